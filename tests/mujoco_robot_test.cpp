// MujocoRobot: the simplan Model rebuilt in MuJoCo as MJCF must be the same robot (masses, frames,
// inertias, joint axes, armature, damping), the state conversion must be lossless, and the PD-held
// robot must behave physically (stand, fall, touch the ground).
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <random>
#include <sstream>

#include "simplan/dynamics.hpp"
#include "simplan/error.hpp"
#include "simplan/mujoco_robot.hpp"
#include "simplan/robot_loader.hpp"
#include "simplan/simulator.hpp"
#include "test_util.hpp"

namespace simplan {
namespace {

// Forward dynamics must agree per entry to 1e-6 relative with a floor of 1 (see
// mujoco_oracle_test.cpp for why a floor of 1 m/s^2 is the right scale); the MJCF carries every
// number in 17 digits and the inertias are diagonalised in double precision, so the real
// agreement is near 1e-12 and anything above 1e-6 is a wrong frame, axis or inertia.
constexpr double kAbaTol = 1e-6;
constexpr int kStates = 20;

MujocoOptions dynamicsOnly() {
  MujocoOptions o;
  o.contacts = false;
  o.pd_actuators = false;
  return o;
}

// q with the joints at `joints` and the root upright, raised so that the lowest contact vertex is
// `clearance` above z = 0.
VecX placedAbove(const Model& model, const VecX& joints, double clearance) {
  VecX q = model.neutral();
  for (int j = 0; j < model.nj(); ++j) q[model.joints[j].q_index] = joints[j];
  Data data(model);
  forwardKinematics(model, data, q);
  double zmin = std::numeric_limits<double>::infinity();
  for (int i = 0; i < model.nvertex(); ++i)
    zmin = std::min(zmin, (data.oMb[model.vertex_body[i]] * model.vertices[i]).z());
  q[2] += clearance - zmin;
  return q;
}

TEST(MujocoRobot, MassesEqualTheModels) {
  for (const std::string& name : test::bundledRobots()) {
    SCOPED_TRACE(name);
    const Model model = loadRobot(name);
    const MujocoRobot robot(model);
    const mjModel* m = robot.model();
    ASSERT_EQ(static_cast<int>(robot.bodyIds().size()), model.nbody());
    EXPECT_EQ(m->nbody, model.nbody() + 1);  // + MuJoCo's world body
    double total = 0;
    for (int i = 1; i < m->nbody; ++i) total += m->body_mass[i];
    EXPECT_NEAR(total, model.totalMass(), 1e-12 * model.totalMass());
    for (int b = 0; b < model.nbody(); ++b)
      EXPECT_EQ(m->body_mass[robot.bodyIds()[b]], model.bodies[b].mass) << model.bodies[b].name;
    EXPECT_EQ(m->nq, model.nq);
    EXPECT_EQ(m->nv, model.nv);
    EXPECT_EQ(m->nu, model.nj());
    EXPECT_EQ(robot.loadWarnings(), "");
  }
}

// Worst per-entry relative error (floor 1) of MuJoCo's qacc against aba() over kStates random
// states, with every joint's damping, the random joint torques and root wrench applied in both.
double abaError(const Model& model, std::string& where) {
  MujocoRobot robot(model, dynamicsOnly());
  mjModel* m = robot.model();
  mjData* d = robot.data();
  Data data(model);
  std::mt19937 rng(7);
  double worst = 0;
  for (int s = 0; s < kStates; ++s) {
    const test::State st = test::randomState(model, rng);
    robot.setState(st.q, st.v);
    // aba() leaves joint damping to the caller's tau; MuJoCo applies it as a passive force.
    VecX tau = st.tau;
    for (const Joint& jt : model.joints) tau[jt.v_index] -= jt.damping * st.v[jt.v_index];
    const VecX qdd = aba(model, data, st.q, st.v, tau);
    const Mat3 R = robot.rootPose().R;
    // simplan's root wrench is in the root frame: MuJoCo's free dofs take a world force and a
    // body-frame moment.
    mju_zero(d->qfrc_applied, m->nv);
    const Vec3 f = R * st.tau.head<3>();
    for (int i = 0; i < 3; ++i) {
      d->qfrc_applied[robot.freeDofAdr() + i] = f[i];
      d->qfrc_applied[robot.freeDofAdr() + 3 + i] = st.tau[3 + i];
    }
    for (int j = 0; j < model.nj(); ++j) d->qfrc_applied[robot.jointDofAdr()[j]] = st.tau[model.joints[j].v_index];
    robot.forward();
    for (int w = 0; w < mjNWARNING; ++w) EXPECT_EQ(d->warning[w].number, 0) << "MuJoCo warning " << w;
    EXPECT_EQ(d->nefc, 0) << "a constraint is active (limit?) in state " << s;
    // MuJoCo's free-joint linear acceleration is the world-frame derivative of the world-frame
    // velocity: R (dv + w x v) in simplan's root-frame terms.
    VecX expect(model.nv), got(model.nv);
    const Vec3 lin = R * (qdd.head<3>() + st.v.segment<3>(3).cross(st.v.head<3>()));
    for (int i = 0; i < 3; ++i) {
      got[i] = lin[i];
      got[3 + i] = qdd[3 + i];
      expect[i] = d->qacc[robot.freeDofAdr() + i];
      expect[3 + i] = d->qacc[robot.freeDofAdr() + 3 + i];
    }
    for (int j = 0; j < model.nj(); ++j) {
      got[model.joints[j].v_index] = qdd[model.joints[j].v_index];
      expect[model.joints[j].v_index] = d->qacc[robot.jointDofAdr()[j]];
    }
    const double e = test::maxRelativeError(got, expect, 1.0);
    if (e > worst) {
      worst = e;
      where = "state " + std::to_string(s);
    }
  }
  std::cout << "[          ] " << model.name << ": qacc max relative error vs aba " << worst << "\n";
  return worst;
}

TEST(MujocoRobot, ForwardDynamicsEqualsAba) {
  for (const std::string& name : test::bundledRobots()) {
    SCOPED_TRACE(name);
    std::string where;
    EXPECT_LT(abaError(loadRobot(name), where), kAbaTol) << "worst in " << where;
  }
}

// The bundled robots have body frames parallel to their parents' and diagonal inertias; these
// URDFs have rotated joint frames, general axes and full inertia tensors.
TEST(MujocoRobot, ForwardDynamicsEqualsAbaOnSharedRobots) {
  const std::string dir = test::sharedRobotsDir();
  if (dir.empty()) GTEST_SKIP() << "shared/robots not found beside the project";
  struct Spec {
    std::string urdf;
    std::map<std::string, std::string> packages;
  };
  const std::vector<Spec> specs = {
      {"talos/urdf/talos_reduced.urdf", {{"talos_data", "talos"}}},
      {"atlas/atlas/atlas_convex_hull.urdf", {{"drake_models", "atlas"}}},
      {"unitree_h1/robots/h1_description/urdf/h1.urdf", {{"h1_description", "unitree_h1/robots/h1_description"}}},
      {"unitree_g1/robots/g1_description/g1_29dof_rev_1_0.urdf", {}},
  };
  for (const Spec& spec : specs) {
    SCOPED_TRACE(spec.urdf);
    if (!std::filesystem::exists(dir + "/" + spec.urdf)) continue;
    LoadOptions lo;
    for (const auto& [name, rel] : spec.packages) lo.package_paths[name] = dir + "/" + rel;
    std::string where;
    EXPECT_LT(abaError(loadRobot(dir + "/" + spec.urdf, lo), where), kAbaTol) << "worst in " << where;
  }
}

TEST(MujocoRobot, StateRoundTrip) {
  for (const bool fixed : {false, true}) {
    SCOPED_TRACE(fixed ? "fixed base" : "floating base");
    LoadOptions lo;
    lo.fixed_base = fixed;
    const Model model = loadRobot("humanoid32", lo);
    MujocoRobot robot(model, dynamicsOnly());
    std::mt19937 rng(11);
    for (int s = 0; s < 10; ++s) {
      const test::State st = test::randomState(model, rng);
      robot.setState(st.q, st.v);
      VecX q, v;
      robot.getState(q, v);
      // Positions, quaternion, joints and the angular velocity are copies and must come back
      // bit for bit.
      ASSERT_EQ(q.size(), model.nq);
      ASSERT_EQ(v.size(), model.nv);
      for (int i = 0; i < model.nq; ++i) EXPECT_EQ(q[i], st.q[i]) << "q " << i;
      for (int i = model.floating_base ? 3 : 0; i < model.nv; ++i) EXPECT_EQ(v[i], st.v[i]) << "v " << i;
      // The linear velocity goes through MuJoCo's world frame and back: R^T (R v) is v to rounding.
      for (int i = 0; i < (model.floating_base ? 3 : 0); ++i)
        EXPECT_NEAR(v[i], st.v[i], 4 * std::numeric_limits<double>::epsilon() * st.v.head<3>().norm()) << "v " << i;
      // And MuJoCo sees the same root pose.
      robot.forward();
      const Pose p = robot.rootPose();
      if (model.floating_base) {
        const Eigen::Quaterniond quat(st.q[6], st.q[3], st.q[4], st.q[5]);
        EXPECT_LT((p.R - quat.normalized().toRotationMatrix()).norm(), 1e-14);
        EXPECT_EQ(p.p, Vec3(st.q.head<3>()));
        const int root = robot.bodyIds()[0];
        for (int i = 0; i < 3; ++i) EXPECT_NEAR(robot.data()->xpos[3 * root + i], st.q[i], 1e-15);
      }
    }
    EXPECT_THROW(robot.setState(VecX::Zero(model.nq + 1), VecX::Zero(model.nv)), Error);
  }
}

TEST(MujocoRobot, StandsUnderPdHold) {
  const Model model = loadRobot("humanoid32");
  ASSERT_TRUE(model.postures.count("stand"));
  const VecX stand = model.postures.at("stand");
  MujocoRobot robot(model);
  const VecX q0 = placedAbove(model, stand, 0.0);
  robot.setState(q0, VecX::Zero(model.nv));
  const double z0 = q0[2];
  double max_dz = 0;
  int min_ncon = 1 << 30;
  const int steps = static_cast<int>(std::lround(2.0 / robot.model()->opt.timestep));
  for (int k = 0; k < steps; ++k) {
    robot.step(stand);
    max_dz = std::max(max_dz, std::abs(robot.rootPose().p.z() - z0));
    if (k > 100) min_ncon = std::min(min_ncon, robot.ncon());
  }
  const Pose p = robot.rootPose();
  std::cout << "[          ] after 2 s: root height change " << p.p.z() - z0 << " m (max " << max_dz
            << "), root tilt " << std::acos(std::clamp(p.R(2, 2), -1.0, 1.0)) << " rad, fewest contacts " << min_ncon
            << "\n";
  EXPECT_LT(max_dz, 0.05);
  EXPECT_GT(p.R(2, 2), std::cos(0.1)) << "the root tipped over";
  EXPECT_GT(min_ncon, 0) << "the feet left the ground";
  // The PD torques stay within the effort limits.
  for (int j = 0; j < model.nj(); ++j) EXPECT_LE(std::abs(robot.jointTorques()[j]), model.joints[j].effort_limit);
}

TEST(MujocoRobot, DroppedRobotFallsAndTouchesTheGround) {
  const Model model = loadRobot("humanoid32");
  const VecX stand = model.postures.at("stand");
  MujocoRobot robot(model);
  const VecX q0 = placedAbove(model, stand, 1.0);
  robot.setState(q0, VecX::Zero(model.nv));
  robot.forward();
  EXPECT_EQ(robot.ncon(), 0);
  const double dt = robot.model()->opt.timestep;
  // Free fall for 0.3 s (the lowest point falls 0.44 m): no contact yet, the root drops by g t^2 / 2.
  const int fall = static_cast<int>(std::lround(0.3 / dt));
  for (int k = 0; k < fall; ++k) {
    robot.step(stand);
    ASSERT_EQ(robot.ncon(), 0) << "contact at t = " << robot.time();
  }
  const double t = robot.time();
  EXPECT_NEAR(q0[2] - robot.rootPose().p.z(), 0.5 * 9.81 * t * t, 0.01);
  // The ground is reached after about 0.45 s.
  int first_contact = -1;
  for (int k = 0; k < static_cast<int>(std::lround(1.0 / dt)) && first_contact < 0; ++k) {
    robot.step(stand);
    if (robot.ncon() > 0) first_contact = k;
  }
  ASSERT_GE(first_contact, 0) << "no ground contact within 1.3 s of a 1 m drop";
  EXPECT_NEAR(robot.time(), std::sqrt(2.0 / 9.81), 0.03);
  // Nothing sinks through the ground.
  for (int k = 0; k < static_cast<int>(std::lround(1.0 / dt)); ++k) robot.step(stand);
  EXPECT_GT(robot.ncon(), 0);
  const mjData* d = robot.data();
  for (int c = 0; c < d->ncon; ++c) EXPECT_GT(d->contact[c].dist, -0.02) << "contact " << c;
}

TEST(MujocoRobot, RefusedModelThrowsWithMujocosMessage) {
  Model model = loadRobot("humanoid32");
  model.bodies[3].mass = 0;
  model.bodies[3].inertia.setZero();
  const auto handler = mju_user_warning;
  try {
    MujocoRobot robot(model);
    ADD_FAILURE() << "MuJoCo accepted a moving body without mass";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("mjMINVAL"), std::string::npos) << e.what();
  }
  EXPECT_EQ(mju_user_warning, handler) << "the warning handler was not restored";
  // The bound options let MuJoCo take it.
  MujocoOptions o;
  o.bound_mass = 1e-6;
  o.bound_inertia = 1e-9;
  EXPECT_NO_THROW(MujocoRobot(model, o));
}

// A knee driven 1 rad past its range stops at its limit in MuJoCo (a joint limit of its own solver)
// as in simplan (Joint::limit_kp): MuJoCo is the oracle that simplan's stop is where a stop is.
TEST(MujocoRobot, AJointDrivenPastItsRangeStopsWhereSimplansStops) {
  LoadOptions fixed;
  fixed.fixed_base = true;
  const Model model = loadRobot("humanoid32", fixed);
  const int knee = model.jointIndex("l_knee_p");
  const Joint& jt = model.joints[knee];
  VecX target = model.postures.at("stand");
  target[knee] = jt.upper - 0.3;
  MujocoOptions hung;  // in the air: no ground
  hung.contacts = false;
  MujocoRobot robot(model, hung);
  robot.setState(target, VecX::Zero(model.nv));  // a fixed base: q is the joints
  const Simulator sim(model, Environment{});
  SimData d(sim);
  reset(sim, d, target, VecX::Zero(model.nv));
  target[knee] = jt.upper + 1.0;
  const int steps = static_cast<int>(std::lround(2.0 / robot.model()->opt.timestep));
  for (int k = 0; k < steps; ++k) robot.step(target);
  for (int k = 0; k < 2000; ++k) step(sim, d, target);
  VecX q, v;
  robot.getState(q, v);
  std::cout << "[          ] knee past its upper limit: MuJoCo " << q[jt.q_index] - jt.upper << " rad, simplan "
            << d.q[jt.q_index] - jt.upper << " rad\n";
  EXPECT_NEAR(q[jt.q_index], jt.upper, 0.02);
  EXPECT_NEAR(d.q[jt.q_index], q[jt.q_index], 0.02);
}

TEST(MujocoRobot, MovesAndRejectsBadTargets) {
  const Model model = loadRobot("biped12");
  MujocoRobot a(model);
  const mjModel* m = a.model();
  MujocoRobot b(std::move(a));
  EXPECT_EQ(b.model(), m);
  EXPECT_EQ(a.model(), nullptr);
  MujocoRobot c(model, dynamicsOnly());
  c = std::move(b);
  EXPECT_EQ(c.model(), m);
  EXPECT_THROW(c.step(VecX::Zero(model.nj() + 1)), Error);
  MujocoRobot passive(model, dynamicsOnly());
  EXPECT_THROW(passive.step(VecX::Zero(model.nj())), Error);
  EXPECT_NO_THROW(passive.step());
}

}  // namespace
}  // namespace simplan

// The accuracy bench's two references. CVODE against closed forms (a damped linear oscillator, an
// undamped pendulum's energy, a free-falling humanoid's centre of mass and angular momentum), then
// the fixed-step simulator against CVODE: first-order convergence, and a 1e-5 s run close enough to
// serve as the reference where CVODE cannot go (contact). Also: the contact scenario does what it
// says, and a blown-up run is reported as such.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "simplan/dynamics.hpp"
#include "simplan/robot_loader.hpp"
#include "simplan/simulator.hpp"
#include "simulator/accuracy.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

namespace simplan {
namespace {

// One link on a continuous hinge about y, fixed base: mass m, centre of mass l along x, Iyy about it.
constexpr double kMass = 2.0, kLength = 0.5, kIyy = 0.1;

Model pendulum() {
  const fs::path dir = fs::temp_directory_path() / ("simplan_accuracy_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path urdf = dir / "pendulum.urdf";
  std::ofstream(urdf) << "<robot name=\"pendulum\">"
                         "<link name=\"base\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" iyy=\"1\" izz=\"1\" "
                         "ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>"
                         "<link name=\"arm\"><inertial><origin xyz=\""
                      << kLength << " 0 0\"/><mass value=\"" << kMass << "\"/><inertia ixx=\"0.01\" iyy=\"" << kIyy
                      << "\" izz=\"0.01\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>"
                         "<joint name=\"hinge\" type=\"continuous\"><parent link=\"base\"/><child link=\"arm\"/>"
                         "<axis xyz=\"0 1 0\"/></joint></robot>\n";
  LoadOptions opt;
  opt.fixed_base = true;
  return loadRobot(urdf.string(), opt);
}

accuracy::Scenario hold(const Model& m, double q0, double duration) {
  accuracy::Scenario s;
  s.name = "pendulum";
  s.model = &m;
  s.q0 = VecX::Constant(1, q0);
  s.v0 = VecX::Zero(1);
  s.target = [](double, VecX& qd) { qd.setZero(); };
  s.duration = duration;
  return s;
}

TEST(Accuracy, CvodeMatchesDampedOscillator) {
  // No gravity: J qdd = -kp q - (kd + damping) qd, whose solution is closed form.
  Model m = pendulum();
  m.gravity.setZero();
  Joint& j = m.joints[0];
  j.kp = 10, j.kd = 0.3, j.damping = 0.1, j.armature = 0.05;
  const double J = kIyy + kMass * kLength * kLength + j.armature, c = j.kd + j.damping;
  const double w0 = std::sqrt(j.kp / J), zeta = c / (2 * std::sqrt(j.kp * J)), wd = w0 * std::sqrt(1 - zeta * zeta);
  const double q0 = 0.5;
  const accuracy::Trajectory t = accuracy::integrateCvode(hold(m, q0, 3.0));
  ASSERT_EQ(t.time.size(), 300u);
  double worst = 0;
  for (size_t k = 0; k < t.time.size(); ++k) {
    const double s = t.time[k];
    const double exact = q0 * std::exp(-zeta * w0 * s) * (std::cos(wd * s) + zeta * w0 / wd * std::sin(wd * s));
    worst = std::max(worst, std::abs(t.q[k][0] - exact));
  }
  EXPECT_LT(worst, 1e-8);
}

TEST(Accuracy, CvodeConservesPendulumEnergy) {
  Model m = pendulum();  // passive: no gains, damping or armature without an overlay
  // q = 0 holds the arm horizontal and q > 0 lowers it: from 0.2 it swings through the bottom to
  // pi - 0.2, at up to 6 rad/s.
  const accuracy::Trajectory t = accuracy::integrateCvode(hold(m, 0.2, 3.0));
  Data d(m);
  const auto energy = [&](size_t k) { return kineticEnergy(m, d, t.q[k], t.v[k]) + potentialEnergy(m, d, t.q[k]); };
  const VecX q0 = VecX::Constant(1, 0.2);
  const double e0 = potentialEnergy(m, d, q0), scale = kMass * 9.81 * kLength;
  double worst = 0, swing = 0;
  for (size_t k = 0; k < t.time.size(); ++k) {
    worst = std::max(worst, std::abs(energy(k) - e0));
    swing = std::max(swing, std::abs(t.q[k][0] - 0.2));
  }
  EXPECT_GT(swing, 2.5);  // it does swing
  EXPECT_LT(worst / scale, 1e-8);
}

// The flight scenario once for every test that needs it: CVODE and simplan at three steps.
struct Flight {
  Model model;
  accuracy::Scenario scenario;
  accuracy::Trajectory cvode;
  accuracy::Table table;
  Flight() : model(loadRobot("humanoid32")), scenario(accuracy::smoothFlightScenario(model, 1.0)) {
    cvode = accuracy::integrateCvode(scenario);
    for (double dt : {1e-3, 1e-4, 1e-5}) {
      accuracy::Row r;
      const accuracy::Trajectory run = accuracy::simulate(scenario, dt);
      r.dt = dt;
      r.errors = accuracy::compare(model, cvode, run);
      r.diverged = run.diverged;
      r.clamped_steps = run.clamped_steps;
      table.rows.push_back(r);
    }
  }
};

const Flight& flight() {
  static const Flight f;
  return f;
}

TEST(Accuracy, CvodeFlightFollowsFreeFall) {
  // In free fall the centre of mass follows a parabola and the angular momentum about it is
  // constant, whatever the servos do: this checks the root's kinematic equations in the RHS.
  const Flight& f = flight();
  const Model& m = f.model;
  Data d(m);
  const Vec3 c0 = centerOfMass(m, d, f.scenario.q0);
  const Vec6 h0 = momentum(m, d, f.scenario.q0, f.scenario.v0);
  const double mass = m.totalMass();
  const Vec3 cdot0 = h0.tail<3>() / mass, hG0 = h0.head<3>() - c0.cross(h0.tail<3>());
  double pos = 0, ang = 0;
  for (size_t k = 0; k < f.cvode.time.size(); ++k) {
    const double s = f.cvode.time[k];
    const Vec3 c = centerOfMass(m, d, f.cvode.q[k]);
    const Vec6 h = momentum(m, d, f.cvode.q[k], f.cvode.v[k]);
    pos = std::max(pos, (c - (c0 + cdot0 * s + 0.5 * m.gravity * s * s)).norm());
    ang = std::max(ang, (h.head<3>() - c.cross(h.tail<3>()) - hG0).norm());
  }
  EXPECT_LT(pos, 1e-8);
  EXPECT_LT(ang, 1e-8 * std::max(1.0, hG0.norm()));
}

TEST(Accuracy, SimplanConvergesToCvodeAtFirstOrder) {
  const Flight& f = flight();
  const auto& r = f.table.rows;
  for (const accuracy::Row& row : r) {
    EXPECT_FALSE(row.diverged) << row.dt;
    EXPECT_EQ(row.clamped_steps, 0) << "the flight must stay smooth, dt " << row.dt;
  }
  const double joint_ratio = r[0].errors.rms_joint / r[1].errors.rms_joint;
  const double attitude_ratio = r[0].errors.rms_attitude / r[1].errors.rms_attitude;
  EXPECT_GT(joint_ratio, 5);
  EXPECT_LT(joint_ratio, 20);
  EXPECT_GT(attitude_ratio, 5);
  EXPECT_LT(attitude_ratio, 20);
  EXPECT_GT(r[1].errors.rms_joint, r[2].errors.rms_joint);
}

TEST(Accuracy, TinyStepIsAReference) {
  const accuracy::Errors& e = flight().table.rows[2].errors;
  EXPECT_LT(e.rms_joint, 1e-4);
  EXPECT_LT(e.max_joint, 1e-4);
  EXPECT_LT(e.rms_attitude, 1e-4);
}

TEST(Accuracy, KneeScenarioEndsKneeling) {
  // The contact scenario is only worth its name if the robot does land on its knee pads and come to
  // rest there (no balance controller keeps it so: a retuned robot could topple instead).
  const Model m = loadRobot("humanoid32");
  const accuracy::Scenario s = accuracy::kneeContactScenario(m, 2.0);
  const accuracy::Trajectory t = accuracy::simulate(s, 1e-3);
  ASSERT_FALSE(t.diverged);
  const VecX& q = t.q.back();
  Data d(m);
  forwardKinematics(m, d, q);
  double pad = 1e9, rest = 1e9;
  for (int i = 0; i < m.nvertex(); ++i) {
    const double z = (d.oMb[m.vertex_body[i]] * m.vertices[i]).z();
    const std::string& link = m.frames[m.vertex_frame[i]].name;
    if (link.find("knee_pad") != std::string::npos) pad = std::min(pad, z);
    else if (link.find("foot") == std::string::npos) rest = std::min(rest, z);
  }
  EXPECT_LT(pad, 0.0);    // knee pads on the ground
  EXPECT_GT(rest, 0.01);  // nothing but pads and feet touches
  const Eigen::Quaterniond root(q[6], q[3], q[4], q[5]);
  EXPECT_LT(Eigen::AngleAxisd(root).angle(), 0.1);  // upright
  EXPECT_LT(t.v.back().cwiseAbs().maxCoeff(), 0.02);  // at rest
}

TEST(Accuracy, DivergenceIsReportedNotThrown) {
  // A 1 kg box landing on very stiff ground: at 10 ms the explicit contact spring (dt^2 k / m far
  // above the bound of 4 + 2 dt kd / m of semi-implicit Euler with implicit damping) throws it off at
  // thousands of m/s. The run must stop and say
  // so; the comparison then gives NaN.
  const fs::path dir = fs::temp_directory_path() / ("simplan_accuracy_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "stiffbox.urdf")
      << "<robot name=\"stiffbox\"><link name=\"body\"><inertial><mass value=\"1\"/><inertia ixx=\"0.01\" "
         "iyy=\"0.01\" izz=\"0.01\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial><collision><geometry><box "
         "size=\"0.2 0.2 0.2\"/></geometry></collision></link></robot>\n";
  std::ofstream(dir / "stiffbox.yaml") << "urdf: stiffbox.urdf\ngeometry: {spacing: 0.2}\ncontact:\n  default: "
                                          "{kp: 1.0e8, kd: 10, kp_h: 1.0e4, kd_h: 10, mu: 0.8}\n";
  const Model m = loadRobot((dir / "stiffbox.yaml").string());
  accuracy::Scenario s;
  s.name = "stiff box";
  s.model = &m;
  s.env = Environment::flatGround();
  s.q0 = m.neutral();
  s.q0[2] = groundedRootHeight(m, s.q0) + 0.005;
  s.v0 = VecX::Zero(m.nv);
  s.v0[2] = -1.0;
  s.target = [](double, VecX&) {};
  s.duration = 0.1;
  const accuracy::Trajectory fine = accuracy::simulate(s, 1e-5);
  EXPECT_FALSE(fine.diverged);
  ASSERT_EQ(fine.time.size(), 10u);
  const accuracy::Trajectory coarse = accuracy::simulate(s, 1e-2);
  EXPECT_TRUE(coarse.diverged);
  EXPECT_LT(coarse.steps, 10);
  EXPECT_TRUE(std::isnan(accuracy::compare(m, fine, coarse).rms_joint));
}

// geometry.max_vertices under the patch law, where a link's stiffness does not depend on its vertex
// count, changes only the shape: G1 (mesh collision geometry, 27,956 hull vertices) toppling onto its
// hands and knees through hulls cut to 128 vertices a link lands where the full hulls land, within
// a few times the full geometry's own error at half the time step. A reduction that kept the wrong
// vertices (or moved them) would land elsewhere.
TEST(Accuracy, ReducedMeshHullsLandWhereTheFullHullsLand) {
  const std::string shared = test::sharedRobotsDir();
  if (shared.empty()) GTEST_SKIP() << "../shared/robots is absent";
  const std::string overlay = std::string(SIMPLAN_SOURCE_DIR) + "/bench/robots/unitree_g1_patch.yaml";
  const Model full = loadRobot(overlay);
  LoadOptions o;
  o.max_vertices = 128;
  const Model cut = loadRobot(overlay, o);
  ASSERT_LT(cut.nvertex(), full.nvertex() / 5);
  const accuracy::Trajectory a = accuracy::simulate(accuracy::toppleScenario(full, 2.0), 1e-3);
  const accuracy::Trajectory b = accuracy::simulate(accuracy::toppleScenario(cut, 2.0), 1e-3);
  const accuracy::Trajectory half = accuracy::simulate(accuracy::toppleScenario(full, 2.0), 5e-4);
  ASSERT_FALSE(a.diverged || b.diverged || half.diverged);
  auto rootRms = [&](const accuracy::Trajectory& x) {
    double s = 0;
    for (size_t k = 0; k < a.q.size(); ++k) s += (x.q[k].head<3>() - a.q[k].head<3>()).squaredNorm();
    return std::sqrt(s / a.q.size());
  };
  // It does fall: the root ends far from where it started.
  EXPECT_GT((a.q.back().head<3>() - a.q.front().head<3>()).norm(), 0.2);
  const double cut_error = rootRms(b), step_error = rootRms(half);
  EXPECT_LT(cut_error, std::max(3 * step_error, 0.005)) << "the time step's own error: " << step_error;
  EXPECT_LT(accuracy::compare(full, a, b).rms_attitude, 0.01);
}

}  // namespace
}  // namespace simplan

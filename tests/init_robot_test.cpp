// simplan init-robot: the guesses against what the bundled robots' hand-written overlays say, and the
// written overlay of every robot in ../shared/robots loaded, held standing and toppled.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "simplan/dynamics.hpp"
#include "simplan/init_robot.hpp"
#include "simplan/objective.hpp"
#include "simplan/robot_loader.hpp"
#include "simplan/settle.hpp"
#include "simplan/simulator.hpp"
#include "simulator/accuracy.hpp"
#include "test_util.hpp"

namespace simplan {
namespace {

namespace fs = std::filesystem;

std::string bundledUrdf(const std::string& name) { return bundledRobotsDir() + "/" + name + "/" + name + ".urdf"; }

Model bare(const std::string& urdf, LoadOptions o = {}) {
  o.bare = true;
  return loadRobot(urdf, o);
}

TEST(InitRobot, OtherSideSwapsTheNamingConventionsOfPublicRobots) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"l_hip_y", "r_hip_y"},                // humanoid32, iCub, Atlas (l_leg_hpz)
      {"leg_left_1_joint", "leg_right_1_joint"},  // TALOS
      {"left_knee_joint", "right_knee_joint"},    // Unitree
      {"LLEG_JOINT0", "RLEG_JOINT0"},        // JAXON
      {"LF_HAA", "RF_HAA"},                  // ANYmal
      {"LeftKnee", "RightKnee"},
      {"arm-L-elbow", "arm-R-elbow"},
      {"l_hip_r", "r_hip_r"},                // the last "r" is the roll axis
      {"leg_r_left", "leg_r_right"},         // a side word wins over a letter
  };
  for (const auto& [a, b] : cases) {
    EXPECT_EQ(init::otherSide(a), b) << a;
    EXPECT_EQ(init::otherSide(b), a) << b;
  }
  for (const char* none : {"torso_pitch", "neck_y", "waist_yaw_joint", "head"})
    EXPECT_EQ(init::otherSide(none), "") << none;
}

// The hand-written overlays of the bundled robots are the oracle: the pairs found from the bare
// URDF's names are exactly theirs, and so are the feet found from the geometry.
TEST(InitRobot, MirrorPairsAndFeetMatchTheBundledRobotsHandWrittenOverlays) {
  for (const std::string& name : test::bundledRobots()) {
    const Model hand = loadRobot(name);
    const Model m = bare(bundledUrdf(name));
    std::set<std::pair<std::string, std::string>> expected, found;
    for (const Joint& jt : hand.joints)
      if (jt.mirror >= 0 && hand.joints[jt.mirror].name != jt.name) {
        const auto& other = hand.joints[jt.mirror].name;
        expected.insert(std::minmax(jt.name, other));
      }
    for (const auto& p : init::mirrorPairsByName(m)) found.insert(std::minmax(p.left, p.right));
    EXPECT_FALSE(expected.empty()) << name;
    EXPECT_EQ(found, expected) << name;

    const init::Feet feet = init::findFeet(m);
    ASSERT_GE(feet.left, 0) << name << ": " << feet.why;
    EXPECT_EQ(m.frames[feet.left].name, hand.frames[hand.left_foot].name) << name;
    EXPECT_EQ(m.frames[feet.right].name, hand.frames[hand.right_foot].name) << name;
  }
}

// The gains follow the load: the same robot with every mass doubled gets about double the gravity
// stiffness and kp on its legs (the frequency floor aside), so the guess reads the model, not a table.
TEST(InitRobot, GainsScaleWithTheWeightEachJointCarries) {
  const Model m = bare(bundledUrdf("biped12"));
  Model heavy = m;
  for (Body& b : heavy.bodies) b.mass *= 2, b.inertia *= 2;
  heavy.finalize();
  const init::Feet feet = init::findFeet(m);
  const auto g1 = init::servoGains(m, feet).joints, g2 = init::servoGains(heavy, feet).joints;
  int legs = 0;
  for (int j = 0; j < m.nj(); ++j) {
    EXPECT_NEAR(g2[j].gravity_stiffness, 2 * g1[j].gravity_stiffness, 1e-9 * g1[j].gravity_stiffness) << m.joints[j].name;
    if (!g1[j].on_leg) continue;
    ++legs;
    EXPECT_GT(g1[j].gravity_stiffness, 0) << m.joints[j].name;
    // Doubled too, but for the armature's fixed share where the frequency floor decides.
    const double floor_share = g1[j].armature * std::pow(2 * M_PI * init::GainOptions{}.min_frequency, 2);
    EXPECT_NEAR(g2[j].kp, 2 * g1[j].kp, floor_share + 1e-9 * g1[j].kp) << m.joints[j].name;
  }
  EXPECT_EQ(legs, 12);
}

// The servo bound, checked by simulation: biped12 floating free without gravity, each joint set off
// by 0.1 rad and held at zero by explicit PD (a servo closing its loop every 1 ms). Under the bounded
// kd every joint settles; under the kd that the carried bodies ask for it blows up. And where kp
// alone breaks the bound (a 30 ms servo), kd is left as wanted and servo_mode says so.
TEST(InitRobot, HeldKdKeepsExplicitServosStableWhereTheWantedKdIsNot) {
  Model m = bare(bundledUrdf("biped12"));
  const init::Feet feet = init::findFeet(m);
  const init::ServoGains servo = init::servoGains(m, feet);
  const auto& gains = servo.joints;
  int held = 0;
  for (const auto& g : gains) held += g.kd < g.kd_wanted;
  ASSERT_GT(held, 0) << "nothing to check: no kd was held";
  EXPECT_LE(servo.servo_mode, 2 + 1e-2);
  const auto run = [&](bool bounded) {
    Model r = m;
    r.gravity.setZero();
    for (int j = 0; j < r.nj(); ++j) {
      r.joints[j].armature += gains[j].armature;
      r.joints[j].kp = gains[j].kp;
      r.joints[j].kd = bounded ? gains[j].kd : gains[j].kd_wanted;
      r.joints[j].damping = 0;
    }
    r.finalize();
    SimOptions o;
    o.implicit_pd = false;
    const Simulator sim(r, Environment{}, o);
    SimData d(sim);
    VecX q = r.neutral();
    for (int j = 0; j < r.nj(); ++j) q[r.joints[j].q_index] += 0.1;
    reset(sim, d, q, VecX::Zero(r.nv));
    const VecX zero = VecX::Zero(r.nj());
    for (int k = 0; k < 2000 && d.q.allFinite(); ++k) step(sim, d, zero);
    double worst = d.q.allFinite() ? 0 : INFINITY;
    for (int j = 0; d.q.allFinite() && j < r.nj(); ++j) worst = std::max(worst, std::abs(d.q[r.joints[j].q_index]));
    return worst;
  };
  EXPECT_LT(run(true), 1e-3) << "bounded kd: a joint still off after 2 s";
  EXPECT_GT(run(false), 0.1) << "the wanted kd did not blow up: the bound is not what held it";
  init::GainOptions slow;
  slow.dt = 0.03;
  const init::ServoGains past = init::servoGains(m, feet, slow);
  EXPECT_GT(past.servo_mode, 4);
  EXPECT_EQ(past.dt, slow.dt);
  for (const auto& g : past.joints) EXPECT_EQ(g.kd, g.kd_wanted);
}

// The command on a bundled robot's bare URDF (its hand-written overlay lies beside it and must not be
// read): the overlay it writes loads, says at its top that the robot stands, and gives every joint
// gains, every off-plane joint a partner, and the feet the hand-written overlay names.
TEST(InitRobot, TheCommandWritesAnOverlayThatLoadsAndStandsForABareUrdf) {
  const fs::path out = test::freshTempDir("InitRobot", "command") / "sub" / "biped12.yaml";
  const auto r = test::run(std::string(SIMPLAN_BINARY) + " init-robot " + bundledUrdf("biped12") + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(out);
  std::string first, second, third;
  std::getline(in, first), std::getline(in, second), std::getline(in, third);
  EXPECT_EQ(third.rfind("# Checked: holding `stand` on flat ground", 0), 0u) << third;
  const Model m = loadRobot(out.string());
  // Whether it came to rest, as `settle` finds it over the same 5 s.
  const RestingPose rest = settlePosture(m, Environment::flatGround(), SimOptions{}, m.postures.at("stand"), 0, 0, 5.0);
  EXPECT_NE(third.find(rest.speed > 0.01 ? "still moved at" : "the root was at rest"), std::string::npos)
      << third << "\nsettle: " << rest.speed << " m/s";
  const Model hand = loadRobot("biped12");
  EXPECT_EQ(m.frames[m.left_foot].name, hand.frames[hand.left_foot].name);
  for (const Joint& jt : m.joints) {
    EXPECT_GT(jt.kp, 0) << jt.name;
    EXPECT_GT(jt.kd, 0) << jt.name;
    EXPECT_GT(jt.armature, 0) << jt.name;
    EXPECT_GE(jt.mirror, 0) << jt.name;
  }
  EXPECT_EQ(m.contact_law, ContactLaw::Patch);
  // Bad input: one line, exit code 2.
  const auto bad = test::run(std::string(SIMPLAN_BINARY) + " init-robot " + bundledUrdf("biped12") + " --out x.txt");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--out"), std::string::npos) << bad.output;
}

struct Shared {
  std::string name, urdf;
  std::vector<std::string> packages;  // NAME=DIR under ../shared/robots
  std::string skip;                   // why the robot cannot stand, when it cannot
  std::string options = "";           // more init-robot options, each with its reason beside the robot
};

// Every robot in ../shared/robots: `simplan init-robot` writes an overlay that loads and, on its
// own check, holds `stand` for 5 s; this test then holds it again for 5 s from the written file, and
// topples it (3 s, root pitched 0.3 rad) without the simulation blowing up.
TEST(InitRobot, EverySharedRobotGetsAnOverlayThatLoadsAndStands) {
  const std::string shared = test::sharedRobotsDir();
  if (shared.empty()) GTEST_SKIP() << "../shared/robots is absent";
  const std::vector<Shared> robots = {
      {"talos_reduced", "talos/urdf/talos_reduced.urdf", {"talos_data=talos"}, ""},
      {"talos_full", "talos/urdf/talos_full_v2.urdf", {"talos_data=talos"}, ""},
      {"atlas_hull", "atlas/atlas/atlas_convex_hull.urdf", {"drake_models=atlas"}, ""},
      {"atlas_minimal", "atlas/atlas/atlas_minimal_contact.urdf", {"drake_models=atlas"}, ""},
      // MuJoCo Menagerie's H1 armature: under the default floor (0.0198 kg m^2) the servo bound holds
      // the ankles' kd so low that the stand still sways after 15 s.
      {"h1", "unitree_h1/robots/h1_description/urdf/h1.urdf", {"h1_description=unitree_h1/robots/h1_description"}, "",
       " --armature 0.1"},
      {"g1", "unitree_g1/robots/g1_description/g1_29dof_rev_1_0.urdf", {}, ""},
      {"berkeley", "berkeley_humanoid_lite_biped/data/urdf/berkeley_humanoid_lite_biped.urdf", {}, ""},
      {"icub", "icub/iCub/robots/iCubGazeboV2_7/model.urdf", {"iCub=icub/iCub"}, ""},
      {"anymal", "anymal_b/urdf/anymal.urdf", {"anymal_b_simple_description=anymal_b"}, ""},
      {"jaxon", "jaxon/urdf/jaxon_jvrc.urdf", {"jaxon_description=jaxon"},
       "its collision meshes (.dae) are not in ../shared/robots, so it has no contact vertices"},
  };
  const fs::path dir = test::freshTempDir("InitRobot", "shared");
  for (const Shared& r : robots) {
    SCOPED_TRACE(r.name);
    if (!r.skip.empty()) {
      std::cout << "[ SKIPPED  ] " << r.name << ": " << r.skip << "\n";
      continue;
    }
    const fs::path out = dir / (r.name + ".yaml");
    std::string cmd = std::string(SIMPLAN_BINARY) + " init-robot " + shared + "/" + r.urdf + " --out " + out.string() + r.options;
    for (const auto& p : r.packages) cmd += " --package-path " + p.substr(0, p.find('=')) + "=" + shared + "/" + p.substr(p.find('=') + 1);
    const test::CommandResult res = test::run(cmd);
    ASSERT_EQ(res.exit_code, 0) << res.output;
    ASSERT_TRUE(fs::exists(out)) << res.output;
    EXPECT_NE(res.output.find("stands"), std::string::npos) << res.output;

    const Model m = loadRobot(out.string());
    ASSERT_TRUE(m.postures.count("stand"));
    for (const Joint& jt : m.joints) EXPECT_GT(jt.kp, 0) << jt.name;
    const VecX stand = m.postures.at("stand");
    const VecX q0 = configurationOnGround(m, stand);
    const Simulator sim(m, Environment::flatGround());
    SimData d(sim);
    reset(sim, d, q0, VecX::Zero(m.nv));
    Data fk(m);
    const double h0 = centerOfMass(m, fk, q0).z();
    for (int k = 0; k < 15000; ++k) step(sim, d, stand);
    ASSERT_TRUE(d.q.allFinite());
    EXPECT_GT(centerOfMass(m, fk, d.q).z(), 0.9 * h0);
    // At rest, as a problem's start must be after its settle time: a leg's kd damps the body it
    // carries as far as the servo bound allows (H1 swayed at 0.04 m/s after 5 s when it damped only
    // its own subtree). Under the bound iCub and Atlas take up to 10 s.
    std::printf("%s: root speed %.4f m/s after 15 s\n", r.name.c_str(), d.v.head<3>().norm());
    EXPECT_LT(d.v.head<3>().norm(), kRestSpeed) << "still moving after 15 s";
    // And under explicit PD, the law of a servo that closes its loop once a step and of the MuJoCo
    // replay: a kd past its stability bound chatters there and throws the robot over (G1's did).
    SimOptions explicit_pd;
    explicit_pd.implicit_pd = false;
    const Simulator servo(m, Environment::flatGround(), explicit_pd);
    SimData e(servo);
    reset(servo, e, q0, VecX::Zero(m.nv));
    double tilt = 0;
    for (int k = 0; k < 3000; ++k) {
      step(servo, e, stand);
      tilt = std::max(tilt, std::acos(std::clamp(rootPose(e.q).R(2, 2), -1.0, 1.0)));
    }
    ASSERT_TRUE(e.q.allFinite()) << "explicit PD";
    EXPECT_GT(centerOfMass(m, fk, e.q).z(), 0.9 * h0) << "explicit PD";
    EXPECT_LT(tilt, 0.3) << "explicit PD";
    // Nor does it blow up when it falls onto whatever it meets first (dense mesh links included).
    EXPECT_FALSE(accuracy::simulate(accuracy::toppleScenario(m, 3.0), 1e-3).diverged);
  }
}

}  // namespace
}  // namespace simplan

// Robust planning: the scenario reader, the worlds it draws, that each perturbation changes what it
// names and nothing else (against physics where there is an oracle: the friction angle of a slide,
// the standing weight, a delayed servo), the aggregations, racing against scoring every world, and
// that a robust run gives the same result on one and two threads and after kill and resume.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>


#include "simplan/error.hpp"
#include "simplan/planner.hpp"
#include "simplan/problem.hpp"
#include "simplan/robot_loader.hpp"
#include "simplan/robust_objective.hpp"
#include "simplan/robustness.hpp"
#include "simplan/robustness_report.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

namespace simplan {
namespace {

const std::string kHumanoid = std::string(SIMPLAN_SOURCE_DIR) + "/problems/robots/humanoid32/humanoid32.yaml";

fs::path tempDir(const std::string& name) { return test::freshTempDir("robustness", name); }

// A short knee problem (as search_test's) with the given robustness section.
std::string problemWith(const fs::path& dir, const std::string& robustness, const std::string& name = "p.yaml",
                        const std::string& search = "{population: 24, budget_rollouts: 96, seed: 3}") {
  const std::string path = (dir / name).string();
  std::ofstream(path) << "robot: " << kHumanoid << R"(
start: {posture: stand, settle_time: 0.2}
goal: {posture: kneel, root: {position: [0.21, 0, 0.524]}}
search_space: {symmetric: true, duration: [1.0, 1.4], settle_time: 0.3}
search: )" << search << "\n"
                      << robustness;
  return path;
}

// Every world from the first generation on (the curriculum has its own test).
const char* kEnsemble = R"(robustness:
  scenarios: 4
  curriculum: false
  link_groups: {trunk: [pelvis, chest]}
  joint_groups: {legs: ["*_hip_?", "*_knee_p", "*_ankle_?"]}
  perturb:
    contact.*.mu: {scale: [0.7, 1.3]}
    contact.default.kp: {scale: [0.5, 2.0], distribution: log_uniform}
    kp_scale.legs: {range: [0.85, 1.15]}
    mass_scale.trunk: {range: [0.9, 1.1]}
    com_offset.trunk.x: {range: [-0.02, 0.02]}
    joint_offset.l_knee_p: {range: [-0.005, 0.005]}
    start.pitch: {range: [-0.02, 0.02]}
    control.latency_steps: {range: [0, 2]}
    contact.vertex_jitter: {range: [0, 0.003]}
  drag_anchor_probability: 0.5
  carry_start_anchors_probability: 0.5
)";

std::string errorOf(const std::string& path, const Model& m) {
  try {
    readProblem(path, m);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(RobustnessSettings, ReadsTheSectionAndExpandsWildcards) {
  const fs::path dir = tempDir("read");
  const Model m = loadRobot(kHumanoid, {});
  const Problem p = readProblem(problemWith(dir, kEnsemble), m);
  const RobustnessSettings& st = p.robustness;
  EXPECT_EQ(st.scenarios, 4);
  EXPECT_TRUE(st.enabled());
  // contact.*.mu: one per contact group of humanoid32 (default, knees).
  int mu = 0;
  for (const Perturbation& q : st.perturbations) mu += q.name.find(".mu") != std::string::npos;
  EXPECT_EQ(mu, static_cast<int>(m.contact_groups.size()));
  EXPECT_EQ(st.perturbations.size(), m.contact_groups.size() + 8);
  for (const Perturbation& q : st.perturbations)
    if (q.target == Perturbation::Parameter) {
      EXPECT_EQ(st.params.params[q.param].name, q.name);
    }
}

TEST(RobustnessSettings, BadInputNamesFileLineAndKey) {
  const fs::path dir = tempDir("bad");
  const Model m = loadRobot(kHumanoid, {});
  struct Case {
    std::string section, key;
  };
  const std::vector<Case> cases = {
      {"robustness: {scenarios: 0}", "robustness.scenarios"},
      {"robustness: {aggregate: median}", "robustness.aggregate"},
      {"robustness: {wobble: 1}", "robustness.wobble"},
      {"robustness: {perturb: {joint_offset.l_knee_p: {scale: [0.9, 1.1]}}}", "robustness.perturb.joint_offset.l_knee_p.scale"},
      {"robustness: {perturb: {mass_scale.nothing: {range: [0.9, 1.1]}}}", "robustness.perturb.mass_scale.nothing"},
      {"robustness: {perturb: {contact.default.mu: {range: [0.0, 1.1]}}}", "robustness.perturb.contact.default.mu"},
      {"robustness: {perturb: {contact.default.kp: {scale: [0, 2], distribution: log_uniform}}}",
       "robustness.perturb.contact.default.kp"},
      {"robustness: {perturb: {joint_offset.no_such_*: {range: [-0.01, 0.01]}}}", "robustness.perturb.joint_offset.no_such_*"},
      {"robustness: {perturb: {start.pitch: {distribution: normal, mean: 0}}}", "robustness.perturb.start.pitch"},
      {"robustness: {carry_start_anchors_probability: 2}", "robustness.carry_start_anchors_probability"},
      {"robustness: {curriculum_hold: 0}", "robustness.curriculum_hold"},
      {"robustness: {held_out: -1}", "robustness.held_out"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const std::string path = problemWith(dir, cases[i].section + "\n", "bad" + std::to_string(i) + ".yaml");
    const std::string e = errorOf(path, m);
    EXPECT_NE(e.find(path + ":"), std::string::npos) << cases[i].section << " -> " << e;
    EXPECT_NE(e.find("'" + cases[i].key + "'"), std::string::npos) << cases[i].section << " -> " << e;
  }
}

TEST(RobustnessSettings, RangesFromAnIdentifiedModel) {
  const fs::path dir = tempDir("identified");
  std::ofstream(dir / "identified.yaml") << R"(logs: [a.csv]
parameters:
  contact.default.mu: {value: 0.9, std: 0.05, initial: 0.8, lower: 0.2, upper: 1.5, at_bound: false}
  kp_scale.legs: {value: 1.1, std: 0.02, initial: 1, lower: 0.5, upper: 1.5, at_bound: false}
  bias.imu_rx: {value: 0.01, std: 0.001, initial: 0, lower: -1, upper: 1, at_bound: false}
)";
  const Model m = loadRobot(kHumanoid, {});
  const Problem p = readProblem(
      problemWith(dir, "robustness: {scenarios: 3, joint_groups: {legs: ['*_knee_p']}, from_identification: identified.yaml, sigmas: 2}\n"),
      m);
  ASSERT_EQ(p.robustness.perturbations.size(), 2u);  // the sensor bias is not a model quantity
  EXPECT_DOUBLE_EQ(p.robustness.perturbations[0].lower, 0.8);
  EXPECT_DOUBLE_EQ(p.robustness.perturbations[0].upper, 1.0);
  EXPECT_DOUBLE_EQ(p.robustness.perturbations[1].lower, 1.06);
  EXPECT_DOUBLE_EQ(p.robustness.perturbations[1].upper, 1.14);
}

// The loop of problems/sim_to_real: the fitted overlay (identify --robot-out) already carries the
// fitted values, so the fit's ranges are centred on it instead of applying the values twice.
TEST(RobustnessSettings, RangesFromAFitAreCentredOnTheFittedOverlayThatCarriesThem) {
  const fs::path dir = tempDir("identified_fitted");
  const Model m = loadRobot(kHumanoid, {});
  std::ofstream(dir / "values.yaml") << "joint_groups: {legs: ['*_knee_p']}\nlink_groups: {trunk: [pelvis, chest]}\n"
                                        "parameters: {kp_scale.legs: 1.1, mass_scale.trunk: 1.2, "
                                        "contact.default.kp: 3.0e4, joint_offset.l_knee_p: 0.02}\n";
  VecX x;
  const ParameterSet set = readTrueParameters((dir / "values.yaml").string(), m, x);
  writeFittedOverlay((dir / "fitted.yaml").string(), m, set, x);
  std::ofstream(dir / "identified.yaml") << R"(parameters:
  kp_scale.legs: {value: 1.1, std: 0.011}
  mass_scale.trunk: {value: 1.2, std: 0.06, lower: 0.5, upper: 1.25}
  contact.default.kp: {value: 3.0e4, std: 1000, lower: 5000, upper: 3.1e4}
  joint_offset.l_knee_p: {value: 0.02, std: 0.001}
)";
  const std::string section =
      "robustness: {scenarios: 3, joint_groups: {legs: ['*_knee_p']}, link_groups: {trunk: [pelvis, chest]}, "
      "perturb: {kp_scale.legs: {range: [0.85, 1.15]}, contact.*.mu: {scale: [0.7, 1.3]}}, "
      "from_identification: identified.yaml}\n";
  const auto range = [](const RobustnessSettings& st, const std::string& name) {
    for (const Perturbation& p : st.perturbations)
      if (p.name == name) return std::make_pair(p.lower, p.upper);
    ADD_FAILURE() << name << " is not perturbed";
    return std::make_pair(0.0, 0.0);
  };
  const auto near = [](std::pair<double, double> got, double lo, double hi) {
    EXPECT_NEAR(got.first, lo, 1e-12);
    EXPECT_NEAR(got.second, hi, 1e-12);
  };
  // On the robot the fit started from, the ranges are the fitted values +- 2 std ...
  const std::string on_source = problemWith(dir, section, "source.yaml");
  const Problem a = readProblem(on_source, m);
  near(range(a.robustness, "kp_scale.legs"), 1.078, 1.122);  // the fit's range replaced the problem's
  near(range(a.robustness, "mass_scale.trunk"), 1.08, 1.25);  // cut at the fit's bound
  near(range(a.robustness, "contact.default.kp"), 2.8e4, 3.1e4);
  near(range(a.robustness, "joint_offset.l_knee_p"), 0.018, 0.022);
  range(a.robustness, "contact.knees.mu");  // what the fit did not touch stays the problem's
  // ... and on the fitted overlay, the same spreads about the model as it is.
  const Model fitted = loadRobot((dir / "fitted.yaml").string(), {});
  ASSERT_EQ(fitted.fitted_parameters.size(), 4u);
  const Problem b = readProblem(on_source, fitted);
  near(range(b.robustness, "kp_scale.legs"), 1 - 0.022 / 1.1, 1 + 0.022 / 1.1);
  near(range(b.robustness, "mass_scale.trunk"), 0.9, 1.25 / 1.2);
  near(range(b.robustness, "contact.default.kp"), 2.8e4, 3.1e4);
  near(range(b.robustness, "joint_offset.l_knee_p"), -0.002, 0.002);
  EXPECT_EQ(a.robustness.perturbations.size(), b.robustness.perturbations.size());
}

// An overlay's encoder offset (a fitted robot's calibration) is the same servo law as a scenario's
// joint_offset: the same start state, bit for bit, and a knee that holds q_d - offset.
TEST(RolloutConditions, AnOverlaysEncoderOffsetActsAsTheScenariosOffset) {
  const fs::path dir = tempDir("encoder_offset");
  const Model m = loadRobot(kHumanoid, {});
  std::ofstream(dir / "values.yaml") << "parameters: {joint_offset.l_knee_p: 0.02}\n";
  VecX x;
  const ParameterSet set = readTrueParameters((dir / "values.yaml").string(), m, x);
  writeFittedOverlay((dir / "offset.yaml").string(), m, set, x, false);
  const Model with_offset = loadRobot((dir / "offset.yaml").string(), {});
  const int knee = m.jointIndex("l_knee_p");
  EXPECT_EQ(with_offset.joints[knee].encoder_offset, 0.02);
  EXPECT_TRUE(with_offset.fitted_parameters.empty());
  const std::string path = problemWith(dir, "");
  const Problem p = readProblem(path, m), p_off = readProblem(path, with_offset);
  RolloutConditions c;
  c.joint_offset = VecX::Zero(m.nj());
  c.joint_offset[knee] = 0.02;
  const MotionObjective plain(m, p), overlay(with_offset, p_off), scenario(m, p, c);
  EXPECT_EQ(overlay.startQ(), scenario.startQ());
  EXPECT_EQ(overlay.startV(), scenario.startV());
  const double q_plain = plain.startQ()[m.joints[knee].q_index], q_off = overlay.startQ()[m.joints[knee].q_index];
  EXPECT_NEAR(q_plain - q_off, 0.02, 0.004);
  const VecX gene = plain.straightGene(1.2);
  auto d1 = overlay.makeRolloutData();
  auto d2 = scenario.makeRolloutData();
  EXPECT_EQ(overlay.evaluate(gene, *d1).objective, scenario.evaluate(gene, *d2).objective);
}

TEST(Scenarios, NominalFirstDrawsInRangeAndIndependentOfTheCount) {
  const fs::path dir = tempDir("draw");
  const Model m = loadRobot(kHumanoid, {});
  const Problem p = readProblem(problemWith(dir, kEnsemble), m);
  const RobustnessSettings& st = p.robustness;
  const auto a = drawScenarios(st, AnchorMode::Reset, 40, 7);
  const auto b = drawScenarios(st, AnchorMode::Reset, 10, 7);
  const auto c = drawScenarios(st, AnchorMode::Reset, 10, 8);
  EXPECT_EQ(a[0].params, st.params.initial());
  EXPECT_EQ(a[0].latency_steps, 0);
  EXPECT_EQ(a[0].start_pitch, 0);
  EXPECT_FALSE(a[0].carry_start_anchors);
  int drag = 0, carry = 0, differ = 0;
  for (int k = 1; k < 40; ++k) {
    if (k < 10) {
      EXPECT_EQ(a[k].params, b[k].params) << k;
      EXPECT_EQ(a[k].values, b[k].values) << k;
      differ += a[k].params != c[k].params;
    }
    drag += a[k].anchor == AnchorMode::Drag;
    carry += a[k].carry_start_anchors;
    for (size_t q = 0; q < st.perturbations.size(); ++q) {
      const Perturbation& pt = st.perturbations[q];
      double v = a[k].values[q].second;
      if (pt.relative) v /= st.params.params[pt.param].initial;
      EXPECT_GE(v, pt.lower - 1e-12) << pt.name;
      EXPECT_LE(v, pt.upper + 1e-12) << pt.name;
    }
  }
  EXPECT_EQ(differ, 9);  // another seed, other worlds
  EXPECT_GT(drag, 8);    // p = 0.5 of 39
  EXPECT_LT(drag, 31);
  EXPECT_GT(carry, 8);
  EXPECT_LT(carry, 31);
}

// A ramped scenario is its draw moved toward the nominal model: nothing at 0, everything at 1, and
// in between each quantity by the fraction (geometrically for a log-uniform factor).
TEST(Scenarios, ScaledScenarioMovesEveryDrawnQuantityTowardTheNominalModel) {
  const fs::path dir = tempDir("scale");
  const Model m = loadRobot(kHumanoid, {});
  const Problem p = readProblem(problemWith(dir, kEnsemble), m);
  const RobustnessSettings& st = p.robustness;
  const VecX nominal = st.params.initial();
  const auto drawn = drawScenarios(st, AnchorMode::Reset, 12, 5);
  int latency_seen = 0;
  for (int k = 1; k < 12; ++k) {
    const Scenario& s = drawn[k];
    const Scenario zero = scaleScenario(st, s, 0), one = scaleScenario(st, s, 1), half = scaleScenario(st, s, 0.5);
    const Scenario twice = scaleScenario(st, s, 2);  // as far again beyond the draw (experiment safety)
    EXPECT_LT((zero.params - nominal).cwiseAbs().maxCoeff(), 1e-12) << k;
    EXPECT_EQ(zero.start_pitch, 0);
    EXPECT_EQ(zero.latency_steps, 0);
    EXPECT_EQ(zero.vertex_jitter, 0);
    EXPECT_LT((one.params - s.params).cwiseAbs().maxCoeff(), 1e-12) << k;
    EXPECT_EQ(one.latency_steps, s.latency_steps);
    EXPECT_EQ(one.vertex_jitter, s.vertex_jitter);
    // The contact law and the start anchors are the world's, at any scale.
    EXPECT_EQ(half.anchor, s.anchor);
    EXPECT_EQ(half.carry_start_anchors, s.carry_start_anchors);
    EXPECT_EQ(half.jitter_seed, s.jitter_seed);
    EXPECT_DOUBLE_EQ(half.start_pitch, 0.5 * s.start_pitch);
    EXPECT_EQ(half.latency_steps, static_cast<int>(std::floor(0.5 * s.latency_steps + 0.5)));
    latency_seen += s.latency_steps > 0;
    for (size_t q = 0; q < st.perturbations.size(); ++q) {
      const Perturbation& pt = st.perturbations[q];
      if (pt.target != Perturbation::Parameter) continue;
      const double n = nominal[pt.param], x = s.params[pt.param], h = half.params[pt.param], t = twice.params[pt.param];
      if (pt.distribution == Distribution::LogUniform) {
        EXPECT_NEAR(h, std::sqrt(n * x), 1e-9 * n) << pt.name;
        EXPECT_NEAR(t, x * x / n, 1e-9 * n) << pt.name;
      } else {
        EXPECT_NEAR(h, 0.5 * (n + x), 1e-12 + 1e-12 * std::abs(n)) << pt.name;
        EXPECT_NEAR(t, std::max(2 * x - n, n > 0 ? 0.1 * n : -1e300), 1e-12 + 1e-12 * std::abs(n)) << pt.name;
      }
      EXPECT_DOUBLE_EQ(half.values[q].second, h) << pt.name;
    }
  }
  EXPECT_GT(latency_seen, 0);
}

// A flat box on an incline slides once tan(incline) exceeds its friction: moving mu by a scale must
// move that onset to the new friction angle.
TEST(Perturbations, FrictionMovesTheSlideOnsetToTheNewFrictionAngle) {
  const fs::path dir = tempDir("incline");
  std::ofstream(dir / "box.urdf") << R"(<robot name="box"><link name="box">
  <inertial><mass value="5"/><inertia ixx="0.07" iyy="0.07" izz="0.13" ixy="0" ixz="0" iyz="0"/></inertial>
  <collision><geometry><box size="0.4 0.4 0.08"/></geometry></collision></link></robot>)";
  std::ofstream(dir / "box.yaml") << "urdf: box.urdf\ncontact:\n  default: {kp: 5.0e4, kd: 2.0e3, kp_h: 5.0e4, kd_h: 2.0e3, mu: 0.8}\n";
  const Model m = loadRobot((dir / "box.yaml").string(), {});
  ParameterSet set;
  ParameterDef mu;
  mu.name = "contact.default.mu";
  mu.kind = ParamKind::ContactMu;
  mu.index = 0;
  set.params.push_back(mu);
  auto slides = [&](double mu_value, double incline) {
    const double x = mu_value;
    const Model w = applyParameters(m, set, &x);
    Environment env;
    env.planes.push_back(Plane{Vec3(-std::sin(incline), 0, std::cos(incline)), 0});
    const Simulator sim(w, env, {});
    SimData d(sim);
    VecX q = w.neutral();
    const Eigen::Quaterniond tilt(Eigen::AngleAxisd(-incline, Vec3::UnitY()));
    q.segment<4>(3) << tilt.x(), tilt.y(), tilt.z(), tilt.w();
    q.head<3>() = tilt * Vec3(0, 0, 0.04 + 0.002);
    reset(sim, d, q, VecX::Zero(w.nv));
    const Vec3 start = d.q.head<3>();
    const VecX none(0);
    for (int k = 0; k < 1500; ++k) step(sim, d, none);
    return (d.q.head<3>() - start).norm() > 0.05;
  };
  // Nominal mu 0.8 holds at 34 deg (tan 0.67); x0.7 = 0.56 does not.
  const double a = 34 * 3.14159265358979 / 180, b = 44 * 3.14159265358979 / 180;
  EXPECT_FALSE(slides(0.8, a));
  EXPECT_TRUE(slides(0.8 * 0.7, a));
  // At 44 deg (tan 0.97) mu 0.8 slides and x1.3 = 1.04 holds.
  EXPECT_TRUE(slides(0.8, b));
  EXPECT_FALSE(slides(0.8 * 1.3, b));
}

// One world per perturbation: the model differs from the nominal in that quantity alone.
TEST(Perturbations, EachChangesWhatItNamesAndNothingElse) {
  const fs::path dir = tempDir("alone");
  const Model m = loadRobot(kHumanoid, {});
  const Problem p = readProblem(problemWith(dir, kEnsemble), m);
  const RobustnessSettings& st = p.robustness;
  const auto worlds = drawScenarios(st, AnchorMode::Reset, 6, 11);
  for (size_t q = 0; q < st.perturbations.size(); ++q) {
    const Perturbation& pt = st.perturbations[q];
    if (pt.target != Perturbation::Parameter) continue;
    Scenario s = worlds[0];
    s.params[pt.param] = worlds[3].params[pt.param];
    const Model w = scenarioModel(m, st, s);
    const ParameterDef& def = st.params.params[pt.param];
    for (size_t g = 0; g < m.contact_groups.size(); ++g) {
      const ContactParams &a = m.contact_groups[g].params, &b = w.contact_groups[g].params;
      const bool mine = def.kind <= ParamKind::ContactMu && static_cast<int>(g) == def.index;
      EXPECT_EQ(a.mu != b.mu, mine && def.kind == ParamKind::ContactMu) << pt.name;
      EXPECT_EQ(a.kp != b.kp, mine && def.kind == ParamKind::ContactKp) << pt.name;
      EXPECT_EQ(a.kd, b.kd) << pt.name;
    }
    for (int b = 0; b < m.nbody(); ++b) {
      bool in_trunk = false;
      for (int t : st.params.link_group_bodies[0]) in_trunk = in_trunk || t == b;
      EXPECT_EQ(m.bodies[b].mass != w.bodies[b].mass, def.kind == ParamKind::MassScale && in_trunk) << pt.name;
      EXPECT_EQ(m.bodies[b].com != w.bodies[b].com, def.kind == ParamKind::ComOffset && in_trunk) << pt.name;
    }
    for (int j = 0; j < m.nj(); ++j) {
      bool leg = false;
      for (int l : st.params.joint_group_joints[0]) leg = leg || l == j;
      EXPECT_EQ(m.joints[j].kp != w.joints[j].kp, def.kind == ParamKind::KpScale && leg) << pt.name;
      EXPECT_EQ(m.joints[j].kd, w.joints[j].kd) << pt.name;
    }
    EXPECT_EQ(m.vertices, w.vertices) << pt.name;
  }
}

// Standing still, the ground carries the robot's weight: scaling every link's mass by s scales the
// summed vertical foot force by s.
TEST(Perturbations, AMassScaleScalesTheStandingFootForce) {
  const fs::path dir = tempDir("weight");
  const Model m = loadRobot(kHumanoid, {});
  const Problem p = readProblem(problemWith(dir, R"(robustness:
  scenarios: 2
  link_groups: {all: ["*"]}
  perturb: {mass_scale.all: {range: [1.1, 1.1]}}
)"),
                                m);
  const MotionObjective nominal(m, p);
  const RobustObjective worlds(nominal, 5);
  auto footForce = [](const MotionObjective& o) {
    const Simulator& sim = o.simulator();
    SimData d(sim);
    reset(sim, d, o.startQ(), o.startV());
    double fz = 0;
    for (int k = 0; k < 500; ++k) {
      step(sim, d, o.problem().start_joints);
      if (k >= 400) fz += d.sensors.foot_wrench[0][2] + d.sensors.foot_wrench[1][2];
    }
    return fz / 100;
  };
  const double f0 = footForce(worlds.world(0)), f1 = footForce(worlds.world(1));
  EXPECT_NEAR(f0, m.totalMass() * 9.81, 0.02 * m.totalMass() * 9.81);
  EXPECT_NEAR(f1 / f0, 1.1, 0.01);
}

// A world with a latency of L steps is the nominal rollout of the targets delayed by L steps, and a
// world with an encoder offset holds the joint off by that offset.
TEST(Perturbations, LatencyDelaysTheTargetsAndAnOffsetShiftsTheJoint) {
  const fs::path dir = tempDir("latency");
  const Model m = loadRobot(kHumanoid, {});
  const Problem p = readProblem(problemWith(dir, ""), m);
  const MotionObjective nominal(m, p);
  RolloutConditions late;
  late.latency_steps = 3;
  const MotionObjective delayed(m, p, late);
  const VecX gene = nominal.straightGene(1.2);
  const PostureTrajectory traj = nominal.trajectory(gene);
  Recording rec(m);
  auto d = delayed.makeRolloutData();
  const RolloutTerms t = delayed.evaluate(gene, *d);
  // The oracle: the nominal simulator stepped by hand with targets from 3 steps before.
  const Simulator& sim = nominal.simulator();
  SimData e(sim);
  reset(sim, e, nominal.startQ(), nominal.startV());
  VecX qd(m.nj());
  for (long k = 0; k < t.steps; ++k) {
    traj.at(std::max(0L, k - 3) * sim.options().dt, qd);
    step(sim, e, qd);
  }
  EXPECT_EQ(d->q, e.q);
  auto n = nominal.makeRolloutData();
  nominal.evaluate(gene, *n);
  EXPECT_NE(n->q, d->q);

  RolloutConditions off;
  off.joint_offset = VecX::Zero(m.nj());
  const int knee = m.jointIndex("l_knee_p");
  off.joint_offset[knee] = 0.01;
  const MotionObjective shifted(m, p, off);
  const double dq = shifted.startQ()[m.joints[knee].q_index] - nominal.startQ()[m.joints[knee].q_index];
  EXPECT_NEAR(dq, -0.01, 0.002);
}

TEST(Perturbations, VertexJitterMovesVerticesWithinItsBoundAndKeepsThemBounded) {
  const fs::path dir = tempDir("jitter");
  const Model m = loadRobot(kHumanoid, {});
  const Problem p = readProblem(problemWith(dir, kEnsemble), m);
  Scenario s = drawScenarios(p.robustness, AnchorMode::Reset, 1, 1)[0];
  s.vertex_jitter = 0.003;
  s.jitter_seed = 99;
  const Model w = scenarioModel(m, p.robustness, s);
  double moved = 0;
  for (int i = 0; i < m.nvertex(); ++i) {
    const Vec3 dv = w.vertices[i] - m.vertices[i];
    EXPECT_LE(dv.cwiseAbs().maxCoeff(), 0.003 + 1e-15);
    moved = std::max(moved, dv.cwiseAbs().maxCoeff());
  }
  EXPECT_GT(moved, 0.002);
  for (const VertexCluster& c : w.clusters)
    for (int i = c.begin; i < c.end; ++i) EXPECT_LE((w.vertices[i] - c.center).norm(), c.radius + 1e-12);
  for (const Body& b : w.bodies)
    for (int i = b.vertex_begin; i < b.vertex_end; ++i)
      EXPECT_LE((w.vertices[i] - b.bound.center).norm(), b.bound.radius + 1e-12);
}

TEST(Perturbations, CarriedStartAnchorsChangeTheRollout) {
  const fs::path dir = tempDir("carry");
  const Model m = loadRobot(kHumanoid, {});
  const Problem p = readProblem(problemWith(dir, ""), m);
  const MotionObjective nominal(m, p);
  RolloutConditions carry;
  carry.carry_start_anchors = true;
  const MotionObjective carried(m, p, carry);
  EXPECT_EQ(nominal.startQ(), carried.startQ());  // the same start hold
  const VecX gene = nominal.straightGene(1.2);
  auto a = nominal.makeRolloutData(), b = carried.makeRolloutData();
  nominal.evaluate(gene, *a);
  carried.evaluate(gene, *b);
  EXPECT_NE(a->q, b->q);
}

// Stage 1's answer among its candidates counts the worlds first: one that reaches 11 of 12 worlds and
// stops on a collision in the last beats one that fails gently in all 12, which `mean` ranks first.
TEST(Aggregate, TheCandidateFeasibleInTheMostWorldsIsChosen) {
  RobustnessSettings st;
  auto worlds = [](std::vector<std::pair<double, bool>> v) {
    std::vector<RolloutTerms> t(v.size());
    for (size_t k = 0; k < v.size(); ++k) t[k].objective = v[k].first, t[k].feasible = v[k].second;
    return t;
  };
  std::vector<std::pair<double, bool>> most(11, {300.0, true}), gentle(12, {2e5, false});
  most.push_back({2e8, false});
  for (Aggregate a : {Aggregate::Mean, Aggregate::Cvar, Aggregate::Worst}) {
    st.aggregate = a;
    const std::vector<std::vector<RolloutTerms>> c{worlds(gentle), worlds(most)};
    if (a == Aggregate::Mean) {
      EXPECT_LT(combineWorlds(st, c[0]).f, combineWorlds(st, c[1]).f);  // what the score alone picks
    }
    EXPECT_EQ(mostWorldsFeasible(st, c), 1) << toString(a);
  }
  // As many worlds feasible: the lower score; the first on a tie.
  st.aggregate = Aggregate::Mean;
  std::vector<std::pair<double, bool>> lower = most;
  lower[0].first = 200;
  EXPECT_EQ(mostWorldsFeasible(st, {worlds(most), worlds(lower)}), 1);
  EXPECT_EQ(mostWorldsFeasible(st, {worlds(lower), worlds(most)}), 0);
  EXPECT_EQ(mostWorldsFeasible(st, {worlds(most), worlds(most)}), 0);
  // Held-out worlds come first: a gene feasible in fewer planning worlds wins in more held-out ones,
  // and on as many held-out ones the planning worlds decide again.
  EXPECT_EQ(mostWorldsFeasible(st, {worlds(most), worlds(gentle)}, {3, 4}), 1);
  EXPECT_EQ(mostWorldsFeasible(st, {worlds(gentle), worlds(most)}, {4, 4}), 1);
}

// The held-out worlds are drawn from a seed of their own: neither the planning ensemble's worlds nor
// a robustness check's fresh ones; 48 unless the problem says otherwise, none without an ensemble.
TEST(Aggregate, HeldOutWorldsAreNeitherThePlanningNorTheCheckedOnes) {
  const Model m = loadRobot(kHumanoid, {});
  const fs::path dir = tempDir("held_out");
  const Problem p = readProblem(problemWith(dir, kEnsemble, "p.yaml"), m);
  ASSERT_GT(p.robustness.scenarios, 1);
  EXPECT_EQ(p.robustness.heldOutWorlds(), 48);
  const unsigned long long seed = ensembleSeed(p, p.search.seed);
  const auto planning = drawScenarios(p.robustness, p.sim.anchor, p.robustness.scenarios, seed, true);
  const auto held = drawScenarios(p.robustness, p.sim.anchor, 48, heldOutSeed(seed), false);
  const auto fresh = drawScenarios(p.robustness, p.sim.anchor, p.robustness.scenarios, freshSeed(p.search.seed), false);
  for (const Scenario& h : held) {
    for (const Scenario& s : planning) EXPECT_NE(h.values, s.values);
    for (const Scenario& s : fresh) EXPECT_NE(h.values, s.values);
  }
  const MotionObjective obj(m, p);
  HeldOutWorlds worlds(obj, seed, 2);
  EXPECT_EQ(worlds.size(), 48);
  // Its count is the worlds' own rollouts of the gene.
  const RobustObjective again(obj, std::vector<Scenario>(held.begin(), held.end()), false);
  const VecX gene = obj.straightGene(1.2);
  long n = 0;
  for (int k = 0; k < again.size(); ++k) n += again.world(k).evaluate(gene, *again.world(k).makeRolloutData()).feasible;
  EXPECT_EQ(worlds.feasibleIn(gene), n);
  const Problem none = readProblem(problemWith(dir, std::string(kEnsemble) + "  held_out: 0\n", "none.yaml"), m);
  const MotionObjective none_obj(m, none);
  EXPECT_EQ(HeldOutWorlds(none_obj, seed, 1).size(), 0);
  const Problem nominal = readProblem(problemWith(dir, "", "nominal.yaml"), m);
  const MotionObjective nominal_obj(m, nominal);
  EXPECT_EQ(HeldOutWorlds(nominal_obj, seed, 1).size(), 0);
}

TEST(Aggregate, MeanCvarWorstAndTheirLowerBounds) {
  RobustnessSettings st;
  const std::vector<double> v{1, 5, 2, 10, 3, 4, 8, 7};
  st.aggregate = Aggregate::Mean;
  EXPECT_DOUBLE_EQ(aggregate(st, v), 5.0);
  st.aggregate = Aggregate::Worst;
  EXPECT_DOUBLE_EQ(aggregate(st, v), 10.0);
  st.aggregate = Aggregate::Cvar;
  st.cvar_fraction = 0.25;  // the worst 2 of 8
  EXPECT_DOUBLE_EQ(aggregate(st, v), 9.0);
  st.cvar_fraction = 0.3;  // ceil(2.4) = 3
  EXPECT_DOUBLE_EQ(aggregate(st, v), (10 + 8 + 7) / 3.0);
  // A bound from any prefix never exceeds the score of any completion above the floor.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 100);
  for (Aggregate a : {Aggregate::Mean, Aggregate::Cvar, Aggregate::Worst})
    for (int trial = 0; trial < 200; ++trial) {
      st.aggregate = a;
      std::vector<double> all(12);
      for (double& x : all) x = 2 + u(rng);
      const int known = trial % 13;
      const std::vector<double> prefix(all.begin(), all.begin() + known);
      EXPECT_LE(aggregateLowerBound(st, prefix, 12, 2.0), aggregate(st, all) + 1e-12);
      if (known == 12) {
        EXPECT_DOUBLE_EQ(aggregateLowerBound(st, prefix, 12, 2.0), aggregate(st, all));
      }
    }
  st.feasible_fraction = 0.9;
  EXPECT_EQ(feasibleNeeded(st, 12), 11);
  st.feasible_fraction = 1;
  EXPECT_EQ(feasibleNeeded(st, 12), 12);
}

// A synthetic ensemble: gene i in world k scores a bowl plus a world's shift, and some worlds fail with
// a large penalty, as a fall would; 40% of the box never fails, as late in a search where the elite
// is robust.
TaskFunction synthetic(long* rollouts) {
  return [rollouts](const std::vector<VecX>& genes, const std::vector<WorldTask>& tasks, std::vector<Evaluation>& out) {
    out.assign(tasks.size(), Evaluation{});
    for (size_t t = 0; t < tasks.size(); ++t) {
      const VecX& x = genes[tasks[t].gene];
      const int k = tasks[t].world;
      double f = 1;
      for (int d = 0; d < x.size(); ++d) f += 50 * std::pow(x[d] - 0.3 - 0.02 * ((k * 7 + d) % 5), 2);
      const bool fail = x[0] > 0.4 + 0.05 * k;
      out[t] = {fail ? 1e5 + f : f, !fail && f < 3, 1};
      if (rollouts) ++*rollouts;
    }
  };
}

TEST(Racing, ScoresTheBestOfABatchExactlyWithFewerRollouts) {
  RobustnessSettings st;
  st.scenarios = 8;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<VecX> genes(200, VecX(4));
  for (VecX& g : genes)
    for (int d = 0; d < 4; ++d) g[d] = u(rng);
  for (Aggregate a : {Aggregate::Mean, Aggregate::Cvar, Aggregate::Worst}) {
    st.aggregate = a;
    long with = 0, without = 0;
    std::vector<Evaluation> r, full;
    const auto floor = [](int) { return 1.0; };
    evaluateBatch(st, 8, floor, genes, synthetic(&with), RacingOptions{true, 0.3}, r);
    evaluateBatch(st, 8, floor, genes, synthetic(&without), RacingOptions{false, 0.3}, full);
    EXPECT_EQ(without, 200 * 8);
    EXPECT_LT(with, without) << toString(a);
    long counted = 0;
    std::vector<int> order(200);
    for (int i = 0; i < 200; ++i) order[i] = i, counted += r[i].rollouts;
    EXPECT_EQ(counted, with);
    std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return full[x].f < full[y].f; });
    // The best 60 (0.3 of 200) are exact, and no stopped gene ranks among them.
    for (int n = 0; n < 60; ++n) {
      EXPECT_EQ(r[order[n]].f, full[order[n]].f) << toString(a) << " rank " << n;
      EXPECT_EQ(r[order[n]].feasible, full[order[n]].feasible);
      EXPECT_EQ(r[order[n]].rollouts, 8);
    }
    for (int i = 0; i < 200; ++i) EXPECT_LE(r[i].f, full[i].f + 1e-9);
    for (int n = 60; n < 200; ++n) EXPECT_GE(r[order[n]].f, full[order[59]].f) << toString(a);
  }
}

// The whole search sees the same ranking with and without racing, so paper-ea walks the same path:
// each generation's best is the same, at fewer rollouts.
TEST(Racing, PaperEaFollowsTheSamePathAsWithoutRacing) {
  RobustnessSettings st;
  st.scenarios = 6;
  std::vector<std::pair<double, VecX>> path[2];
  for (int racing = 0; racing < 2; ++racing) {
    SearchOptions o;
    o.population = 40;
    o.budget_rollouts = 40 * 6 * 12;
    o.stagnation_generations = 0;
    o.on_generation = [&](const GenerationRecord& rec, const VecX& best) { path[racing].push_back({rec.best, best}); };
    const TaskFunction run = synthetic(nullptr);
    const SearchSummary s = minimize(
        4,
        [&](const std::vector<VecX>& x, std::vector<Evaluation>& out) {
          evaluateBatch(st, 6, [](int) { return 1.0; }, x, run, RacingOptions{racing == 1, 0.3}, out);
        },
        o);
    EXPECT_LE(s.rollouts, o.budget_rollouts + 40 * 6);
  }
  ASSERT_GE(path[0].size(), 10u);
  EXPECT_GT(path[1].size(), path[0].size());  // the same budget lasts longer
  for (size_t g = 0; g < path[0].size() - 1; ++g) {  // the last of the plain run may be cut short
    EXPECT_EQ(path[0][g].first, path[1][g].first) << "generation " << g;
    EXPECT_EQ(path[0][g].second, path[1][g].second) << "generation " << g;
  }
}

// Common random numbers: every gene of a batch meets the same worlds, so a gene's score does not
// depend on its batch; and racing on the real objective scores the batch's best exactly.
TEST(RobustObjective, EveryGeneMeetsTheSameWorldsAndRacingKeepsTheBestExact) {
  const fs::path dir = tempDir("crn");
  const Model m = loadRobot(kHumanoid, {});
  const Problem p = readProblem(problemWith(dir, kEnsemble), m);
  const MotionObjective nominal(m, p);
  const RobustObjective worlds(nominal, 9);
  WorldRollouts rollouts(worlds, 2);
  const TaskFunction run = [&](const std::vector<VecX>& genes, const std::vector<WorldTask>& tasks,
                               std::vector<Evaluation>& out) {
    std::vector<VecX> x;
    for (const WorldTask& t : tasks) x.push_back(WorldRollouts::encode(genes[t.gene], t.world));
    rollouts(x, out);
  };
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(0.3, 0.7);
  std::vector<VecX> genes(12, VecX(nominal.dim()));
  for (VecX& g : genes)
    for (int d = 0; d < g.size(); ++d) g[d] = u(rng);
  genes[0] = nominal.straightGene(1.2);
  genes[11] = genes[0];
  std::vector<Evaluation> full, raced, alone;
  evaluateBatch(worlds, genes, run, RacingOptions{false, 0.3}, full);
  evaluateBatch(worlds, genes, run, RacingOptions{true, 0.3}, raced);
  evaluateBatch(worlds, {genes[0]}, run, RacingOptions{false, 0.3}, alone);
  EXPECT_EQ(full[0].f, full[11].f);
  EXPECT_EQ(full[0].f, alone[0].f);
  // The straight gene in world k is the world's own rollout of it.
  double mean = 0;
  for (int k = 0; k < worlds.size(); ++k) mean += rollouts.evaluate(genes[0], k).objective / worlds.size();
  EXPECT_NEAR(full[0].f, mean, 1e-9 * mean);
  std::vector<int> order(genes.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return full[a].f < full[b].f; });
  for (int r = 0; r < 4; ++r) EXPECT_EQ(raced[order[r]].f, full[order[r]].f) << "rank " << r;  // ceil(0.3 x 12)
}

// With the ramp, each lower level of the curriculum meets worlds of its own, built from the same
// draws scaled to level / top; the top level and the nominal world are the ensemble's own.
TEST(RobustObjective, TheCurriculumRampBuildsScaledWorldsForTheLowerLevels) {
  const fs::path dir = tempDir("ramp");
  const Model m = loadRobot(kHumanoid, {});
  std::string ensemble = kEnsemble;
  ensemble.replace(ensemble.find("  curriculum: false\n"), 20, "");
  const Problem p = readProblem(problemWith(dir, ensemble), m);
  ASSERT_TRUE(p.robustness.curriculum_ramp) << "the default";
  const MotionObjective nominal(m, p);
  const RobustObjective worlds(nominal, 9);
  // Levels of 1, 2 and 4 worlds: level 1 holds world 1 at half strength.
  ASSERT_EQ(worlds.size(), 4);
  ASSERT_EQ(worlds.totalWorlds(), 5);
  EXPECT_EQ(worlds.levelWorld(1, 0), 0);
  EXPECT_EQ(worlds.levelWorld(1, 1), 4);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(worlds.levelWorld(0, k), k);
    EXPECT_EQ(worlds.levelWorld(2, k), k);
    EXPECT_EQ(worlds.levelWorld(-1, k), k);
  }
  const RobustnessSettings& st = p.robustness;
  const Scenario half = scaleScenario(st, worlds.scenario(1), 0.5);
  const Model& ramped = worlds.world(4).model();
  const Model expected = scenarioModel(m, st, half);
  EXPECT_EQ(ramped.contact_groups[0].params.kp, expected.contact_groups[0].params.kp);
  EXPECT_NE(ramped.contact_groups[0].params.kp, worlds.world(1).model().contact_groups[0].params.kp);
  EXPECT_EQ(worlds.world(4).problem().start_pitch, p.start_pitch + half.start_pitch);
  // A gene's rollout there is that of the scaled world.
  WorldRollouts rollouts(worlds, 1);
  const VecX g = nominal.straightGene(1.2);
  const Problem& hp = worlds.world(4).problem();
  MotionObjective alone(expected, hp, RolloutConditions{calibrationOf(m, st.params, half.params.data()).joint_offset,
                                                        half.latency_steps, half.carry_start_anchors});
  const auto data = alone.makeRolloutData();
  EXPECT_EQ(rollouts.evaluate(g, 4).objective, alone.evaluate(g, *data).objective);

  ensemble += "  curriculum_ramp: false\n";
  const Problem q = readProblem(problemWith(dir, ensemble, "q.yaml"), m);
  const MotionObjective qn(m, q);
  const RobustObjective plain(qn, 9);
  EXPECT_EQ(plain.totalWorlds(), 4);
  EXPECT_EQ(plain.levelWorld(1, 1), 1);
}

// The plan of `p` on one thread, and on two with its run folder in `out_two`.
struct OneAndTwoThreads {
  PlanResult one, two;
};
OneAndTwoThreads planOnOneAndTwoThreads(const MotionObjective& obj, const Problem& p, const fs::path& out_two) {
  PlanOptions o;
  o.search = searchOptionsOf(p);
  o.progress = false;
  o.threads = 1;
  OneAndTwoThreads r{plan(obj, o), {}};
  o.threads = 2;
  o.out_dir = out_two.string();
  r.two = plan(obj, o);
  return r;
}

TEST(RobustPlan, SameResultOnOneAndTwoThreadsAndItsEnsembleInResult) {
  const fs::path dir = tempDir("threads");
  const Model m = loadRobot(kHumanoid, {});
  const Problem p = readProblem(problemWith(dir, kEnsemble), m);
  const MotionObjective obj(m, p);
  const auto [one, two] = planOnOneAndTwoThreads(obj, p, dir / "two");
  EXPECT_EQ(one.best_gene, two.best_gene);
  EXPECT_EQ(one.robust.f, two.robust.f);
  EXPECT_EQ(one.search.rollouts, two.search.rollouts);
  EXPECT_EQ(two.worlds, 4);
  EXPECT_GT(one.search.rollouts, one.search.evaluations);  // more than one world per gene
  // The best gene's score is its worlds' mean, world by world.
  ASSERT_EQ(two.world_terms.size(), 4u);
  double mean = 0;
  for (const RolloutTerms& t : two.world_terms) mean += t.objective / 4;
  EXPECT_NEAR(two.robust.f, mean, 1e-9 * mean);
  const auto j = nlohmann::json::parse(std::ifstream(dir / "two" / "result.json"));
  EXPECT_EQ(j["ensemble"]["worlds"], 4);
  EXPECT_EQ(j["ensemble"]["per_world"].size(), 4u);
  EXPECT_DOUBLE_EQ(j["ensemble"]["objective"].get<double>(), two.robust.f);
}

// The curriculum on a motion the nominal robot can do from the first generation (stand, bend the
// knees, stand): the search climbs from 1 world to 2 and 4, each step right after a generation with a
// feasible gene, on one thread as on two; its best is then a score over all 4 worlds.
TEST(RobustPlan, CurriculumClimbsToEveryWorldTheSameOnOneAndTwoThreads) {
  const fs::path dir = tempDir("curriculum");
  const Model m = loadRobot(kHumanoid, {});
  std::string ensemble = kEnsemble;
  ensemble.replace(ensemble.find("  curriculum: false\n"), 20, "");
  ensemble += "  held_out: 8\n";  // fewer than the default's 48, for the sanitizer runs' sake
  const std::string path = (dir / "p.yaml").string();
  std::ofstream(path) << "robot: " << kHumanoid << R"(
start: {posture: stand, settle_time: 0.2}
goal: {posture: stand, root: {position: [-0.004, 0, 0.923]}}
search_space: {symmetric: true, duration: [1.0, 1.4], settle_time: 0.3}
search: {population: 24, budget_rollouts: 240, seed: 3}
)" << ensemble;
  const Problem p = readProblem(path, m);
  const MotionObjective obj(m, p);
  const auto [one, two] = planOnOneAndTwoThreads(obj, p, dir / "two");
  EXPECT_EQ(one.best_gene, two.best_gene);
  EXPECT_EQ(one.search.rollouts, two.search.rollouts);
  ASSERT_EQ(two.search.level, 2) << "levels of 1, 2 and 4 worlds";
  const auto& h = two.search.history;
  EXPECT_EQ(h.front().level, 0);
  EXPECT_EQ(h.front().generation_rollouts, h.front().genes) << "level 0 is the nominal world alone";
  for (size_t i = 1; i < h.size(); ++i)
    if (h[i].level > h[i - 1].level) {
      EXPECT_GT(h[i - 1].generation_feasible, 0) << "generation " << h[i].generation;
    }
  EXPECT_GT(h.back().generation_rollouts, h.back().genes) << "the top level meets more than one world";
  // The best of each level the run climbed from, scored again over all 4 worlds (rolled out here on
  // an ensemble of its own) and in the problem's 8 held-out worlds; the plan is, of
  // those and the search's own best (already a score over all 4 worlds), the one feasible in the most
  // held-out worlds, then in the most planning worlds, then the lowest score.
  ASSERT_EQ(two.search.level_best.size(), 2u);
  ASSERT_EQ(two.level_scores.size(), 2u);
  EXPECT_EQ(one.level_scores.size(), 2u);
  const RobustObjective worlds(obj, ensembleSeed(p, p.search.seed));
  WorldRollouts again(worlds, 1);
  const RobustObjective held_worlds(
      obj, drawScenarios(p.robustness, p.sim.anchor, 8, heldOutSeed(ensembleSeed(p, p.search.seed)), false), false);
  WorldRollouts held(held_worlds, 1);
  auto feasibleIn = [&](WorldRollouts& r, int K, const VecX& gene) {
    int n = 0;
    for (int k = 0; k < K; ++k) n += r.evaluate(gene, k).feasible ? 1 : 0;
    return n;
  };
  double lowest = two.search.best;
  VecX chosen = two.search.best_x;
  int chosen_level = 2, most = feasibleIn(again, 4, chosen), most_held = feasibleIn(held, 8, chosen);
  EXPECT_EQ(two.held_out, 8);
  for (int l = 0; l < 2; ++l) {
    std::vector<RolloutTerms> terms;
    for (int k = 0; k < worlds.size(); ++k) terms.push_back(again.evaluate(two.search.level_best[l], k));
    const double f = combineWorlds(p.robustness, terms).f;
    EXPECT_DOUBLE_EQ(two.level_scores[l].f, f) << "level " << l;
    const int n = feasibleIn(again, 4, two.search.level_best[l]), h = feasibleIn(held, 8, two.search.level_best[l]);
    EXPECT_EQ(two.level_held_out_feasible[l], h) << "level " << l;
    if (h > most_held || (h == most_held && (n > most || (n == most && f < lowest))))
      lowest = f, chosen = two.search.level_best[l], chosen_level = l, most = n, most_held = h;
  }
  EXPECT_DOUBLE_EQ(two.robust.f, lowest);
  EXPECT_EQ(two.best_gene, chosen);
  EXPECT_EQ(two.chosen_level, chosen_level);
  EXPECT_EQ(two.held_out_feasible, most_held);
  EXPECT_EQ(two.search_best_held_out_feasible, feasibleIn(held, 8, two.search.best_x));
  const auto j = nlohmann::json::parse(std::ifstream(dir / "two" / "result.json"));
  EXPECT_EQ(j["ensemble"]["curriculum"]["worlds_per_level"], nlohmann::json::array({1, 2, 4}));
  EXPECT_EQ(j["ensemble"]["curriculum"]["level_reached"], 2);
  EXPECT_EQ(j["ensemble"]["curriculum"]["ramp"], true);
  EXPECT_EQ(j["ensemble"]["curriculum"]["level_best"].size(), 2u);
  EXPECT_EQ(j["ensemble"]["curriculum"]["chosen_level"], chosen_level);
  EXPECT_DOUBLE_EQ(j["ensemble"]["objective"].get<double>(), lowest);
}

// kill -9 a robust run after some generations, --resume it, compare with an uninterrupted run; then
// simplan robustness on the result.
TEST(RobustPlan, KilledRunResumesToTheUninterruptedResultAndIsChecked) {
  const fs::path dir = tempDir("kill");
  const std::string problem = problemWith(dir, kEnsemble, "p.yaml", "{population: 24, seed: 3}");
  const std::string bin = SIMPLAN_BINARY;
  const test::ResumedRun run = test::planWholeAndKilledThenResumed(
      problem, dir, {"--budget-rollouts", "900", "--threads", "1", "--quiet", "--no-pictures", "--no-robustness"});
  const nlohmann::json &a = run.whole, &b = run.resumed;
  ASSERT_FALSE(a.is_null() || b.is_null());
  EXPECT_EQ(a["gene"], b["gene"]);
  EXPECT_EQ(a["ensemble"]["objective"], b["ensemble"]["objective"]);
  EXPECT_EQ(a["rollouts"], b["rollouts"]);

  auto r = test::run(bin + " robustness " + (dir / "whole").string() + " --scenarios 6 --no-pictures --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("fresh worlds"), std::string::npos) << r.output;
  const auto c = nlohmann::json::parse(std::ifstream(dir / "whole" / "robustness.json"));
  EXPECT_EQ(c["worlds"].size(), 6u);
  EXPECT_TRUE(c.contains("mujoco"));
  const auto res = nlohmann::json::parse(std::ifstream(dir / "whole" / "result.json"));
  EXPECT_EQ(res["robustness"]["reached"], c["reached"]);
  // The check's worlds are not the planning ensemble's.
  EXPECT_NE(c["seed"].get<unsigned long long>(), 3ull);
  r = test::run(bin + " robustness " + (dir / "nothing").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

}  // namespace
}  // namespace simplan

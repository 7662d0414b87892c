// The objective (Eq. 3 to 6) on hand-made rollouts, each term recomputed independently from the
// rollout's trajectory CSV; early termination; the gene map and its symmetry filter; problem errors.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include "simplan/error.hpp"
#include "simplan/objective.hpp"
#include "simplan/planner.hpp"
#include "simplan/problem.hpp"
#include "simplan/settle.hpp"
#include "simplan/search.hpp"
#include "simplan/robot_loader.hpp"

namespace fs = std::filesystem;

namespace simplan {
namespace {

const std::string kRobots = std::string(SIMPLAN_SOURCE_DIR) + "/problems/robots";
const std::string kHumanoid = kRobots + "/humanoid32/humanoid32.yaml";

const Model& humanoid() {
  static const Model m = loadRobot(kHumanoid, {});
  return m;
}

std::string tempFile(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / ("simplan_objective_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  return (dir / name).string();
}

// A problem on `robot` from the given sections (YAML text), written to a file.
std::string problemFile(const std::string& name, const std::string& body, const std::string& robot = kHumanoid) {
  return tempFile(name, "robot: " + robot + "\n" + body);
}

// The trajectory CSV as columns.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  int col(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
};

Csv readCsv(const Recording& rec) {
  const std::string path = tempFile("rollout.csv", "");
  rec.write(path);
  std::ifstream in(path);
  Csv c;
  std::string line, cell;
  std::getline(in, line);
  std::stringstream h(line);
  while (std::getline(h, cell, ',')) c.header.push_back(cell);
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::vector<double> row;
    while (std::getline(ss, cell, ',')) row.push_back(std::stod(cell));
    c.rows.push_back(row);
  }
  return c;
}

double B(double v, double soft, double hard) { return v <= soft ? 0 : std::pow((v - soft) / (hard - soft), 2); }

TEST(Barrier, MatchesEquationSix) {
  const Limit l{300, 600};
  EXPECT_EQ(barrier(0, l), 0);
  EXPECT_EQ(barrier(300, l), 0);
  EXPECT_DOUBLE_EQ(barrier(450, l), 0.25);
  EXPECT_DOUBLE_EQ(barrier(600, l), 1);
  EXPECT_DOUBLE_EQ(barrier(900, l), 4);
}

// Holding the standing posture with a goal 0.3 m ahead: every term from the CSV.
TEST(Objective, EveryTermOfAHoldMatchesTheRecordedRollout) {
  const Model& m = humanoid();
  for (const char* acc : {"worst", "integral"}) {
    const std::string path = problemFile("hold.yaml", std::string(R"(
start: {posture: stand}
goal:
  posture: stand
  root: {position: [0.3, 0, 0.92], rotation: [0, 0, 0.35]}
search_space: {duration: [1.2, 1.2], settle_time: 0.3}
objective:
  joint_torque: {soft: 20, hard: 600}
  joint_velocity: {soft: 0.001, hard: 10}
  foot_force: {soft: 300, hard: 4000}
  foot_moment: {soft: 2, hard: 100}
  accumulation: )") + acc + "\n");
    const Problem p = readProblem(path, m);
    const MotionObjective obj(m, p);
    auto d = obj.makeRolloutData();
    Recording rec(m);
    const RolloutTerms t = obj.evaluate(obj.straightGene(1.2), *d, &rec);
    ASSERT_TRUE(t.completed) << t.stop_reason;
    const Csv c = readCsv(rec);
    const double dt = p.sim.dt;
    ASSERT_EQ(c.rows.size(), static_cast<size_t>(std::lround(1.5 / dt)));
    const int nj = m.nj();
    double tau2 = 0, w2 = 0, pe = 0, pf = 0;
    for (const auto& row : c.rows) {
      double e = 0, f = 0;
      for (const Joint& j : m.joints) {
        const double tau = row[c.col("tau_" + j.name)], w = row[c.col("qdot_" + j.name)];
        tau2 += tau * tau / nj * dt;
        w2 += w * w / nj * dt;
        e += B(std::abs(tau), 20, 600) + B(std::abs(w), 0.001, 10);
      }
      for (const char* foot : {"lfoot_", "rfoot_"}) {
        for (const char* k : {"fx", "fy", "fz"}) f += B(std::abs(row[c.col(std::string(foot) + k)]), 300, 4000);
        for (const char* k : {"mx", "my", "mz"}) f += B(std::abs(row[c.col(std::string(foot) + k)]), 2, 100);
      }
      if (std::string(acc) == "worst") pe = std::max(pe, e), pf = std::max(pf, f);
      else pe += e * dt / 1.5, pf += f * dt / 1.5;
    }
    EXPECT_GT(pe, 0);
    EXPECT_GT(pf, 0);
    EXPECT_NEAR(t.torque_term, std::sqrt(tau2), 1e-9 * std::sqrt(tau2));
    EXPECT_NEAR(t.velocity_term, std::sqrt(w2), 1e-9 * std::sqrt(w2));
    EXPECT_NEAR(t.inv_score, 10 * 1.2 + std::sqrt(tau2) + std::sqrt(w2), 1e-9 * t.inv_score);
    EXPECT_NEAR(t.P_e, pe, 1e-9 * pe) << acc;
    EXPECT_NEAR(t.P_f, pf, 1e-9 * pf) << acc;
    // The robot stands still: the root ends about 0.3 m behind its goal and 0.35 rad off in yaw.
    const auto& last = c.rows.back();
    const double dx = std::abs(last[c.col("root_x")] - 0.3);
    EXPECT_NEAR(dx, 0.3, 0.01);
    const double expect_pr = B(dx, 0.1, 1.0) + B(0.35, 0.2, 1.5708);
    EXPECT_NEAR(t.P_r, expect_pr, 0.02 * expect_pr);
    EXPECT_EQ(t.P_t, 0);
    EXPECT_NEAR(t.penalty, 1e6 * t.P_r + 1e3 * t.P_f + 1e6 * t.P_e + 1e6 * t.P_c, 1e-9 * t.penalty);
    EXPECT_DOUBLE_EQ(t.objective, t.inv_score + t.penalty);
    EXPECT_FALSE(t.feasible);  // P_r alone is > 1000
  }
}

// A standing robot that holds still on its goal is feasible, and its score is what holding costs.
TEST(Objective, HoldingStillOnTheGoalIsFeasible) {
  const Model& m = humanoid();
  const std::string path = problemFile("still.yaml", R"(
start: {posture: stand}
goal: {posture: stand, root: {position: [0, 0, 0.92]}}
search_space: {duration: [1, 1], settle_time: 0.2}
)");
  const Problem p = readProblem(path, m);
  const MotionObjective obj(m, p);
  auto d = obj.makeRolloutData();
  const RolloutTerms t = obj.evaluate(obj.straightGene(1.0), *d);
  EXPECT_TRUE(t.completed);
  EXPECT_TRUE(t.feasible) << t.objective;
  EXPECT_EQ(t.penalty, 0);
  EXPECT_GT(t.torque_term, 0);
  // At rest from the start, so the hold ends at the shortest settle time.
  EXPECT_TRUE(t.at_rest);
  EXPECT_NEAR(t.total_time, 1.2, 1e-9);
  EXPECT_LT(t.root_speed, p.objective.rest_speed.soft);
}

// A robot still falling when settle_time runs out: with no longer hold allowed, its speed at the end
// is penalised (P_r gets B of the root's speed and angular speed); with a longer hold allowed, it is
// held until it comes to rest or a hard limit stops it, and judged there.
TEST(Objective, AMotionStillMovingAtTheEndIsHeldOnAndPenalised) {
  const Model& m = humanoid();
  auto problem = [&](double settle_max) {
    return problemFile("falling.yaml", R"(
start: {posture: stand, pitch: 0.3, settle_time: 0}
goal: {posture: stand, root: {position: [0, 0, 0.9], rotation: [0, 0.3, 0]}}
search_space: {duration: [0.3, 0.3], settle_time: 0.2, settle_max_time: )" + std::to_string(settle_max) + R"(}
objective:
  root_rotation: {soft: 0.2, hard: 3}
  root_position: {soft: 0.1, hard: 5}
  joint_velocity: {soft: 3, hard: 100}
  joint_torque: {soft: 300, hard: 1e9}
  foot_force: {soft: 2000, hard: 1e9}
  foot_moment: {soft: 50, hard: 1e9}
  rest_speed: {soft: 0.02, hard: 0.2}
  rest_angular_speed: {soft: 0.05, hard: 0.5}
  collision_hard: 1e9
)");
  };
  {
    const Problem p = readProblem(problem(0.2), m);
    const MotionObjective obj(m, p);
    auto d = obj.makeRolloutData();
    const RolloutTerms t = obj.evaluate(obj.straightGene(0.3), *d);
    ASSERT_TRUE(t.completed) << t.stop_reason;
    EXPECT_FALSE(t.at_rest);
    EXPECT_NEAR(t.total_time, 0.5, 1e-9);
    const double speed = d->v.head<3>().norm(), spin = d->v.segment<3>(3).norm();
    EXPECT_GT(speed, 0.2);  // mid-fall
    const Pose root = rootPose(d->q);
    const Vec3 dp = (root.p - Vec3(0, 0, 0.9)).cwiseAbs();
    const Vec3 dr = rotationVector(Eigen::AngleAxisd(0.3, Vec3::UnitY()).toRotationMatrix().transpose() * root.R).cwiseAbs();
    double expect = B(speed, 0.02, 0.2) + B(spin, 0.05, 0.5);
    for (int i = 0; i < 3; ++i) expect += B(dp[i], 0.1, 5) + B(dr[i], 0.2, 3);
    EXPECT_NEAR(t.P_r, expect, 1e-9 * expect);
    EXPECT_GT(B(speed, 0.02, 0.2), 0.5);
  }
  {
    const Problem p = readProblem(problem(4), m);
    const MotionObjective obj(m, p);
    auto d = obj.makeRolloutData();
    const RolloutTerms t = obj.evaluate(obj.straightGene(0.3), *d);
    // Held on past 0.5 s: either it came to rest lying down, or the hold ran to its end.
    EXPECT_GT(t.total_time, 1.0);
    if (t.at_rest) {
      EXPECT_LT(t.total_time, 4.3 - 1e-9);
      EXPECT_LE(t.root_speed, 0.02);
      EXPECT_LE(t.root_angular_speed, 0.05);
    }
    EXPECT_GT(t.root_rotation, 0.6);  // it fell
  }
}

// Toppling from a 0.4 rad forward pitch crosses the root-rotation hard limit: the rollout stops
// at the first step beyond it and pays W_t (total - t).
TEST(Objective, EarlyTerminationStopsAtTheFirstStepBeyondAHardLimit) {
  const Model& m = humanoid();
  const std::string path = problemFile("topple.yaml", R"(
start: {posture: stand, pitch: 0.4, settle_time: 0}
goal: {posture: stand, root: {position: [0, 0, 0.9], rotation: [0, 0.4, 0]}}
search_space: {duration: [2, 2], settle_time: 1}
objective:
  root_rotation: {soft: 0.2, hard: 0.9}
  root_position: {soft: 0.1, hard: 5}
  joint_velocity: {soft: 3, hard: 100}
  foot_force: {soft: 2000, hard: 1e9}
  foot_moment: {soft: 50, hard: 1e9}
  collision_hard: 1e9
)");
  const Problem p = readProblem(path, m);
  const MotionObjective obj(m, p);
  auto d = obj.makeRolloutData();
  Recording rec(m);
  const RolloutTerms t = obj.evaluate(obj.straightGene(2.0), *d, &rec);
  ASSERT_FALSE(t.completed);
  EXPECT_NE(t.stop_reason.find("root rotation"), std::string::npos) << t.stop_reason;
  EXPECT_LT(t.steps, 3000);
  EXPECT_DOUBLE_EQ(t.simulated_time, t.steps * p.sim.dt);
  EXPECT_DOUBLE_EQ(t.P_t, 3.0 - t.simulated_time);
  {
    // objective.stop_penalty: fraction, the same rollout's time not run as a fraction of 3 s.
    std::string text;
    std::getline(std::ifstream(path), text, '\0');
    const std::string frac_path = tempFile("topple_fraction.yaml", text + "  stop_penalty: fraction\n");
    const Problem pf = readProblem(frac_path, m);
    const MotionObjective of(m, pf);
    auto df = of.makeRolloutData();
    const RolloutTerms tf = of.evaluate(of.straightGene(2.0), *df);
    EXPECT_EQ(tf.steps, t.steps);
    EXPECT_DOUBLE_EQ(tf.P_t, (3.0 - t.simulated_time) / 3.0);
  }
  EXPECT_GE(t.penalty, 1e6 * t.P_t);
  EXPECT_FALSE(t.feasible);
  {
    // Stopped mid-fall: P_r is the distance and rotation where it stopped, without the rest-speed
    // barriers (which would be large here).
    const Pose root = rootPose(d->q);
    const Vec3 dp = (root.p - Vec3(0, 0, 0.9)).cwiseAbs();
    const Vec3 dr = rotationVector(Eigen::AngleAxisd(0.4, Vec3::UnitY()).toRotationMatrix().transpose() * root.R).cwiseAbs();
    double expect = 0;
    for (int i = 0; i < 3; ++i) expect += B(dp[i], 0.1, 5) + B(dr[i], 0.2, 0.9);
    EXPECT_NEAR(t.P_r, expect, 1e-9 * std::max(1.0, expect));
    EXPECT_GT(B(t.root_speed, p.objective.rest_speed.soft, p.objective.rest_speed.hard), 1.0);  // it was falling
  }
  // The recording holds the start of every step taken, each of which passed the check; the state the
  // last step reached did not. Start and goal have the same rotation, so the path's reference is it.
  const Csv c = readCsv(rec);
  ASSERT_EQ(static_cast<long>(c.rows.size()), t.steps);
  const Mat3 R0 = Eigen::AngleAxisd(0.4, Vec3::UnitY()).toRotationMatrix();
  auto tilt = [&](const Mat3& R) { return rotationVector(R0.transpose() * R).cwiseAbs().maxCoeff(); };
  for (size_t i = 0; i < c.rows.size(); ++i) {
    const auto& row = c.rows[i];
    const Vec3 r(row[c.col("root_rx")], row[c.col("root_ry")], row[c.col("root_rz")]);
    ASSERT_LE(tilt(Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix()), 0.9 + 1e-9) << "row " << i;
  }
  EXPECT_GT(tilt(rootPose(d->q).R), 0.9);
}

TEST(Objective, JointVelocityHardLimitStopsTheRollout) {
  const Model& m = humanoid();
  const std::string path = problemFile("fast.yaml", R"(
start: {posture: stand}
goal: {posture: kneel, root: {position: [0.2, 0, 0.52]}}
search_space: {duration: [1, 1]}
objective: {joint_velocity: {soft: 0.2, hard: 0.5}}
)");
  const Problem p = readProblem(path, m);
  const MotionObjective obj(m, p);
  auto d = obj.makeRolloutData();
  Recording rec(m);
  const RolloutTerms t = obj.evaluate(obj.straightGene(1.0), *d, &rec);
  ASSERT_FALSE(t.completed);
  EXPECT_NE(t.stop_reason.find("joint velocity"), std::string::npos) << t.stop_reason;
  const Csv c = readCsv(rec);
  auto fastest = [&](const std::vector<double>& row) {
    double w = 0;
    for (const Joint& j : m.joints) w = std::max(w, std::abs(row[c.col("qdot_" + j.name)]));
    return w;
  };
  for (size_t i = 0; i + 1 < c.rows.size(); ++i) ASSERT_LE(fastest(c.rows[i]), 0.5) << "row " << i;
  EXPECT_GT(fastest(c.rows.back()), 0.5);
  EXPECT_GT(t.P_e, 0);
}

// Knee pads counted as collision links: P_c is the sum over steps of the recorded collision counts,
// and the rollout stops when the running count passes collision_hard.
TEST(Objective, CollisionCountIsTheRecordedSumAndItsHardLimitStops) {
  std::ifstream in(kHumanoid);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string overlay = ss.str();
  overlay.replace(overlay.find("urdf: humanoid32.urdf"), 21, "urdf: " + kRobots + "/humanoid32/humanoid32.urdf");
  overlay += "\ncollision: {environment_links: [\"*_knee_pad\"]}\n";
  const std::string robot = tempFile("kneepads.yaml", overlay);
  const Model m = loadRobot(robot, {});
  for (double hard : {1e9, 100.0}) {
    const std::string path = problemFile("kneel.yaml", R"(
start: {posture: kneel}
goal: {posture: kneel, root: {position: [0, 0, 0.52]}}
search_space: {duration: [1, 1], settle_time: 0}
objective: {collision_hard: )" + std::to_string(hard) + "}\n", robot);
    const Problem p = readProblem(path, m);
    const MotionObjective obj(m, p);
    auto d = obj.makeRolloutData();
    Recording rec(m);
    const RolloutTerms t = obj.evaluate(obj.straightGene(1.0), *d, &rec);
    const Csv c = readCsv(rec);
    double sum = 0, before_last = 0;
    for (const auto& row : c.rows) {
      before_last = sum;
      sum += row[c.col("env_collisions")] + row[c.col("self_collisions")];
    }
    EXPECT_GT(sum, 0);
    EXPECT_DOUBLE_EQ(t.P_c, sum);
    if (hard > 1e8) {
      EXPECT_TRUE(t.completed);
      EXPECT_GT(sum, 100);
    } else {
      ASSERT_FALSE(t.completed);
      EXPECT_NE(t.stop_reason.find("collision"), std::string::npos);
      EXPECT_GT(sum, hard);
      EXPECT_LE(before_last, hard);
    }
  }
}

TEST(GeneMap, SymmetryFilterHalvesTheGenesAndMirrorsThePostures) {
  const Model& m = humanoid();
  const std::string sym = problemFile("sym.yaml", R"(
start: {posture: stand}
goal: {posture: kneel, root: {position: [0.2, 0, 0.52]}}
search_space: {symmetric: true}
)");
  const std::string asym = problemFile("asym.yaml", R"(
start: {posture: stand}
goal: {posture: kneel, root: {position: [0.2, 0, 0.52]}}
)");
  const Problem ps = readProblem(sym, m), pa = readProblem(asym, m);
  const GeneMap gs = buildGeneMap(m, ps), ga = buildGeneMap(m, pa);
  int pairs = 0, plane_plus = 0;
  for (int j = 0; j < m.nj(); ++j) {
    const Joint& jt = m.joints[j];
    if (jt.mirror > j) ++pairs;
    if (jt.mirror == j && jt.mirror_sign > 0) ++plane_plus;
  }
  EXPECT_EQ(ga.perPosture(), m.nj());
  EXPECT_EQ(gs.perPosture(), pairs + plane_plus);
  EXPECT_EQ(gs.dim(), pairs + plane_plus + 1);
  EXPECT_LT(gs.perPosture(), m.nj() * 0.6);

  const MotionObjective obj(m, ps);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 20; ++trial) {
    VecX g(gs.dim());
    for (int i = 0; i < g.size(); ++i) g[i] = u(rng);
    const PostureTrajectory traj = obj.trajectory(g);
    const VecX q1 = traj.control().row(1).transpose();
    for (int j = 0; j < m.nj(); ++j) {
      const Joint& jt = m.joints[j];
      EXPECT_NEAR(q1[jt.mirror], jt.mirror_sign * q1[j], 1e-12) << jt.name;
      EXPECT_GE(q1[j], jt.lower - 1e-12);
      EXPECT_LE(q1[j], jt.upper + 1e-12);
    }
    EXPECT_GE(traj.duration(), 1.0);
    EXPECT_LE(traj.duration(), 5.0);
  }
}

TEST(GeneMap, SymmetricProblemWithAnAsymmetricPostureIsAnError) {
  const Model& m = humanoid();
  const std::string path = problemFile("bad_sym.yaml", R"(
start: {posture: {l_hip_r: 0.1}}
goal: {posture: kneel, root: {position: [0.2, 0, 0.52]}}
search_space: {symmetric: true}
)");
  const Problem p = readProblem(path, m);
  try {
    buildGeneMap(m, p);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not symmetric at joint 'l_hip_r'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

void expectProblemError(const std::string& body, const std::string& where) {
  const std::string path = problemFile("bad.yaml", body);
  try {
    readProblem(path, humanoid());
    FAIL() << "expected an error for: " << body;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":" + where), std::string::npos) << e.what();
  }
}

TEST(Problem, BadFilesNameFileLineAndKey) {
  const std::string ok_goal = "goal: {posture: kneel, root: {position: [0, 0, 0.5]}}\n";
  expectProblemError("start: {posture: stand}\n" + ok_goal + "serach: {seed: 1}\n", "4: 'serach': unknown key");
  expectProblemError("start: {posture: stand}\n" + ok_goal + "search: {seed: one}\n", "4: 'search.seed': expected an integer");
  expectProblemError("start: {posture: {l_knee: 0.3}}\n" + ok_goal, "2: 'start.posture.l_knee': no moving joint");
  expectProblemError("start: {posture: crouch}\n" + ok_goal, "2: 'start.posture': the robot's overlay has no posture");
  expectProblemError("start: {posture: stand}\n" + ok_goal + "objective: {joint_torque: {soft: 700, hard: 600}}\n",
                     "4: 'objective.joint_torque': hard must be larger");
  expectProblemError("start: {posture: stand}\ngoal: {posture: kneel}\n", "3: 'goal.root': missing");
  expectProblemError("start: {posture: stand}\n" + ok_goal + "search_space: {joints: [\"*_elbow\"]}\n",
                     "4: 'search_space.joints': '*_elbow' matches no joint");
  expectProblemError("start: {posture: stand}\n" + ok_goal + "search_space: {interpolation: cubic}\n",
                     "4: 'search_space.interpolation'");
  expectProblemError("start: {posture: stand}\n" + ok_goal + "refine: {trust_region_max: 2}\n",
                     "4: 'refine.trust_region_max': must be at most 1");
  expectProblemError("start: {posture: stand}\n" + ok_goal + "refine: {trust_regoin: 0.1}\n",
                     "4: 'refine.trust_regoin': unknown key");
  expectProblemError("start: {posture: stand}\ngoal: {posture: kneel, root: {relative_to_start: {align: sideways}}}\n",
                     "3: 'goal.root.relative_to_start.align': expected 'feet' or 'root'");
  expectProblemError("start: {posture: stand}\ngoal: {posture: kneel, root: {relative_to_start: {}, position: [0, 0, 1]}}\n",
                     "3: 'goal.root.position': unknown key");
  expectProblemError("start: {posture: stand}\ngoal: {posture: kneel, root: {relative_to_start: {yaw: left}}}\n",
                     "3: 'goal.root.relative_to_start.yaw'");
}

// The bundled humanoid32 problems' goals were derived by hand from `simplan settle` (the comments in
// problems/*.yaml): a goal relative to the start must land on them without the arithmetic.
TEST(Problem, AGoalRelativeToTheStartLandsOnTheHandDerivedGoals) {
  struct Case {
    const char* bundled;
    const char* start;
    const char* goal;
    const char* relative;
  };
  for (const Case& c : {Case{"sit_down", "stand", "kneel", "{}"}, Case{"stand_up", "kneel", "stand", ""},
                        Case{"rotate_on_knees", "kneel", "kneel", "{align: root, yaw: -0.5}"}}) {
    SCOPED_TRACE(c.bundled);
    const Problem bundled = readProblem(std::string(SIMPLAN_SOURCE_DIR) + "/problems/" + c.bundled + ".yaml", humanoid());
    const Problem rel = readProblem(problemFile("rel.yaml", std::string("start: {posture: ") + c.start +
                                                              "}\ngoal:\n  posture: " + c.goal +
                                                              "\n  root:\n    relative_to_start: " + c.relative + "\n"),
                                    humanoid());
    // The bundled goals are written to the millimetre.
    EXPECT_LT((rel.goal_root.p - bundled.goal_root.p).norm(), 0.002) << rel.goal_root.p.transpose();
    EXPECT_LT(rotationVector(rel.goal_root.R.transpose() * bundled.goal_root.R).norm(), 0.002);
  }
  // Moved and turned in the start's heading frame: the kneeling robot's heading is x.
  const auto kneelGoal = [](const std::string& rel) {
    return readProblem(problemFile("rel.yaml", "start: {posture: kneel}\ngoal: {posture: kneel, root: {relative_to_start: " + rel + "}}\n"),
                       humanoid()).goal_root;
  };
  const Pose base = kneelGoal("{align: root}"), moved = kneelGoal("{align: root, forward: 0.2, left: -0.1, yaw: 1.0}");
  EXPECT_NEAR(moved.p.x() - base.p.x(), 0.2, 0.002);
  EXPECT_NEAR(moved.p.y() - base.p.y(), -0.1, 0.002);
  EXPECT_NEAR(moved.p.z(), base.p.z(), 1e-12);
  EXPECT_NEAR(rotationVector(base.R.transpose() * moved.R).z(), 1.0, 0.01);
  // Turned with the feet aligned, the root swings about the middle of the feet, which stays put:
  // kneeling, the toes rest 0.3 m behind the root.
  const Pose feet = kneelGoal("{}"), turned = kneelGoal("{yaw: 1.0}");
  const RestingPose kneel = settlePosture(humanoid(), Environment::flatGround(), SimOptions{}, humanoid().postures.at("kneel"), 0, 0, 2.0);
  const double m = kneel.supportMiddle();
  ASSERT_LT(m, -0.2);
  const auto supportOf = [m](const Pose& root) {
    return Vec3(root.p + m * Vec3(root.R(0, 0), root.R(1, 0), 0).normalized());
  };
  EXPECT_LT((supportOf(turned) - supportOf(feet)).head<2>().norm(), 1e-9);
  EXPECT_NEAR((turned.p - feet.p).head<2>().norm(), 2 * -m * std::sin(0.5), 0.01);
}

}  // namespace
}  // namespace simplan

namespace simplan {
namespace {

// A robot whose simulation goes wrong: contact stiffness far beyond any material (the robot starts
// on the ground with no settling hold, so that the contact blows up during the motion), or a mass
// that is not a number. The problem's hard limits are far out of reach, as a user's may be, so that
// only the divergence checks can stop it. Each rollout must end
// with its reason, and a search over such rollouts must run on to its budget and count them by reason.
struct Diverging {
  Model model;
  Problem problem;
};
Diverging divergingRobot(bool nan_mass) {
  Diverging r{humanoid(), {}};
  if (nan_mass) r.model.bodies[1].mass = std::numeric_limits<double>::quiet_NaN();
  else
    for (auto& g : r.model.contact_groups) g.params.kp = 1e9;
  r.model.finalize();
  r.problem = readProblem(problemFile("diverging.yaml", R"(
start: {posture: stand, settle_time: 0}
goal: {posture: kneel, root: {position: [0, 0, 0.6]}}
search_space: {duration: [1, 2], settle_time: 0.2}
objective:
  joint_torque: {soft: 1.0e11, hard: 1.0e12}
  joint_velocity: {soft: 1.0e11, hard: 1.0e12}
  foot_force: {soft: 1.0e11, hard: 1.0e12}
  foot_moment: {soft: 1.0e11, hard: 1.0e12}
  root_position: {soft: 0.1, hard: 1.0e12}
  root_rotation: {soft: 0.2, hard: 1.0e12}
)"),
                          r.model);
  return r;
}

TEST(Objective, ADivergingRolloutEndsWithItsReason) {
  for (const bool nan_mass : {false, true}) {
    SCOPED_TRACE(nan_mass ? "NaN mass" : "contact stiffness 1e9");
    const Diverging r = divergingRobot(nan_mass);
    const MotionObjective obj(r.model, r.problem);
    auto d = obj.makeRolloutData();
    const RolloutTerms t = obj.evaluate(obj.straightGene(1.5), *d);
    EXPECT_EQ(t.diverged, nan_mass ? Divergence::NonFinite : Divergence::ContactForce) << t.stop_reason;
    EXPECT_NE(t.stop_reason.find("diverged"), std::string::npos) << t.stop_reason;
    EXPECT_FALSE(t.feasible);
    EXPECT_TRUE(std::isfinite(t.objective));
  }
  // The nominal robot, same motion: no divergence (the check does not fire on a real landing).
  const Diverging ok{humanoid(), divergingRobot(false).problem};
  const MotionObjective obj(ok.model, ok.problem);
  EXPECT_EQ(obj.evaluate(obj.straightGene(1.5), *obj.makeRolloutData()).diverged, Divergence::None);
}

TEST(Objective, ASearchOverDivergingRolloutsGoesOnAndCountsThem) {
  const Diverging r = divergingRobot(false);
  const MotionObjective obj(r.model, r.problem);
  auto d = obj.makeRolloutData();
  SearchOptions so;
  so.population = 8;
  so.budget_rollouts = 24;
  so.stagnation_generations = 0;
  std::array<long, 2> seen{};  // what the rollouts themselves said
  const SearchSummary s = minimize(
      obj.dim(),
      [&](const std::vector<VecX>& x, std::vector<Evaluation>& out) {
        out.assign(x.size(), Evaluation{});
        for (size_t i = 0; i < x.size(); ++i) {
          const RolloutTerms t = obj.evaluate(x[i], *d);
          out[i] = Evaluation{t.objective, t.feasible, 1};
          if (t.diverged != Divergence::None) {
            ++out[i].diverged[static_cast<int>(t.diverged) - 1];
            ++seen[static_cast<int>(t.diverged) - 1];
          }
        }
      },
      so);
  EXPECT_EQ(s.rollouts, 24);  // ran to its budget
  EXPECT_EQ(s.stop_reason, "budget (rollouts)");
  EXPECT_GE(s.generations, 3);
  EXPECT_GT(seen[1], 0);
  EXPECT_EQ(s.diverged, seen);
  std::array<long, 2> per_generation{};
  for (const auto& g : s.history)
    for (int k = 0; k < 2; ++k) per_generation[k] += g.generation_diverged[k];
  EXPECT_EQ(per_generation, seen);
}

// And a planning run says so in result.json and history.csv.
TEST(Objective, APlanningRunReportsItsDivergedRolloutsByReason) {
  const Diverging r = divergingRobot(false);
  const MotionObjective obj(r.model, r.problem);
  PlanOptions o;
  o.search.population = 8;
  o.search.budget_rollouts = 16;
  o.search.stagnation_generations = 0;
  o.threads = 1;
  o.progress = false;
  o.out_dir = (fs::temp_directory_path() / ("simplan_objective_" + std::to_string(::getpid())) / "diverging_run").string();
  fs::remove_all(o.out_dir);
  const PlanResult res = plan(obj, o);
  EXPECT_GT(res.search.diverged[1], 0);
  std::ifstream in(fs::path(o.out_dir) / "result.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j.at("diverged_rollouts").at("contact force beyond any physical bound").get<long>(), res.search.diverged[1]);
  EXPECT_EQ(j.at("diverged_rollouts").at("non-finite state").get<long>(), res.search.diverged[0]);
  std::ifstream h(fs::path(o.out_dir) / "history.csv");
  std::string header;
  std::getline(h, header);
  EXPECT_NE(header.find("diverged_nonfinite,diverged_contact_force"), std::string::npos) << header;
}

}  // namespace
}  // namespace simplan

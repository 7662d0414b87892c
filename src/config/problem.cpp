#include "simplan/problem.hpp"

#include <fnmatch.h>

#include <cmath>
#include <cstdio>

#include "config/environment.hpp"
#include "config/robustness.hpp"
#include "config/yaml_reader.hpp"
#include "simplan/settle.hpp"

namespace simplan {

namespace {

using config::YamlReader;
using config::readEnvironment;
using config::toVec3;

// How long relative_to_start holds each posture before reading where it rests, as `simplan settle`.
constexpr double kRestSeconds = 2.0;
constexpr double kGoalRestSeconds = 10.0;

double positive(const YamlReader& r, const YAML::Node& n, const std::string& key) {
  const double v = r.toDouble(n, key);
  if (!(v > 0)) r.fail(n, key, "must be positive");
  return v;
}

double nonNegative(const YamlReader& r, const YAML::Node& n, const std::string& key) {
  const double v = r.toDouble(n, key);
  if (v < 0) r.fail(n, key, "must not be negative");
  return v;
}

Limit readLimit(const YamlReader& r, const YAML::Node& n, const std::string& key, Limit l) {
  r.checkKeys(n, key, {"soft", "hard"});
  if (n["soft"]) l.soft = nonNegative(r, n["soft"], key + ".soft");
  if (n["hard"]) l.hard = nonNegative(r, n["hard"], key + ".hard");
  if (!(l.hard > l.soft)) r.fail(n, key, "hard must be larger than soft");
  return l;
}

// A posture: the name of an overlay posture, or a map joint -> value (absent joints 0).
VecX readPosture(const YamlReader& r, const YAML::Node& n, const std::string& key, const Model& m) {
  if (n.IsScalar()) {
    const std::string name = n.Scalar();
    const auto it = m.postures.find(name);
    if (it == m.postures.end()) {
      std::string names;
      for (const auto& [k, v] : m.postures) names += (names.empty() ? "" : ", ") + k;
      r.fail(n, key, "the robot's overlay has no posture '" + name + "' (it has: " + (names.empty() ? "none" : names) + ")");
    }
    return it->second;
  }
  r.requireMap(n, key);
  VecX q = VecX::Zero(m.nj());
  for (const auto& kv : n) {
    const std::string joint = kv.first.as<std::string>();
    const int j = m.jointIndex(joint);
    if (j < 0) r.fail(kv.first, key + "." + joint, "no moving joint of that name in " + m.name);
    q[j] = r.toDouble(kv.second, key + "." + joint);
  }
  return q;
}

// goal.root.relative_to_start: both postures settled where the problem's start settles, the goal's
// feet under the middle of the start's (align: feet, as `simplan settle --goal-for` prints) or its
// root over the start's (align: root), then moved and turned in the start's heading frame.
Pose goalRelativeToStart(const YamlReader& r, const YAML::Node& rel, const Model& m, const Problem& p) {
  const std::string key = "goal.root.relative_to_start";
  GoalOffset off;
  if (!rel.IsNull()) {  // `relative_to_start:` alone is `{}`
    r.requireMap(rel, key);
    r.checkKeys(rel, key, {"forward", "left", "yaw", "align"});
    if (rel["forward"]) off.forward = r.toDouble(rel["forward"], key + ".forward");
    if (rel["left"]) off.left = r.toDouble(rel["left"], key + ".left");
    if (rel["yaw"]) off.yaw = r.toDouble(rel["yaw"], key + ".yaw");
    if (rel["align"]) {
      const std::string a = r.toString(rel["align"], key + ".align");
      if (a == "feet") off.under_support = true;
      else if (a == "root") off.under_support = false;
      else r.fail(rel["align"], key + ".align", "expected 'feet' or 'root'");
    }
  }
  if (!m.floating_base) r.fail(rel, key, "needs a floating-base robot");
  if (off.under_support && m.left_foot < 0 && m.right_foot < 0)
    r.fail(rel, key, "align: feet needs the overlay's feet (feet: {left, right}); or align: root");
  SimOptions sim = p.sim;
  sim.self_collision_every = 0;  // the counts do not move the robot
  // The start is where the rollouts begin, after the problem's own settle time when that is longer.
  const double start_seconds = std::max(kRestSeconds, p.start_settle_time);
  const RestingPose start = settlePosture(m, p.environment, sim, p.start_joints, p.start_pitch, 0, start_seconds);
  // The goal only says where the root would rest: a posture that still sways after 2 s gets up to
  // kGoalRestSeconds to come to rest.
  RestingPose goal = settlePosture(m, p.environment, sim, p.goal_joints, 0, 0, kRestSeconds);
  double goal_seconds = kRestSeconds;
  if (!goal.atRest()) {
    goal_seconds = kGoalRestSeconds;
    goal = settlePosture(m, p.environment, sim, p.goal_joints, 0, 0, goal_seconds);
  }
  const auto atRest = [&](const RestingPose& rp, const char* which, double seconds) {
    if (!rp.atRest()) {
      char why[160];
      std::snprintf(why, sizeof why, "the %s posture is not at rest after %.3g s on the problem's ground (root speed %.2g m/s)",
                    which, seconds, rp.speed);
      r.fail(rel, key, why);
    }
    if (off.under_support && !std::isfinite(rp.supportMiddle()))
      r.fail(rel, key, std::string("in the ") + which + " posture no foot touches the ground: use align: root");
  };
  atRest(start, "start", start_seconds);
  atRest(goal, "goal", goal_seconds);
  return goalUnderStart(start, goal, off);
}

}  // namespace

std::string robotPathOf(const std::string& problem_path) {
  const YamlReader r(problem_path);
  if (!r.root().IsMap()) r.fail(r.root(), "", "expected a map of keys");
  if (!r.root()["robot"]) r.fail(r.root(), "robot", "missing: the problem must name its robot");
  return r.toPath(r.root()["robot"], "robot");
}

Problem readProblem(const std::string& path, const Model& m) {
  const YamlReader r(path);
  const YAML::Node& root = r.root();
  r.checkKeys(root, "", {"robot", "environment", "simulation", "start", "goal", "search_space", "objective",
                         "search", "refine", "robustness"});
  Problem p;
  p.path = path;
  if (!root["robot"]) r.fail(root, "robot", "missing: the problem must name its robot");
  p.robot_path = r.toPath(root["robot"], "robot");

  if (const auto e = root["environment"]) readEnvironment(r, e, p.environment);

  if (const auto s = root["simulation"]) {
    r.checkKeys(s, "simulation", {"dt", "anchor", "self_collision_every"});
    if (s["dt"]) p.sim.dt = positive(r, s["dt"], "simulation.dt");
    if (s["anchor"]) {
      const std::string a = r.toString(s["anchor"], "simulation.anchor");
      if (a == "reset") p.sim.anchor = AnchorMode::Reset;
      else if (a == "drag") p.sim.anchor = AnchorMode::Drag;
      else r.fail(s["anchor"], "simulation.anchor", "expected 'reset' or 'drag'");
    }
    if (s["self_collision_every"]) {
      p.sim.self_collision_every = r.toInt(s["self_collision_every"], "simulation.self_collision_every");
      if (p.sim.self_collision_every < 0) r.fail(s["self_collision_every"], "simulation.self_collision_every", "must not be negative");
    }
  }

  if (!root["start"]) r.fail(root, "start", "missing: where the motion starts");
  {
    const auto s = root["start"];
    r.checkKeys(s, "start", {"posture", "pitch", "settle_time"});
    if (!s["posture"]) r.fail(s, "start.posture", "missing");
    p.start_joints = readPosture(r, s["posture"], "start.posture", m);
    if (s["pitch"]) p.start_pitch = r.toDouble(s["pitch"], "start.pitch");
    if (s["settle_time"]) p.start_settle_time = nonNegative(r, s["settle_time"], "start.settle_time");
  }

  if (!root["goal"]) r.fail(root, "goal", "missing: what the motion must reach");
  {
    const auto g = root["goal"];
    r.checkKeys(g, "goal", {"posture", "root"});
    if (!g["posture"]) r.fail(g, "goal.posture", "missing");
    p.goal_joints = readPosture(r, g["posture"], "goal.posture", m);
    if (!g["root"]) r.fail(g, "goal.root", "missing: where the root must end up (simplan settle prints it)");
    r.requireMap(g["root"], "goal.root");
    if (const auto rel = g["root"]["relative_to_start"]) {
      r.checkKeys(g["root"], "goal.root", {"relative_to_start"});
      p.goal_root = goalRelativeToStart(r, rel, m, p);
    } else {
      r.checkKeys(g["root"], "goal.root", {"position", "rotation", "relative_to_start"});
      if (!g["root"]["position"]) r.fail(g["root"], "goal.root.position", "missing (or relative_to_start)");
      p.goal_root.p = toVec3(r, g["root"]["position"], "goal.root.position");
      if (g["root"]["rotation"]) p.goal_root.R = rotationFromVector(toVec3(r, g["root"]["rotation"], "goal.root.rotation"));
    }
  }

  if (const auto s = root["search_space"]) {
    r.checkKeys(s, "search_space", {"control_postures", "interpolation", "joints", "symmetric", "duration",
                                    "settle_time", "settle_max_time", "rest_window", "ranges"});
    SearchSpace& sp = p.space;
    if (s["control_postures"]) {
      sp.control_postures = r.toInt(s["control_postures"], "search_space.control_postures");
      if (sp.control_postures < 2 || sp.control_postures > kMaxControlPostures)
        r.fail(s["control_postures"], "search_space.control_postures",
               "must be between 2 and " + std::to_string(kMaxControlPostures));
    }
    if (s["interpolation"]) {
      const std::string name = r.toString(s["interpolation"], "search_space.interpolation");
      if (name != "lagrange" && name != "bspline")
        r.fail(s["interpolation"], "search_space.interpolation", "expected 'lagrange' or 'bspline'");
      sp.interpolation = parseInterpolation(name);
    }
    if (s["joints"]) {
      sp.joint_patterns = r.toStringList(s["joints"], "search_space.joints");
      for (const auto& pat : sp.joint_patterns) {
        bool any = false;
        for (const Joint& j : m.joints) any = any || fnmatch(pat.c_str(), j.name.c_str(), 0) == 0;
        if (!any) r.fail(s["joints"], "search_space.joints", "'" + pat + "' matches no joint of " + m.name);
      }
    }
    if (s["symmetric"]) sp.symmetric = r.toBool(s["symmetric"], "search_space.symmetric");
    if (const auto d = s["duration"]) {
      if (!d.IsSequence() || d.size() != 2) r.fail(d, "search_space.duration", "expected [min, max] in seconds");
      sp.duration_min = positive(r, d[0], "search_space.duration");
      sp.duration_max = positive(r, d[1], "search_space.duration");
      if (sp.duration_max < sp.duration_min) r.fail(d, "search_space.duration", "max must not be below min");
    }
    if (s["settle_time"]) sp.settle_time = nonNegative(r, s["settle_time"], "search_space.settle_time");
    if (s["settle_max_time"]) sp.settle_max_time = nonNegative(r, s["settle_max_time"], "search_space.settle_max_time");
    else sp.settle_max_time = std::max(sp.settle_max_time, sp.settle_time);
    if (sp.settle_max_time < sp.settle_time)
      r.fail(s["settle_max_time"], "search_space.settle_max_time", "must not be below settle_time");
    if (s["rest_window"]) sp.rest_window = nonNegative(r, s["rest_window"], "search_space.rest_window");
    if (const auto rs = s["ranges"]) {
      r.requireMap(rs, "search_space.ranges");
      for (const auto& kv : rs) {
        const std::string pat = kv.first.as<std::string>();
        const std::string key = "search_space.ranges." + pat;
        if (!kv.second.IsSequence() || kv.second.size() != 2) r.fail(kv.second, key, "expected [lower, upper]");
        SearchSpace::Range range{pat, r.toDouble(kv.second[0], key), r.toDouble(kv.second[1], key),
                                 YamlReader::line(kv.first)};
        if (!(range.upper > range.lower)) r.fail(kv.second, key, "upper must be larger than lower");
        bool any = false;
        for (const Joint& j : m.joints) any = any || fnmatch(pat.c_str(), j.name.c_str(), 0) == 0;
        if (!any) r.fail(kv.first, key, "matches no joint of " + m.name);
        sp.ranges.push_back(range);
      }
    }
  }

  if (const auto o = root["objective"]) {
    ObjectiveParams& op = p.objective;
    r.checkKeys(o, "objective", {"w_t", "w_e", "W_t", "W_r", "W_f", "W_e", "W_c", "root_position", "root_rotation",
                                 "foot_force", "foot_moment", "joint_torque", "joint_velocity", "rest_speed",
                                 "rest_angular_speed", "collision_hard",
                                 "accumulation", "stop_penalty", "feasible_below"});
    const std::pair<const char*, double*> weights[] = {{"w_t", &op.w_t}, {"w_e", &op.w_e}, {"W_t", &op.W_t},
                                                       {"W_r", &op.W_r}, {"W_f", &op.W_f}, {"W_e", &op.W_e},
                                                       {"W_c", &op.W_c}};
    for (const auto& [k, dst] : weights)
      if (o[k]) *dst = nonNegative(r, o[k], std::string("objective.") + k);
    const std::pair<const char*, Limit*> limits[] = {
        {"root_position", &op.root_position}, {"root_rotation", &op.root_rotation}, {"foot_force", &op.foot_force},
        {"foot_moment", &op.foot_moment},     {"joint_torque", &op.joint_torque},   {"joint_velocity", &op.joint_velocity},
        {"rest_speed", &op.rest_speed},       {"rest_angular_speed", &op.rest_angular_speed}};
    for (const auto& [k, dst] : limits)
      if (o[k]) *dst = readLimit(r, o[k], std::string("objective.") + k, *dst);
    if (o["collision_hard"]) op.collision_hard = nonNegative(r, o["collision_hard"], "objective.collision_hard");
    if (o["stop_penalty"]) {
      const std::string a = r.toString(o["stop_penalty"], "objective.stop_penalty");
      if (a == "time") op.stop_penalty_fraction = false;
      else if (a == "fraction") op.stop_penalty_fraction = true;
      else r.fail(o["stop_penalty"], "objective.stop_penalty", "expected 'time' or 'fraction'");
    }
    if (o["accumulation"]) {
      const std::string a = r.toString(o["accumulation"], "objective.accumulation");
      if (a == "worst") op.accumulation = PenaltyAccumulation::Worst;
      else if (a == "integral") op.accumulation = PenaltyAccumulation::Integral;
      else r.fail(o["accumulation"], "objective.accumulation", "expected 'worst' or 'integral'");
    }
    if (o["feasible_below"]) op.feasible_below = positive(r, o["feasible_below"], "objective.feasible_below");
  }

  if (const auto s = root["search"]) {
    SearchSettings& ss = p.search;
    r.checkKeys(s, "search", {"algorithm", "seed", "population", "budget_rollouts", "budget_seconds",
                              "stagnation_generations", "stagnation_tolerance"});
    if (s["algorithm"]) ss.algorithm = r.toString(s["algorithm"], "search.algorithm");
    if (s["seed"]) {
      const int seed = r.toInt(s["seed"], "search.seed");
      if (seed < 0) r.fail(s["seed"], "search.seed", "must not be negative");
      ss.seed = static_cast<unsigned long long>(seed);
    }
    if (s["population"]) {
      ss.population = r.toInt(s["population"], "search.population");
      ss.population_line = YamlReader::line(s["population"]);
      if (ss.population < 0) r.fail(s["population"], "search.population", "must not be negative");
    }
    if (s["budget_rollouts"]) {
      const double b = nonNegative(r, s["budget_rollouts"], "search.budget_rollouts");
      ss.budget_rollouts = static_cast<long>(b);
    }
    if (s["budget_seconds"]) ss.budget_seconds = nonNegative(r, s["budget_seconds"], "search.budget_seconds");
    if (s["stagnation_generations"]) {
      ss.stagnation_generations = r.toInt(s["stagnation_generations"], "search.stagnation_generations");
      if (ss.stagnation_generations < 0) r.fail(s["stagnation_generations"], "search.stagnation_generations", "must not be negative");
    }
    if (s["stagnation_tolerance"]) ss.stagnation_tolerance = nonNegative(r, s["stagnation_tolerance"], "search.stagnation_tolerance");
  }
  if (const auto s = root["refine"]) {
    RefineSettings& rs = p.refine;
    r.checkKeys(s, "refine", {"seeds", "smoothing", "sharpness", "fd_step", "central", "max_iterations", "tolerance",
                              "max_seconds", "trust_region", "trust_region_max", "rounds"});
    if (s["seeds"]) {
      rs.seeds = r.toInt(s["seeds"], "refine.seeds");
      if (rs.seeds < 1) r.fail(s["seeds"], "refine.seeds", "must be at least 1");
    }
    if (s["smoothing"]) rs.smoothing = positive(r, s["smoothing"], "refine.smoothing");
    if (s["sharpness"]) rs.sharpness = positive(r, s["sharpness"], "refine.sharpness");
    if (s["rounds"]) {
      rs.rounds = r.toInt(s["rounds"], "refine.rounds");
      if (rs.rounds < 1) r.fail(s["rounds"], "refine.rounds", "must be at least 1");
    }
    if (s["trust_region"]) {
      rs.trust_region = positive(r, s["trust_region"], "refine.trust_region");
      if (rs.trust_region > 1) r.fail(s["trust_region"], "refine.trust_region", "must be at most 1 (genes are in [0, 1])");
    }
    if (s["trust_region_max"]) {
      rs.trust_region_max = positive(r, s["trust_region_max"], "refine.trust_region_max");
      if (rs.trust_region_max > 1)
        r.fail(s["trust_region_max"], "refine.trust_region_max", "must be at most 1 (genes are in [0, 1])");
    }
    if (s["fd_step"]) {
      rs.fd_step = positive(r, s["fd_step"], "refine.fd_step");
      if (rs.fd_step >= 0.5) r.fail(s["fd_step"], "refine.fd_step", "must be below 0.5 (genes are in [0, 1])");
    }
    if (s["central"]) rs.central = r.toBool(s["central"], "refine.central");
    if (s["max_iterations"]) {
      rs.max_iterations = r.toInt(s["max_iterations"], "refine.max_iterations");
      if (rs.max_iterations < 0) r.fail(s["max_iterations"], "refine.max_iterations", "must not be negative");
    }
    if (s["tolerance"]) rs.tolerance = positive(r, s["tolerance"], "refine.tolerance");
    if (s["max_seconds"]) rs.max_seconds = nonNegative(r, s["max_seconds"], "refine.max_seconds");
  }
  if (const auto s = root["robustness"]) config::readRobustness(r, s, m, p.robustness);
  return p;
}

}  // namespace simplan

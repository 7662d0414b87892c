// simplan settle: the resting root pose of a posture on the ground, for writing problem goals.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "cli/commands.hpp"
#include "config/yaml_reader.hpp"
#include "simplan/error.hpp"
#include "simplan/objective.hpp"
#include "simplan/simulator.hpp"

namespace simplan::cli {

namespace {

VecX postureOf(const Model& m, const std::string& what) {
  if (auto it = m.postures.find(what); it != m.postures.end()) return it->second;
  if (!std::filesystem::exists(what))
    throw Error("", 0, "--posture", "'" + what + "' is neither a posture of " + m.name + "'s overlay nor a file");
  const config::YamlReader r(what);
  r.requireMap(r.root(), "");
  VecX q = VecX::Zero(m.nj());
  for (const auto& kv : r.root()) {
    const std::string joint = kv.first.as<std::string>();
    const int j = m.jointIndex(joint);
    if (j < 0) r.fail(kv.first, joint, "no moving joint of that name in " + m.name);
    q[j] = r.toDouble(kv.second, joint);
  }
  return q;
}

// A posture at rest on flat ground: the root's pose, and where each foot touches as a span along
// the root's heading measured from the root.
struct Rest {
  Pose root;
  double speed = 0;
  int touching = 0;
  struct Foot {
    std::string name;
    Vec3 at = Vec3::Zero();
    double lo = INFINITY, hi = -INFINITY;  // +-inf: not touching
    bool touches() const { return std::isfinite(lo); }
  };
  std::vector<Foot> feet;
};

Rest settleAt(const Model& model, const VecX& joints, double pitch, double yaw, double seconds) {
  VecX q = configurationOnGround(model, joints, pitch, 0);
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(yaw, Vec3::UnitZ()));
  const Eigen::Quaterniond rot = turn * Eigen::Quaterniond(q[6], q[3], q[4], q[5]);
  q.segment<4>(3) << rot.x(), rot.y(), rot.z(), rot.w();

  const Simulator sim(model, Environment::flatGround());
  SimData d(sim);
  reset(sim, d, q, VecX::Zero(model.nv));
  const long n = std::lround(seconds / sim.options().dt);
  for (long k = 0; k < n; ++k) step(sim, d, joints);
  Rest r;
  r.root = rootPose(d.q);
  r.speed = d.v.head<3>().norm();
  r.touching = d.sensors.touching;
  Data fk(model);
  forwardKinematics(model, fk, d.q);
  // Goals are written from the spans (problems/*.yaml: the line a kneeling robot's feet rest on
  // ends up under the middle of its standing soles, and the reverse).
  const Vec3 heading = Vec3(r.root.R(0, 0), r.root.R(1, 0), 0).normalized();
  for (int f : {model.left_foot, model.right_foot}) {
    if (f < 0) continue;
    Rest::Foot foot;
    foot.name = model.frames[f].name;
    const int b = model.frames[f].body;
    foot.at = fk.oMb[b] * model.frames[f].placement.p;
    for (int i = model.bodies[b].vertex_begin; i < model.bodies[b].vertex_end; ++i) {
      const Vec3 w = fk.oMb[b] * model.vertices[i];
      if (w.z() >= 0) continue;  // flat ground at z = 0
      const double a = heading.dot(w - r.root.p);
      foot.lo = std::min(foot.lo, a), foot.hi = std::max(foot.hi, a);
    }
    r.feet.push_back(foot);
  }
  return r;
}

// The middle of where the feet touch, ahead of the root along its heading; NaN when none touches.
double supportMiddle(const Rest& r) {
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& f : r.feet)
    if (f.touches()) lo = std::min(lo, f.lo), hi = std::max(hi, f.hi);
  return std::isfinite(lo) ? 0.5 * (lo + hi) : NAN;
}

}  // namespace

int runSettle(const SettleArgs& args) {
  const Model model = loadRobot(args.robot.robot, args.robot.options());
  if (!model.floating_base) throw Error("", 0, "robot", "settle needs a floating-base robot");
  if (!(args.seconds > 0)) throw Error("", 0, "--seconds", "must be positive");
  const Rest rest = settleAt(model, postureOf(model, args.posture), args.pitch, args.yaw, args.seconds);
  const Vec3 r = rotationVector(rest.root.R);

  if (!args.goal_for.empty()) {
    // The goal block: the new posture's support under the middle of the start posture's, along the
    // start's heading, as the bundled problems were derived by hand.
    if (model.left_foot < 0) throw Error("", 0, "--goal-for", "needs the overlay's feet (feet: {left, right})");
    const Rest start = settleAt(model, postureOf(model, args.goal_for), 0, args.yaw, args.seconds);
    const double from = supportMiddle(start), to = supportMiddle(rest);
    if (!std::isfinite(from)) throw Error("", 0, "--goal-for", "in posture '" + args.goal_for + "' no foot touches the ground");
    if (!std::isfinite(to)) throw Error("", 0, "--posture", "in posture '" + args.posture + "' no foot touches the ground");
    const Vec3 heading = Vec3(start.root.R(0, 0), start.root.R(1, 0), 0).normalized();
    const Vec3 goal = start.root.p + (from - to) * heading;
    const Vec3 rs = rotationVector(start.root.R);
    std::printf("goal:\n  posture: %s\n", args.posture.c_str());
    std::printf("  # `simplan settle --posture %s --goal-for %s`: from '%s' the root rests at [%.3f, %.3f, %.3f], the feet\n"
                "  # touching around %.3f m ahead of it; in '%s' they touch around %.3f m ahead of the root, which rests\n"
                "  # at %.3f m. The new support goes under the old one's middle: the root ends %.3f m along the heading.\n",
                args.posture.c_str(), args.goal_for.c_str(), args.goal_for.c_str(), start.root.p.x(), start.root.p.y(),
                start.root.p.z(), from, args.posture.c_str(), to, rest.root.p.z(), from - to);
    if (rest.speed > 0.01 || start.speed > 0.01)
      std::printf("  # NOT at rest after %.2f s (root speed %.2g m/s in '%s', %.2g m/s in '%s'): a goal it cannot hold\n",
                  args.seconds, start.speed, args.goal_for.c_str(), rest.speed, args.posture.c_str());
    std::printf("  root: {position: [%.3f, %.3f, %.3f], rotation: [%.3f, %.3f, %.3f]}\n", goal.x(), goal.y(),
                rest.root.p.z(), r.x(), r.y(), rs.z());
    return 0;
  }

  std::string feet, contact_json;
  for (const auto& f : rest.feet) {
    char buf[256];
    if (f.touches())
      std::snprintf(buf, sizeof buf, "%s%s at [%.4f, %.4f, %.4f], touching from %.4f to %.4f m ahead of the root",
                    feet.empty() ? "" : "; ", f.name.c_str(), f.at.x(), f.at.y(), f.at.z(), f.lo, f.hi);
    else
      std::snprintf(buf, sizeof buf, "%s%s at [%.4f, %.4f, %.4f], not touching", feet.empty() ? "" : "; ",
                    f.name.c_str(), f.at.x(), f.at.y(), f.at.z());
    feet += buf;
    char js[96];
    if (f.touches()) std::snprintf(js, sizeof js, "%s[%.6f, %.6f]", contact_json.empty() ? "" : ", ", f.lo, f.hi);
    else std::snprintf(js, sizeof js, "%snull", contact_json.empty() ? "" : ", ");
    contact_json += js;
  }
  const Vec3& p = rest.root.p;
  if (args.json) {
    std::printf("{\"position\": [%.6f, %.6f, %.6f], \"rotation\": [%.6f, %.6f, %.6f], \"root_speed\": %.3g, "
                "\"touching\": %d, \"feet_contact_ahead\": [%s]}\n",
                p.x(), p.y(), p.z(), r.x(), r.y(), r.z(), rest.speed, rest.touching, contact_json.c_str());
  } else {
    std::printf("# %s in posture '%s' after %.2f s on flat ground: root speed %.2g m/s, %d vertices touching%s\n",
                model.name.c_str(), args.posture.c_str(), args.seconds, rest.speed, rest.touching,
                rest.speed > 0.01 ? " (NOT at rest: it may be falling)" : "");
    if (!feet.empty()) std::printf("# feet: %s\n", feet.c_str());
    std::printf("root: {position: [%.4f, %.4f, %.4f], rotation: [%.4f, %.4f, %.4f]}\n", p.x(), p.y(), p.z(), r.x(),
                r.y(), r.z());
  }
  return 0;
}

}  // namespace simplan::cli

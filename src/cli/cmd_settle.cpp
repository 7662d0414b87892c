// simplan settle: the resting root pose of a posture on the ground, for writing problem goals.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "cli/commands.hpp"
#include "config/yaml_reader.hpp"
#include "simplan/error.hpp"
#include "simplan/objective.hpp"
#include "simplan/settle.hpp"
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

}  // namespace

int runSettle(const SettleArgs& args) {
  const Model model = loadRobot(args.robot.robot, args.robot.options());
  if (!model.floating_base) throw Error("", 0, "robot", "settle needs a floating-base robot");
  if (!(args.seconds > 0)) throw Error("", 0, "--seconds", "must be positive");
  const auto settle = [&](const std::string& posture, double pitch) {
    return settlePosture(model, Environment::flatGround(), SimOptions{}, postureOf(model, posture), pitch, args.yaw,
                         args.seconds);
  };
  const RestingPose rest = settle(args.posture, args.pitch);
  const Vec3 r = rotationVector(rest.root.R);

  if (!args.goal_for.empty()) {
    // The goal block: the new posture's support under the middle of the start posture's, along the
    // start's heading, as the bundled problems were derived by hand.
    if (model.left_foot < 0) throw Error("", 0, "--goal-for", "needs the overlay's feet (feet: {left, right})");
    const RestingPose start = settle(args.goal_for, 0);
    const double from = start.supportMiddle(), to = rest.supportMiddle();
    if (!std::isfinite(from)) throw Error("", 0, "--goal-for", "in posture '" + args.goal_for + "' no foot touches the ground");
    if (!std::isfinite(to)) throw Error("", 0, "--posture", "in posture '" + args.posture + "' no foot touches the ground");
    const Pose goal = goalUnderStart(start, rest, GoalOffset{});
    const Vec3 rg = rotationVector(goal.R);
    std::printf("goal:\n  posture: %s\n", args.posture.c_str());
    std::printf("  # `simplan settle --posture %s --goal-for %s`: from '%s' the root rests at [%.3f, %.3f, %.3f], the feet\n"
                "  # touching around %.3f m ahead of it; in '%s' they touch around %.3f m ahead of the root, which rests\n"
                "  # at %.3f m. The new support goes under the old one's middle: the root ends %.3f m along the heading.\n"
                "  # The same without numbers: root: {relative_to_start: {}}\n",
                args.posture.c_str(), args.goal_for.c_str(), args.goal_for.c_str(), start.root.p.x(), start.root.p.y(),
                start.root.p.z(), from, args.posture.c_str(), to, rest.root.p.z(), from - to);
    if (!rest.atRest() || !start.atRest())
      std::printf("  # NOT at rest after %.2f s (root speed %.2g m/s in '%s', %.2g m/s in '%s'): a goal it cannot hold\n",
                  args.seconds, start.speed, args.goal_for.c_str(), rest.speed, args.posture.c_str());
    std::printf("  root: {position: [%.3f, %.3f, %.3f], rotation: [%.3f, %.3f, %.3f]}\n", goal.p.x(), goal.p.y(),
                goal.p.z(), rg.x(), rg.y(), rg.z());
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
                !rest.atRest() ? " (NOT at rest: it may be falling)" : "");
    if (!feet.empty()) std::printf("# feet: %s\n", feet.c_str());
    std::printf("root: {position: [%.4f, %.4f, %.4f], rotation: [%.4f, %.4f, %.4f]}\n", p.x(), p.y(), p.z(), r.x(),
                r.y(), r.z());
  }
  return 0;
}

}  // namespace simplan::cli

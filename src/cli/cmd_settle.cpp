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

}  // namespace

int runSettle(const SettleArgs& args) {
  const Model model = loadRobot(args.robot.robot, args.robot.options());
  if (!model.floating_base) throw Error("", 0, "robot", "settle needs a floating-base robot");
  if (!(args.seconds > 0)) throw Error("", 0, "--seconds", "must be positive");
  const VecX joints = postureOf(model, args.posture);
  VecX q = configurationOnGround(model, joints, args.pitch, 0);
  const Eigen::Quaterniond yaw(Eigen::AngleAxisd(args.yaw, Vec3::UnitZ()));
  const Eigen::Quaterniond rot = yaw * Eigen::Quaterniond(q[6], q[3], q[4], q[5]);
  q.segment<4>(3) << rot.x(), rot.y(), rot.z(), rot.w();

  const Simulator sim(model, Environment::flatGround());
  SimData d(sim);
  reset(sim, d, q, VecX::Zero(model.nv));
  const long n = std::lround(args.seconds / sim.options().dt);
  for (long k = 0; k < n; ++k) step(sim, d, joints);
  const Pose root = rootPose(d.q);
  const Vec3 r = rotationVector(root.R);
  const double speed = d.v.head<3>().norm();
  Data fk(model);
  forwardKinematics(model, fk, d.q);
  std::string feet;
  for (int f : {model.left_foot, model.right_foot}) {
    if (f < 0) continue;
    const Vec3 x = fk.oMb[model.frames[f].body] * model.frames[f].placement.p;
    char buf[128];
    std::snprintf(buf, sizeof buf, "%s%s at [%.4f, %.4f, %.4f]", feet.empty() ? "" : ", ", model.frames[f].name.c_str(),
                  x.x(), x.y(), x.z());
    feet += buf;
  }
  if (args.json) {
    std::printf("{\"position\": [%.6f, %.6f, %.6f], \"rotation\": [%.6f, %.6f, %.6f], \"root_speed\": %.3g, "
                "\"touching\": %d}\n",
                root.p.x(), root.p.y(), root.p.z(), r.x(), r.y(), r.z(), speed, d.sensors.touching);
  } else {
    std::printf("# %s in posture '%s' after %.2f s on flat ground: root speed %.2g m/s, %d vertices touching%s\n",
                model.name.c_str(), args.posture.c_str(), args.seconds, speed, d.sensors.touching,
                speed > 0.01 ? " (NOT at rest: it may be falling)" : "");
    if (!feet.empty()) std::printf("# feet: %s\n", feet.c_str());
    std::printf("root: {position: [%.4f, %.4f, %.4f], rotation: [%.4f, %.4f, %.4f]}\n", root.p.x(), root.p.y(),
                root.p.z(), r.x(), r.y(), r.z());
  }
  return 0;
}

}  // namespace simplan::cli

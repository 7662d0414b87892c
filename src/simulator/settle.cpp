// Where a posture comes to rest, and the goal pose that puts one posture's support under another's.
#include "simplan/settle.hpp"

#include <cmath>

#include "simplan/dynamics.hpp"
#include "simplan/error.hpp"
#include "simplan/objective.hpp"

namespace simplan {

namespace {

Vec3 headingOf(const Mat3& R) {
  const Vec3 h(R(0, 0), R(1, 0), 0);
  // A root pointing straight up or down has no heading; x is as good as any.
  return h.norm() > 1e-9 ? Vec3(h.normalized()) : Vec3(Vec3::UnitX());
}

}  // namespace

Vec3 RestingPose::heading() const { return headingOf(root.R); }

double RestingPose::supportMiddle() const {
  double lo = INFINITY, hi = -INFINITY;
  for (const Foot& f : feet)
    if (f.touches()) lo = std::min(lo, f.lo), hi = std::max(hi, f.hi);
  return lo <= hi ? 0.5 * (lo + hi) : NAN;
}

RestingPose settlePosture(const Model& model, const Environment& env, const SimOptions& options, const VecX& joints,
                          double pitch, double yaw, double seconds) {
  if (!model.floating_base) throw Error("", 0, "robot", "a posture rests on the ground only on a floating-base robot");
  VecX q = configurationOnGround(model, joints, pitch, 0);
  const Eigen::Quaterniond rot = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Vec3::UnitZ())) *
                                 Eigen::Quaterniond(q[6], q[3], q[4], q[5]);
  q.segment<4>(3) << rot.x(), rot.y(), rot.z(), rot.w();

  const Simulator sim(model, env, options);
  SimData d(sim);
  reset(sim, d, q, VecX::Zero(model.nv));
  const long n = std::lround(seconds / options.dt);
  for (long k = 0; k < n; ++k) step(sim, d, joints);

  RestingPose r;
  r.root = rootPose(d.q);
  r.speed = d.v.head<3>().norm();
  r.touching = d.sensors.touching;
  Data fk(model);
  forwardKinematics(model, fk, d.q);
  // A vertex touches where the last step anchored it: below some surface of `env`.
  const Vec3 heading = r.heading();
  for (int f : {model.left_foot, model.right_foot}) {
    if (f < 0) continue;
    RestingPose::Foot foot;
    foot.name = model.frames[f].name;
    const int b = model.frames[f].body;
    foot.at = fk.oMb[b] * model.frames[f].placement.p;
    for (int i = model.bodies[b].vertex_begin; i < model.bodies[b].vertex_end; ++i) {
      if (!d.anchored[i]) continue;
      const double a = heading.dot(fk.oMb[b] * model.vertices[i] - r.root.p);
      foot.lo = std::min(foot.lo, a), foot.hi = std::max(foot.hi, a);
    }
    r.feet.push_back(foot);
  }
  return r;
}

Pose goalUnderStart(const RestingPose& start, const RestingPose& goal, const GoalOffset& offset) {
  const Vec3 hs = start.heading(), hg0 = goal.heading();
  const double start_yaw = std::atan2(hs.y(), hs.x()), goal_yaw = std::atan2(hg0.y(), hg0.x());
  Pose g;
  // Goal's own roll and pitch (how the posture rests), its heading start's turned by offset.yaw.
  g.R = Eigen::AngleAxisd(start_yaw + offset.yaw - goal_yaw, Vec3::UnitZ()).toRotationMatrix() * goal.root.R;
  const Vec3 hg = headingOf(g.R);
  const Vec3 left = Vec3::UnitZ().cross(hs);
  Vec3 p = start.root.p + offset.forward * hs + offset.left * left;
  if (offset.under_support) {
    const double from = start.supportMiddle(), to = goal.supportMiddle();
    if (!std::isfinite(from)) throw Error("", 0, "start", "no foot touches the ground at the start");
    if (!std::isfinite(to)) throw Error("", 0, "goal", "no foot touches the ground in the goal posture");
    p += from * hs - to * hg;
  }
  g.p = Vec3(p.x(), p.y(), goal.root.p.z());
  return g;
}

}  // namespace simplan

#include "simplan/objective.hpp"

#include <fnmatch.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "simplan/error.hpp"

namespace simplan {

Pose rootPose(const VecX& q) {
  const Eigen::Quaterniond quat(q[6], q[3], q[4], q[5]);
  return Pose(quat.normalized().toRotationMatrix(), q.head<3>());
}

GeneMap buildGeneMap(const Model& m, const Problem& p) {
  const SearchSpace& sp = p.space;
  GeneMap g;
  g.inner_postures = sp.control_postures - 2;
  g.duration_min = sp.duration_min;
  g.duration_max = sp.duration_max;
  auto selected = [&](const std::string& name) {
    for (const auto& pat : sp.joint_patterns)
      if (fnmatch(pat.c_str(), name.c_str(), 0) == 0) return true;
    return false;
  };
  auto range = [&](int j) {
    double lo = m.joints[j].lower, hi = m.joints[j].upper;
    for (const auto& r : sp.ranges)
      if (fnmatch(r.pattern.c_str(), m.joints[j].name.c_str(), 0) == 0) {
        lo = std::max(m.joints[j].lower, r.lower);
        hi = std::min(m.joints[j].upper, r.upper);
      }
    return std::pair(lo, hi);
  };
  if (sp.symmetric) {
    bool any_mirror = false;
    for (const Joint& j : m.joints) any_mirror = any_mirror || j.mirror >= 0;
    if (!any_mirror) throw Error(p.path, 0, "search_space.symmetric", "the robot's overlay has no mirror map");
    for (int j = 0; j < m.nj(); ++j) {
      const Joint& jt = m.joints[j];
      for (const auto& [what, q] : {std::pair("start", &p.start_joints), std::pair("goal", &p.goal_joints)})
        if (std::abs((*q)[jt.mirror] - jt.mirror_sign * (*q)[j]) > 1e-9)
          throw Error(p.path, 0, "search_space.symmetric",
                      std::string("the ") + what + " posture is not symmetric at joint '" + jt.name + "'");
    }
  }
  std::vector<char> done(m.nj(), 0);
  for (int j = 0; j < m.nj(); ++j) {
    const Joint& jt = m.joints[j];
    if (done[j] || jt.mimic_of >= 0) continue;
    const int k = sp.symmetric ? jt.mirror : -1;
    if (!selected(jt.name) && !(k >= 0 && selected(m.joints[k].name))) continue;
    done[j] = 1;
    auto [lo, hi] = range(j);
    if (k == j) {
      if (jt.mirror_sign < 0) continue;  // on the plane of symmetry, must stay 0
    } else if (k >= 0) {
      done[k] = 1;
      // q_k = s q_j must stay in k's range too.
      auto [klo, khi] = range(k);
      const double a = jt.mirror_sign * klo, b = jt.mirror_sign * khi;
      lo = std::max(lo, std::min(a, b));
      hi = std::min(hi, std::max(a, b));
    }
    if (!std::isfinite(lo) || !std::isfinite(hi))
      throw Error(p.path, 0, "search_space.ranges",
                  "joint '" + jt.name + "' has no finite range: give it one under search_space.ranges");
    if (!(hi > lo))
      throw Error(p.path, 0, "search_space", "joint '" + jt.name + "' and its mirror have no common range");
    g.joint.push_back(j);
    g.mirror.push_back(k == j ? -1 : k);
    g.mirror_sign.push_back(k >= 0 ? jt.mirror_sign : 1);
    g.lower.push_back(lo);
    g.upper.push_back(hi);
  }
  if (g.joint.empty() && g.inner_postures > 0)
    throw Error(p.path, 0, "search_space.joints", "no joint to search");
  return g;
}

MotionObjective::MotionObjective(const Model& model, const Problem& problem, RolloutConditions conditions)
    : model_(model), problem_(problem), conditions_(std::move(conditions)) {
  if (conditions_.joint_offset.size() == 0) conditions_.joint_offset = model.encoderOffsets();
  if (conditions_.joint_offset.size() != model.nj()) throw Error("", 0, "joint_offset", "expected one offset per joint");
  if (conditions_.latency_steps < 0) throw Error("", 0, "latency_steps", "must not be negative");
  if (!model.floating_base) throw Error(problem.path, 0, "robot", "the planner needs a floating-base robot");
  sim_ = std::make_unique<Simulator>(model, problem.environment, problem.sim);
  SimOptions smooth = problem.sim;
  smooth.contact_smoothing = problem.refine.smoothing;
  smooth.anchor = AnchorMode::Drag;
  smooth.self_collision_every = 0;  // counts are not smooth; the exact re-check sees them
  smooth_sim_ = std::make_unique<Simulator>(model, problem.environment, smooth);
  genes_ = buildGeneMap(model, problem);
  SimData d(*sim_);
  reset(*sim_, d, configurationOnGround(model, problem.start_joints, problem.start_pitch, 0), VecX::Zero(model.nv));
  const long n = std::lround(problem.start_settle_time / problem.sim.dt);
  const VecX hold = problem.start_joints - conditions_.joint_offset;
  for (long k = 0; k < n; ++k) step(*sim_, d, hold);
  q0_ = d.q;
  v0_ = d.v;
  start_anchor_ = d.anchor;
  start_anchored_ = d.anchored;
  start_body_touching_ = d.body_touching;
  start_cluster_touching_ = d.cluster_touching;
  start_root_ = rootPose(q0_);
}

MotionObjective::~MotionObjective() = default;

std::unique_ptr<SimData> MotionObjective::makeRolloutData() const { return std::make_unique<SimData>(*sim_); }
std::unique_ptr<SimData> MotionObjective::makeSmoothRolloutData() const { return std::make_unique<SimData>(*smooth_sim_); }

const char* divergenceName(Divergence d) {
  switch (d) {
    case Divergence::None: return "none";
    case Divergence::NonFinite: return "non-finite state";
    case Divergence::ContactForce: return "contact force beyond any physical bound";
  }
  return "?";
}

const char* SmoothTerms::name(int k) {
  static const char* names[] = {"joint_excess", "foot_excess", "root_position", "root_rotation", "collision_depth"};
  return k >= 0 && k < kCount ? names[k] : "?";
}

PostureTrajectory MotionObjective::trajectory(const VecX& gene) const {
  if (gene.size() != dim()) throw Error("", 0, "gene", "has " + std::to_string(gene.size()) + " values, expected " + std::to_string(dim()));
  const int M = problem_.space.control_postures;
  MatX control(M, model_.nj());
  for (int i = 0; i < M; ++i) {
    const double s = double(i) / (M - 1);
    control.row(i) = ((1 - s) * problem_.start_joints + s * problem_.goal_joints).transpose();
  }
  const int n = genes_.perPosture();
  for (int i = 0; i < genes_.inner_postures; ++i)
    for (int k = 0; k < n; ++k) {
      const double x = std::clamp(gene[i * n + k], 0.0, 1.0);
      const double value = genes_.lower[k] + x * (genes_.upper[k] - genes_.lower[k]);
      control(i + 1, genes_.joint[k]) = value;
      if (genes_.mirror[k] >= 0) control(i + 1, genes_.mirror[k]) = genes_.mirror_sign[k] * value;
    }
  const double x = std::clamp(gene[dim() - 1], 0.0, 1.0);
  const double tm = genes_.duration_min + x * (genes_.duration_max - genes_.duration_min);
  return PostureTrajectory(problem_.space.interpolation, std::move(control), tm);
}

VecX MotionObjective::straightGene(double tm) const {
  VecX g(dim());
  const int n = genes_.perPosture();
  for (int i = 0; i < genes_.inner_postures; ++i) {
    const double s = double(i + 1) / (genes_.inner_postures + 1);
    for (int k = 0; k < n; ++k) {
      const int j = genes_.joint[k];
      const double v = (1 - s) * problem_.start_joints[j] + s * problem_.goal_joints[j];
      g[i * n + k] = std::clamp((v - genes_.lower[k]) / (genes_.upper[k] - genes_.lower[k]), 0.0, 1.0);
    }
  }
  const double span = genes_.duration_max - genes_.duration_min;
  g[dim() - 1] = span > 0 ? std::clamp((tm - genes_.duration_min) / span, 0.0, 1.0) : 0.0;
  return g;
}

RolloutTerms MotionObjective::evaluate(const VecX& gene, SimData& d, Recording* record) const {
  return evaluate(trajectory(gene), d, record);
}

void MotionObjective::servoTarget(const PostureTrajectory& traj, long k, double dt, VecX& commanded, VecX& servo) const {
  // Before its first target arrives a late servo still holds the start posture, which is traj(0).
  traj.at(std::max(0L, k - conditions_.latency_steps) * dt, commanded);
  servo = commanded - conditions_.joint_offset;
}

void MotionObjective::startRollout(const Simulator& sim, SimData& d, bool exact) const {
  reset(sim, d, q0_, v0_);
  // The anchors belong to the exact simulator's start hold; the smoothed one drags its own.
  if (exact && conditions_.carry_start_anchors) {
    d.anchor = start_anchor_;
    d.anchored = start_anchored_;
    d.body_touching = start_body_touching_;
    d.cluster_touching = start_cluster_touching_;
  }
}

namespace {

// A contact force of a thousand times the robot's weight: landings and impacts stay far below it (tens
// of weights at most), a diverging contact passes it within a few steps of going wrong.
constexpr double kPhysicalContactWeights = 1e3;

double barrierSum(const auto& abs_values, const Limit& l) {
  double s = 0;
  for (Eigen::Index i = 0; i < abs_values.size(); ++i) s += barrier(abs_values[i], l);
  return s;
}

}  // namespace

RolloutTerms MotionObjective::evaluate(const PostureTrajectory& traj, SimData& d, Recording* record) const {
  const Simulator& sim = *sim_;
  const Model& m = model_;
  const ObjectiveParams& op = problem_.objective;
  const double dt = sim.options().dt;
  const int nj = m.nj();
  RolloutTerms r;
  r.duration = traj.duration();
  const SearchSpace& sp = problem_.space;
  // The goal posture is held settle_time after t_m, then on until the root has been at rest for
  // rest_window, at most settle_max_time after t_m.
  const double min_total = traj.duration() + sp.settle_time;
  const long n = std::max(1L, std::lround(min_total / dt));
  const long n_max = std::max(n, std::lround((traj.duration() + sp.settle_max_time) / dt));
  const long n_motion = std::lround(traj.duration() / dt);
  const long rest_needed = std::max(1L, std::lround(sp.rest_window / dt));
  long rest_steps = 0;

  startRollout(sim, d, true);
  const double weight = m.totalMass() * m.gravity.norm();
  VecX qd(nj), servo(nj), q_before, v_before(m.nv);
  const Eigen::Quaterniond start_rot(start_root_.R), goal_rot(problem_.goal_root.R);
  double sum_tau2 = 0, sum_w2 = 0, pe = 0, pf = 0, pc = 0;
  const bool worst = op.accumulation == PenaltyAccumulation::Worst;
  long k = 0;
  bool rested = false;
  for (; k < n_max; ++k) {
    const double t = k * dt;
    servoTarget(traj, k, dt, qd, servo);
    // Torques, velocities and wrenches are taken at the start of the step, as the sensors report
    // them (and the trajectory CSV records them).
    v_before = d.v;
    if (record) q_before = d.q;
    step(sim, d, servo);
    if (record) record->add(t, qd, q_before, v_before, d.sensors);
    const Sensors& s = d.sensors;

    const auto tau = s.tau.tail(nj).array().abs();
    const auto w = v_before.tail(nj).array().abs();
    sum_tau2 += s.tau.tail(nj).squaredNorm() / nj * dt;
    sum_w2 += v_before.tail(nj).squaredNorm() / nj * dt;
    if (!std::isfinite(sum_tau2 + sum_w2) || !d.q.allFinite()) {
      r.stop_reason = "the simulation diverged";
      r.diverged = Divergence::NonFinite;
      break;
    }
    if (s.contact_force > kPhysicalContactWeights * weight) {
      r.stop_reason = "the simulation diverged (contact force beyond any physical bound)";
      r.diverged = Divergence::ContactForce;
      break;
    }
    const double e = barrierSum(tau, op.joint_torque) + barrierSum(w, op.joint_velocity);
    double f = 0;
    bool foot_hard = false;
    for (const Vec6& wr : s.foot_wrench) {
      const auto force = wr.head<3>().array().abs(), moment = wr.tail<3>().array().abs();
      f += barrierSum(force, op.foot_force) + barrierSum(moment, op.foot_moment);
      foot_hard = foot_hard || (force > op.foot_force.hard).any() || (moment > op.foot_moment.hard).any();
    }
    pe = worst ? std::max(pe, e) : pe + e * dt;
    pf = worst ? std::max(pf, f) : pf + f * dt;
    pc += s.env_collisions + s.self_collisions;

    if ((tau > op.joint_torque.hard).any()) r.stop_reason = "joint torque above its hard limit";
    else if ((w > op.joint_velocity.hard).any()) r.stop_reason = "joint velocity above its hard limit";
    else if (foot_hard) r.stop_reason = "foot wrench above its hard limit";
    else if (pc > op.collision_hard) r.stop_reason = "collision count above its hard limit";
    else {
      // The root must stay within the hard limits of the path that goes straight from the start pose
      // to the goal pose on the motion's time warp: Eq. 5 compares it with the goal, which would
      // stop any motion that starts farther than p+ from its goal.
      const Pose root = rootPose(d.q);
      const double sw = timeWarp(t + dt, traj.duration());
      const Vec3 p_ref = (1 - sw) * start_root_.p + sw * problem_.goal_root.p;
      const Mat3 R_ref = start_rot.slerp(sw, goal_rot).toRotationMatrix();
      if (((root.p - p_ref).array().abs() > op.root_position.hard).any())
        r.stop_reason = "root position beyond its hard limit";
      else if ((rotationVector(R_ref.transpose() * root.R).array().abs() > op.root_rotation.hard).any())
        r.stop_reason = "root rotation beyond its hard limit";
    }
    if (!r.stop_reason.empty()) break;
    if (k >= n_motion) {
      const bool still = d.v.head<3>().norm() <= op.rest_speed.soft && d.v.segment<3>(3).norm() <= op.rest_angular_speed.soft;
      rest_steps = still ? rest_steps + 1 : 0;
    }
    if (k + 1 >= n && rest_steps >= rest_needed) {
      rested = true;
      ++k;
      break;
    }
  }
  r.completed = r.stop_reason.empty();
  r.steps = r.completed ? k : k + 1;
  r.at_rest = rested;
  r.simulated_time = r.steps * dt;
  r.total_time = r.completed ? r.simulated_time : min_total;
  if (!worst) {
    pe /= r.total_time;
    pf /= r.total_time;
  }

  const Pose root = rootPose(d.q);
  const Vec3 dp = (root.p - problem_.goal_root.p).cwiseAbs();
  const Vec3 dr = rotationVector(problem_.goal_root.R.transpose() * root.R).cwiseAbs();
  r.root_distance = dp.maxCoeff();
  r.root_rotation = dr.maxCoeff();

  r.root_speed = d.v.head<3>().norm();
  r.root_angular_speed = d.v.segment<3>(3).norm();

  r.torque_term = op.w_e * std::sqrt(sum_tau2);
  r.velocity_term = op.w_e * std::sqrt(sum_w2);
  r.inv_score = op.w_t * r.duration + r.torque_term + r.velocity_term;
  r.P_t = std::max(0.0, r.total_time - r.simulated_time);
  if (op.stop_penalty_fraction) r.P_t /= r.total_time;
  r.P_r = barrierSum(dp, op.root_position) + barrierSum(dr, op.root_rotation);
  // The end speeds judge whether a finished motion came to rest. A rollout stopped at a hard limit is
  // mid-fall by construction, and P_t already charges it; its speed there (metres per second, a
  // barrier of several hundred) would otherwise outweigh everything else and rank failed motions by
  // how fast they were falling when they stopped.
  if (r.completed) r.P_r += barrier(r.root_speed, op.rest_speed) + barrier(r.root_angular_speed, op.rest_angular_speed);
  r.P_f = pf;
  r.P_e = pe;
  r.P_c = pc;
  r.penalty = op.W_t * r.P_t + op.W_r * r.P_r + op.W_f * r.P_f + op.W_e * r.P_e + op.W_c * r.P_c;
  r.objective = r.inv_score + r.penalty;
  if (!std::isfinite(r.objective)) r.objective = 1e300;
  r.feasible = r.completed && r.objective < op.feasible_below;
  return r;
}

namespace {

// softplus(beta (r - 1)) / beta: 0 well below the limit r = 1, r - 1 well above, smooth between.
inline double excess(double r, double beta) {
  const double z = beta * (r - 1);
  return (z > 30 ? z : std::log1p(std::exp(z))) / beta;
}

// A smooth maximum (log-sum-exp) of a few values.
double smoothMax(const Vec3& v, double beta) {
  const double m = v.maxCoeff();
  return m + std::log((beta * (v.array() - m)).exp().sum()) / beta;
}

// Mean excess a limit allows before its constraint counts as violated: the barrier B is small there.
constexpr double kExcessAllowance = 1e-4;
constexpr double kDepthAllowance = 1e-6;  // [m s] of summed collision depth

}  // namespace

SmoothTerms MotionObjective::evaluateSmooth(const VecX& gene, SimData& d, Recording* record) const {
  const PostureTrajectory traj = trajectory(gene);
  const Simulator& sim = *smooth_sim_;
  const Model& m = model_;
  const ObjectiveParams& op = problem_.objective;
  const double beta = problem_.refine.sharpness, dt = sim.options().dt;
  const int nj = m.nj();
  const double total = traj.duration() + problem_.space.settle_time;
  const long n = std::max(1L, std::lround(total / dt));
  startRollout(sim, d, false);
  VecX qd(nj), servo(nj), q_before, v_before(m.nv);
  double sum_tau2 = 0, sum_w2 = 0, ej = 0, ef = 0, depth = 0, pf = 0;
  const bool worst = op.accumulation == PenaltyAccumulation::Worst;
  for (long k = 0; k < n; ++k) {
    const double t = k * dt;
    servoTarget(traj, k, dt, qd, servo);
    v_before = d.v;
    if (record) q_before = d.q;
    step(sim, d, servo);
    if (record) record->add(t, qd, q_before, v_before, d.sensors);
    const Sensors& s = d.sensors;
    sum_tau2 += s.tau.tail(nj).squaredNorm() / nj * dt;
    sum_w2 += v_before.tail(nj).squaredNorm() / nj * dt;
    double e = 0, f = 0;
    for (const Joint& jt : m.joints)
      e += excess(std::abs(s.tau[jt.v_index]) / op.joint_torque.soft, beta) +
           excess(std::abs(v_before[jt.v_index]) / op.joint_velocity.soft, beta);
    double fb = 0;
    for (const Vec6& wr : s.foot_wrench) {
      for (int c = 0; c < 6; ++c) f += excess(std::abs(wr[c]) / (c < 3 ? op.foot_force.soft : op.foot_moment.soft), beta);
      fb += barrierSum(wr.head<3>().cwiseAbs(), op.foot_force) + barrierSum(wr.tail<3>().cwiseAbs(), op.foot_moment);
    }
    pf = worst ? std::max(pf, fb) : pf + fb * dt;
    ej += e * dt;
    ef += f * dt;
    depth += s.env_collision_depth * dt;
  }
  SmoothTerms r;
  r.inv_score = op.w_t * traj.duration() + op.w_e * std::sqrt(sum_tau2) + op.w_e * std::sqrt(sum_w2);
  r.P_f = worst ? pf : pf / total;
  const Pose root = rootPose(d.q);
  const Vec3 ep = (root.p - problem_.goal_root.p).cwiseAbs();
  const Vec3 er = rotationVector(problem_.goal_root.R.transpose() * root.R).cwiseAbs();
  // Eq. 6's goal barrier as the exact objective takes it (without the end-speed terms): quadratic
  // beyond the soft limit, so smooth, and what tells a world that misses the goal or falls from one
  // that reaches it by the size of its miss.
  r.P_r = barrierSum(ep, op.root_position) + barrierSum(er, op.root_rotation);
  r.objective = r.inv_score + op.W_f * r.P_f + op.W_r * r.P_r;
  const Vec3 dp = ep / op.root_position.soft;
  const Vec3 dr = er / op.root_rotation.soft;
  r.g[SmoothTerms::JointExcess] = ej / total - kExcessAllowance;
  r.g[SmoothTerms::FootExcess] = ef / total - kExcessAllowance;
  r.g[SmoothTerms::RootPosition] = smoothMax(dp, beta) - 1;
  r.g[SmoothTerms::RootRotation] = smoothMax(dr, beta) - 1;
  r.g[SmoothTerms::CollisionDepth] = depth - kDepthAllowance;
  if (!std::isfinite(r.inv_score) || !r.g.allFinite() || !d.q.allFinite()) {
    r.inv_score = r.objective = std::numeric_limits<double>::quiet_NaN();  // Ipopt backtracks from NaN
  }
  return r;
}

}  // namespace simplan

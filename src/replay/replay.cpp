#include "simplan/replay.hpp"

#include <mujoco/mujoco.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <numbers>

#include "simplan/error.hpp"
#include "simplan/mujoco_robot.hpp"
#include "simplan/recording.hpp"
#include "simplan/run_folder.hpp"
#include "simplan/trajectory.hpp"

namespace simplan {

namespace {

// What one engine shows at the start of one step.
struct Sample {
  Pose root;
  Vec3 rpy = Vec3::Zero();
  VecX q;                       // (nj)
  std::array<Vec3, 2> foot_force{Vec3::Zero(), Vec3::Zero()};  // foot frame
  double tracking_rms = 0, tracking_max = 0;
  int contacts = 0;             // simplan: touching vertices; MuJoCo: active contacts
};

// Running statistics of one difference.
struct Stat {
  double max = 0, sum2 = 0;
  long n = 0;
  void add(double x) {
    max = std::max(max, std::abs(x));
    sum2 += x * x;
    ++n;
  }
  Difference result() const { return {max, n > 0 ? std::sqrt(sum2 / n) : 0.0}; }
};

double wrapAngle(double a) { return std::remainder(a, 2 * std::numbers::pi); }

// The targets the servos actually track: a mimic joint follows its leader (model.hpp).
void servoTargets(const Model& m, const VecX& qd, VecX& out) {
  out = qd;
  for (int j = 0; j < m.nj(); ++j)
    if (m.joints[j].mimic_of >= 0) out[j] = m.joints[j].mimic_multiplier * qd[m.joints[j].mimic_of] + m.joints[j].mimic_offset;
}

void tracking(const VecX& target, const VecX& q, Sample& s) {
  const VecX e = target - q;
  s.tracking_rms = e.size() ? std::sqrt(e.squaredNorm() / e.size()) : 0.0;
  s.tracking_max = e.size() ? e.cwiseAbs().maxCoeff() : 0.0;
}

// Per engine: the fall check against the reference path and the running tracking statistics.
class Judge {
 public:
  Judge(const MotionObjective& obj, double t_m, const ReplayOptions& o)
      : obj_(obj), tm_(t_m), opt_(o), start_(rootPose(obj.startQ())) {}

  void observe(double t, const Sample& s, EngineReplay& e) {
    tracking_.add(s.tracking_rms);
    e.tracking_max = std::max(e.tracking_max, s.tracking_max);
    e.min_root_height = seen_ ? std::min(e.min_root_height, s.root.p.z()) : s.root.p.z();
    seen_ = true;
    if (e.fell) return;
    const ObjectiveParams& op = obj_.problem().objective;
    const Pose& goal = obj_.problem().goal_root;
    // The objective's own hard-limit path (objective.cpp), so that a replay fails where a rollout would.
    const double sw = timeWarp(t, tm_);
    const Vec3 p_ref = (1 - sw) * start_.p + sw * goal.p;
    const Mat3 R_ref = Eigen::Quaterniond(start_.R).slerp(sw, Eigen::Quaterniond(goal.R)).toRotationMatrix();
    std::string why;
    if (((s.root.p - p_ref).array().abs() > op.root_position.hard).any()) why = "root position beyond its hard limit";
    else if ((rotationVector(R_ref.transpose() * s.root.R).array().abs() > op.root_rotation.hard).any())
      why = "root rotation beyond its hard limit";
    else if (s.root.p.z() < opt_.fall_height_fraction * p_ref.z()) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "root height %.3f m below %g of the reference path's %.3f m", s.root.p.z(),
                    opt_.fall_height_fraction, p_ref.z());
      why = buf;
    }
    if (!why.empty()) fall(t, why, e);
  }

  void fall(double t, const std::string& why, EngineReplay& e) {
    if (e.fell) return;
    e.fell = true;
    e.fall_reason = why;
    e.fall_time = t;
  }

  void finish(const VecX& q, const VecX& v, EngineReplay& e) const {
    const ObjectiveParams& op = obj_.problem().objective;
    const Pose& goal = obj_.problem().goal_root;
    const Pose root = rootPose(q);
    e.root_position = root.p;
    e.root_rotation_vector = rotationVector(root.R);
    e.root_distance = (root.p - goal.p).cwiseAbs().maxCoeff();
    e.root_rotation = rotationVector(goal.R.transpose() * root.R).cwiseAbs().maxCoeff();
    e.root_speed = v.head<3>().norm();
    e.root_angular_speed = v.segment<3>(3).norm();
    e.tracking_rms = tracking_.result().rms;
    e.reached = !e.fell && !e.diverged && e.root_distance <= op.root_position.soft &&
                e.root_rotation <= op.root_rotation.soft;
  }

 private:
  const MotionObjective& obj_;
  double tm_;
  ReplayOptions opt_;
  Pose start_;
  Stat tracking_;
  bool seen_ = false;
};

void engineColumns(const Model& m, const std::string& e, std::vector<std::string>& c) {
  for (const char* k : {"root_x", "root_y", "root_z", "roll", "pitch", "yaw"}) c.push_back(e + k);
  for (const Joint& j : m.joints) c.push_back(e + "q_" + j.name);
  for (const char* side : {"lfoot_", "rfoot_"})
    for (const char* k : {"fx", "fy", "fz"}) c.push_back(e + side + k);
  c.push_back(e + "tracking_rms");
  c.push_back(e + "contacts");
}

void engineRow(const Sample* s, int nj, std::vector<double>& row) {
  if (!s) {
    row.insert(row.end(), 6 + nj + 6 + 2, std::numeric_limits<double>::quiet_NaN());
    return;
  }
  for (int i = 0; i < 3; ++i) row.push_back(s->root.p[i]);
  for (int i = 0; i < 3; ++i) row.push_back(s->rpy[i]);
  for (int j = 0; j < nj; ++j) row.push_back(s->q[j]);
  for (const Vec3& f : s->foot_force)
    for (int i = 0; i < 3; ++i) row.push_back(f[i]);
  row.push_back(s->tracking_rms);
  row.push_back(s->contacts);
}

}  // namespace

ReplayResult replayInMujoco(const MotionObjective& obj, const TargetFunction& targets, double t_m, long steps,
                            const ReplayOptions& options) {
  if (steps < 1) throw Error("", 0, "steps", "a replay needs at least one step");
  if (options.record_every < 1) throw Error("", 0, "--record-every", "must be positive");
  if (!(t_m > 0)) throw Error("", 0, "t_m", "the motion's duration must be positive");
  const Model& m = obj.model();
  const Simulator& sim = obj.simulator();
  const int nj = m.nj();
  const double dt = sim.options().dt;

  MujocoOptions mo;
  mo.dt = dt;
  mo.environment = sim.environment();
  MujocoRobot mj(m, mo);

  SimData d(sim);
  reset(sim, d, obj.startQ(), obj.startV());
  mj.setState(obj.startQ(), obj.startV());
  mj.forward();

  ReplayResult r;
  r.t_m = t_m;
  r.dt = dt;
  r.steps = steps;
  r.duration = steps * dt;
  r.columns.push_back("time");
  for (const Joint& j : m.joints) r.columns.push_back("qd_" + j.name);
  engineColumns(m, "simplan_", r.columns);
  engineColumns(m, "mujoco_", r.columns);

  Judge judge_s(obj, t_m, options), judge_m(obj, t_m, options);
  Stat root_p, root_att, roll, pitch, yaw, joint, track, lfoot, rfoot;
  std::vector<double> joint_max(nj, 0.0);
  const int feet[2] = {m.left_foot, m.right_foot};

  VecX qd(nj), servo(nj), target(nj), qm, vm;
  const VecX& offset = obj.conditions().joint_offset;
  Sample ss, sm;
  std::vector<double> row;
  for (long k = 0; k < steps; ++k) {
    const double t = k * dt;
    targets(k, t, qd);
    if (qd.size() != nj) throw Error("", 0, "targets", "expected " + std::to_string(nj) + " joint targets");
    servo = qd - offset;  // both servos close their loops on the encoders (RolloutConditions)
    servoTargets(m, servo, target);

    const bool s_ok = !r.simplan.diverged;
    if (s_ok) {
      ss.root = rootPose(d.q);
      ss.q = d.q.tail(nj);
      step(sim, d, servo);
      ss.rpy = rollPitchYaw(ss.root.R);
      for (int side = 0; side < 2; ++side) ss.foot_force[side] = d.sensors.foot_wrench[side].head<3>();
      ss.contacts = d.sensors.touching;
      tracking(target, ss.q, ss);
      judge_s.observe(t, ss, r.simplan);
      if (!d.q.allFinite() || !d.v.allFinite()) {
        r.simplan.diverged = true;
        judge_s.fall(t, "the simulation diverged", r.simplan);
      }
    }
    const bool m_ok = !r.mujoco.diverged;
    if (m_ok) {
      mj.getState(qm, vm);
      sm.root = rootPose(qm);
      sm.q = qm.tail(nj);
      try {
        mj.step(servo);
      } catch (const Error&) {
        r.mujoco.diverged = true;
        judge_m.fall(t, "MuJoCo diverged", r.mujoco);
      }
      sm.rpy = rollPitchYaw(sm.root.R);
      for (int side = 0; side < 2; ++side) {
        sm.foot_force[side].setZero();
        // MuJoCo reset its data when it diverged: nothing left to read.
        if (feet[side] < 0 || r.mujoco.diverged) continue;
        sm.foot_force[side] = mj.frameWrench(m.frames[feet[side]]).head<3>();
      }
      sm.contacts = mj.ncon();
      tracking(target, sm.q, sm);
      judge_m.observe(t, sm, r.mujoco);
    }

    if (s_ok && m_ok) {
      root_p.add((sm.root.p - ss.root.p).norm());
      root_att.add(rotationVector(ss.root.R.transpose() * sm.root.R).norm());
      roll.add(wrapAngle(sm.rpy[0] - ss.rpy[0]));
      pitch.add(wrapAngle(sm.rpy[1] - ss.rpy[1]));
      yaw.add(wrapAngle(sm.rpy[2] - ss.rpy[2]));
      for (int j = 0; j < nj; ++j) {
        const double e = sm.q[j] - ss.q[j];
        joint.add(e);
        joint_max[j] = std::max(joint_max[j], std::abs(e));
      }
      track.add(sm.tracking_rms - ss.tracking_rms);
      lfoot.add((sm.foot_force[0] - ss.foot_force[0]).norm());
      rfoot.add((sm.foot_force[1] - ss.foot_force[1]).norm());
    }

    if (k % options.record_every == 0 || k + 1 == steps) {
      row.clear();
      row.push_back(t);
      for (int j = 0; j < nj; ++j) row.push_back(qd[j]);
      engineRow(s_ok ? &ss : nullptr, nj, row);
      engineRow(m_ok ? &sm : nullptr, nj, row);
      r.rows.insert(r.rows.end(), row.begin(), row.end());
    }
  }

  // The end state: after the last step (or where the engine stopped).
  judge_s.finish(d.q, d.v, r.simplan);
  mj.getState(qm, vm);
  judge_m.finish(qm, vm, r.mujoco);
  r.root_position = root_p.result();
  r.root_attitude = root_att.result();
  r.roll = roll.result();
  r.pitch = pitch.result();
  r.yaw = yaw.result();
  r.joint_angle = joint.result();
  r.tracking_error = track.result();
  r.lfoot_force = lfoot.result();
  r.rfoot_force = rfoot.result();
  r.joint_max_difference = joint_max;
  return r;
}

EngineReplay judgeGene(const MotionObjective& obj, const VecX& gene, long steps, SimData& d, const ReplayOptions& options) {
  const PostureTrajectory traj = obj.trajectory(gene);
  const Simulator& sim = obj.simulator();
  const Model& m = obj.model();
  const double dt = sim.options().dt;
  Judge judge(obj, traj.duration(), options);
  EngineReplay e;
  obj.beginRollout(d);
  VecX qd(m.nj()), servo(m.nj()), target(m.nj());
  Sample s;
  for (long k = 0; k < steps; ++k) {
    obj.servoTarget(traj, k, dt, qd, servo);
    servoTargets(m, servo, target);
    s.root = rootPose(d.q);
    s.q = d.q.tail(m.nj());
    tracking(target, s.q, s);
    step(sim, d, servo);
    judge.observe(k * dt, s, e);
    if (!d.q.allFinite() || !d.v.allFinite()) {
      e.diverged = true;
      judge.fall(k * dt, "the simulation diverged", e);
      break;
    }
  }
  judge.finish(d.q, d.v, e);
  return e;
}

ReplayResult replayGeneInMujoco(const MotionObjective& obj, const VecX& gene, const ReplayOptions& options) {
  const PostureTrajectory traj = obj.trajectory(gene);
  auto d = obj.makeRolloutData();
  const RolloutTerms terms = obj.evaluate(traj, *d);
  const double dt = obj.simulator().options().dt;
  // A rollout stopped at a hard limit says nothing of how long the motion would have lasted; the
  // objective counts it as t_m + settle_time (RolloutTerms::total_time).
  const long steps = terms.completed ? terms.steps : std::lround(terms.total_time / dt);
  ReplayResult r = replayInMujoco(
      obj, [&](long, double t, VecX& qd) { traj.at(t, qd); }, traj.duration(), std::max(1L, steps), options);
  r.have_terms = true;
  r.terms = terms;
  return r;
}

namespace {

std::string number(double x) {
  if (std::isnan(x)) return "nan";
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, res.ptr);
}

nlohmann::ordered_json vec(const Vec3& v) { return {v[0], v[1], v[2]}; }

nlohmann::ordered_json engineJson(const EngineReplay& e) {
  nlohmann::ordered_json j;
  j["reached"] = e.reached;
  j["fell"] = e.fell;
  j["fall_reason"] = e.fall_reason;
  j["fall_time"] = e.fall_time;
  j["diverged"] = e.diverged;
  j["root_distance"] = e.root_distance;
  j["root_rotation"] = e.root_rotation;
  j["root_position"] = vec(e.root_position);
  j["root_rotation_vector"] = vec(e.root_rotation_vector);
  j["root_speed"] = e.root_speed;
  j["root_angular_speed"] = e.root_angular_speed;
  j["min_root_height"] = e.min_root_height;
  j["tracking_rms"] = e.tracking_rms;
  j["tracking_max"] = e.tracking_max;
  return j;
}

nlohmann::ordered_json diffJson(const Difference& d) { return {{"max", d.max}, {"rms", d.rms}}; }

}  // namespace

void writeReplay(const MotionObjective& obj, const ReplayResult& r, const std::string& dir, const std::string& info_json) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  const Model& m = obj.model();
  const ObjectiveParams& op = obj.problem().objective;

  std::string csv;
  for (size_t c = 0; c < r.columns.size(); ++c) csv += (c ? "," : "") + r.columns[c];
  csv += '\n';
  const size_t nc = r.columns.size();
  for (size_t i = 0; i < r.rows.size(); ++i) {
    csv += number(r.rows[i]);
    csv += (i + 1) % nc == 0 ? '\n' : ',';
  }
  writeFileAtomically((fs::path(dir) / "replay.csv").string(), csv);

  nlohmann::ordered_json j = nlohmann::ordered_json::parse(info_json);
  j["engine"] = "mujoco";
  j["mujoco_version"] = mj_version();
  j["reached"] = r.mujoco.reached;
  j["dt"] = r.dt;
  j["steps"] = r.steps;
  j["duration"] = r.duration;
  j["t_m"] = r.t_m;
  j["goal"] = {{"root_position", vec(obj.problem().goal_root.p)},
               {"root_rotation_vector", vec(rotationVector(obj.problem().goal_root.R))}};
  j["limits"] = {{"root_position_soft", op.root_position.soft}, {"root_position_hard", op.root_position.hard},
                 {"root_rotation_soft", op.root_rotation.soft}, {"root_rotation_hard", op.root_rotation.hard}};
  j["simplan"] = engineJson(r.simplan);
  if (r.have_terms) {
    j["simplan"]["objective"] = r.terms.objective;
    j["simplan"]["feasible"] = r.terms.feasible;
    j["simplan"]["stop_reason"] = r.terms.stop_reason;
  }
  j["mujoco"] = engineJson(r.mujoco);
  nlohmann::ordered_json diff;
  diff["root_position"] = diffJson(r.root_position);
  diff["root_attitude"] = diffJson(r.root_attitude);
  diff["roll"] = diffJson(r.roll);
  diff["pitch"] = diffJson(r.pitch);
  diff["yaw"] = diffJson(r.yaw);
  diff["joint_angle"] = diffJson(r.joint_angle);
  diff["tracking_error"] = diffJson(r.tracking_error);
  diff["lfoot_force"] = diffJson(r.lfoot_force);
  diff["rfoot_force"] = diffJson(r.rfoot_force);
  nlohmann::ordered_json per_joint;
  for (int k = 0; k < m.nj(); ++k) per_joint[m.joints[k].name] = r.joint_max_difference[k];
  diff["joint_max"] = per_joint;
  j["differences"] = diff;
  writeFileAtomically((fs::path(dir) / "replay.json").string(), j.dump(2) + "\n");
}

}  // namespace simplan

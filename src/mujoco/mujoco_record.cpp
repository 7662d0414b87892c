// An experiment log recorded in MuJoCo (mujoco_record.hpp).
#include "simplan/mujoco_record.hpp"

#include <cmath>

#include "simplan/error.hpp"
#include "simplan/mujoco_robot.hpp"

namespace simplan {

std::vector<std::string> parametersWithoutMujocoCounterpart(const ParameterSet& set) {
  std::vector<std::string> out;
  for (const ParameterDef& p : set.params)
    if (p.kind == ParamKind::ContactKp || p.kind == ParamKind::ContactKd || p.kind == ParamKind::ContactKpH ||
        p.kind == ParamKind::ContactKdH)
      out.push_back(p.name);
  return out;
}

namespace {

// What simplan's Sensors would hold for MuJoCo's last step: the feet's contact wrenches in the foot
// frames (moments about the frame origins), from the contacts and poses at the step's start.
void footWrenches(const Model& m, const MujocoRobot& mj, Sensors& s) {
  const int feet[2] = {m.left_foot, m.right_foot};
  for (int side = 0; side < 2; ++side) {
    s.foot_wrench[side].setZero();
    if (feet[side] < 0) continue;
    const Frame& fr = m.frames[feet[side]];
    Vec3 f, moment;
    mj.contactWrench(fr.body, f, moment);  // world axes, about the world origin
    const Pose foot = mj.bodyPose(fr.body) * fr.placement;
    s.foot_wrench[side].head<3>() = foot.R.transpose() * f;
    s.foot_wrench[side].tail<3>() = foot.R.transpose() * (moment - foot.p.cross(f));
  }
}

}  // namespace

ExperimentLog recordExperimentInMujoco(const Model& model, const ParameterSet& set, const VecX& x_true,
                                       const NoiseModel& noise, const RecordSpec& spec) {
  checkRecordInputs(model, set, x_true, spec);
  const Model truth = applyParameters(model, set, x_true.data());
  const Calibration cal = calibrationOf(model, set, x_true.data());
  const double dt = spec.sim.dt;
  const long sub = std::lround(spec.sample_period / dt);
  if (sub < 1 || std::abs(sub * dt - spec.sample_period) > 1e-9 * spec.sample_period)
    throw Error("", 0, "sample_period", "must be a whole number of simulation steps (dt " + std::to_string(dt) + " s)");
  MujocoOptions opt;
  opt.dt = dt;
  opt.environment = spec.environment;
  MujocoRobot mj(truth, opt);

  // Settle the start posture on the real robot, whose servos hold the commanded posture less the
  // encoder offsets (as recordExperiment does).
  const VecX hold = spec.start_joints - cal.joint_offset;
  mj.setState(configurationOnGround(truth, hold, spec.start_pitch, 0), VecX::Zero(truth.nv));
  mj.forward();
  const long n_settle = std::lround(spec.settle_time / dt);
  for (long k = 0; k < n_settle; ++k) mj.step(hold);
  VecX q, v;
  mj.getState(q, v);
  LogInitialState init{q, v};
  for (int j = 0; j < model.nj(); ++j) init.q[model.joints[j].q_index] += cal.joint_offset[j];

  ExperimentLog log = unmeasuredLog(model, spec, init);
  const int imu = model.frameIndex(log.imu_frame.empty() ? model.bodies[0].name : log.imu_frame);
  if (imu < 0) throw Error("", 0, "imu_frame", "no link named '" + log.imu_frame + "'");
  const int nc = Channels::count(model);
  MatX clean(log.rows(), nc);
  Sensors s;
  VecX target(model.nj()), row(nc);
  for (int r = 0; r < log.rows(); ++r) {
    target = log.qd.row(r).transpose() - cal.joint_offset;
    for (long k = 0; k < sub; ++k) {
      if (k == 0) mj.getState(q, v);
      mj.step(target);
      if (k == 0) {
        footWrenches(model, mj, s);
        predictChannels(model, imu, cal, q, v, s, row.data());
        clean.row(r) = row.transpose();
      }
    }
  }
  mj.getState(q, v);
  if (!q.allFinite() || !v.allFinite() || v.cwiseAbs().maxCoeff() > 1e4)
    throw Error("", 0, "record", "the experiment diverged in MuJoCo");
  addReadings(model, clean, noise, log);
  return log;
}

}  // namespace simplan

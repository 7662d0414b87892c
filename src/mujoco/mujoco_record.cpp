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

ExperimentLog recordExperimentInMujoco(const Model& model, const ParameterSet& set, const VecX& x_true,
                                       const NoiseModel& noise, const RecordSpec& spec) {
  checkRecordInputs(model, set, x_true, spec);
  const Model truth = applyParameters(model, set, x_true.data());
  const Calibration cal = calibrationOf(model, set, x_true.data());
  const double dt = spec.sim.dt;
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

  ExperimentLog log = unmeasuredLog(model, spec, cal, q, v);
  const long sub = stepsPerSample(log, dt);
  const int imu = imuFrameOf(model, log);
  const int feet[2] = {model.left_foot, model.right_foot};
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
        for (int side = 0; side < 2; ++side)
          s.foot_wrench[side] = feet[side] < 0 ? Vec6::Zero() : mj.frameWrench(model.frames[feet[side]]);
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

// Rollouts of a log (what the sensors would read under given parameters) and synthetic experiments.
// The recorder and the fit share predictLog(), so that a noise-free log recorded with the hidden
// values is reproduced exactly by the fit at those values.
#include <cmath>
#include <filesystem>
#include <limits>
#include <random>

#include "simplan/error.hpp"
#include "simplan/identify.hpp"

namespace simplan {

int imuFrameOf(const Model& m, const ExperimentLog& log) {
  const int f = m.frameIndex(log.imu_frame.empty() ? m.bodies[0].name : log.imu_frame);
  if (f < 0) throw Error(log.sidecar_path, 0, "sensors.imu", "no link named '" + log.imu_frame + "'");
  return f;
}

long stepsPerSample(const ExperimentLog& log, double dt) {
  const long sub = std::lround(log.sample_period / dt);
  if (sub < 1 || std::abs(sub * dt - log.sample_period) > 1e-9 * log.sample_period)
    throw Error(log.sidecar_path, 0, "sample_period",
                "must be a whole number of simulation steps (dt " + std::to_string(dt) + " s)");
  return sub;
}

void predictChannels(const Model& m, int imu_frame, const Calibration& c, const VecX& q, const VecX& v,
                     const Sensors& s, double* out) {
  for (int j = 0; j < m.nj(); ++j) out[j] = q[m.joints[j].q_index] + c.joint_offset[j];
  const int a = Channels::attitude(m), g = Channels::gyro(m);
  if (m.floating_base) {
    const Eigen::Quaterniond quat(q[6], q[3], q[4], q[5]);
    const Mat3& P = m.frames[imu_frame].placement.R;  // the root body's frame is the root frame
    const Vec3 r = rotationVector(quat.normalized().toRotationMatrix() * P * rotationFromVector(c.bias.segment<3>(a)));
    const Vec3 w = P.transpose() * v.segment<3>(3);
    for (int k = 0; k < 3; ++k) out[a + k] = r[k], out[g + k] = w[k] + c.bias[g + k];
  } else {
    for (int k = 0; k < 3; ++k) out[a + k] = c.bias[a + k], out[g + k] = c.bias[g + k];
  }
  for (int side = 0; side < 2; ++side) {
    const int f = Channels::foot(m, side);
    for (int k = 0; k < 6; ++k) out[f + k] = s.foot_wrench[side][k] + c.bias[f + k];
  }
}

bool predictLog(const Simulator& sim, const ExperimentLog& log, const Calibration& c, MatX& out) {
  const Model& m = sim.model();
  const long sub = stepsPerSample(log, sim.options().dt);
  const int imu = imuFrameOf(m, log);
  VecX q0, v0;
  if (log.initial) {
    q0 = log.initial->q;
    v0 = log.initial->v;
    for (int j = 0; j < m.nj(); ++j) q0[m.joints[j].q_index] -= c.joint_offset[j];
  } else {
    // Encoders and IMU of the first row, the root on the ground, at rest.
    q0 = m.neutral();
    v0 = VecX::Zero(m.nv);
    for (int j = 0; j < m.nj(); ++j) q0[m.joints[j].q_index] = log.measured(0, j) - c.joint_offset[j];
    if (m.floating_base) {
      const int a = Channels::attitude(m);
      const Mat3 R_imu = rotationFromVector(log.measured.row(0).segment<3>(a).transpose());
      const Mat3 R_root = R_imu * rotationFromVector(c.bias.segment<3>(a)).transpose() * m.frames[imu].placement.R.transpose();
      q0.segment<4>(3) = Eigen::Quaterniond(R_root).coeffs();
      q0[2] = groundedRootHeight(m, q0);
    }
  }
  const int nc = Channels::count(m);
  MatX pred(log.rows(), nc);
  SimData d(sim);
  reset(sim, d, q0, v0);
  VecX target(m.nj()), q_before, v_before, row(nc);
  for (int r = 0; r < log.rows(); ++r) {
    target = log.qd.row(r).transpose() - c.joint_offset;
    for (long k = 0; k < sub; ++k) {
      if (k == 0) q_before = d.q, v_before = d.v;
      step(sim, d, target);
      if (k == 0) {
        predictChannels(m, imu, c, q_before, v_before, d.sensors, row.data());
        pred.row(r) = row.transpose();
      }
    }
    // A diverged rollout (parameters far from physical) is a failed evaluation, not a residual.
    if (!d.q.allFinite() || !d.v.allFinite() || d.v.cwiseAbs().maxCoeff() > 1e4) return false;
  }
  out = std::move(pred);
  return true;
}

void channelResiduals(const Model& m, const MatX& pred, const MatX& meas, int row, double* out) {
  const int nc = Channels::count(m), a = Channels::attitude(m);
  for (int c = 0; c < nc; ++c) out[c] = pred(row, c) - meas(row, c);
  // Attitude: the rotation from measured to predicted, which stays right across the rotation
  // vector's wrap at pi.
  const Vec3 rp = pred.row(row).segment<3>(a).transpose(), rm = meas.row(row).segment<3>(a).transpose();
  if (rp.allFinite() && rm.allFinite()) {
    const Vec3 d = rotationVector(rotationFromVector(rm).transpose() * rotationFromVector(rp));
    for (int k = 0; k < 3; ++k) out[a + k] = d[k];
  }
}

double attitudeChange(const Model& m, const MatX& readings, int row) {
  const int a = Channels::attitude(m);
  const Vec3 r0 = readings.row(0).segment<3>(a).transpose(), r = readings.row(row).segment<3>(a).transpose();
  if (!r0.allFinite() || !r.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  return rotationVector(rotationFromVector(r0).transpose() * rotationFromVector(r)).norm();
}

ExperimentLog unmeasuredLog(const Model& model, const RecordSpec& spec, const Calibration& cal, const VecX& q,
                            const VecX& v) {
  ExperimentLog log;
  // Absolute, since a sidecar's relative paths are read relative to the sidecar.
  log.robot = model.overlay_path.empty() ? model.urdf_path : model.overlay_path;
  if (!log.robot.empty()) log.robot = std::filesystem::absolute(log.robot).lexically_normal().string();
  log.sample_period = spec.sample_period;
  log.environment = spec.environment;
  log.imu_frame = spec.imu_frame.empty() ? model.bodies[0].name : spec.imu_frame;
  const int nc = Channels::count(model);
  log.present.assign(nc, 0);
  for (int j = 0; j < model.nj(); ++j) log.present[j] = 1;
  if (model.floating_base)
    for (int k = 0; k < 6; ++k) log.present[Channels::attitude(model) + k] = 1;
  if (model.left_foot >= 0 && model.right_foot >= 0)
    for (int k = 0; k < 12; ++k) log.present[Channels::foot(model, 0) + k] = 1;
  if (!model.floating_base) log.imu_frame.clear();
  LogInitialState init{q, v};
  for (int j = 0; j < model.nj(); ++j) init.q[model.joints[j].q_index] += cal.joint_offset[j];
  log.initial = init;
  log.qd = spec.targets;
  log.time.resize(spec.targets.rows());
  for (int r = 0; r < log.rows(); ++r) log.time[r] = r * spec.sample_period;
  log.measured = MatX::Constant(log.rows(), nc, std::numeric_limits<double>::quiet_NaN());
  return log;
}

void addReadings(const Model& model, const MatX& clean, const NoiseModel& noise, ExperimentLog& log) {
  const int nc = Channels::count(model);
  if (clean.rows() != log.rows() || clean.cols() != nc) throw Error("", 0, "record", "readings of the wrong size");
  std::mt19937_64 rng(noise.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int a = Channels::attitude(model);
  for (int r = 0; r < log.rows(); ++r) {
    for (int c = 0; c < nc; ++c) {
      if (!log.present[c]) continue;
      double v = clean(r, c);
      const Signal s = Channels::signalOf(model, c);
      if (s == Signal::JointAngle) v += noise.q * normal(rng);
      else if (s == Signal::ImuGyro) v += noise.imu_gyro * normal(rng);
      else if (s == Signal::FootForce) v += (noise.force_absolute + noise.force_relative * std::abs(v)) * normal(rng);
      else if (s == Signal::FootMoment) v += (noise.moment_absolute + noise.moment_relative * std::abs(v)) * normal(rng);
      log.measured(r, c) = v;
    }
    if (log.present[a]) {
      Vec3 n;
      for (int k = 0; k < 3; ++k) n[k] = noise.imu_attitude * normal(rng);
      const Vec3 rv = rotationVector(rotationFromVector(clean.row(r).segment<3>(a).transpose()) * rotationFromVector(n));
      for (int k = 0; k < 3; ++k) log.measured(r, a + k) = rv[k];
    }
  }
}

void checkRecordInputs(const Model& model, const ParameterSet& set, const VecX& x_true, const RecordSpec& spec) {
  if (x_true.size() != set.size()) throw Error("", 0, "true parameters", "wrong number of values");
  if (spec.targets.cols() != model.nj() || spec.targets.rows() < 1)
    throw Error("", 0, "targets", "need at least one row of one value per moving joint");
}

ExperimentLog recordExperiment(const Model& model, const ParameterSet& set, const VecX& x_true,
                               const NoiseModel& noise, const RecordSpec& spec) {
  checkRecordInputs(model, set, x_true, spec);
  const Model truth = applyParameters(model, set, x_true.data());
  const Calibration cal = calibrationOf(model, set, x_true.data());
  const Simulator sim(truth, spec.environment, spec.sim);

  // Settle the start posture on the real robot, whose servos hold the commanded posture less the
  // encoder offsets.
  const VecX hold = spec.start_joints - cal.joint_offset;
  SimData d(sim);
  reset(sim, d, configurationOnGround(truth, hold, spec.start_pitch, 0), VecX::Zero(truth.nv));
  const long n_settle = std::lround(spec.settle_time / spec.sim.dt);
  for (long k = 0; k < n_settle; ++k) step(sim, d, hold);

  // The clean readings are the fit's own prediction at the hidden values, so that a noise-free log
  // is reproduced exactly.
  ExperimentLog log = unmeasuredLog(model, spec, cal, d.q, d.v);
  MatX clean;
  if (!predictLog(sim, log, cal, clean)) throw Error("", 0, "record", "the simulated experiment diverged");
  addReadings(model, clean, noise, log);
  return log;
}

}  // namespace simplan

#include "simplan/experiment.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

#include "simplan/dynamics.hpp"
#include "simplan/error.hpp"
#include "simplan/thread_pool.hpp"

namespace simplan {

int ExperimentDesign::safe() const {
  return static_cast<int>(std::count_if(candidates.begin(), candidates.end(), [](const auto& c) { return c.safe; }));
}

namespace {

// The legs' joints that shape a squat, a weight shift and a lean, found from the joint axes at the
// start posture: on each chain root -> foot, the pitch joint with the widest range is the knee, the
// pitch joints before and after it hip and ankle; the first and last roll joints hip and ankle roll.
// `sign` turns a world rotation about the axis (x for roll, y for pitch) into the joint's own.
struct LegJoints {
  int hip_p = -1, knee = -1, ankle_p = -1, hip_r = -1, ankle_r = -1;
  double hip_p_sign = 1, knee_sign = 1, ankle_p_sign = 1, hip_r_sign = 1, ankle_r_sign = 1;
  double knee_bend = 1;  // the knee's direction with the more room from the start
};

LegJoints legJoints(const Model& model, const VecX& q_start, int foot_frame) {
  LegJoints leg;
  if (foot_frame < 0) return leg;
  Data data(model);
  forwardKinematics(model, data, q_start);
  std::vector<int> chain;  // joints root -> foot
  for (int b = model.frames[foot_frame].body; b > 0; b = model.bodies[b].parent) chain.push_back(model.bodies[b].joint);
  std::reverse(chain.begin(), chain.end());
  std::vector<int> pitch, roll;
  std::vector<double> pitch_sign, roll_sign;
  for (int j : chain) {
    const Joint& jt = model.joints[j];
    if (jt.type == JointType::Prismatic || jt.mimic_of >= 0) continue;
    const Vec3 a = data.S[jt.body].head<3>();
    int axis;
    a.cwiseAbs().maxCoeff(&axis);
    if (axis == 1) pitch.push_back(j), pitch_sign.push_back(a.y() > 0 ? 1.0 : -1.0);
    if (axis == 0) roll.push_back(j), roll_sign.push_back(a.x() > 0 ? 1.0 : -1.0);
  }
  if (pitch.size() >= 3) {
    size_t k = 1;
    for (size_t i = 1; i + 1 < pitch.size(); ++i) {
      const Joint& a = model.joints[pitch[i]];
      const Joint& b = model.joints[pitch[k]];
      if (a.upper - a.lower > b.upper - b.lower) k = i;
    }
    leg.hip_p = pitch[k - 1], leg.knee = pitch[k], leg.ankle_p = pitch[k + 1];
    leg.hip_p_sign = pitch_sign[k - 1], leg.knee_sign = pitch_sign[k], leg.ankle_p_sign = pitch_sign[k + 1];
    const Joint& kj = model.joints[leg.knee];
    const double qk = q_start[kj.q_index];
    leg.knee_bend = (kj.upper - qk) >= (qk - kj.lower) ? 1.0 : -1.0;
  }
  if (roll.size() >= 2) {
    leg.hip_r = roll.front(), leg.ankle_r = roll.back();
    leg.hip_r_sign = roll_sign.front(), leg.ankle_r_sign = roll_sign.back();
  }
  return leg;
}

// One keyframe: the start posture with a squat d (knee bend, >= 0), a weight shift r and a lean f
// (world rotations), kept 0.05 rad inside the joints' limits.
VecX keyframe(const Model& model, const VecX& start, const LegJoints* legs, double d, double r, double f) {
  VecX q = start;
  for (int side = 0; side < 2; ++side) {
    const LegJoints& L = legs[side];
    if (L.knee >= 0) {
      const double knee_world = d * L.knee_bend * L.knee_sign;  // the knee's rotation about world y
      q[L.knee] += d * L.knee_bend;
      q[L.hip_p] += (-0.5 * knee_world - f) * L.hip_p_sign;
      q[L.ankle_p] += (-0.5 * knee_world + f) * L.ankle_p_sign;
    }
    if (L.hip_r >= 0) {
      q[L.hip_r] += r * L.hip_r_sign;
      q[L.ankle_r] -= r * L.ankle_r_sign;
    }
  }
  for (int j = 0; j < model.nj(); ++j) {
    const Joint& jt = model.joints[j];
    if (!std::isfinite(jt.lower) || !std::isfinite(jt.upper)) continue;
    const double margin = std::min(0.05, 0.25 * (jt.upper - jt.lower));
    q[j] = std::clamp(q[j], jt.lower + margin, jt.upper - margin);
  }
  return q;
}

MatX candidateTargets(const Model& model, const VecX& start, const LegJoints* legs, const ExperimentOptions& o,
                      unsigned long long seed, int index) {
  std::mt19937_64 rng(seed * 1000003ULL + static_cast<unsigned long long>(index));
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<VecX> keys{start};
  for (int k = 0; k < o.keyframes; ++k) {
    const double d = o.squat * 0.5 * (1 + u(rng)), r = o.shift * u(rng), f = o.lean * u(rng);
    keys.push_back(keyframe(model, start, legs, d, r, f));
  }
  keys.push_back(start);
  // Start held, then per keyframe a blend and a dwell, the last blend back to the start, held.
  std::vector<double> t_key{o.hold};
  for (size_t k = 1; k < keys.size(); ++k) t_key.push_back(t_key.back() + o.segment + (k + 1 < keys.size() ? o.dwell : 0.0));
  const double duration = t_key.back() + o.hold;
  const long rows = std::lround(duration / o.sample_period) + 1;
  MatX targets(rows, model.nj());
  for (long i = 0; i < rows; ++i) {
    const double t = i * o.sample_period;
    VecX q = keys.front();
    for (size_t k = 1; k < keys.size(); ++k) {
      const double t1 = t_key[k], t0 = t1 - o.segment - (k + 1 < keys.size() ? o.dwell : 0.0);
      if (t < t0) break;
      // Blend over the segment, then dwell at the new keyframe.
      const double a = std::clamp((t - t0) / o.segment, 0.0, 1.0);
      q = keys[k - 1] + (keys[k] - keys[k - 1]) * (0.5 - 0.5 * std::cos(M_PI * a));
    }
    targets.row(i) = q.transpose();
  }
  return targets;
}

// Whether a noise-free log stays standing: both feet loaded, the root near its start attitude.
bool standing(const Model& model, const MatX& clean, const ExperimentOptions& o, double& min_load, double& max_tilt,
              std::string& why) {
  const double weight = model.totalMass() * 9.81;
  min_load = 1e300, max_tilt = 0;
  for (int r = 0; r < clean.rows(); ++r) {
    if (!clean.row(r).allFinite()) {
      why = "the rollout diverged";
      return false;
    }
    if (model.left_foot >= 0 && model.right_foot >= 0)
      for (int side = 0; side < 2; ++side)
        min_load = std::min(min_load, clean(r, Channels::foot(model, side) + 2) / weight);
    max_tilt = std::max(max_tilt, attitudeChange(model, clean, r));
  }
  char buf[160];
  if (min_load < o.min_foot_load) {
    std::snprintf(buf, sizeof buf, "a foot carried only %.0f%% of the weight", 100 * std::max(0.0, min_load));
    why = buf;
    return false;
  }
  if (max_tilt > o.max_tilt) {
    std::snprintf(buf, sizeof buf, "the root tilted by %.3f rad", max_tilt);
    why = buf;
    return false;
  }
  return true;
}

// The fit's rollout of `log` with x applied, as predicted readings.
bool predictAt(const Model& model, const ParameterSet& set, const VecX& x, const ExperimentLog& log, const SimOptions& sim,
               MatX& out) {
  const Model m = applyParameters(model, set, x.data());
  const Simulator s(m, log.environment, sim);
  return predictLog(s, log, calibrationOf(model, set, x.data()), out);
}

}  // namespace

ExperimentDesign designExperiment(const Model& model, const RecordSpec& start, const ParameterSet& set,
                                  const IdentifyOptions& fit, const RobustnessSettings& robustness,
                                  const ExperimentOptions& o) {
  if (o.candidates < 1) throw Error("", 0, "candidates", "must be at least 1");
  if (!(o.sample_period > 0) || !(o.segment > 0) || o.keyframes < 1)
    throw Error("", 0, "experiment", "sample period and segment must be positive, keyframes at least 1");
  if (set.size() < 1) throw Error(set.path, 0, "parameters", "nothing to identify");
  if (!model.floating_base) throw Error("", 0, "robot", "an identification experiment needs a floating-base robot");
  const auto t0 = std::chrono::steady_clock::now();
  const int P = set.size();
  const VecX x0 = set.initial();

  // Commanded start posture, as the robot's encoders see it.
  const VecX start_q = configurationOnGround(model, start.start_joints, start.start_pitch, 0);
  const LegJoints legs[2] = {legJoints(model, start_q, model.left_foot), legJoints(model, start_q, model.right_foot)};
  if (legs[0].knee < 0 || legs[1].knee < 0)
    throw Error("", 0, "robot", "no leg with hip, knee and ankle pitch joints found on the chains to the feet");

  SimOptions fit_sim = fit.sim;
  if (!fit.smoothing_schedule.empty()) fit_sim.contact_smoothing = fit.smoothing_schedule.back();
  std::vector<Scenario> worlds;
  if (robustness.perturbsAnything() && o.safety_worlds > 0) {
    worlds = drawScenarios(robustness, start.sim.anchor, o.safety_worlds + 1, o.seed + 7919);
    for (Scenario& s : worlds) s = scaleScenario(robustness, s, o.safety_scale);
  }

  ExperimentDesign design;
  design.candidates.resize(o.candidates);
  std::vector<long> rollouts(o.candidates, 0);
  ThreadPool pool(o.threads);
  pool.parallelFor(o.candidates, [&](int i, int) {
    ExperimentCandidate& c = design.candidates[i];
    c.targets = candidateTargets(model, start.start_joints, legs, o, o.seed, i);
    RecordSpec spec = start;
    spec.targets = c.targets;
    spec.sample_period = o.sample_period;
    const NoiseModel quiet;
    // Safety: the exact law the robot obeys, on the nominal robot and the perturbed ones.
    c.safe = true;
    c.min_foot_load = 1e300;
    for (size_t w = 0; w <= worlds.size() && c.safe; ++w) {
      if (w == 1) continue;  // worlds[0] is the nominal model again
      MatX clean;
      try {
        const ExperimentLog log = w == 0 ? recordExperiment(model, set, x0, quiet, spec)
                                         : recordExperiment(model, robustness.params, worlds[w - 1].params, quiet, spec);
        clean = log.measured;
      } catch (const Error&) {
        clean = MatX::Constant(1, Channels::count(model), NAN);
      }
      ++rollouts[i];
      double load, tilt;
      std::string why;
      if (!standing(model, clean, o, load, tilt, why)) {
        c.safe = false;
        c.unsafe_reason = (w == 0 ? std::string("nominal robot: ") : "perturbed world " + std::to_string(w - 1) + ": ") + why;
      }
      c.min_foot_load = std::min(c.min_foot_load, load);
      c.max_tilt = std::max(c.max_tilt, tilt);
    }
    if (!c.safe) return;

    // The information matrix at the fit's starting values, from the fit's own rollouts, from a start
    // settled under the fit's own law: from a state settled under the exact law, the smoothed
    // rollouts begin with a transient that makes their differences depend on the step.
    RecordSpec own = spec;
    own.sim = fit_sim;
    const ExperimentLog log = recordExperiment(model, set, x0, quiet, own);
    const int nc = Channels::count(model);
    std::vector<int> rows;
    for (int r = 0; r < log.rows(); r += std::max(1, fit.residual_every)) rows.push_back(r);
    MatX J = MatX::Zero(static_cast<long>(rows.size()) * nc, P);
    std::vector<double> res(nc);
    for (int p = 0; p < P; ++p) {
      const ParameterDef& def = set.params[p];
      const double range = def.upper - def.lower;
      const double h = fit.fd_step * range;
      VecX xp = x0, xm = x0;
      xp[p] += h, xm[p] -= h;
      MatX plus, minus;
      rollouts[i] += 2;
      if (!predictAt(model, set, xp, log, fit_sim, plus) || !predictAt(model, set, xm, log, fit_sim, minus)) continue;
      for (size_t k = 0; k < rows.size(); ++k) {
        channelResiduals(model, plus, minus, rows[k], res.data());
        for (int ch = 0; ch < nc; ++ch) {
          if (!log.present[ch] || !std::isfinite(res[ch])) continue;
          const double w = fit.weights[static_cast<int>(Channels::signalOf(model, ch))];
          // d(weighted residual) / d(parameter scaled to its bounds)
          J(static_cast<long>(k) * nc + ch, p) = w * res[ch] / (2 * h) * range;
        }
      }
    }
    const MatX F = J.transpose() * J;
    const Eigen::SelfAdjointEigenSolver<MatX> eig(F);
    c.min_eigenvalue = eig.eigenvalues()[0];
    c.cramer_rao_std = VecX::Constant(P, std::numeric_limits<double>::infinity());
    if (c.min_eigenvalue > 0) {
      const MatX Finv = eig.eigenvectors() * eig.eigenvalues().cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
      for (int p = 0; p < P; ++p)
        c.cramer_rao_std[p] = std::sqrt(Finv(p, p)) * (set.params[p].upper - set.params[p].lower);
    }
  });
  for (int i = 0; i < o.candidates; ++i) {
    design.rollouts += rollouts[i];
    const ExperimentCandidate& c = design.candidates[i];
    if (c.safe && (design.best < 0 || c.min_eigenvalue > design.candidates[design.best].min_eigenvalue)) design.best = i;
  }
  design.duration = (design.candidates[0].targets.rows() - 1) * o.sample_period;
  design.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return design;
}

}  // namespace simplan

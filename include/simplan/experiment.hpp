#pragma once
// Designing an identification experiment (docs/identification.md, "Designing the experiment"): a
// short motion a person would dare to run on the robot, chosen among random candidates for how well
// its log determines the parameters to fit.
//
//   ExperimentOptions   how many candidates, how long, how large their motions, the safety limits
//   designExperiment    draws candidates (squats, weight shifts from foot to foot, leans over the
//                       ankles, mixed in random keyframes), keeps those that stay standing with both
//                       feet loaded on the nominal robot and on perturbed copies of it, and ranks them
//                       by the smallest eigenvalue of the fit's information matrix J^T J (parameters
//                       scaled to their bounds, residuals weighted as the fit weighs them; J by central
//                       differences of the fit's own rollouts)
//
// The ranking is D-optimal design's cautious cousin (E-optimal): it maximizes what the worst
// determined direction of the parameters learns, so that no parameter of the fit is left to noise.
// What no safe candidate can determine (friction, when nothing slides) shows as a Cramer-Rao standard
// deviation as large as its bounds, and the report names it.
#include <string>
#include <vector>

#include "simplan/identify.hpp"
#include "simplan/robustness.hpp"

namespace simplan {

struct ExperimentOptions {
  int candidates = 24;
  unsigned long long seed = 1;
  int keyframes = 4;            // random postures between the start held before and after
  double segment = 1.0;         // [s] from one keyframe to the next (cosine blend)
  double dwell = 0.3;           // [s] held at each keyframe
  double hold = 0.5;            // [s] at the start posture before and after
  double sample_period = 0.01;  // [s] of the targets and of the information matrix's rows
  // Largest motions, as world rotations of the legs' joints: a squat bends each knee by up to
  // `squat` (hips and ankles taking half each way, so that trunk and feet keep their attitude); a
  // weight shift tilts both legs sideways by up to `shift` (hip and ankle roll); a lean tilts them
  // forward or back over the ankles by up to `lean`.
  double squat = 0.9, shift = 0.04, lean = 0.04;
  // Safety: a candidate must keep at least this fraction of the robot's weight on each foot, and its
  // root within this angle of its start attitude, on the nominal robot and on `safety_worlds`
  // perturbed copies: the problem's robustness worlds, each taken `safety_scale` times as far from
  // the nominal robot (0 worlds without a robustness section). The robot an experiment identifies
  // is the one whose model is wrong by more than everyday error: measured on the sim-to-real loop,
  // a motion safe on 8 copies at the problem's ranges threw its hidden robot over.
  double min_foot_load = 0.1;
  double max_tilt = 0.15;       // [rad]
  int safety_worlds = 12;
  double safety_scale = 2;
  int threads = 0;
};

struct ExperimentCandidate {
  MatX targets;                 // (rows x nj) commanded, every sample_period
  bool safe = false;
  std::string unsafe_reason;    // which world, and what it did
  double min_foot_load = 0;     // fraction of the weight, the least over worlds and rows
  double max_tilt = 0;          // [rad]
  double min_eigenvalue = 0;    // of J^T J, parameters scaled to their bounds (only when safe)
  VecX cramer_rao_std;          // (P) in the parameters' units, with white noise at the fit's sigmas
};

struct ExperimentDesign {
  std::vector<ExperimentCandidate> candidates;
  int best = -1;                // the safe candidate with the largest min_eigenvalue; -1: none is safe
  int safe() const;
  double duration = 0;          // [s] of every candidate
  long rollouts = 0;
  double wall_seconds = 0;
};

// `set` are the parameters to fit (ident.yaml), at `fit` (its weights, residual_every and the sharpest
// smoothing of its schedule); `robustness` (may perturb nothing) gives the safety worlds.
ExperimentDesign designExperiment(const Model& model, const RecordSpec& start, const ParameterSet& set,
                                  const IdentifyOptions& fit, const RobustnessSettings& robustness,
                                  const ExperimentOptions& options);

}  // namespace simplan

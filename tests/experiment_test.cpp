// Designing an identification experiment (simplan experiment): its candidates stay standing, its
// information matrix agrees with the cost of a changed parameter computed another way, a parameter no
// standing motion moves is reported as undetermined, and the design does not depend on the threads.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "simplan/experiment.hpp"
#include "simplan/robot_loader.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

namespace simplan {
namespace {

const Model& biped() {
  static const Model m = loadRobot("biped12");
  return m;
}

ParameterSet params(const std::string& body) {
  const fs::path dir = test::freshTempDir("experiment", "params");
  const std::string path = (dir / "ident.yaml").string();
  std::ofstream(path) << "link_groups: {trunk: [pelvis]}\njoint_groups: {legs: [\"*_hip_?\", \"*_knee_p\", \"*_ankle_?\"]}\n"
                      << "parameters:\n" << body;
  return readIdentifyConfig(path, biped()).params;
}

RecordSpec standing() {
  RecordSpec s;
  s.start_joints = biped().postures.at("stand");
  s.settle_time = 0.3;
  s.sim.self_collision_every = 0;
  return s;
}

IdentifyOptions fit() {
  IdentifyOptions o;
  o.sim.contact_smoothing = 0.002;
  o.sim.anchor = AnchorMode::Drag;
  o.sim.self_collision_every = 0;
  return o;
}

ExperimentOptions small(int threads = 2) {
  ExperimentOptions o;
  o.candidates = 4;
  o.keyframes = 2;
  o.seed = 5;
  o.threads = threads;
  return o;
}

const char* kTwo = "  mass_scale.trunk: {lower: 0.5, upper: 1.5}\n  kp_scale.legs: {lower: 0.5, upper: 1.5}\n";

TEST(ExperimentDesign, KeepsTheSafeCandidateWhoseLeastDeterminedDirectionIsBest) {
  const ExperimentDesign d = designExperiment(biped(), standing(), params(kTwo), fit(), RobustnessSettings{}, small());
  ASSERT_GE(d.best, 0);
  ASSERT_EQ(d.candidates.size(), 4u);
  for (const ExperimentCandidate& c : d.candidates) {
    if (!c.safe) continue;
    EXPECT_GE(c.min_foot_load, 0.1);
    EXPECT_LE(c.max_tilt, 0.15);
    EXPECT_LE(c.min_eigenvalue, d.candidates[d.best].min_eigenvalue);
    for (int p = 0; p < 2; ++p) EXPECT_TRUE(c.cramer_rao_std[p] > 0 && c.cramer_rao_std[p] < 0.1) << c.cramer_rao_std[p];
  }
  // The candidates differ: a design that ranks copies of one motion is no design.
  EXPECT_NE(d.candidates[0].targets, d.candidates[1].targets);
}

// With one parameter J^T J is the squared norm of the weighted residuals' derivative: compare it with
// the weighted differences between the fit's predictions of a noise-free log at two values of the
// parameter, at three times the design's step and summed here over every row and channel. The fit's law is smoothed over
// 2 mm, where the prediction is smooth in the parameter (at 0.5 mm the same quotient moves by a
// factor 2.5 between steps of 0.0005 and 0.004: the roughness docs/identification.md describes).
TEST(ExperimentDesign, ItsInformationIsTheCostOfAChangedParameter) {
  const ParameterSet set = params("  mass_scale.trunk: {lower: 0.5, upper: 1.5}\n");
  const IdentifyOptions o = fit();
  ExperimentOptions eo = small();
  eo.candidates = 1;
  const ExperimentDesign d = designExperiment(biped(), standing(), set, o, RobustnessSettings{}, eo);
  ASSERT_EQ(d.best, 0);
  RecordSpec spec = standing();
  spec.targets = d.candidates[0].targets;
  spec.sample_period = eo.sample_period;
  spec.sim = o.sim;
  const Model& m = biped();
  const ExperimentLog log = recordExperiment(m, set, VecX::Ones(1), NoiseModel{}, spec);
  const double delta = 0.003;  // the parameter scaled to its bounds (range 1) moves by +-delta
  const VecX x1 = VecX::Constant(1, 1 + delta);
  const Model changed = applyParameters(m, set, x1.data());
  MatX pred, pred0;
  ASSERT_TRUE(predictLog(Simulator(changed, log.environment, o.sim), log, calibrationOf(m, set, x1.data()), pred));
  const VecX x2 = VecX::Constant(1, 1 - delta);
  ASSERT_TRUE(predictLog(Simulator(applyParameters(m, set, x2.data()), log.environment, o.sim), log,
                         calibrationOf(m, set, x2.data()), pred0));
  std::vector<double> r(Channels::count(m));
  double sum = 0;
  for (int row = 0; row < log.rows(); ++row) {
    channelResiduals(m, pred, pred0, row, r.data());
    for (int c = 0; c < Channels::count(m); ++c)
      if (log.present[c] && std::isfinite(r[c])) {
        const double w = o.weights[static_cast<int>(Channels::signalOf(m, c))];
        sum += w * w * r[c] * r[c];
      }
  }
  const double F = sum / (4 * delta * delta);
  EXPECT_NEAR(d.candidates[0].min_eigenvalue / F, 1.0, 0.1) << d.candidates[0].min_eigenvalue << " against " << F;
  // The Cramer-Rao std of the one parameter is 1 / sqrt(F) in its own units (range 1).
  EXPECT_NEAR(d.candidates[0].cramer_rao_std[0] * std::sqrt(F), 1.0, 0.06);
}

TEST(ExperimentDesign, AParameterThatNoStandingMotionMovesIsUndetermined) {
  // The knee pads never touch a standing robot: their stiffness leaves no trace in any log.
  const ExperimentDesign with = designExperiment(
      biped(), standing(), params(std::string(kTwo) + "  contact.knees.kp: {lower: 5.0e3, upper: 8.0e4}\n"), fit(),
      RobustnessSettings{}, small());
  const ExperimentDesign without = designExperiment(biped(), standing(), params(kTwo), fit(), RobustnessSettings{}, small());
  ASSERT_GE(with.best, 0);
  for (size_t i = 0; i < with.candidates.size(); ++i) {
    if (!with.candidates[i].safe) continue;
    EXPECT_LE(std::abs(with.candidates[i].min_eigenvalue), 1e-9 * without.candidates[i].min_eigenvalue);
    EXPECT_FALSE(with.candidates[i].cramer_rao_std[2] < 0.1 * (8.0e4 - 5.0e3)) << with.candidates[i].cramer_rao_std[2];
  }
}

TEST(ExperimentDesign, LargeWeightShiftsAreRejectedWithTheReason) {
  ExperimentOptions o = small();
  o.shift = 0.4;
  o.squat = 0;
  const ExperimentDesign d = designExperiment(biped(), standing(), params(kTwo), fit(), RobustnessSettings{}, o);
  EXPECT_LT(d.safe(), 4);
  for (const ExperimentCandidate& c : d.candidates) {
    if (c.safe) continue;
    EXPECT_NE(c.unsafe_reason.find("nominal robot: "), std::string::npos) << c.unsafe_reason;
  }
}

TEST(ExperimentDesign, SameDesignWhateverTheThreadCount) {
  const ExperimentDesign one = designExperiment(biped(), standing(), params(kTwo), fit(), RobustnessSettings{}, small(1));
  const ExperimentDesign two = designExperiment(biped(), standing(), params(kTwo), fit(), RobustnessSettings{}, small(2));
  ASSERT_EQ(one.best, two.best);
  for (size_t i = 0; i < one.candidates.size(); ++i) {
    EXPECT_EQ(one.candidates[i].targets, two.candidates[i].targets);
    EXPECT_EQ(one.candidates[i].min_eigenvalue, two.candidates[i].min_eigenvalue);
  }
}

}  // namespace
}  // namespace simplan

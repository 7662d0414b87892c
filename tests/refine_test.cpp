// Stage 2 on a motion problem: finite-difference gradients of smoothed rollouts are consistent
// across step sizes (the rollout is smooth enough to differentiate), and a refinement reports what
// it did, exact and smoothed, before and after.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "simplan/objective.hpp"
#include "simplan/refine.hpp"
#include "simplan/robot_loader.hpp"

namespace fs = std::filesystem;

namespace simplan {
namespace {

const std::string kHumanoid = std::string(SIMPLAN_SOURCE_DIR) + "/problems/robots/humanoid32/humanoid32.yaml";

std::string problemFile(const std::string& name, const std::string& goal) {
  const fs::path dir = fs::temp_directory_path() / ("simplan_refine_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << "robot: " << kHumanoid << "\n" << goal << R"(
start: {posture: stand, settle_time: 0.2}
search_space: {symmetric: true, duration: [1.2, 1.6], settle_time: 0.3}
refine: {smoothing: 0.002, max_iterations: 3}
)";
  return path;
}

// A crouch and back: a motion that stays on its feet, as the near-feasible seeds of stage 2 do.
std::string crouchProblem() { return problemFile("crouch.yaml", "goal: {posture: stand, root: {position: [0, 0, 0.92]}}"); }
std::string smallProblem() { return problemFile("small.yaml", "goal: {posture: kneel, root: {position: [0.21, 0, 0.524]}}"); }

TEST(SmoothRollout, FiniteDifferencesAgreeAcrossStepSizes) {
  const Model m = loadRobot(kHumanoid, {});
  const Problem p = readProblem(crouchProblem(), m);
  const MotionObjective obj(m, p);
  auto d = obj.makeSmoothRolloutData();
  VecX g = obj.straightGene(1.4);
  // Bend the knees (gene 3: l_knee_p, mirrored) 0.3 rad at mid-motion, hips and ankles to keep the
  // feet flat.
  const GeneMap& gm = obj.genes();
  for (int k = 0; k < gm.perPosture(); ++k) {
    const std::string& name = m.joints[gm.joint[k]].name;
    const double dq = name == "l_knee_p" ? 0.3 : (name == "l_hip_p" || name == "l_ankle_p") ? -0.15 : 0;
    g[k] += dq / (gm.upper[k] - gm.lower[k]);
  }
  auto f = [&](const VecX& x) {
    const SmoothTerms t = obj.evaluateSmooth(x, *d);
    VecX r(1 + SmoothTerms::kCount);
    r << t.inv_score, t.g;
    return r;
  };
  // Same inputs, same numbers: a requirement of finite differences.
  EXPECT_EQ(f(g), f(g));
  // Derivative along the knee gene and along t_m: central differences with h and h / 4.
  int knee = -1;
  for (int k = 0; k < gm.perPosture(); ++k)
    if (m.joints[gm.joint[k]].name == "l_knee_p") knee = k;
  ASSERT_GE(knee, 0);
  for (int k : {knee, obj.dim() - 1}) {
    VecX e = VecX::Zero(obj.dim());
    e[k] = 1;
    const double h = 4e-3;
    const VecX d1 = (f(g + h * e) - f(g - h * e)) / (2 * h);
    const VecX d2 = (f(g + h / 4 * e) - f(g - h / 4 * e)) / (h / 2);
    // The score's derivative is stable across step sizes; the constraints' end-of-motion terms are
    // noisier (the robot still rocks a little when the rollout ends), so only their finiteness is
    // required here.
    EXPECT_GT(std::abs(d1[0]), 1e-3) << "gene " << k << ": the score must depend on it";
    EXPECT_NEAR(d1[0], d2[0], 0.2 * std::abs(d2[0])) << "gene " << k;
    EXPECT_TRUE(d1.allFinite() && d2.allFinite());
  }
}

TEST(Refine, ReportsIpoptStatusAndBothSimulatorsBeforeAndAfter) {
  const Model m = loadRobot(kHumanoid, {});
  const Problem p = readProblem(smallProblem(), m);
  const MotionObjective obj(m, p);
  RefineOptions o = refineOptionsOf(p);
  o.progress = false;
  o.threads = 2;
  const RefineResult r = refine(obj, {obj.straightGene(1.4)}, o);
  ASSERT_EQ(r.seeds.size(), 1u);
  const SeedRefinement& s = r.seeds[0];
  EXPECT_FALSE(s.nlp.status.empty());
  EXPECT_LE(s.nlp.iterations, 3);
  EXPECT_GT(s.nlp.evaluations, 2 * obj.dim());
  EXPECT_GT(r.rollouts, s.nlp.evaluations);
  EXPECT_EQ(s.accepted, s.exact_after.objective < s.exact_before.objective);
  // The final answer is never worse than the seed in the exact simulator.
  EXPECT_LE(r.best_terms.objective, s.exact_before.objective);
  EXPECT_EQ(s.smooth_before.g.size(), SmoothTerms::kCount);
  EXPECT_NE(s.gene_after, s.gene_before);
}

}  // namespace
}  // namespace simplan

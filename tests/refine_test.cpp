// Stage 2 on a motion problem: finite-difference gradients of smoothed rollouts are consistent
// across step sizes (the rollout is smooth enough to differentiate), and a refinement reports what
// it did, exact and smoothed, before and after.
#include <gtest/gtest.h>

#include <filesystem>
#include <cstdio>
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
    // t_m moves the rollout's end by whole 1 ms steps, and one step more or less changes the score by
    // about 1e-2: its differences must span many steps. With h = 0.1 of t_m's 0.4 s range, h / 4 is
    // 10 ms, where that costs 4% of the derivative; the knee's steps can be small.
    const double h = k == obj.dim() - 1 ? 0.1 : 4e-3;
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

// Falling onto the knees, with impacts, sticking and sliding: as the smoothing goes to zero the
// smoothed rollout tends to the exact one with dragged anchors (the law it smooths), in the score,
// the foot-wrench penalty and where the root ends.
TEST(SmoothRollout, ApproachesTheExactRolloutAsTheSmoothingVanishes) {
  const Model m = loadRobot(kHumanoid, {});
  // Hard limits out of reach: the exact rollout must run to its end as the smoothed one does.
  Problem p = readProblem(problemFile("fall.yaml", R"(goal: {posture: kneel, root: {position: [0.21, 0, 0.524]}}
objective:
  root_position: {soft: 0.1, hard: 100}
  root_rotation: {soft: 0.2, hard: 100}
  foot_force: {soft: 300, hard: 1e4}
  foot_moment: {soft: 5, hard: 500}
  joint_torque: {soft: 300, hard: 1e12}
  joint_velocity: {soft: 3.14, hard: 1e12}
  collision_hard: 1e12)"), m);
  p.sim.anchor = AnchorMode::Drag;
  p.space.settle_max_time = p.space.settle_time;  // the smoothed rollout has a fixed length
  const MotionObjective exact_obj(m, p);
  auto de = exact_obj.makeRolloutData();
  const VecX gene = exact_obj.straightGene(1.4);
  const RolloutTerms exact = exact_obj.evaluate(gene, *de);
  ASSERT_GT(exact.P_f, 0);
  const Vec3 exact_root = rootPose(de->q).p;
  std::vector<double> err;
  for (double eps : {1e-3, 1e-4, 1e-6}) {
    p.refine.smoothing = eps;
    const MotionObjective obj(m, p);
    auto d = obj.makeSmoothRolloutData();
    const SmoothTerms t = obj.evaluateSmooth(gene, *d);
    const double e_root = (rootPose(d->q).p - exact_root).norm();
    const double e_score = std::abs(t.inv_score - exact.inv_score) / exact.inv_score;
    const double e_pf = std::abs(t.P_f - exact.P_f) / exact.P_f;
    err.push_back(e_root);
    std::printf("smoothing %g: root %.3g m, score %.3g, P_f %.3g (relative errors; P_f %.4g, exact %.4g)\n", eps, e_root, e_score, e_pf, t.P_f, exact.P_f);
    if (eps == 1e-6) {
      EXPECT_LT(e_root, 6e-4);  // 1.5 mm when the damper walked sticking anchors (fixed)
      EXPECT_LT(e_score, 0.01);
      // The worst instant of the foot wrench is an impact peak, decided within a step or two of each
      // touchdown, where the two laws differ most (the exact one has no friction on a vertex's first
      // step down): it agrees to about 25% here.
      EXPECT_LT(e_pf, 0.3);
    }
  }
  EXPECT_LT(err[2], err[0]);
}

// The small kneeling problem, refined quietly on 2 threads.
class RefineSmall : public ::testing::Test {
 protected:
  RefineSmall() {
    o.progress = false;
    o.threads = 2;
  }
  const Model m = loadRobot(kHumanoid, {});
  const Problem p = readProblem(smallProblem(), m);
  const MotionObjective obj{m, p};
  RefineOptions o = refineOptionsOf(p);
};

TEST_F(RefineSmall, ReportsIpoptStatusAndBothSimulatorsBeforeAndAfter) {
  o.rounds = 2;
  o.trust_region_max = 3 * o.trust_region;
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
  // Trust regions: a rejected step halves the radius, an accepted one doubles it up to its maximum,
  // and the gene moves at most the radii of the accepted rounds away from its seed.
  ASSERT_EQ(static_cast<int>(s.rounds.size()), o.rounds);
  double reach = 0;
  for (size_t i = 0; i < s.rounds.size(); ++i) {
    const RefineRound& rr = s.rounds[i];
    if (i == 0) {
      EXPECT_EQ(rr.radius, o.trust_region);
    } else {
      const double before = s.rounds[i - 1].radius;
      EXPECT_NEAR(rr.radius, s.rounds[i - 1].accepted ? std::min(2 * before, o.trust_region_max) : before / 2, 1e-15);
    }
    if (rr.accepted) reach += rr.radius;
    EXPECT_GT(rr.rollouts, 2 * obj.dim());
    // The candidate is the best exact point of the round, Ipopt's last one or an earlier iterate.
    EXPECT_LE(rr.exact_after, rr.exact_final);
    EXPECT_EQ(rr.from_iterate, rr.exact_after < rr.exact_final);
  }
  EXPECT_LE((s.gene_after - s.gene_before).cwiseAbs().maxCoeff(), reach + 1e-12);
  EXPECT_EQ(s.accepted, s.gene_after != s.gene_before);
  // What the report says it kept is what the exact simulator gives for it.
  auto d = obj.makeRolloutData();
  EXPECT_EQ(obj.evaluate(s.gene_after, *d).objective, s.exact_after.objective);
}

// The call's budget: the first seed always runs, and once the budget is spent no further seed starts.
TEST_F(RefineSmall, SharedBudgetEndsAfterTheSeedThatSpentIt) {
  o.max_seconds = 1e-3;  // spent by the first seed's own exact and smoothed rollouts
  const RefineResult r = refine(obj, {obj.straightGene(1.4), obj.straightGene(1.2)}, o);
  ASSERT_EQ(r.seeds.size(), 1u);
  EXPECT_TRUE(r.seeds[0].rounds.empty());
  EXPECT_EQ(r.best, 0);
  EXPECT_EQ(r.best_terms.objective, r.seeds[0].exact_before.objective);
}

}  // namespace
}  // namespace simplan

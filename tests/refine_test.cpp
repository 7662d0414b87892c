// Stage 2 on a motion problem: finite-difference gradients of smoothed rollouts are consistent
// across step sizes (the rollout is smooth enough to differentiate), and a refinement reports what
// it did, exact and smoothed, before and after; the same over an ensemble of perturbed worlds.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>

#include "simplan/objective.hpp"
#include "simplan/planner.hpp"
#include "simplan/refine.hpp"
#include "simplan/robot_loader.hpp"
#include "simplan/robust_objective.hpp"

namespace fs = std::filesystem;

namespace simplan {
namespace {

const std::string kHumanoid = std::string(SIMPLAN_SOURCE_DIR) + "/problems/robots/humanoid32/humanoid32.yaml";

std::string problemFile(const std::string& name, const std::string& goal, const std::string& extra = "") {
  const fs::path dir = fs::temp_directory_path() / ("simplan_refine_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << "robot: " << kHumanoid << "\n" << goal << R"(
start: {posture: stand, settle_time: 0.2}
search_space: {symmetric: true, duration: [1.2, 1.6], settle_time: 0.3}
refine: {smoothing: 0.002, max_iterations: 3}
)" << extra;
  return path;
}

// A crouch and back: a motion that stays on its feet, as the near-feasible seeds of stage 2 do.
std::string crouchProblem() { return problemFile("crouch.yaml", "goal: {posture: stand, root: {position: [0, 0, 0.92]}}"); }
// Falling onto the knees with every hard limit out of reach, so that the exact rollout runs to its
// end as the smoothed one does.
const char* kFall = R"(goal: {posture: kneel, root: {position: [0.21, 0, 0.524]}}
objective:
  root_position: {soft: 0.1, hard: 100}
  root_rotation: {soft: 0.2, hard: 100}
  foot_force: {soft: 300, hard: 1e4}
  foot_moment: {soft: 5, hard: 500}
  joint_torque: {soft: 300, hard: 1e12}
  joint_velocity: {soft: 3.14, hard: 1e12}
  collision_hard: 1e12)";

std::string smallProblem() { return problemFile("small.yaml", "goal: {posture: kneel, root: {position: [0.21, 0, 0.524]}}"); }

// The crouch's straight gene with the knees (l_knee_p, mirrored) bent 0.3 rad more at mid-motion,
// hips and ankles 0.15 rad to keep the feet flat.
VecX crouchGene(const MotionObjective& obj) {
  VecX g = obj.straightGene(1.4);
  const GeneMap& gm = obj.genes();
  for (int k = 0; k < gm.perPosture(); ++k) {
    const std::string& name = obj.model().joints[gm.joint[k]].name;
    const double dq = name == "l_knee_p" ? 0.3 : (name == "l_hip_p" || name == "l_ankle_p") ? -0.15 : 0;
    g[k] += dq / (gm.upper[k] - gm.lower[k]);
  }
  return g;
}

TEST(SmoothRollout, FiniteDifferencesAgreeAcrossStepSizes) {
  const Model m = loadRobot(kHumanoid, {});
  const Problem p = readProblem(crouchProblem(), m);
  const MotionObjective obj(m, p);
  auto d = obj.makeSmoothRolloutData();
  const VecX g = crouchGene(obj);
  const GeneMap& gm = obj.genes();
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
  Problem p = readProblem(problemFile("fall.yaml", kFall), m);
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
      // 1.5 mm when the damper walked sticking anchors (fixed). 0.2 mm before the friction cone check
      // after the solve, 1.0 mm since: it is a switch in both laws, met at the knees' touchdowns, and a
      // step where the two take it differently parts this fall's rollouts for good (the same 1 mm at
      // a smoothing of 1e-4 and 1e-6).
      EXPECT_LT(e_root, 1.5e-3);
      EXPECT_LT(e_score, 0.01);
      // The worst instant of the foot wrench is an impact peak, decided within a step or two of each
      // touchdown: it agrees to 1e-8 here. It differed by 15 to 25% while the exact law had no friction
      // on a vertex's first step down and the smoothed law had.
      EXPECT_LT(e_pf, 0.05);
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
  // Stage 1's order with one world: feasible first, then the lower objective.
  const auto before = [](const RolloutTerms& a, const RolloutTerms& b) {
    return ranksBefore(a.feasible, a.objective, b.feasible, b.objective);
  };
  EXPECT_EQ(s.accepted, before(s.exact_after, s.exact_before));
  // The final answer never comes after the seed in the exact simulator.
  EXPECT_FALSE(before(s.exact_before, r.best_terms));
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
    EXPECT_FALSE(ranksBefore(rr.feasible_final, rr.exact_final, rr.feasible_after, rr.exact_after));
    EXPECT_EQ(rr.from_iterate, ranksBefore(rr.feasible_after, rr.exact_after, rr.feasible_final, rr.exact_final));
    EXPECT_LE(rr.feasible_after, 1);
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

// Three perturbed worlds besides the nominal one (drag_anchors: the exact law the smoothed one tends
// to), with or without an encoder offset.
std::string ensembleSection(double drag_anchors, bool offset = true) {
  return R"(robustness:
  scenarios: 4
  curriculum: false
  link_groups: {trunk: [pelvis, chest]}
  joint_groups: {legs: ["*_hip_?", "*_knee_p", "*_ankle_?"]}
  perturb:
    contact.*.mu: {scale: [0.7, 1.3]}
    contact.default.kp: {scale: [0.5, 2.0], distribution: log_uniform}
    kp_scale.legs: {range: [0.85, 1.15]}
    mass_scale.trunk: {range: [0.9, 1.1]}
)" + std::string(offset ? "    joint_offset.l_knee_p: {range: [-0.005, 0.005]}\n" : "") +
         "  drag_anchor_probability: " + std::to_string(drag_anchors) + "\n";
}

// The ensemble NLP's functions are the mean of every world's smoothed terms, and they are smooth
// enough to differentiate: central differences at h and h / 4 agree. Not with the knee's encoder
// offset: it tilts a foot by a few mrad, its heel or toe vertices then hover within the smoothing's
// reach, and the worlds' derivatives differ by up to a factor 10 between the two steps (measured;
// docs/refine.md).
TEST(EnsembleSmooth, IsTheMeanOfTheWorldsAndItsDifferencesAgreeAcrossStepSizes) {
  const Model m = loadRobot(kHumanoid, {});
  const Problem p = readProblem(problemFile("crouch_ensemble.yaml", "goal: {posture: stand, root: {position: [0, 0, 0.92]}}",
                                            ensembleSection(0.5, false)),
                                m);
  const MotionObjective nominal(m, p);
  const RobustObjective robust(nominal, 7);
  ASSERT_EQ(robust.size(), 4);
  RefineWorlds worlds(robust, 2);
  ASSERT_EQ(worlds.size(), 4);
  const VecX g = crouchGene(nominal);
  const GeneMap& gm = nominal.genes();
  int knee = -1;
  for (int k = 0; k < gm.perPosture(); ++k)
    if (m.joints[gm.joint[k]].name == "l_knee_p") knee = k;
  ASSERT_GE(knee, 0);
  // The mean, world by world on this thread.
  const SmoothTerms mean = worlds.smooth(g);
  double objective = 0, inv_score = 0;
  VecX gsum = VecX::Zero(SmoothTerms::kCount);
  std::vector<double> per_world;
  for (int k = 0; k < robust.size(); ++k) {
    auto d = robust.world(k).makeSmoothRolloutData();
    const SmoothTerms t = robust.world(k).evaluateSmooth(g, *d);
    objective += t.objective / 4;
    inv_score += t.inv_score / 4;
    gsum += t.g / 4;
    per_world.push_back(t.inv_score);
  }
  EXPECT_NEAR(mean.objective, objective, 1e-9 * std::abs(objective));
  EXPECT_NEAR(mean.inv_score, inv_score, 1e-9 * inv_score);
  EXPECT_LT((mean.g - gsum).cwiseAbs().maxCoeff(), 1e-12);
  // The worlds differ, or the mean would say nothing about the ensemble.
  EXPECT_GT(*std::max_element(per_world.begin(), per_world.end()) - *std::min_element(per_world.begin(), per_world.end()), 1e-3);

  auto f = [&](const VecX& x) {
    const SmoothTerms t = worlds.smooth(x);
    VecX r(1 + SmoothTerms::kCount);
    r << t.inv_score, t.g;
    return r;
  };
  EXPECT_EQ(f(g), f(g));  // the same numbers whatever thread ran which world
  VecX e = VecX::Zero(nominal.dim());
  e[knee] = 1;
  const double h = 4e-3;
  const VecX d1 = (f(g + h * e) - f(g - h * e)) / (2 * h);
  const VecX d2 = (f(g + h / 4 * e) - f(g - h / 4 * e)) / (h / 2);
  EXPECT_GT(std::abs(d1[0]), 1e-3);
  EXPECT_NEAR(d1[0], d2[0], 0.2 * std::abs(d2[0]));
  EXPECT_TRUE(d1.allFinite() && d2.allFinite());
}

// Over an ensemble whose worlds all use dragged anchors (the law the smoothed one smooths), the mean
// of the smoothed worlds tends to the mean of the exact ones as the smoothing goes to zero.
TEST(EnsembleSmooth, ApproachesTheExactEnsembleAsTheSmoothingVanishes) {
  const Model m = loadRobot(kHumanoid, {});
  Problem p = readProblem(problemFile("fall_ensemble.yaml", kFall, ensembleSection(1.0)),
                          m);
  p.sim.anchor = AnchorMode::Drag;
  p.space.settle_max_time = p.space.settle_time;  // the smoothed rollout has a fixed length
  const MotionObjective exact_nominal(m, p);
  const RobustObjective exact_robust(exact_nominal, 7);
  const VecX gene = exact_nominal.straightGene(1.4);
  double exact_score = 0, exact_pf = 0;
  for (int k = 0; k < exact_robust.size(); ++k) {
    auto d = exact_robust.world(k).makeRolloutData();
    const RolloutTerms t = exact_robust.world(k).evaluate(gene, *d);
    ASSERT_TRUE(t.completed) << "world " << k;
    exact_score += t.inv_score / 4;
    exact_pf += t.P_f / 4;
  }
  ASSERT_GT(exact_pf, 0);
  std::vector<double> err;
  for (double eps : {1e-3, 1e-6}) {
    p.refine.smoothing = eps;
    const MotionObjective nominal(m, p);
    const RobustObjective robust(nominal, 7);
    RefineWorlds worlds(robust, 2);
    const SmoothTerms t = worlds.smooth(gene);
    const double e_score = std::abs(t.inv_score - exact_score) / exact_score;
    const double e_pf = std::abs(t.P_f - exact_pf) / exact_pf;
    std::printf("smoothing %g: mean score %.3g, mean P_f %.3g (relative errors)\n", eps, e_score, e_pf);
    err.push_back(e_score + e_pf);
    if (eps == 1e-6) {
      EXPECT_LT(e_score, 0.01);
      EXPECT_LT(e_pf, 0.3);  // impact peaks, as on the nominal robot alone (above)
    }
  }
  EXPECT_LT(err[1], err[0]);
}

// Stage 2 over an ensemble decides on stage 1's robust score over every world, the worlds feasible
// first: what it reports is recomputed from scratch, and its answer never comes after its seed. Run as
// simplan refine runs it (on a run folder, over the run's own ensemble), it then decides as plan
// --refine does: stage 2's answer, unless its seed is feasible in more held-out worlds; both counts are
// those worlds' own rollouts, and the gene written is the one chosen.
TEST(RefineEnsemble, DecidesOnTheExactRobustScoreAndNeverEndsWorse) {
  const Model m = loadRobot(kHumanoid, {});
  const Problem p = readProblem(problemFile("small_ensemble.yaml", "goal: {posture: kneel, root: {position: [0.21, 0, 0.524]}}",
                                            ensembleSection(0.5) + "  held_out: 8\n"),
                                m);
  const MotionObjective nominal(m, p);
  const RobustObjective robust(nominal, 7);
  RefineOptions o = refineOptionsOf(p);
  o.progress = false;
  o.threads = 2;
  o.rounds = 1;
  const VecX seed = nominal.straightGene(1.4);
  const fs::path dir = fs::path(p.path).parent_path() / "held_out_run";
  fs::create_directories(dir);
  nlohmann::json run;
  run["gene"] = std::vector<double>(seed.data(), seed.data() + seed.size());
  run["seed"] = 7;  // the ensemble above
  std::ofstream(dir / "result.json") << run.dump();
  const RefineRunResult answer = refineRun(nominal, dir.string(), (dir / "out").string(), 1, o);
  const RefineResult& r = answer.refine;
  ASSERT_EQ(r.seeds.size(), 1u);
  EXPECT_EQ(r.worlds, 4);
  const SeedRefinement& s = r.seeds[0];
  // Every round's stencils ran in all four worlds.
  for (const RefineRound& rr : s.rounds) EXPECT_GT(rr.rollouts, 4 * 2 * nominal.dim());
  struct Scored {
    Evaluation e;
    int feasible = 0;
  };
  const auto score = [&](const VecX& gene) {
    std::vector<double> f;
    int feasible = 0;
    for (int k = 0; k < robust.size(); ++k) {
      auto d = robust.world(k).makeRolloutData();
      const RolloutTerms t = robust.world(k).evaluate(gene, *d);
      f.push_back(t.objective);
      feasible += t.feasible ? 1 : 0;
    }
    return Scored{combineWorlds(robust.settings(), robust.size(), f, feasible), feasible};
  };
  const Scored before = score(seed), after = score(r.best_gene);
  EXPECT_EQ(s.score_before.f, before.e.f);
  EXPECT_EQ(s.feasible_before, before.feasible);
  EXPECT_EQ(r.best_score.f, after.e.f);
  EXPECT_EQ(r.best_score.feasible, after.e.feasible);
  EXPECT_EQ(s.feasible_after, after.feasible);
  EXPECT_FALSE(ranksBefore(before.feasible, before.e.f, after.feasible, after.e.f));
  EXPECT_EQ(s.accepted, ranksBefore(s.feasible_after, s.score_after.f, s.feasible_before, s.score_before.f));
  EXPECT_EQ(static_cast<int>(r.best_worlds.size()), 4);
  // The robust score is not the nominal one: it is the mean over worlds that differ.
  auto d0 = nominal.makeRolloutData();
  EXPECT_NE(s.score_before.f, robust.world(0).evaluate(seed, *d0).objective);
  // The held-out decision.
  const RobustObjective held(nominal, drawScenarios(p.robustness, p.sim.anchor, 8, heldOutSeed(ensembleSeed(p, 7)), false),
                             false);
  const auto heldFeasibleIn = [&](const VecX& gene) {
    long n = 0;
    for (int k = 0; k < held.size(); ++k) n += held.world(k).evaluate(gene, *held.world(k).makeRolloutData()).feasible ? 1 : 0;
    return n;
  };
  EXPECT_EQ(answer.held_out, 8);
  EXPECT_EQ(answer.seed_held_out_feasible, heldFeasibleIn(seed));
  EXPECT_EQ(answer.answer_held_out_feasible, heldFeasibleIn(r.best_gene));
  EXPECT_EQ(answer.kept_seed, answer.seed_held_out_feasible > answer.answer_held_out_feasible);
  EXPECT_EQ(answer.gene, answer.kept_seed ? seed : r.best_gene);
  const auto written = nlohmann::json::parse(std::ifstream(dir / "out" / "result.json"));
  const auto gene = written.at("gene").get<std::vector<double>>();
  EXPECT_EQ(Eigen::Map<const VecX>(gene.data(), static_cast<Eigen::Index>(gene.size())), answer.gene);
  EXPECT_EQ(written["stage2"]["held_out"]["kept_seed"], answer.kept_seed);
  EXPECT_EQ(written["stage2"]["held_out"]["answer_feasible"], answer.answer_held_out_feasible);
}

}  // namespace
}  // namespace simplan

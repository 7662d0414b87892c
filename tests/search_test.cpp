// Stage-1 search: every algorithm on functions with a known minimum; the same result whatever the
// thread count; a stopped run resumed from its checkpoint ends where an uninterrupted one does.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>


#include "simplan/error.hpp"
#include "simplan/planner.hpp"
#include "simplan/robot_loader.hpp"
#include "simplan/search.hpp"
#include "simplan/thread_pool.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

namespace simplan {
namespace {

const std::string kHumanoid = std::string(SIMPLAN_SOURCE_DIR) + "/problems/robots/humanoid32/humanoid32.yaml";

fs::path tempDir(const std::string& name) { return test::freshTempDir("search", name); }

// Shifted ellipsoid with its minimum 0 at x* inside the box; "feasible" within 1e-3 of it.
BatchFunction ellipsoid(int dim, long* calls = nullptr) {
  return [dim, calls](const std::vector<VecX>& x, std::vector<Evaluation>& out) {
    out.resize(x.size());
    for (size_t i = 0; i < x.size(); ++i) {
      double f = 0;
      for (int d = 0; d < dim; ++d) f += (d + 1) * std::pow(x[i][d] - (0.2 + 0.6 * d / dim), 2);
      out[i] = {f, f < 1e-3};
      if (calls) ++*calls;
    }
  };
}

// A curriculum over the ellipsoid: at the caller's `level` it is lifted by 10 per level, with a
// smaller feasible region at each (0.1, 0.01, 1e-3, ...).
BatchFunction curriculumEllipsoid(int dim, const int& level) {
  return [dim, &level](const std::vector<VecX>& x, std::vector<Evaluation>& out) {
    ellipsoid(dim)(x, out);
    for (Evaluation& e : out) {
      const double base = e.f;
      e.f = base + 10.0 * level;
      e.feasible = base < 0.1 * std::pow(0.1, level);
    }
  };
}

// A paper-ea run over curriculumEllipsoid's three levels that reports each climb into `level`.
SearchOptions curriculumOptions(int& level) {
  SearchOptions o;
  o.population = 24;
  o.stagnation_generations = 0;
  o.budget_rollouts = 20000;
  o.levels = 3;
  o.on_level = [&level](int l) { level = l; };
  return o;
}

struct AlgorithmCase {
  std::string name;
  int population;
  long budget;
  double tolerance;
};

void PrintTo(const AlgorithmCase& c, std::ostream* os) { *os << c.name; }

class EveryAlgorithm : public ::testing::TestWithParam<AlgorithmCase> {};

TEST_P(EveryAlgorithm, FindsTheMinimumOfAShiftedEllipsoid) {
  const AlgorithmCase& c = GetParam();
  SearchOptions o;
  o.algorithm = c.name;
  o.population = c.population;
  o.budget_rollouts = c.budget;
  o.stagnation_generations = 0;
  long calls = 0;
  const SearchSummary s = minimize(6, ellipsoid(6, &calls), o);
  EXPECT_LT(s.best, c.tolerance) << c.name << " stopped by " << s.stop_reason;
  EXPECT_EQ(s.rollouts, calls);
  EXPECT_LE(s.rollouts, c.budget);
  EXPECT_GE(s.first_feasible_rollouts, 1);
  EXPECT_FALSE(s.history.empty());
  for (size_t i = 1; i < s.history.size(); ++i) EXPECT_LE(s.history[i].best, s.history[i - 1].best);
}

INSTANTIATE_TEST_SUITE_P(Search, EveryAlgorithm,
                         ::testing::Values(AlgorithmCase{"paper-ea", 64, 6000, 1e-4}, AlgorithmCase{"cmaes", 16, 4000, 1e-8},
                                           AlgorithmCase{"nlopt:CRS2_LM", 0, 4000, 1e-4},
                                           AlgorithmCase{"nlopt:LN_SBPLX", 0, 4000, 1e-8}),
                         [](const auto& info) {
                           std::string n = info.param.name;
                           for (char& ch : n)
                             if (!isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });

TEST(Search, UnknownAlgorithmsAndGradientAlgorithmsAreErrors) {
  SearchOptions o;
  o.budget_rollouts = 10;
  o.algorithm = "simplex";
  EXPECT_THROW(minimize(2, ellipsoid(2), o), Error);
  o.algorithm = "nlopt:NOPE";
  EXPECT_THROW(minimize(2, ellipsoid(2), o), Error);
  o.algorithm = "nlopt:LD_MMA";
  EXPECT_THROW(minimize(2, ellipsoid(2), o), Error);
}

TEST(Search, SameSeedSameResultDifferentSeedDifferentPath) {
  SearchOptions o;
  o.population = 32;
  o.budget_rollouts = 500;
  const SearchSummary a = minimize(4, ellipsoid(4), o), b = minimize(4, ellipsoid(4), o);
  EXPECT_EQ(a.best_x, b.best_x);
  o.seed = 2;
  const SearchSummary c = minimize(4, ellipsoid(4), o);
  EXPECT_NE(a.best_x, c.best_x);
}

// Stop after part of the budget (a checkpoint per generation), resume to the full budget: the
// same best point, bit for bit, and the same history, as one uninterrupted run.
TEST(Search, ResumedRunEndsWhereAnUninterruptedOneDoes) {
  for (const std::string alg : {"paper-ea", "cmaes", "nlopt:ISRES"}) {
    const fs::path dir = tempDir("resume_" + std::to_string(std::hash<std::string>{}(alg)));
    SearchOptions o;
    o.algorithm = alg;
    o.population = 24;
    o.stagnation_generations = 0;
    o.budget_rollouts = 960;
    const SearchSummary whole = minimize(5, ellipsoid(5), o);

    o.checkpoint = (dir / "checkpoint.json").string();
    o.budget_rollouts = 400;
    const SearchSummary first = minimize(5, ellipsoid(5), o);
    ASSERT_TRUE(fs::exists(o.checkpoint)) << alg;
    o.resume = true;
    o.budget_rollouts = 960;
    long calls = 0;
    const SearchSummary rest = minimize(5, ellipsoid(5, &calls), o);
    EXPECT_TRUE(rest.resumed);
    EXPECT_EQ(rest.best_x, whole.best_x) << alg;
    EXPECT_EQ(rest.best, whole.best) << alg;
    EXPECT_EQ(rest.rollouts, whole.rollouts) << alg;
    EXPECT_LT(calls, whole.rollouts) << alg << ": the resumed run must not redo the first part";
    ASSERT_EQ(rest.history.size(), whole.history.size()) << alg;
    for (size_t i = 0; i < whole.history.size(); ++i) EXPECT_EQ(rest.history[i].best, whole.history[i].best);
    EXPECT_LT(first.rollouts, whole.rollouts);
  }
}

TEST(Search, ResumeRefusesACheckpointOfAnotherRun) {
  const fs::path dir = tempDir("mismatch");
  SearchOptions o;
  o.population = 16;
  o.budget_rollouts = 64;
  o.checkpoint = (dir / "checkpoint.json").string();
  minimize(3, ellipsoid(3), o);
  o.resume = true;
  o.seed = 9;
  try {
    minimize(3, ellipsoid(3), o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("seed"), std::string::npos) << e.what();
  }
  std::ofstream(o.checkpoint) << "{not json";
  o.seed = 1;
  EXPECT_THROW(minimize(3, ellipsoid(3), o), Error);
}

// A curriculum of three levels: the ellipsoid lifted by 10 per level, with a smaller feasible
// region at each (0.1, 0.01, 1e-3). The run must climb a level right after a generation that held a
// feasible point, score its population again there, restart its best (the final best is a top-level
// value), count only a top-level point as first feasible, and resume to the uninterrupted result.
TEST(Search, CurriculumClimbsAfterAFeasibleGenerationAndResumes) {
  for (const std::string alg : {"paper-ea", "cmaes"}) {
    int level = -1;
    std::vector<int> levels_seen;
    const BatchFunction f = curriculumEllipsoid(5, level);
    SearchOptions o;
    o.algorithm = alg;
    o.population = 24;
    o.stagnation_generations = 0;
    o.budget_rollouts = 2400;
    o.levels = 3;
    o.on_level = [&](int l) {
      level = l;
      levels_seen.push_back(l);
    };
    const SearchSummary whole = minimize(5, f, o);
    EXPECT_EQ(whole.level, 2) << alg;
    EXPECT_EQ(levels_seen, (std::vector<int>{0, 1, 2})) << alg;
    ASSERT_FALSE(whole.history.empty());
    EXPECT_EQ(whole.history.front().level, 0);
    for (size_t i = 1; i < whole.history.size(); ++i) {
      const GenerationRecord &a = whole.history[i - 1], &b = whole.history[i];
      ASSERT_GE(b.level, a.level) << alg;
      if (b.level > a.level) {
        EXPECT_EQ(b.level, a.level + 1) << alg;
        EXPECT_GT(a.generation_feasible, 0) << alg << ": climbed after generation " << a.generation;
        if (alg == "paper-ea") {
          EXPECT_EQ(b.genes, 24) << "its whole population, scored again";
        }
      }
    }
    // The best is a value of the top level, and its own.
    EXPECT_GE(whole.best, 20.0) << alg;
    std::vector<Evaluation> again;
    f({whole.best_x}, again);
    EXPECT_EQ(again[0].f, whole.best) << alg;
    ASSERT_GE(whole.first_feasible_rollouts, 0) << alg;
    for (const GenerationRecord& r : whole.history)
      if (r.rollouts >= whole.first_feasible_rollouts) {
        EXPECT_EQ(r.level, 2) << alg << ": first feasible below the top level";
        break;
      }

    // Stopped after the first climb, resumed to the same budget: the uninterrupted result.
    long climbed_at = 0;
    for (const GenerationRecord& r : whole.history)
      if (r.level == 1) {
        climbed_at = r.rollouts;
        break;
      }
    ASSERT_GT(climbed_at, 0) << alg;
    const fs::path dir = tempDir("curriculum_" + std::to_string(std::hash<std::string>{}(alg)));
    o.checkpoint = (dir / "checkpoint.json").string();
    o.budget_rollouts = climbed_at + 30;
    const SearchSummary first = minimize(5, f, o);
    EXPECT_GE(first.level, 1) << alg;
    o.resume = true;
    o.budget_rollouts = 2400;
    const SearchSummary rest = minimize(5, f, o);
    EXPECT_EQ(rest.best_x, whole.best_x) << alg;
    EXPECT_EQ(rest.best, whole.best) << alg;
    EXPECT_EQ(rest.level, whole.level) << alg;
    ASSERT_EQ(rest.history.size(), whole.history.size()) << alg;
    for (size_t i = 0; i < whole.history.size(); ++i) {
      EXPECT_EQ(rest.history[i].best, whole.history[i].best) << alg << " generation " << i;
      EXPECT_EQ(rest.history[i].level, whole.history[i].level) << alg << " generation " << i;
    }
  }
}

// Handing over to a later stage: with top_level_generations = 3 the curriculum run above stops after
// exactly three generations at its top level (the rescoring one counted), says why, and a run killed
// at the top level and resumed stops at the same generation. A run that cannot reach the top level
// runs its budget out instead.
TEST(Search, StopsOnceTheTopLevelHeldAndResumesToTheSameStop) {
  int level = -1;
  const BatchFunction f = curriculumEllipsoid(5, level);
  SearchOptions o = curriculumOptions(level);
  o.top_level_generations = 3;
  const auto atTop = [](const SearchSummary& s) {
    return std::count_if(s.history.begin(), s.history.end(), [](const GenerationRecord& r) { return r.level == 2; });
  };
  const SearchSummary whole = minimize(5, f, o);
  EXPECT_EQ(whole.stop_reason, kTopLevelHeld);
  EXPECT_EQ(atTop(whole), 3);
  EXPECT_LT(whole.rollouts, o.budget_rollouts);

  long top_at = 0;
  for (const GenerationRecord& r : whole.history)
    if (r.level == 2) {
      top_at = r.rollouts;
      break;
    }
  ASSERT_GT(top_at, 0);
  const fs::path dir = tempDir("handover");
  o.checkpoint = (dir / "checkpoint.json").string();
  o.budget_rollouts = top_at;  // killed right after the climb
  const SearchSummary first = minimize(5, f, o);
  EXPECT_EQ(first.level, 2);
  EXPECT_NE(first.stop_reason, kTopLevelHeld);
  o.resume = true;
  o.budget_rollouts = 20000;
  const SearchSummary rest = minimize(5, f, o);
  EXPECT_EQ(rest.stop_reason, kTopLevelHeld);
  EXPECT_EQ(rest.generations, whole.generations);
  EXPECT_EQ(rest.best_x, whole.best_x);

  // Nothing is ever feasible at level 1: the run stays below the top level until its budget ends.
  level = -1;
  const BatchFunction stuck = [&](const std::vector<VecX>& x, std::vector<Evaluation>& out) {
    f(x, out);
    if (level >= 1)
      for (Evaluation& e : out) e.feasible = false;
  };
  SearchOptions s = o;
  s.checkpoint.clear();
  s.resume = false;
  s.budget_rollouts = 1200;
  const SearchSummary low = minimize(5, stuck, s);
  EXPECT_EQ(low.stop_reason, "budget (rollouts)");
  EXPECT_LT(low.level, 2);
}

// The first climb waits until first_level_hold generations at level 0 held a feasible point;
// without the hold it follows the first. Resumed from a checkpoint taken between those generations,
// the run climbs where the uninterrupted one did.
TEST(Search, TheFirstClimbWaitsForTheHoldAndResumesToTheSameClimb) {
  int level = -1;
  const BatchFunction f = curriculumEllipsoid(5, level);
  SearchOptions o = curriculumOptions(level);
  // Level-0 generations that held a feasible point before the first generation at level 1.
  const auto heldBeforeClimb = [](const SearchSummary& s) {
    int held = 0;
    for (const GenerationRecord& r : s.history) {
      if (r.level > 0) return held;
      held += r.generation_feasible > 0 ? 1 : 0;
    }
    return -1;  // never climbed
  };
  const SearchSummary at_once = minimize(5, f, o);
  EXPECT_EQ(heldBeforeClimb(at_once), 1);
  o.first_level_hold = 6;
  const SearchSummary whole = minimize(5, f, o);
  EXPECT_EQ(heldBeforeClimb(whole), 6);
  EXPECT_EQ(whole.level, 2);

  int third = 0;  // the generation at which level 0 had held a feasible point 3 times
  for (int g = 0, held = 0; g < static_cast<int>(whole.history.size()) && held < 3; ++g)
    if (whole.history[g].generation_feasible > 0 && ++held == 3) third = g;
  const fs::path dir = tempDir("hold");
  o.checkpoint = (dir / "checkpoint.json").string();
  o.budget_rollouts = whole.history[third].rollouts;
  const SearchSummary first = minimize(5, f, o);
  EXPECT_EQ(first.level, 0);
  o.resume = true;
  o.budget_rollouts = 20000;
  const SearchSummary rest = minimize(5, f, o);
  EXPECT_EQ(heldBeforeClimb(rest), 6);
  EXPECT_EQ(rest.generations, whole.generations);
  EXPECT_EQ(rest.best_x, whole.best_x);
  o.first_level_hold = 0;
  EXPECT_NE(o.validate(), "");
}

TEST(ThreadPool, RunsEveryIndexOnceAndRethrows) {
  for (int threads : {1, 2, 3}) {
    ThreadPool pool(threads);
    std::vector<int> hits(1000, 0);
    pool.parallelFor(1000, [&](int i, int w) {
      ASSERT_LT(w, threads);
      ++hits[i];
    });
    for (int h : hits) EXPECT_EQ(h, 1);
    EXPECT_THROW(pool.parallelFor(10, [](int i, int) { if (i == 3) throw std::runtime_error("x"); }),
                 std::runtime_error);
    pool.parallelFor(5, [&](int i, int) { hits[i] = 7; });
    EXPECT_EQ(hits[4], 7);
  }
}

// Alternating with parallelFor, so that a worker waking late (after the caller has finished a
// parallelFor alone) is exercised: each worker must still run each forEachWorker call exactly once,
// on its own thread, worker 0 on the caller's.
TEST(ThreadPool, ForEachWorkerRunsOnceOnEveryThread) {
  for (int threads : {1, 2, 3}) {
    ThreadPool pool(threads);
    for (int round = 0; round < 200; ++round) {
      std::vector<int> calls(threads, 0);
      std::vector<std::thread::id> ids(threads);
      pool.forEachWorker([&](int w) {
        ++calls[w];
        ids[w] = std::this_thread::get_id();
      });
      for (int c : calls) ASSERT_EQ(c, 1) << "threads " << threads << ", round " << round;
      EXPECT_EQ(ids[0], std::this_thread::get_id());
      for (int a = 0; a < threads; ++a)
        for (int b = a + 1; b < threads; ++b) EXPECT_NE(ids[a], ids[b]);
      pool.parallelFor(1, [](int, int) {});
    }
    const auto made = perWorker(pool, [] { return std::make_unique<std::thread::id>(std::this_thread::get_id()); });
    ASSERT_EQ(static_cast<int>(made.size()), threads);
    EXPECT_EQ(*made[0], std::this_thread::get_id());
    EXPECT_THROW(pool.forEachWorker([&](int w) { if (w == threads - 1) throw std::runtime_error("x"); }),
                 std::runtime_error);
  }
}
// A small knee problem: a short motion, a small population.
std::string smallProblem(const fs::path& dir) {
  const std::string path = (dir / "small.yaml").string();
  std::ofstream(path) << "robot: " << kHumanoid << R"(
start: {posture: stand, settle_time: 0.2}
goal: {posture: kneel, root: {position: [0.21, 0, 0.524]}}
search_space: {symmetric: true, duration: [1.0, 1.4], settle_time: 0.3}
search: {population: 24, budget_rollouts: 96, seed: 3}
)";
  return path;
}

TEST(Plan, SameResultOnOneAndTwoThreads) {
  const fs::path dir = tempDir("threads");
  const Model m = loadRobot(kHumanoid, {});
  const Problem p = readProblem(smallProblem(dir), m);
  const MotionObjective obj(m, p);
  for (const std::string alg : {"paper-ea", "cmaes"}) {
    PlanOptions o;
    o.search = searchOptionsOf(p);
    o.search.algorithm = alg;
    o.progress = false;
    o.threads = 1;
    const PlanResult one = plan(obj, o);
    o.threads = 2;
    const PlanResult two = plan(obj, o);
    EXPECT_EQ(one.best_gene, two.best_gene) << alg;
    EXPECT_EQ(one.best.objective, two.best.objective) << alg;
    EXPECT_EQ(one.search.history.size(), two.search.history.size());
    EXPECT_EQ(two.threads, 2);
  }
}

// The command line: kill -9 a run after some generations, --resume it, compare result.json with
// an uninterrupted run's.
TEST(Plan, KilledRunResumesToTheUninterruptedResult) {
  const fs::path dir = tempDir("kill");
  const std::string problem = smallProblem(dir);
  const std::string bin = SIMPLAN_BINARY;
  const std::vector<std::string> budget = {"--budget-rollouts", "480", "--threads", "1", "--quiet", "--no-pictures"};
  const test::ResumedRun run = test::planWholeAndKilledThenResumed(problem, dir, budget);
  const fs::path killed = dir / "killed";
  const nlohmann::json &a = run.whole, &b = run.resumed;
  ASSERT_FALSE(a.is_null() || b.is_null());
  EXPECT_EQ(a["gene"], b["gene"]);
  EXPECT_EQ(a["objective"], b["objective"]);
  EXPECT_EQ(a["terms"], b["terms"]);
  EXPECT_EQ(a["rollouts"], b["rollouts"]);
  EXPECT_TRUE(b["resumed"].get<bool>());
  for (const char* f : {"history.csv", "best_trajectory.csv"}) EXPECT_TRUE(fs::exists(killed / f)) << f;

  // Resuming without a checkpoint is a user error.
  const auto r = test::run(bin + " plan " + problem + " --out " + (dir / "nothing").string() +
                           " --budget-rollouts 480 --quiet --resume");
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

}  // namespace
}  // namespace simplan

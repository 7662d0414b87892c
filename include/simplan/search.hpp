#pragma once
// Stage 1: global search over genes scaled to the unit box [0, 1]^n. One interface for every
// algorithm (Options in, Summary out, as Ceres does):
//   paper-ea    the reference's evolutionary search: uniform random genes; each generation sorts
//               them, gives the best 30% a Nelder-Mead-like differential step toward the best (kept
//               when better) and replaces the other 70% by Gaussian mutants of the best 30%
//               (solvers/paper_ea.cpp);
//   cmaes       CMA-ES (Hansen's tutorial) with IPOP restarts (solvers/cmaes.cpp);
//   nlopt:NAME  any NLopt algorithm, by its name with or without the prefix: nlopt:ISRES,
//               nlopt:GN_CRS2_LM, nlopt:LN_SBPLX ... (solvers/nlopt_search.cpp). NLopt asks for one
//               point at a time, so these evaluate one rollout at a time.
// A batch of genes is evaluated by the caller's function (the planner runs it on its thread pool);
// the search itself is sequential and draws every random number from one generator seeded by
// `seed`, so the result depends on the seed and never on the number of threads.
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "simplan/spatial.hpp"

namespace simplan {

struct Evaluation {
  double f = 0;           // to minimize
  bool feasible = false;  // meets the caller's feasibility criterion
  int rollouts = 1;       // simulations it took (robust planning: worlds rolled out); counts toward budgets
  // Of those, the ones whose simulation diverged, by reason (the objective's Divergence order: the
  // state turned non-finite, a contact force beyond any physical bound). They still have a value.
  std::array<int, 2> diverged{};
};

// Evaluates every x (each in [0, 1]^n) into out (resized by the callee to x.size()).
using BatchFunction = std::function<void(const std::vector<VecX>& x, std::vector<Evaluation>& out)>;

struct GenerationRecord {
  int generation = 0;
  long rollouts = 0;         // total so far
  double best = 0;           // best objective so far
  double generation_best = 0, generation_median = 0;
  int generation_feasible = 0;  // feasible genes in this generation
  double seconds = 0;        // wall time so far (over resumed runs too)
  double rollouts_per_second = 0;  // of this generation
  int genes = 0;                   // evaluated in this generation
  long generation_rollouts = 0;    // their rollouts (more than genes when each is scored in several worlds)
  std::array<int, 2> generation_diverged{};  // their rollouts that diverged, by reason (Evaluation::diverged)
  int level = 0;                   // of the curriculum (SearchOptions::levels) it was scored at
};

struct SearchOptions {
  std::string algorithm = "paper-ea";
  unsigned long long seed = 1;
  int population = 0;        // 0: the algorithm's default (paper-ea 1024, cmaes 64, nlopt: its own)
  long budget_rollouts = 0;  // 0: unlimited; the last generation is cut to fit (Evaluation::rollouts)
  double budget_seconds = 0; // 0: unlimited; checked between generations
  int stagnation_generations = 30;     // 0: never stop on stagnation
  double stagnation_tolerance = 1e-6;  // relative improvement of the best that counts
  // Written atomically after every generation when not empty; with `resume` an existing checkpoint
  // is continued (its algorithm, seed and dimension must match) and the run ends where an
  // uninterrupted one would.
  std::string checkpoint;
  bool resume = false;
  // Points of the run's first generation (paper-ea; CMA-ES starts its first mean at the first one;
  // NLopt ignores them). Each in [0, 1]^dim.
  std::vector<VecX> initial;
  std::function<void(const GenerationRecord&, const VecX& best_x)> on_generation;
  // A curriculum: the objective has `levels` levels, each harder than the one before (robust
  // planning: more worlds). The run starts at level 0 and rises one level after a generation that
  // held a feasible point. on_level(level) is called before the first batch at a level, so that the
  // caller's function scores at that level. At a new level the algorithm's population is scored again
  // (a generation of its own), and the best point and the elite start over: values of two levels do
  // not compare. The level only depends on values, so threads, ranks and resume do not change it.
  // paper-ea and cmaes; NLopt, which cannot score its state again, needs levels = 1.
  int levels = 1;
  std::function<void(int level)> on_level;
  // > 0 (with levels > 1): stop once this many generations were searched at the top level ("top
  // level held"), so that a later stage can take the rest of the budget from a population that has
  // met every level. Counted from the history, so a resumed run stops where an uninterrupted one would.
  int top_level_generations = 0;
  // With levels > 1: the first climb waits until this many generations at level 0 held a feasible
  // point (1: at the first), so that the population converges on the first level, where a
  // generation is cheapest, before it meets the next. Counted from the history, as above.
  int first_level_hold = 1;
  // Returns "" when valid, else why not.
  std::string validate() const;
};

// SearchSummary::stop_reason of a run stopped by SearchOptions::top_level_generations.
inline constexpr const char* kTopLevelHeld = "top level held";

struct SearchSummary {
  std::string algorithm;
  std::string stop_reason;   // "budget (rollouts)", "budget (seconds)", "stagnation", kTopLevelHeld, "converged", ...
  int generations = 0;
  long rollouts = 0;         // simulations, Evaluation::rollouts summed
  long evaluations = 0;      // points evaluated
  std::array<long, 2> diverged{};  // rollouts whose simulation diverged, by reason (Evaluation::diverged)
  double best = 0;
  VecX best_x;
  bool best_feasible = false;
  // The first feasible gene: when it was found (-1 when none was).
  long first_feasible_rollouts = -1;
  double first_feasible_seconds = -1;
  double wall_seconds = 0;   // over resumed runs too
  bool resumed = false;
  int level = 0;             // the curriculum's level at the end (levels - 1 when it got to the top)
  // The best point of every level the run climbed from (index: the level), as it was just before the
  // climb: a caller that can score them all on the top level's objective may find one better than
  // best_x (the planner does).
  std::vector<VecX> level_best;
  std::vector<GenerationRecord> history;
  // The best points found that differ from each other by more than 0.02 in some coordinate (up to
  // kEliteSize, best first): the seeds of stage 2.
  static constexpr int kEliteSize = 8;
  struct ElitePoint {
    double f;
    bool feasible;
    VecX x;
  };
  std::vector<ElitePoint> elite;
};

// Minimizes over [0, 1]^dim. Throws Error on bad options or an unusable checkpoint.
SearchSummary minimize(int dim, const BatchFunction& f, const SearchOptions& options);

// The algorithms `minimize` knows, for help texts.
std::vector<std::string> searchAlgorithms();

// Points per generation when SearchOptions::population is 0: paper-ea 1024, cmaes 64; NLopt asks one
// point at a time, and its generations are reported every 64.
int defaultPopulation(const std::string& algorithm);

}  // namespace simplan

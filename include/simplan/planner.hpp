#pragma once
// A planning run (stage 1): a problem's objective evaluated on a thread pool by a search algorithm,
// with progress, checkpoints and the run's output folder (docs/formats.md):
//   result.json          the best gene, every objective term, feasibility, the run's figures
//   history.csv          one row per generation
//   best_trajectory.csv  the best gene's rollout in the simulator's CSV format
//   checkpoint.json      the whole search state after the last generation (for --resume)
#include <string>

#include "simplan/objective.hpp"
#include "simplan/search.hpp"

namespace simplan {

struct PlanOptions {
  SearchOptions search;      // its checkpoint is set to out_dir/checkpoint.json when out_dir is given
  int threads = 0;           // 0: all hardware threads
  std::string out_dir;       // empty: write nothing
  bool progress = true;      // a line on stderr per generation
};

struct PlanResult {
  SearchSummary search;
  RolloutTerms best;         // the best gene's rollout
  VecX best_gene;
  int threads = 1;
};

PlanResult plan(const MotionObjective& objective, const PlanOptions& options);

// The search settings of a problem file, as defaults for the command line to override.
SearchOptions searchOptionsOf(const Problem& problem);

}  // namespace simplan

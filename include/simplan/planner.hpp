#pragma once
// A planning run (stage 1): a problem's objective evaluated on a thread pool by a search algorithm,
// with progress, checkpoints and the run's output folder (docs/formats.md):
//   result.json          the best gene, every objective term, feasibility, the run's figures
//   history.csv          one row per generation
//   best_trajectory.csv  the best gene's rollout in the simulator's CSV format
//   checkpoint.json      the whole search state after the last generation (for --resume)
#include <functional>
#include <string>
#include <vector>

#include <optional>

#include "simplan/objective.hpp"
#include "simplan/refine.hpp"
#include "simplan/robust_objective.hpp"
#include "simplan/search.hpp"
#include "simplan/thread_pool.hpp"

namespace simplan {

struct PlanOptions {
  SearchOptions search;      // its checkpoint is set to out_dir/checkpoint.json when out_dir is given
  int threads = 0;           // 0: all hardware threads
  std::string out_dir;       // empty: write nothing
  bool progress = true;      // a line on stderr per generation
  // Stage 2 after stage 1 (plan --refine): the best `refine_seeds` distinct genes of stage 1.
  bool refine = false;
  int refine_seeds = 3;
  RefineOptions refine_options;
  // > 0, with a curriculum: stage 1 runs until its top level has held this many generations, or its
  // budget ends; stage 2 then runs only if the top level held, for what is left of stage 1's seconds
  // budget (at most refine_options.max_seconds when that is set). Stage 2 works on all K worlds and
  // cannot climb the curriculum, so it is given a population that has met every world.
  int refine_after_top_level = 0;
  // When set, every generation goes through it instead of straight to this process's thread pool,
  // which it gets as `local` for its own share (MPI across ranks: MpiEvaluator). It must fill out
  // exactly as `local` alone would.
  std::function<void(const std::vector<VecX>& x, std::vector<Evaluation>& out, const BatchFunction& local)> distribute;
  int ranks = 1;             // processes evaluating, for result.json
};

// Rollouts of (gene, world) tasks on a thread pool, every worker with its own data for every world.
// A task travels as x = [gene; world], so that MPI's batches of points carry tasks unchanged.
class WorldRollouts {
 public:
  WorldRollouts(const RobustObjective& objective, int threads);
  int threads() const { return pool_.size(); }
  static VecX encode(const VecX& gene, int world);
  void operator()(const std::vector<VecX>& tasks, std::vector<Evaluation>& out);
  // The world's exact rollout of one gene on the calling thread (worker 0's data).
  RolloutTerms evaluate(const VecX& gene, int world);
  // fn(world, d) for every world of the objective, in parallel, d the running worker's data of it.
  void forEachWorld(const std::function<void(int world, SimData& d)>& fn);

 private:
  const RobustObjective& obj_;
  ThreadPool pool_;
  std::vector<std::vector<std::unique_ptr<SimData>>> data_;  // [worker][world]
};

// The held-out worlds (RobustnessSettings::held_out) of the ensemble of `nominal`'s problem drawn
// from `ensemble_seed`, with the problem's own goal limits, and a gene's rollouts in them on a pool of
// its own. None without an ensemble or with held_out: 0.
class HeldOutWorlds {
 public:
  HeldOutWorlds(const MotionObjective& nominal, unsigned long long ensemble_seed, int threads);
  ~HeldOutWorlds();
  int size() const { return worlds_ ? worlds_->size() : 0; }
  // The worlds in which the gene is feasible.
  long feasibleIn(const VecX& gene);

 private:
  std::unique_ptr<RobustObjective> worlds_;
  std::unique_ptr<WorldRollouts> rollouts_;
};

// The racing options of a search algorithm: the fraction of a batch whose ranking it uses (paper-ea's
// elite 30%, CMA-ES's parents half of each generation), unless the problem sets robustness.racing_keep.
RacingOptions racingOptionsOf(const RobustnessSettings& settings, const std::string& algorithm);

struct PlanResult {
  SearchSummary search;
  RolloutTerms best;         // the best gene's rollout
  VecX best_gene;
  int threads = 1;
  RolloutTerms stage1_best;  // before stage 2
  std::optional<RefineResult> stage2;
  // Robust planning: the best gene's score over the ensemble, and each world's rollout of it.
  int worlds = 1;
  Evaluation robust;
  std::vector<RolloutTerms> world_terms;
  int feasibleWorlds() const;
  // A curriculum: the best gene of each level the search climbed from, scored over all K worlds as
  // the final best is (level_scores[level]; racing off). Stage 1's answer is, of these and the final
  // best, the one feasible in the most held-out worlds, then in the most of the K, then the lowest
  // score (mostWorldsFeasible; the final best on a tie); chosen_level is the level it was found at.
  std::vector<Evaluation> level_scores;
  int chosen_level = 0;
  // Held-out worlds (RobustnessSettings::held_out; 0 without an ensemble), and the worlds among them
  // in which the answer, the search's final best, each level's best and stage 2's answer are feasible.
  int held_out = 0;
  long held_out_feasible = 0, search_best_held_out_feasible = 0;
  std::vector<long> level_held_out_feasible;
  long stage2_held_out_feasible = 0;
};

PlanResult plan(const MotionObjective& objective, const PlanOptions& options);

// What a run will hold in memory at its peak, estimated before it starts: a generation's genes with
// their world tasks and scores, and every worker's rollout data for every world.
struct MemoryEstimate {
  long population = 0;  // genes per generation (the algorithm's default when the options leave it 0)
  int worlds = 1, threads = 1;
  double genes_bytes = 0, worlds_bytes = 0;
  double total() const { return genes_bytes + worlds_bytes; }
};
MemoryEstimate estimateMemory(const MotionObjective& objective, const PlanOptions& options);
// The memory the system can still give a process (MemAvailable) [bytes], or 0 when unknown.
double availableMemoryBytes();

// The search settings of a problem file, as defaults for the command line to override.
SearchOptions searchOptionsOf(const Problem& problem);

// simplan refine: stage 2 on the best `seeds` genes of the stage-1 run in run_dir (its result.json),
// written to out_dir like a planning run (result.json with a stage-2 section, best_trajectory.csv).
// Beside stage 2's result, the held-out worlds (RobustnessSettings::held_out) in which the first seed
// and stage 2's answer are feasible, and the gene written: stage 2's answer, or the first seed when
// that is feasible in more held-out worlds (stage 2 fits the K worlds it optimizes over).
struct RefineRunResult {
  RefineResult refine;
  int held_out = 0;
  long seed_held_out_feasible = 0, answer_held_out_feasible = 0;
  bool kept_seed = false;
  VecX gene;
};
RefineRunResult refineRun(const MotionObjective& objective, const std::string& run_dir, const std::string& out_dir,
                          int seeds, const RefineOptions& options);

// The genes of a run's result.json elite, best first (at most `count`).
std::vector<VecX> eliteGenesOf(const std::string& run_dir, int count);

}  // namespace simplan

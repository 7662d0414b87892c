#pragma once
// The objective of robust planning: one gene scored in K worlds (robustness.hpp), each a
// MotionObjective of its own perturbed model, problem and rollout conditions. World 0 is the nominal
// objective the RobustObjective was built from; the others are owned here. Immutable after
// construction and shared read-only by every thread, like MotionObjective.
//
// evaluateBatch() scores a batch of genes with racing (docs/robustness.md): every gene's nominal
// rollout first, then the other worlds only while the gene can still rank among the best `keep`
// fraction of the batch. Each round of rollouts goes through the caller's task function, so that the
// planner can run it on its threads or across MPI ranks; every decision depends on rollout values
// alone, so the result does not depend on how the rounds were run.
#include <memory>
#include <vector>

#include "simplan/objective.hpp"
#include "simplan/robustness.hpp"
#include "simplan/search.hpp"

namespace simplan {

class RobustObjective {
 public:
  // The problem's ensemble (problem.robustness) drawn from `seed`; scenario 0 is `nominal` itself, or
  // its copy with the goal's soft limits scaled by robustness.goal_margin when that is below 1.
  RobustObjective(const MotionObjective& nominal, unsigned long long seed);
  // Given scenarios, with the problem's own goal limits (a check); with include_nominal world 0 is
  // `nominal` and `scenarios` follow it.
  RobustObjective(const MotionObjective& nominal, std::vector<Scenario> scenarios, bool include_nominal);
  ~RobustObjective();

  // The K worlds of the ensemble.
  int size() const { return static_cast<int>(scenarios_.size()); }
  const MotionObjective& nominal() const { return *worlds_[0]; }
  // World k < totalWorlds(): the ensemble's K first, then the ramped worlds of the curriculum's lower
  // levels (levelWorld).
  const MotionObjective& world(int k) const { return *worlds_[k]; }
  int totalWorlds() const { return static_cast<int>(worlds_.size()); }
  // The index in world() of the k-th world of the curriculum's level `level` (curriculumWorlds): with
  // RobustnessSettings::curriculum_ramp, the k-th scenario scaled to level / top_level below the top
  // level; otherwise, and for the nominal world, k itself.
  int levelWorld(int level, int k) const;
  const Scenario& scenario(int k) const { return scenarios_[k]; }
  const RobustnessSettings& settings() const { return settings_; }
  // Each world's objective is at least w_t t_m (1/S without its torque and speed terms, P >= 0).
  double floor(const VecX& gene) const;

 private:
  struct World;
  const MotionObjective& nominal_;
  RobustnessSettings settings_;
  std::vector<Scenario> scenarios_;
  std::vector<std::unique_ptr<World>> owned_;
  std::vector<const MotionObjective*> worlds_;
  std::vector<int> level_offset_;  // per curriculum level: where its ramped worlds 1.. start, or -1
  void build(bool include_nominal, double goal_margin);
  void addWorld(const Scenario& s, double goal_margin);
  void buildRamp(double goal_margin);
};

// A gene's robust score and feasibility from its objectives in all K worlds and how many of them
// were feasible (rollouts = K).
Evaluation combineWorlds(const RobustnessSettings& settings, int K, const std::vector<double>& f, int feasible);
// The same from every world's rollout (K = worlds.size()).
Evaluation combineWorlds(const RobustnessSettings& settings, const std::vector<RolloutTerms>& worlds);

// Of candidate genes, each rolled out in the same K worlds (candidates[i][k]), the index of the one
// feasible in the most worlds, the lowest robust score among those; the first on a tie. Stage 1's
// answer among its levels' bests: under `mean` one world stopped by a collision (about 1e8) outweighs
// eleven that reach the goal, so the lowest score alone would pick a motion that fails gently in
// every world over one that reaches most of them (docs/robustness.md).
// With held_out_feasible (one count per candidate: the worlds it is feasible in among held-out ones
// that no search saw), that count comes first: a search fits the worlds it meets, and a gene that
// gained a planning world by losing slack everywhere else loses it there.
int mostWorldsFeasible(const RobustnessSettings& settings, const std::vector<std::vector<RolloutTerms>>& candidates,
                       const std::vector<long>& held_out_feasible = {});
// That order on two answers rolled out in the same worlds, as (worlds feasible, score) pairs: whether
// the first is feasible in more of them, or in as many at a lower score. Stage 2 decides by it too.
inline bool ranksBefore(long feasible_a, double f_a, long feasible_b, double f_b) {
  return feasible_a > feasible_b || (feasible_a == feasible_b && f_a < f_b);
}
// How many of a gene's rollouts, one per world, are feasible.
long feasibleWorlds(const std::vector<RolloutTerms>& worlds);

// The worlds scored at each level of the curriculum (RobustnessSettings::curriculum) of K worlds:
// 1, 2, 4, ... below K, then K; {K} without a curriculum.
std::vector<int> curriculumWorlds(const RobustnessSettings& settings, int K);

// The seed of the problem's ensemble for a search seed (robustness.seed when set).
unsigned long long ensembleSeed(const Problem& problem, unsigned long long search_seed);
// The seed of the held-out worlds (RobustnessSettings::held_out) of an ensemble drawn from
// `ensemble_seed`: never the ensemble's, nor a robustness check's (freshSeed).
unsigned long long heldOutSeed(unsigned long long ensemble_seed);

// One rollout of the batch: gene `gene` in world `world`.
struct WorldTask {
  int gene = 0, world = 0;
};
// Evaluates tasks of the batch `genes` into out (resized to tasks.size()), each its world's
// Evaluation (rollouts = 1).
using TaskFunction = std::function<void(const std::vector<VecX>& genes, const std::vector<WorldTask>& tasks,
                                        std::vector<Evaluation>& out)>;

struct RacingOptions {
  bool racing = true;
  double keep = 0.3;  // the fraction of a batch whose robust scores must be exact
};

// Robust scores of genes (out[i].rollouts: how many worlds gene i was rolled out in) over the
// objective's first `worlds` worlds (0: all; a curriculum's level uses fewer). A gene stopped by
// racing gets the lower bound of its score, which ranks it below the batch's best `keep` fraction,
// and is infeasible.
// `level`: the curriculum's level whose worlds these are (RobustObjective::levelWorld); -1: the
// ensemble's own.
void evaluateBatch(const RobustObjective& objective, const std::vector<VecX>& genes, const TaskFunction& run,
                   const RacingOptions& options, std::vector<Evaluation>& out, int worlds = 0, int level = -1);
// The same for any K worlds: floor(i) bounds every world's objective of gene i from below.
void evaluateBatch(const RobustnessSettings& settings, int K, const std::function<double(int gene)>& floor,
                   const std::vector<VecX>& genes, const TaskFunction& run, const RacingOptions& options,
                   std::vector<Evaluation>& out);

}  // namespace simplan

#pragma once
// Stage 2: Ipopt refines stage-1 genes over the same parameterization (docs/refine.md). The NLP
// minimizes 1/S + W_f P_f of smoothed rollouts subject to smooth constraints standing for the
// other penalty terms (SmoothTerms), with finite-difference derivatives whose stencils run in
// parallel on the thread pool, in a trust region around the current gene. With an ensemble every
// function is the mean over stage 1's K worlds (common random numbers: the same worlds for every
// point), a randomized smoothing of the nominal one. Every point Ipopt steps to is simulated again
// with the exact contact law and scored as stage 1 scores it (the ensemble's robust score); the first
// of them in stage 1's order (feasible in more worlds, then the lower score: ranksBefore) replaces the
// current gene only if it comes before it there, and a rejected round halves the trust region.
#include <memory>
#include <vector>

#include "simplan/nlp.hpp"
#include "simplan/objective.hpp"
#include "simplan/robust_objective.hpp"
#include "simplan/search.hpp"
#include "simplan/thread_pool.hpp"

namespace simplan {

struct RefineOptions {
  int threads = 0;       // 0: all hardware threads
  bool progress = true;  // a line on stderr per seed
  // Ipopt settings; defaults from the problem's `refine` section (refineOptionsOf()).
  NlpOptions nlp;
  double trust_region = 0.01;  // initial box half-width around each seed, in the unit gene box
  double trust_region_max = 0.08;  // an accepted round doubles the box, up to this
  int rounds = 40;             // Ipopt solves per seed (each in the trust region of the current gene)
  // Wall budget of the whole call, 0: none. The seeds are refined in order, each with all the time
  // left (and at most nlp.max_seconds), so the time a seed does not use (its trust region shrank
  // below the difference stencil, or its rounds ran out) goes to the next; the first always runs.
  double max_seconds = 0;
};

// Stage 2's worlds, the nominal objective alone or every world of an ensemble, and their rollouts on
// a thread pool whose workers each own a smoothed and an exact SimData per world.
class RefineWorlds {
 public:
  RefineWorlds(const MotionObjective& nominal, int threads);
  // The ensemble's K worlds (world(0..K-1) of the objective, world 0 with its goal margin).
  RefineWorlds(const RobustObjective& ensemble, int threads);

  int size() const { return static_cast<int>(worlds_.size()); }
  const MotionObjective& world(int k) const { return *worlds_[k]; }
  // A gene's exact rollouts, one per world, and the score stage 1 gives them: the ensemble's
  // aggregate and feasibility rule, or with one world its own objective and feasibility.
  struct Exact {
    Evaluation score;
    std::vector<RolloutTerms> worlds;
  };
  // One parallel batch: for each of smooth_genes the mean over the worlds of its smoothed terms, and
  // for each of exact_genes its exact score. Every rollout is a task of its own, so a stencil of 2n
  // genes in K worlds keeps every thread busy.
  void evaluate(const std::vector<VecX>& smooth_genes, std::vector<SmoothTerms>& smooth,
                const std::vector<VecX>& exact_genes, std::vector<Exact>& exact);
  SmoothTerms smooth(const VecX& gene);
  Exact exact(const VecX& gene);

 private:
  std::vector<const MotionObjective*> worlds_;
  const RobustnessSettings* settings_ = nullptr;  // null: one world, scored as itself
  ThreadPool pool_;
  std::vector<std::vector<std::unique_ptr<SimData>>> smooth_data_, exact_data_;  // [worker][world]
  void makeData();
};

// The mean of per-world smoothed terms (every field, each constraint on its own).
SmoothTerms meanSmoothTerms(const std::vector<SmoothTerms>& worlds);

struct RefineRound {
  double radius = 0;
  std::string status;
  int iterations = 0;
  long rollouts = 0;
  double smooth_before = 0, smooth_after = 0;  // SmoothTerms::objective
  // Exact scores (RefineWorlds::Exact::score.f): of Ipopt's final point, and of the round's candidate.
  double exact_final = 0;
  double exact_after = 0;
  long feasible_final = 0, feasible_after = 0; // the worlds in which each is feasible
  // The candidate is an earlier iterate, before the final point in stage 1's order (ranksBefore:
  // feasible in more worlds, then the lower score); it is accepted when it comes before the current gene.
  bool from_iterate = false;
  bool accepted = false;
};

struct SeedRefinement {
  VecX gene_before, gene_after;            // after: the last accepted gene (the seed when none was)
  Evaluation score_before, score_after;    // the exact score stage 2 decides on (RefineWorlds::Exact)
  RolloutTerms exact_before, exact_after;  // world 0's exact rollout
  std::vector<RolloutTerms> worlds_after;  // every world's exact rollout of gene_after
  long feasible_before = 0, feasible_after = 0;  // the worlds in which each gene is feasible
  SmoothTerms smooth_before, smooth_after; // the mean over the worlds
  NlpSummary nlp;                          // the last Ipopt solve
  std::vector<RefineRound> rounds;
  int iterations = 0;                      // over all rounds
  long rollouts = 0;
  double seconds = 0;
  bool accepted = false;                   // gene_after comes before gene_before (ranksBefore)
};

struct RefineResult {
  std::vector<SeedRefinement> seeds;
  int worlds = 1;         // the worlds every function and score was taken over
  int best = -1;          // index of the seed whose final gene (after, if accepted) comes first (ranksBefore)
  VecX best_gene;
  Evaluation best_score;
  RolloutTerms best_terms;               // world 0's
  std::vector<RolloutTerms> best_worlds; // every world's
  long rollouts = 0;
  double wall_seconds = 0;
};

RefineOptions refineOptionsOf(const Problem& problem);
// Stage 2 in the given worlds (options.threads is the worlds' own pool's).
RefineResult refine(RefineWorlds& worlds, const std::vector<VecX>& seeds, const RefineOptions& options);
// On the nominal objective alone, and on every world of an ensemble.
RefineResult refine(const MotionObjective& objective, const std::vector<VecX>& seeds, const RefineOptions& options);
RefineResult refine(const RobustObjective& objective, const std::vector<VecX>& seeds, const RefineOptions& options);

}  // namespace simplan

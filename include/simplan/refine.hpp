#pragma once
// Stage 2: Ipopt refines stage-1 genes over the same parameterization (docs/refine.md). The NLP
// minimizes 1/S + W_f P_f of a smoothed rollout subject to smooth constraints standing for the
// other penalty terms (SmoothTerms), with finite-difference derivatives whose stencils run in
// parallel on the thread pool, in a trust region around the current gene. Every point Ipopt steps to
// is simulated again with the exact contact law and scored with the exact objective; the best of
// them replaces the current gene only if it beats it there, and a rejected round halves the trust
// region.
#include <vector>

#include "simplan/nlp.hpp"
#include "simplan/objective.hpp"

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

struct RefineRound {
  double radius = 0;
  std::string status;
  int iterations = 0;
  long rollouts = 0;
  double smooth_before = 0, smooth_after = 0;  // SmoothTerms::objective
  double exact_final = 0;                      // exact objective of Ipopt's final point
  double exact_after = 0;                      // exact objective of the round's candidate
  bool from_iterate = false;                   // the candidate is an earlier iterate, better than the final point
  bool accepted = false;
};

struct SeedRefinement {
  VecX gene_before, gene_after;            // after: the last accepted gene (the seed when none was)
  RolloutTerms exact_before, exact_after;
  SmoothTerms smooth_before, smooth_after;
  NlpSummary nlp;                          // the last Ipopt solve
  std::vector<RefineRound> rounds;
  int iterations = 0;                      // over all rounds
  long rollouts = 0;
  double seconds = 0;
  bool accepted = false;                   // exact_after beats exact_before
};

struct RefineResult {
  std::vector<SeedRefinement> seeds;
  int best = -1;          // index of the seed whose final gene (after, if accepted) scores best
  VecX best_gene;
  RolloutTerms best_terms;
  long rollouts = 0;
  double wall_seconds = 0;
};

RefineOptions refineOptionsOf(const Problem& problem);
RefineResult refine(const MotionObjective& objective, const std::vector<VecX>& seeds, const RefineOptions& options);

}  // namespace simplan

#pragma once
// Stage 2: Ipopt refines stage-1 genes over the same parameterization (docs/refine.md). The NLP
// minimizes the score 1/S of a smoothed rollout subject to smooth constraints standing for the
// penalty terms (SmoothTerms), with finite-difference derivatives whose stencils run in parallel on
// the thread pool. Every result is simulated again with the exact contact law and scored with the
// exact objective; it replaces its seed only if it beats it there.
#include <vector>

#include "simplan/nlp.hpp"
#include "simplan/objective.hpp"

namespace simplan {

struct RefineOptions {
  int threads = 0;       // 0: all hardware threads
  bool progress = true;  // a line on stderr per seed
  // Ipopt settings; defaults from the problem's `refine` section (refineOptionsOf()).
  NlpOptions nlp;
};

struct SeedRefinement {
  VecX gene_before, gene_after;
  RolloutTerms exact_before, exact_after;
  SmoothTerms smooth_before, smooth_after;
  NlpSummary nlp;
  bool accepted = false;  // exact_after beats exact_before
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

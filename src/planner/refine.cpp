#include "simplan/refine.hpp"

#include <chrono>
#include <cstdio>
#include <limits>

#include "simplan/thread_pool.hpp"

namespace simplan {

RefineOptions refineOptionsOf(const Problem& p) {
  RefineOptions o;
  o.nlp.max_iterations = p.refine.max_iterations;
  o.nlp.tolerance = p.refine.tolerance;
  o.nlp.fd_step = p.refine.fd_step;
  o.nlp.central = p.refine.central;
  o.nlp.max_seconds = p.refine.max_seconds;
  o.trust_region = p.refine.trust_region;
  o.trust_region_max = p.refine.trust_region_max;
  o.rounds = p.refine.rounds;
  return o;
}

RefineResult refine(const MotionObjective& obj, const std::vector<VecX>& seeds, const RefineOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  ThreadPool pool(o.threads);
  const auto smooth = perWorker(pool, [&] { return obj.makeSmoothRolloutData(); });
  const auto exact = perWorker(pool, [&] { return obj.makeRolloutData(); });
  RefineResult result;

  const auto since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  };
  for (size_t k = 0; k < seeds.size(); ++k) {
    if (k > 0 && o.max_seconds > 0 && since(t0) >= o.max_seconds) break;
    // This seed's budget: what is left of the call's, at most the per-seed one (0: none).
    double seed_budget = o.nlp.max_seconds;
    if (o.max_seconds > 0) {
      const double left = std::max(1e-3, o.max_seconds - since(t0));  // 0 would mean no limit
      seed_budget = seed_budget > 0 ? std::min(seed_budget, left) : left;
    }
    const auto seed_t0 = std::chrono::steady_clock::now();
    SeedRefinement sr;
    sr.gene_before = sr.gene_after = seeds[k];
    sr.exact_before = sr.exact_after = obj.evaluate(seeds[k], *exact[0]);
    sr.smooth_before = sr.smooth_after = obj.evaluateSmooth(seeds[k], *smooth[0]);
    result.rollouts += 2;
    double radius = o.trust_region;
    for (int round = 0; round < o.rounds; ++round) {
      const double used = since(seed_t0);
      if (seed_budget > 0 && used >= seed_budget) break;
      if (radius < 4 * o.nlp.fd_step) break;  // a box this small is all finite-difference stencil
      // Ipopt works in a box around the current gene, y in [0, 1]^n mapped to [lo, hi]: the smoothed
      // law matches the exact one only near a motion the exact simulator has checked (self-collision,
      // which only counts, is not in it at all), and the re-check decides. A constraint the current
      // gene already violates is relaxed to its value there (the smoothed limits are the soft ones,
      // which a feasible motion of the exact objective may exceed a little), so that Ipopt starts
      // feasible and spends its iterations on the objective.
      const VecX& center = sr.gene_after;
      const VecX lo = (center.array() - radius).max(0.0).matrix();
      const VecX hi = (center.array() + radius).min(1.0).matrix();
      const VecX span = (hi - lo).cwiseMax(1e-12);
      const auto toGene = [&](const VecX& y) -> VecX { return lo + y.cwiseProduct(span); };
      const VecX g_allow = sr.smooth_after.g.cwiseMax(0.0);
      long round_rollouts = 0;
      // A single point is one of Ipopt's iterates or line-search trials (a stencil comes as 2n): its
      // exact rollout runs beside the smoothed one, on a thread that would otherwise wait, and the
      // round's candidate is the best exact point Ipopt visited, not only its last. The smoothed
      // objective is a stand-in whose minimum need not be the exact one's.
      VecX probe_best;
      RolloutTerms probe_best_terms;
      probe_best_terms.objective = std::numeric_limits<double>::infinity();
      const NlpBatchFunction f = [&](const std::vector<VecX>& y, std::vector<VecX>& out) {
        out.assign(y.size(), VecX());
        const int n = static_cast<int>(y.size()), items = n == 1 ? 2 : n;
        RolloutTerms probe;
        pool.parallelFor(items, [&](int i, int w) {
          const VecX gene = toGene(y[i == n ? 0 : i]);
          if (i == n) {
            probe = obj.evaluate(gene, *exact[w]);
            return;
          }
          const SmoothTerms t = obj.evaluateSmooth(gene, *smooth[w]);
          out[i].resize(1 + SmoothTerms::kCount);
          out[i][0] = t.objective;
          out[i].tail(SmoothTerms::kCount) = t.g - g_allow;
        });
        round_rollouts += items;
        if (n == 1 && probe.objective < probe_best_terms.objective) {
          probe_best = toGene(y[0]);
          probe_best_terms = probe;
        }
      };
      NlpOptions nlp = o.nlp;
      nlp.fd_step = o.nlp.fd_step / span.maxCoeff();  // the same step in gene units where the box is whole
      if (seed_budget > 0) nlp.max_seconds = seed_budget - used;
      sr.nlp = minimizeNlp(obj.dim(), SmoothTerms::kCount, f, (center - lo).cwiseQuotient(span), nlp);
      sr.nlp.x = toGene(sr.nlp.x);
      RefineRound rr;
      rr.radius = radius;
      rr.status = sr.nlp.status;
      rr.iterations = sr.nlp.iterations;
      rr.smooth_before = sr.smooth_after.objective;
      RolloutTerms t = obj.evaluate(sr.nlp.x, *exact[0]);
      round_rollouts += 1;
      rr.exact_final = t.objective;
      VecX candidate = sr.nlp.x;
      if (probe_best_terms.objective < t.objective) {
        candidate = probe_best;
        t = probe_best_terms;
        rr.from_iterate = true;
      }
      rr.exact_after = t.objective;
      rr.rollouts = round_rollouts;
      rr.accepted = t.objective < sr.exact_after.objective;
      if (rr.accepted) {
        radius = std::max(radius, std::min(2 * radius, o.trust_region_max));
        sr.gene_after = candidate;
        sr.exact_after = t;
        sr.smooth_after = obj.evaluateSmooth(sr.gene_after, *smooth[0]);
        rr.rollouts += 1;
      } else {
        radius /= 2;
      }
      rr.smooth_after = rr.accepted ? sr.smooth_after.objective : std::numeric_limits<double>::quiet_NaN();
      sr.iterations += rr.iterations;
      sr.rollouts += rr.rollouts;
      result.rollouts += rr.rollouts;
      if (o.progress)
        std::fprintf(stderr, "refine seed %zu/%zu round %d (radius %.3g): %s after %d iterations, %ld rollouts; "
                     "exact objective %.4g -> %.4g (%s)\n",
                     k + 1, seeds.size(), round + 1, rr.radius, rr.status.c_str(), rr.iterations, rr.rollouts,
                     sr.exact_before.objective, t.objective, rr.accepted ? "accepted" : "rejected");
      sr.rounds.push_back(rr);
    }
    sr.accepted = sr.exact_after.objective < sr.exact_before.objective;
    sr.seconds = since(seed_t0);
    const RolloutTerms& final_terms = sr.accepted ? sr.exact_after : sr.exact_before;
    if (result.best < 0 || final_terms.objective < result.best_terms.objective) {
      result.best = static_cast<int>(k);
      result.best_terms = final_terms;
      result.best_gene = sr.accepted ? sr.gene_after : sr.gene_before;
    }
    result.seeds.push_back(std::move(sr));
  }
  result.wall_seconds = since(t0);
  return result;
}

}  // namespace simplan

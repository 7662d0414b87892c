#include "simplan/refine.hpp"

#include <chrono>
#include <cstdio>

#include "simplan/thread_pool.hpp"

namespace simplan {

RefineOptions refineOptionsOf(const Problem& p) {
  RefineOptions o;
  o.nlp.max_iterations = p.refine.max_iterations;
  o.nlp.tolerance = p.refine.tolerance;
  o.nlp.fd_step = p.refine.fd_step;
  o.nlp.central = p.refine.central;
  o.nlp.max_seconds = p.refine.max_seconds;
  return o;
}

RefineResult refine(const MotionObjective& obj, const std::vector<VecX>& seeds, const RefineOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  ThreadPool pool(o.threads);
  std::vector<std::unique_ptr<SimData>> smooth, exact;
  for (int w = 0; w < pool.size(); ++w) smooth.push_back(obj.makeSmoothRolloutData());
  exact.push_back(obj.makeRolloutData());
  RefineResult result;

  const NlpBatchFunction f = [&](const std::vector<VecX>& x, std::vector<VecX>& out) {
    out.assign(x.size(), VecX());
    pool.parallelFor(static_cast<int>(x.size()), [&](int i, int w) {
      const SmoothTerms t = obj.evaluateSmooth(x[i], *smooth[w]);
      out[i].resize(1 + SmoothTerms::kCount);
      out[i][0] = t.inv_score;
      out[i].tail(SmoothTerms::kCount) = t.g;
    });
    result.rollouts += static_cast<long>(x.size());
  };

  for (size_t k = 0; k < seeds.size(); ++k) {
    SeedRefinement sr;
    sr.gene_before = seeds[k];
    sr.exact_before = obj.evaluate(seeds[k], *exact[0]);
    sr.smooth_before = obj.evaluateSmooth(seeds[k], *smooth[0]);
    sr.nlp = minimizeNlp(obj.dim(), SmoothTerms::kCount, f, seeds[k], o.nlp);
    sr.gene_after = sr.nlp.x;
    sr.smooth_after = obj.evaluateSmooth(sr.gene_after, *smooth[0]);
    sr.exact_after = obj.evaluate(sr.gene_after, *exact[0]);
    result.rollouts += 4;
    sr.accepted = sr.exact_after.objective < sr.exact_before.objective;
    if (o.progress)
      std::fprintf(stderr, "refine seed %zu/%zu: %s after %d iterations, %ld rollouts; exact objective %.4g -> %.4g (%s), "
                   "smoothed 1/S %.4g -> %.4g\n",
                   k + 1, seeds.size(), sr.nlp.status.c_str(), sr.nlp.iterations, sr.nlp.evaluations,
                   sr.exact_before.objective, sr.exact_after.objective, sr.accepted ? "accepted" : "kept the seed",
                   sr.smooth_before.inv_score, sr.smooth_after.inv_score);
    const RolloutTerms& final_terms = sr.accepted ? sr.exact_after : sr.exact_before;
    if (result.best < 0 || final_terms.objective < result.best_terms.objective) {
      result.best = static_cast<int>(k);
      result.best_terms = final_terms;
      result.best_gene = sr.accepted ? sr.gene_after : sr.gene_before;
    }
    result.seeds.push_back(std::move(sr));
  }
  result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace simplan

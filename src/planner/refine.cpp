#include "simplan/refine.hpp"

#include <chrono>
#include <cstdio>
#include <limits>
#include <string>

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

RefineWorlds::RefineWorlds(const MotionObjective& nominal, int threads) : pool_(threads) {
  worlds_.push_back(&nominal);
  makeData();
}

RefineWorlds::RefineWorlds(const RobustObjective& ensemble, int threads) : pool_(threads) {
  for (int k = 0; k < ensemble.size(); ++k) worlds_.push_back(&ensemble.world(k));
  if (ensemble.size() > 1) settings_ = &ensemble.settings();
  makeData();
}

void RefineWorlds::makeData() {
  smooth_data_.resize(pool_.size());
  exact_data_.resize(pool_.size());
  // Each worker allocates its own (thread_pool.hpp says why).
  pool_.forEachWorker([&](int w) {
    for (const MotionObjective* o : worlds_) {
      smooth_data_[w].push_back(o->makeSmoothRolloutData());
      exact_data_[w].push_back(o->makeRolloutData());
    }
  });
}

SmoothTerms meanSmoothTerms(const std::vector<SmoothTerms>& worlds) {
  SmoothTerms m;
  if (worlds.empty()) return m;
  for (const SmoothTerms& t : worlds) {
    m.objective += t.objective;
    m.P_f += t.P_f;
    m.P_r += t.P_r;
    m.inv_score += t.inv_score;
    m.g += t.g;
  }
  const double n = static_cast<double>(worlds.size());
  m.objective /= n;
  m.P_f /= n;
  m.P_r /= n;
  m.inv_score /= n;
  m.g /= n;
  return m;
}

void RefineWorlds::evaluate(const std::vector<VecX>& smooth_genes, std::vector<SmoothTerms>& smooth,
                            const std::vector<VecX>& exact_genes, std::vector<Exact>& exact) {
  const int K = size(), ns = static_cast<int>(smooth_genes.size()), ne = static_cast<int>(exact_genes.size());
  std::vector<SmoothTerms> s(static_cast<size_t>(ns) * K);
  exact.assign(ne, Exact{});
  for (Exact& e : exact) e.worlds.resize(K);
  // Task i: smoothed (gene i / K, world i % K), then exact ones. Each writes its own slot, and the
  // means below sum them in a fixed order, so the result does not depend on the thread count.
  pool_.parallelFor((ns + ne) * K, [&](int i, int w) {
    const int k = i % K;
    if (i < ns * K) s[i] = worlds_[k]->evaluateSmooth(smooth_genes[i / K], *smooth_data_[w][k]);
    else exact[(i - ns * K) / K].worlds[k] = worlds_[k]->evaluate(exact_genes[(i - ns * K) / K], *exact_data_[w][k]);
  });
  smooth.resize(ns);
  for (int g = 0; g < ns; ++g)
    smooth[g] = meanSmoothTerms(std::vector<SmoothTerms>(s.begin() + g * K, s.begin() + (g + 1) * K));
  for (Exact& e : exact)
    e.score = settings_ ? combineWorlds(*settings_, e.worlds) : Evaluation{e.worlds[0].objective, e.worlds[0].feasible, 1};
}

SmoothTerms RefineWorlds::smooth(const VecX& gene) {
  std::vector<SmoothTerms> s;
  std::vector<Exact> e;
  evaluate({gene}, s, {}, e);
  return s[0];
}

RefineWorlds::Exact RefineWorlds::exact(const VecX& gene) {
  std::vector<SmoothTerms> s;
  std::vector<Exact> e;
  evaluate({}, s, {gene}, e);
  return e[0];
}

RefineResult refine(const MotionObjective& obj, const std::vector<VecX>& seeds, const RefineOptions& o) {
  RefineWorlds worlds(obj, o.threads);
  return refine(worlds, seeds, o);
}

RefineResult refine(const RobustObjective& obj, const std::vector<VecX>& seeds, const RefineOptions& o) {
  RefineWorlds worlds(obj, o.threads);
  return refine(worlds, seeds, o);
}

namespace {

// Stage 1's order on answers (ranksBefore): feasible in more of the worlds, then the lower score. By
// the score alone, one world stopped by a collision outweighs several that reach the goal.
bool comesBefore(const RefineWorlds::Exact& a, const RefineWorlds::Exact& b) {
  return ranksBefore(feasibleWorlds(a.worlds), a.score.f, feasibleWorlds(b.worlds), b.score.f);
}

}  // namespace

RefineResult refine(RefineWorlds& worlds, const std::vector<VecX>& seeds, const RefineOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const int K = worlds.size();
  RefineResult result;
  result.worlds = K;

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
    {
      std::vector<SmoothTerms> s;
      std::vector<RefineWorlds::Exact> e;
      worlds.evaluate({seeds[k]}, s, {seeds[k]}, e);
      sr.smooth_before = sr.smooth_after = s[0];
      sr.score_before = sr.score_after = e[0].score;
      sr.exact_before = sr.exact_after = e[0].worlds[0];
      sr.worlds_after = e[0].worlds;
      sr.feasible_before = sr.feasible_after = feasibleWorlds(e[0].worlds);
    }
    result.rollouts += 2 * K;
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
      RefineWorlds::Exact probe_best_terms;
      probe_best_terms.score.f = std::numeric_limits<double>::infinity();
      const NlpBatchFunction f = [&](const std::vector<VecX>& y, std::vector<VecX>& out) {
        const int n = static_cast<int>(y.size());
        std::vector<VecX> genes(n);
        for (int i = 0; i < n; ++i) genes[i] = toGene(y[i]);
        std::vector<SmoothTerms> s;
        std::vector<RefineWorlds::Exact> probe;
        worlds.evaluate(genes, s, n == 1 ? genes : std::vector<VecX>{}, probe);
        out.assign(n, VecX());
        for (int i = 0; i < n; ++i) {
          out[i].resize(1 + SmoothTerms::kCount);
          out[i][0] = s[i].objective;
          out[i].tail(SmoothTerms::kCount) = s[i].g - g_allow;
        }
        round_rollouts += static_cast<long>(n + probe.size()) * K;
        if (n == 1 && comesBefore(probe[0], probe_best_terms)) {
          probe_best = genes[0];
          probe_best_terms = probe[0];
        }
      };
      NlpOptions nlp = o.nlp;
      nlp.fd_step = o.nlp.fd_step / span.maxCoeff();  // the same step in gene units where the box is whole
      if (seed_budget > 0) nlp.max_seconds = seed_budget - used;
      sr.nlp = minimizeNlp(static_cast<int>(center.size()), SmoothTerms::kCount, f, (center - lo).cwiseQuotient(span), nlp);
      sr.nlp.x = toGene(sr.nlp.x);
      RefineRound rr;
      rr.radius = radius;
      rr.status = sr.nlp.status;
      rr.iterations = sr.nlp.iterations;
      rr.smooth_before = sr.smooth_after.objective;
      RefineWorlds::Exact t = worlds.exact(sr.nlp.x);
      round_rollouts += K;
      rr.exact_final = t.score.f;
      rr.feasible_final = feasibleWorlds(t.worlds);
      VecX candidate = sr.nlp.x;
      if (comesBefore(probe_best_terms, t)) {
        candidate = probe_best;
        t = probe_best_terms;
        rr.from_iterate = true;
      }
      rr.exact_after = t.score.f;
      rr.feasible_after = feasibleWorlds(t.worlds);
      rr.rollouts = round_rollouts;
      rr.accepted = ranksBefore(rr.feasible_after, t.score.f, sr.feasible_after, sr.score_after.f);
      if (rr.accepted) {
        radius = std::max(radius, std::min(2 * radius, o.trust_region_max));
        sr.gene_after = candidate;
        sr.score_after = t.score;
        sr.exact_after = t.worlds[0];
        sr.worlds_after = t.worlds;
        sr.feasible_after = rr.feasible_after;
        sr.smooth_after = worlds.smooth(sr.gene_after);
        rr.smooth_after = sr.smooth_after.objective;
        rr.rollouts += K;
      } else {
        radius /= 2;
        rr.smooth_after = std::numeric_limits<double>::quiet_NaN();
      }
      sr.iterations += rr.iterations;
      sr.rollouts += rr.rollouts;
      result.rollouts += rr.rollouts;
      if (o.progress)
        std::fprintf(stderr, "refine seed %zu/%zu round %d (radius %.3g): %s after %d iterations, %ld rollouts; "
                     "exact %s %.4g -> %.4g, feasible in %ld -> %ld of %d (%s)\n",
                     k + 1, seeds.size(), round + 1, rr.radius, rr.status.c_str(), rr.iterations, rr.rollouts,
                     K > 1 ? ("robust objective over " + std::to_string(K) + " worlds").c_str() : "objective",
                     sr.score_before.f, t.score.f, sr.feasible_before, rr.feasible_after, K,
                     rr.accepted ? "accepted" : "rejected");
      sr.rounds.push_back(rr);
    }
    sr.accepted = ranksBefore(sr.feasible_after, sr.score_after.f, sr.feasible_before, sr.score_before.f);
    sr.seconds = since(seed_t0);
    // gene_after, score_after and worlds_after are the seed's when nothing was accepted.
    if (result.best < 0 ||
        ranksBefore(sr.feasible_after, sr.score_after.f, feasibleWorlds(result.best_worlds), result.best_score.f)) {
      result.best = static_cast<int>(k);
      result.best_score = sr.score_after;
      result.best_terms = sr.exact_after;
      result.best_worlds = sr.worlds_after;
      result.best_gene = sr.gene_after;
    }
    result.seeds.push_back(std::move(sr));
  }
  result.wall_seconds = since(t0);
  return result;
}

}  // namespace simplan

// simplan bench rollouts: rollouts/s of one problem on 1 thread and on N threads, measured
// alternately in one run (medians), over one fixed set of random genes; under mpirun, 1 rank of 1
// thread against K ranks of N threads.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <random>

#include "cli/commands.hpp"
#include "simplan/error.hpp"
#include "simplan/mpi_evaluator.hpp"
#include "simplan/objective.hpp"
#include "simplan/thread_pool.hpp"

namespace simplan::cli {

namespace {

std::vector<VecX> randomGenes(int count, int dim) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<VecX> genes(count, VecX(dim));
  for (auto& g : genes)
    for (int i = 0; i < g.size(); ++i) g[i] = u(rng);
  return genes;
}

double medianOf(std::vector<double> x) {
  std::sort(x.begin(), x.end());
  return x[x.size() / 2];
}

// Under mpirun -np K: the same genes on rank 0 alone with 1 thread, then spread over the K ranks with
// --threads each, as plan spreads a generation (MpiEvaluator), alternately, medians. While rank 0
// measures alone the other ranks sleep in their wait.
int benchRolloutsMpi(const BenchRolloutsArgs& args, const MotionObjective& obj, MpiEvaluator& mpi) {
  ThreadPool one(1), many(args.threads);
  const auto data = perWorker(many, [&] { return obj.makeRolloutData(); });
  const BatchFunction local = [&](const std::vector<VecX>& x, std::vector<Evaluation>& out) {
    out.assign(x.size(), Evaluation{});
    many.parallelFor(static_cast<int>(x.size()), [&](int i, int w) {
      const RolloutTerms t = obj.evaluate(x[i], *data[w]);
      out[i] = Evaluation{t.objective, t.feasible};
    });
  };
  if (mpi.rank() > 0) {
    mpi.serve(local);
    return 0;
  }
  const std::vector<VecX> genes = randomGenes(args.genes, obj.dim());
  std::vector<double> alone_f(genes.size()), r1, rk;
  long steps = 0;
  for (int k = 0; k < args.repeats; ++k) {
    auto t0 = std::chrono::steady_clock::now();
    one.parallelFor(static_cast<int>(genes.size()), [&](int i, int) {
      const RolloutTerms t = obj.evaluate(genes[i], *data[0]);
      alone_f[i] = t.objective;
      if (k == 0) steps += t.steps;
    });
    r1.push_back(genes.size() / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    std::vector<Evaluation> out;
    t0 = std::chrono::steady_clock::now();
    mpi.evaluate(genes, out, local);
    rk.push_back(genes.size() / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    for (size_t i = 0; i < genes.size(); ++i)
      if (out[i].f != alone_f[i])
        throw Error("", 0, "", "gene " + std::to_string(i) + " gave another objective across ranks than alone");
  }
  mpi.release();
  const double m1 = medianOf(r1), mk = medianOf(rk);
  const double mean_steps = double(steps) / genes.size();
  if (args.json)
    std::printf("{\"problem\": \"%s\", \"genes\": %d, \"mean_steps\": %.0f, \"ranks\": %d, \"threads_per_rank\": %d, "
                "\"rollouts_per_s_1\": %.2f, \"rollouts_per_s_n\": %.2f, \"ratio\": %.3f}\n",
                obj.problem().path.c_str(), args.genes, mean_steps, mpi.size(), many.size(), m1, mk, mk / m1);
  else
    std::printf("%s: %d random genes (mean %.0f steps each), median of %d\n  1 rank x 1 thread:   %.1f rollouts/s\n"
                "  %d ranks x %d threads: %.1f rollouts/s\n  ratio %.2f (same objectives on every gene)\n",
                obj.problem().path.c_str(), args.genes, mean_steps, args.repeats, m1, mpi.size(), many.size(), mk, mk / m1);
  return 0;
}

}  // namespace

int runBenchRollouts(const BenchRolloutsArgs& args) {
  MpiEvaluator mpi;
  const Model model = loadRobot(robotPathOf(args.problem), {});
  const Problem problem = readProblem(args.problem, model);
  const MotionObjective obj(model, problem);
  if (args.genes < 1 || args.repeats < 1) throw Error("", 0, "--genes", "must be positive");
  if (mpi.size() > 1) return benchRolloutsMpi(args, obj, mpi);
  const std::vector<VecX> genes = randomGenes(args.genes, obj.dim());

  ThreadPool one(1), many(args.threads);
  // Worker 0 is this thread in both pools, so the 1-thread runs use data[0], built here.
  const auto data = perWorker(many, [&] { return obj.makeRolloutData(); });
  long steps = 0;
  auto measure = [&](ThreadPool& pool) {
    std::vector<long> s(genes.size());
    const auto t0 = std::chrono::steady_clock::now();
    pool.parallelFor(static_cast<int>(genes.size()), [&](int i, int w) { s[i] = obj.evaluate(genes[i], *data[w]).steps; });
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    steps = 0;
    for (long x : s) steps += x;
    return genes.size() / dt;
  };
  std::vector<double> r1, rn;
  for (int k = 0; k < args.repeats; ++k) {
    r1.push_back(measure(one));
    rn.push_back(measure(many));
  }
  std::sort(r1.begin(), r1.end());
  std::sort(rn.begin(), rn.end());
  const double m1 = r1[r1.size() / 2], mn = rn[rn.size() / 2];
  if (args.json)
    std::printf("{\"problem\": \"%s\", \"genes\": %d, \"mean_steps\": %.0f, \"threads\": %d, \"rollouts_per_s_1\": %.2f, "
                "\"rollouts_per_s_n\": %.2f, \"ratio\": %.3f}\n",
                problem.path.c_str(), args.genes, double(steps) / genes.size(), many.size(), m1, mn, mn / m1);
  else
    std::printf("%s: %d random genes (mean %.0f steps each), median of %d\n  1 thread:  %.1f rollouts/s (%.0f steps/s)\n"
                "  %d threads: %.1f rollouts/s (%.0f steps/s)\n  ratio %.2f\n",
                problem.path.c_str(), args.genes, double(steps) / genes.size(), args.repeats, m1,
                m1 * steps / genes.size(), many.size(), mn, mn * steps / genes.size(), mn / m1);
  return 0;
}

}  // namespace simplan::cli

// simplan bench rollouts: rollouts/s of one problem on 1 thread and on N threads, measured
// alternately in one run (medians), over one fixed set of random genes.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>

#include "cli/commands.hpp"
#include "simplan/error.hpp"
#include "simplan/objective.hpp"
#include "simplan/thread_pool.hpp"

namespace simplan::cli {

int runBenchRollouts(const BenchRolloutsArgs& args) {
  const Model model = loadRobot(robotPathOf(args.problem), {});
  const Problem problem = readProblem(args.problem, model);
  const MotionObjective obj(model, problem);
  if (args.genes < 1 || args.repeats < 1) throw Error("", 0, "--genes", "must be positive");
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<VecX> genes(args.genes, VecX(obj.dim()));
  for (auto& g : genes)
    for (int i = 0; i < g.size(); ++i) g[i] = u(rng);

  ThreadPool one(1), many(args.threads);
  std::vector<std::unique_ptr<SimData>> data;
  for (int w = 0; w < many.size(); ++w) data.push_back(obj.makeRolloutData());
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

// simplan bench search: every (problem, algorithm, seed) planned for a fixed wall budget; time and
// rollouts to the first feasible motion, best objective at the budget, motion duration.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "simplan/error.hpp"
#include "simplan/planner.hpp"
#include "simplan/problem.hpp"

namespace simplan::cli {

namespace {

}  // namespace

int runBenchSearch(const BenchSearchArgs& args) {
  const std::vector<std::string> problems = args.problems.empty() ? kneeProblems() : args.problems;
  const std::string out = args.out.empty() ? (std::filesystem::temp_directory_path() / "simplan-bench-search").string() : args.out;

  nlohmann::json all = nlohmann::json::array();
  // With --json, stdout carries the JSON alone, so that scripts read it whole; the table goes to stderr.
  FILE* table = args.json ? stderr : stdout;
  std::fprintf(table, "%-18s %-14s %4s %9s %12s %12s %10s %7s\n", "problem", "algorithm", "seed", "feasible", "first_feas_s",
              "first_feas_n", "best", "t_m");
  for (const std::string& path : problems) {
    const Model model = loadRobot(robotPathOf(path), {});
    const Problem problem = readProblem(path, model);
    const MotionObjective objective(model, problem);
    const std::string name = std::filesystem::path(path).stem().string();
    for (const std::string& alg : args.algorithms) {
      std::vector<double> first_s, first_n, best, tm;
      int feasible = 0;
      for (int seed = 1; seed <= args.seeds; ++seed) {
        PlanOptions o;
        o.search = searchOptionsOf(problem);
        o.search.algorithm = alg;
        o.search.seed = seed;
        o.search.budget_seconds = args.budget_seconds;
        o.search.budget_rollouts = 0;
        o.search.stagnation_generations = 0;  // a fixed budget for every algorithm
        if (alg != problem.search.algorithm) o.search.population = 0;
        o.threads = args.threads;
        o.progress = false;
        std::string safe = alg;
        std::replace(safe.begin(), safe.end(), ':', '_');
        o.out_dir = (std::filesystem::path(out) / name / safe / std::to_string(seed)).string();
        std::filesystem::remove_all(o.out_dir);
        const PlanResult r = plan(objective, o);
        const auto& s = r.search;
        // What the search minimized: the robust score over the problem's worlds when it has an ensemble.
        const bool robust_ok = r.worlds > 1 ? r.robust.feasible : r.best.feasible;
        const double robust_f = r.worlds > 1 ? r.robust.f : r.best.objective;
        feasible += robust_ok;
        if (s.first_feasible_seconds >= 0) first_s.push_back(s.first_feasible_seconds), first_n.push_back(s.first_feasible_rollouts);
        best.push_back(robust_f);
        tm.push_back(r.best.duration);
        std::fprintf(table, "%-18s %-14s %4d %9s %12.1f %12ld %10.4g %7.2f\n", name.c_str(), alg.c_str(), seed,
                    robust_ok ? "yes" : "no", s.first_feasible_seconds, s.first_feasible_rollouts, robust_f,
                    r.best.duration);
        std::fflush(table);
        all.push_back({{"problem", name}, {"algorithm", alg}, {"seed", seed}, {"feasible", robust_ok},
                       {"first_feasible_seconds", s.first_feasible_seconds},
                       {"first_feasible_rollouts", s.first_feasible_rollouts}, {"best", robust_f},
                       {"worlds", r.worlds}, {"feasible_worlds", r.feasibleWorlds()},
                       {"nominal_objective", r.best.objective}, {"nominal_feasible", r.best.feasible},
                       {"t_m", r.best.duration}, {"rollouts", s.rollouts}, {"threads", r.threads},
                       {"budget_seconds", args.budget_seconds}});
      }
      std::fprintf(table, "%-18s %-14s %4s %6d/%-2d %12.1f %12.0f %10.4g %7.2f   (medians)\n", name.c_str(), alg.c_str(), "all",
                  feasible, args.seeds, median(first_s), median(first_n), median(best), median(tm));
    }
  }
  if (args.json) std::cout << all.dump(2) << "\n";
  return 0;
}

}  // namespace simplan::cli

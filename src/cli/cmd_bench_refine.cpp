// simplan bench refine: per problem and seed, stage 1 alone for a wall budget against stage 1 for
// half of it and Ipopt for the other half; the exact objective and feasibility of each.
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "simplan/planner.hpp"
#include "simplan/problem.hpp"

namespace simplan::cli {

int runBenchRefine(const BenchRefineArgs& args) {
  const std::vector<std::string> problems = args.problems.empty() ? kneeProblems() : args.problems;
  const std::string out = args.out.empty() ? (std::filesystem::temp_directory_path() / "simplan-bench-refine").string() : args.out;
  nlohmann::json all = nlohmann::json::array();
  // With --json, stdout carries the JSON alone, so that scripts read it whole; the table goes to stderr.
  FILE* table = args.json ? stderr : stdout;
  std::fprintf(table, "%-18s %4s | %-24s | %-24s | %s\n", "problem", "seed", "stage 1 alone", "stage 1 + Ipopt", "improvement");
  for (const std::string& path : problems) {
    const Model model = loadRobot(robotPathOf(path), {});
    const Problem problem = readProblem(path, model);
    const MotionObjective objective(model, problem);
    const std::string name = std::filesystem::path(path).stem().string();
    for (int seed = 1; seed <= args.seeds; ++seed) {
      PlanOptions o;
      o.search = searchOptionsOf(problem);
      o.search.seed = seed;
      o.search.budget_rollouts = 0;
      o.search.stagnation_generations = 0;
      o.threads = args.threads;
      o.progress = false;
      o.search.budget_seconds = args.budget_seconds;
      o.out_dir = (std::filesystem::path(out) / name / std::to_string(seed) / "stage1").string();
      const PlanResult alone = plan(objective, o);

      o.search.budget_seconds = args.budget_seconds / 2;
      o.refine = true;
      // Ipopt gets the other half: the best stage-1 gene first, then the next distinct ones while
      // time is left (a seed stops early once its trust region has shrunk to the stencil).
      o.refine_seeds = SearchSummary::kEliteSize;
      o.refine_options = refineOptionsOf(problem);
      o.refine_options.nlp.max_seconds = 0;
      o.refine_options.max_seconds = args.budget_seconds / 2;
      o.out_dir = (std::filesystem::path(out) / name / std::to_string(seed) / "two_stage").string();
      const PlanResult both = plan(objective, o);
      const double gain = (alone.best.objective - both.best.objective) / alone.best.objective;
      std::fprintf(table, "%-18s %4d | %10.4g %-13s | %10.4g %-13s | %+.1f%%  (%.0f s, %.0f s)\n", name.c_str(), seed,
                  alone.best.objective, alone.best.feasible ? "feasible" : "infeasible", both.best.objective,
                  both.best.feasible ? "feasible" : "infeasible", 100 * gain, alone.search.wall_seconds,
                  both.search.wall_seconds + (both.stage2 ? both.stage2->wall_seconds : 0));
      std::fflush(table);
      all.push_back({{"problem", name}, {"seed", seed}, {"stage1_objective", alone.best.objective},
                     {"stage1_feasible", alone.best.feasible}, {"two_stage_objective", both.best.objective},
                     {"two_stage_feasible", both.best.feasible}, {"half_stage1_objective", both.stage1_best.objective},
                     {"improvement", gain}, {"budget_seconds", args.budget_seconds}});
    }
  }
  if (args.json) std::cout << all.dump(2) << "\n";
  return 0;
}

}  // namespace simplan::cli

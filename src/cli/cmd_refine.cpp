// simplan refine: stage 2 (Ipopt on smoothed rollouts) on the best genes of a planning run.
#include <filesystem>
#include <iostream>

#include "cli/commands.hpp"
#include "cli/run_result.hpp"
#include "simplan/error.hpp"
#include "simplan/planner.hpp"
#include "simplan/problem.hpp"

namespace simplan::cli {

int runRefine(const RefineArgs& args) {
  const std::string problem_path = args.problem.empty() ? runProblem(args.run_dir) : args.problem;
  const Model model = loadRobot(robotPathOf(problem_path), {});
  const Problem problem = readProblem(problem_path, model);
  const MotionObjective objective(model, problem);
  RefineOptions o = refineOptionsOf(problem);
  o.threads = args.threads;
  o.progress = !args.quiet;
  o.max_seconds = args.budget_seconds;
  const int seeds = args.seeds >= 0 ? args.seeds : problem.refine.seeds;
  const RefineRunResult run = refineRun(objective, args.run_dir, args.out, seeds, o);
  const RefineResult& r = run.refine;
  const auto& first = r.seeds.front();
  const char* what = r.worlds > 1 ? "robust objective" : "objective";
  std::cout << "stage 1 best " << what;
  if (r.worlds > 1) std::cout << " over " << r.worlds << " worlds";
  std::cout << " " << first.score_before.f << " (" << (first.score_before.feasible ? "feasible" : "infeasible")
            << "), after Ipopt " << r.best_score.f << " (" << (r.best_score.feasible ? "feasible" : "infeasible") << "), "
            << r.rollouts << " rollouts in " << r.wall_seconds << " s\n";
  if (run.held_out > 0)
    std::cout << "held-out worlds: stage 1's best is feasible in " << run.seed_held_out_feasible << " of "
              << run.held_out << ", stage 2's answer in " << run.answer_held_out_feasible
              << (run.kept_seed ? ": wrote stage 1's best" : ": wrote stage 2's answer") << "\n";
  std::cout << "wrote " << args.out
            << "/result.json, best_trajectory.csv\n";
  return 0;
}

}  // namespace simplan::cli

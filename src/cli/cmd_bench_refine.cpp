// simplan bench refine: per problem and seed, stage 1 alone for a wall budget against stage 1 for
// half of it and Ipopt for the other half (or, with --handover N, stage 1 until its top curriculum
// level held N generations and Ipopt for the rest), on the objective stage 1 optimizes (with an
// ensemble its robust objective over all K worlds), and how each motion fares on 50 fresh worlds
// and in MuJoCo.
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "simplan/planner.hpp"
#include "simplan/problem.hpp"
#include "simplan/robustness_report.hpp"

namespace simplan::cli {

int runBenchRefine(const BenchRefineArgs& args) {
  const std::vector<std::string> problems = args.problems.empty() ? kneeProblems() : args.problems;
  const std::string out = args.out.empty() ? (std::filesystem::temp_directory_path() / "simplan-bench-refine").string() : args.out;
  nlohmann::json all = nlohmann::json::array();
  // With --json, stdout carries the JSON alone, so that scripts read it whole; the table goes to stderr.
  FILE* table = args.json ? stderr : stdout;
  std::fprintf(table, "%-18s %4s | %-34s | %-34s | %s\n", "problem", "seed", "stage 1 alone", "stage 1 + Ipopt",
               "improvement");
  for (const std::string& path : problems) {
    const Model model = loadRobot(robotPathOf(path), {});
    const Problem problem = readProblem(path, model);
    const MotionObjective objective(model, problem);
    const std::string name = std::filesystem::path(path).stem().string();
    const bool ensemble = problem.robustness.scenarios > 1 && problem.robustness.perturbsAnything();
    for (int seed = args.first_seed; seed < args.first_seed + args.seeds; ++seed) {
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

      o.search.budget_seconds = args.handover > 0 ? args.budget_seconds : args.budget_seconds / 2;
      o.refine = true;
      o.refine_after_top_level = args.handover;
      // Ipopt gets the other half (with a handover, what stage 1 left): the best stage-1 gene first,
      // then the next distinct ones while time is left (a seed stops early once its trust region has
      // shrunk to the stencil).
      o.refine_seeds = SearchSummary::kEliteSize;
      o.refine_options = refineOptionsOf(problem);
      o.refine_options.nlp.max_seconds = 0;
      o.refine_options.max_seconds = args.handover > 0 ? 0 : args.budget_seconds / 2;
      o.out_dir = (std::filesystem::path(out) / name / std::to_string(seed) / "two_stage").string();
      const PlanResult both = plan(objective, o);
      // Both motions on the same fresh worlds (a seed neither search used) and in MuJoCo.
      RobustnessCheckOptions co;
      co.run_seed = static_cast<unsigned long long>(seed);
      co.scenarios = args.scenarios;
      co.threads = args.threads;
      co.mujoco = true;
      RobustnessCheck check_alone, check_both;
      if (ensemble) {
        check_alone = checkRobustness(objective, alone.best_gene, co);
        check_both = checkRobustness(objective, both.best_gene, co);
      }
      const auto cell = [&](const PlanResult& r, const RobustnessCheck& c) {
        char buf[96];
        if (ensemble)
          std::snprintf(buf, sizeof buf, "%10.4g %-10s %3.0f%% %s", r.robust.f, r.robust.feasible ? "feasible" : "infeasible",
                        100 * c.success_rate, c.mujoco_run && c.mujoco.reached ? "MuJoCo" : "-");
        else
          std::snprintf(buf, sizeof buf, "%10.4g %-10s", r.robust.f, r.robust.feasible ? "feasible" : "infeasible");
        return std::string(buf);
      };
      const double gain = (alone.robust.f - both.robust.f) / alone.robust.f;
      std::fprintf(table, "%-18s %4d | %-34s | %-34s | %+.1f%%  (%.0f s, %.0f s)\n", name.c_str(), seed,
                   cell(alone, check_alone).c_str(), cell(both, check_both).c_str(), 100 * gain, alone.search.wall_seconds,
                   both.search.wall_seconds + (both.stage2 ? both.stage2->wall_seconds : 0));
      std::fflush(table);
      nlohmann::json row = {{"problem", name}, {"seed", seed}, {"worlds", alone.worlds},
                            {"stage1_objective", alone.robust.f}, {"stage1_feasible", alone.robust.feasible},
                            {"two_stage_objective", both.robust.f}, {"two_stage_feasible", both.robust.feasible},
                            {"half_stage1_objective", both.stage2 && !both.stage2->seeds.empty()
                                                          ? both.stage2->seeds.front().score_before.f
                                                          : both.robust.f},
                            {"improvement", gain}, {"budget_seconds", args.budget_seconds},
                            {"handover", args.handover}, {"two_stage_stage1_stop", both.search.stop_reason},
                            {"two_stage_stage1_seconds", both.search.wall_seconds},
                            {"stage2_ran", both.stage2.has_value()}};
      if (ensemble) {
        row["stage1_success_rate"] = check_alone.success_rate;
        row["two_stage_success_rate"] = check_both.success_rate;
        row["stage1_mujoco_reached"] = check_alone.mujoco_run && check_alone.mujoco.reached;
        row["two_stage_mujoco_reached"] = check_both.mujoco_run && check_both.mujoco.reached;
      }
      all.push_back(row);
    }
  }
  if (args.json) std::cout << all.dump(2) << "\n";
  return 0;
}

}  // namespace simplan::cli

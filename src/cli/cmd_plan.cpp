// simplan plan: stage-1 search of a problem file; writes the run folder (docs/formats.md).
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "simplan/error.hpp"
#include "simplan/mpi_evaluator.hpp"
#include "simplan/planner.hpp"
#include "simplan/problem.hpp"
#include "simplan/thread_pool.hpp"
#include "simplan/recording.hpp"

#include <yaml-cpp/yaml.h>

namespace simplan::cli {

namespace {

namespace fs = std::filesystem;

// With --robot, --from-identification or --nominal: the problem with those changed, written where
// the run's later commands find it (OUT/problem.yaml; other MPI ranks keep a copy of their own), and
// read once here so that a bad file is reported against the file the user wrote. Returns the path to
// plan.
std::string effectiveProblem(const PlanArgs& args, int rank) {
  if (args.robot.empty() && args.from_identification.empty() && !args.nominal) {
    if (args.sigmas >= 0) throw Error("", 0, "--sigmas", "goes with --from-identification");
    return args.problem;
  }
  const Model check_model = loadRobot(args.robot.empty() ? robotPathOf(args.problem) : args.robot, {});
  (void)readProblem(args.problem, check_model);
  YAML::Node root;
  try {
    root = YAML::LoadFile(args.problem);
  } catch (const YAML::Exception& e) {
    throw Error(args.problem, 0, "", e.what());
  }
  const fs::path dir = fs::absolute(fs::path(args.problem)).parent_path();
  const auto absolute = [&](const std::string& p) {
    const fs::path f(p);
    return (f.is_relative() ? dir / f : f).lexically_normal().string();
  };
  root["robot"] = args.robot.empty() ? fs::absolute(robotPathOf(args.problem)).lexically_normal().string()
                                     : fs::absolute(args.robot).lexically_normal().string();
  YAML::Node rob = root["robustness"];
  if (rob && rob["from_identification"]) rob["from_identification"] = absolute(rob["from_identification"].as<std::string>());
  if (!args.from_identification.empty()) {
    if (!rob || !rob.IsMap())
      throw Error(args.problem, 0, "robustness", "missing: --from-identification adds ranges to the problem's robustness section");
    rob["from_identification"] = fs::absolute(args.from_identification).lexically_normal().string();
    if (args.sigmas >= 0) rob["sigmas"] = args.sigmas;
  }
  // One world, the nominal one, and the goal's own limits: the search plans as without a robustness
  // section, while the section's ranges stay for the check at the end and for `simplan robustness`.
  if (args.nominal && rob && rob.IsMap()) rob["scenarios"] = 1, rob["goal_margin"] = 1.0;
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << root;
  fs::create_directories(args.out);
  const std::string path = fs::absolute(fs::path(args.out) / (rank == 0 ? "problem.yaml" : ".problem_rank" + std::to_string(rank) + ".yaml")).lexically_normal().string();
  writeFileAtomically(path, "# " + fs::absolute(args.problem).lexically_normal().string() + " as simplan plan ran it" +
                                (args.robot.empty() ? "" : ", on --robot " + args.robot) +
                                (args.from_identification.empty() ? "" : ", ranges from " + args.from_identification) +
                                (args.nominal ? ", on the nominal robot alone (--nominal)" : "") +
                                "\n" + out.c_str() + "\n");
  return path;
}

// A rank other than 0: the same objective, its share of every generation, nothing written.
int servePlan(PlanArgs args, MpiEvaluator& mpi) {
  try {
    args.problem = effectiveProblem(args, mpi.rank());
    const Model model = loadRobot(robotPathOf(args.problem), {});
    const Problem problem = readProblem(args.problem, model);
    const MotionObjective objective(model, problem);
    const unsigned long long seed = args.seed >= 0 ? static_cast<unsigned long long>(args.seed) : problem.search.seed;
    const RobustObjective robust(objective, ensembleSeed(problem, seed));
    WorldRollouts local(robust, args.threads);
    mpi.serve([&](const std::vector<VecX>& x, std::vector<Evaluation>& out) { local(x, out); });
  } catch (const std::exception& e) {
    // Rank 0 would wait for this rank's share forever.
    std::fprintf(stderr, "error: rank %d: %s\n", mpi.rank(), e.what());
    mpi.abort(2);
  }
  return 0;
}

}  // namespace

int runPlan(const PlanArgs& given) {
  MpiEvaluator mpi;
  if (mpi.rank() > 0) return servePlan(given, mpi);
  PlanArgs args = given;
  args.problem = effectiveProblem(given, 0);
  const Model model = loadRobot(robotPathOf(args.problem), {});
  const Problem problem = readProblem(args.problem, model);
  const MotionObjective objective(model, problem);

  PlanOptions o;
  o.search = searchOptionsOf(problem);
  if (!args.algorithm.empty()) o.search.algorithm = args.algorithm;
  if (args.seed >= 0) o.search.seed = static_cast<unsigned long long>(args.seed);
  if (args.population >= 0) o.search.population = args.population;
  // A budget on the command line replaces the problem's budget, rather than adding a second limit:
  // --budget-rollouts N must give the same result whatever the machine's speed.
  if (args.budget_rollouts >= 0) o.search.budget_rollouts = args.budget_rollouts, o.search.budget_seconds = 0;
  if (args.budget_seconds >= 0) o.search.budget_seconds = args.budget_seconds, o.search.budget_rollouts = 0;
  o.search.resume = args.resume;
  o.threads = args.threads;
  o.out_dir = args.out;
  o.progress = !args.quiet;
  o.refine = args.refine;
  o.refine_seeds = args.refine_seeds >= 0 ? args.refine_seeds : problem.refine.seeds;
  if (args.refine_after_top > 0 && !args.refine)
    throw Error("", 0, "--refine-after-top", "needs --refine");
  o.refine_after_top_level = args.refine_after_top;
  o.refine_options = refineOptionsOf(problem);
  if (mpi.size() > 1) {
    o.distribute = [&](const std::vector<VecX>& x, std::vector<Evaluation>& out, const BatchFunction& local) {
      mpi.evaluate(x, out, local);
    };
    o.ranks = mpi.size();
  }
  // Refuse up front what cannot fit, rather than swap for minutes and die (a typo'd population).
  if (const double available = availableMemoryBytes(); available > 0) {
    const MemoryEstimate mem = estimateMemory(objective, o);
    if (mem.total() > 0.8 * available) {
      char msg[320];
      std::snprintf(msg, sizeof msg,
                    "a generation of %ld genes in %d worlds on %d threads needs about %.1f GiB of memory; this machine "
                    "has %.1f GiB available",
                    mem.population, mem.worlds, mem.threads, mem.total() / 1073741824.0, available / 1073741824.0);
      if (args.population >= 0) throw Error("", 0, "--population", msg);
      throw Error(problem.path, problem.search.population_line, "search.population", msg);
    }
  }
  if (args.resume && !std::filesystem::exists(std::filesystem::path(args.out) / "checkpoint.json"))
    throw Error(args.out, 0, "--resume", "no checkpoint.json in this folder to resume from");

  std::cerr << "plan: " << problem.path << " on " << model.name << ", " << objective.dim() << " genes, algorithm "
            << o.search.algorithm << ", seed " << o.search.seed << "\n";
  const PlanResult r = plan(objective, o);
  // Stage 2 (inside plan()) and the outputs are rank 0's alone: the other ranks only evaluate
  // stage 1's generations, and may go now.
  mpi.release();
  if (r.worlds > 1) {
    std::cout << "robust objective " << r.robust.f << " (" << (r.robust.feasible ? "feasible" : "infeasible") << ", "
              << r.feasibleWorlds() << " of " << r.worlds << " worlds feasible, " << toString(problem.robustness.aggregate)
              << (r.held_out > 0 ? ", " + std::to_string(r.held_out_feasible) + " of " + std::to_string(r.held_out) +
                                       " held-out worlds"
                                 : std::string())
              << "), " << static_cast<double>(r.search.rollouts) / std::max(1L, r.search.evaluations)
              << " rollouts per gene\n";
  }
  std::cout << (r.worlds > 1 ? "nominal world: objective " : "best objective ") << r.best.objective << " ("
            << (r.best.feasible ? "feasible" : "infeasible")
            << "), t_m " << r.best.duration << " s, " << r.search.rollouts << " rollouts in " << r.search.wall_seconds
            << " s on " << (mpi.size() > 1 ? std::to_string(mpi.size()) + " ranks x " : std::string()) << r.threads
            << " threads, stopped by " << r.search.stop_reason << "\n";
  if (r.chosen_level != r.search.level)
    std::cout << "the plan is the best gene of level " << r.chosen_level << " (feasible in "
              << (r.held_out > 0 ? std::to_string(r.level_held_out_feasible[r.chosen_level]) + " of " +
                                       std::to_string(r.held_out) + " held-out worlds and "
                                 : std::string())
              << r.feasibleWorlds() << " of all " << r.worlds << " planning worlds, score "
              << r.level_scores[r.chosen_level].f << "): level " << r.search.level
              << "'s best is feasible in fewer held-out worlds, or in as many and fewer planning worlds, or in as "
                 "many at a higher score\n";
  if (r.search.first_feasible_rollouts >= 0)
    std::cout << "first feasible motion after " << r.search.first_feasible_rollouts << " rollouts, "
              << r.search.first_feasible_seconds << " s\n";
  if (r.stage2) {
    // Stage 2's own answer, and whether the plan took it (it may keep stage 1's: held-out worlds first).
    const bool taken = r.best_gene == r.stage2->best_gene;
    std::cout << "stage 2 (Ipopt on " << r.stage2->seeds.size() << " genes"
              << (r.worlds > 1 ? " over " + std::to_string(r.worlds) + " worlds): robust objective of stage 1's best "
                               : std::string("): stage-1 best "))
              << r.stage2->seeds.front().score_before.f << " -> " << r.stage2->best_score.f << " ("
              << (r.stage2->best_score.feasible ? "feasible" : "infeasible") << "), " << r.stage2->rollouts
              << " rollouts in " << r.stage2->wall_seconds << " s"
              << (r.held_out > 0 ? "; its answer is feasible in " + std::to_string(r.stage2_held_out_feasible) + " of " +
                                       std::to_string(r.held_out) + " held-out worlds"
                                 : std::string())
              << (taken ? "; the plan is stage 2's answer" : "; the plan stays stage 1's") << "\n";
  }
  std::cout << "wrote " << args.out << "/result.json, history.csv, best_trajectory.csv\n";
  writeRunExtras(args.out, !args.no_pictures, args.quiet);
  if (!args.no_robustness && problem.robustness.perturbsAnything()) {
    RobustnessArgs ra;
    ra.run_dir = args.out;
    ra.problem = args.problem;
    ra.scenarios = args.robustness_scenarios;
    ra.threads = args.threads;
    ra.no_pictures = args.no_pictures;
    ra.quiet = args.quiet;
    writeRobustnessCheck(ra);
  }
  return 0;
}

}  // namespace simplan::cli

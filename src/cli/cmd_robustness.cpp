// simplan robustness: a run's motion on fresh perturbed worlds and in MuJoCo (docs/robustness.md).
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>

#include "cli/commands.hpp"
#include "cli/octave.hpp"
#include "cli/run_result.hpp"
#include "config/robustness.hpp"
#include "simplan/error.hpp"
#include "simplan/problem.hpp"
#include "simplan/recording.hpp"
#include "simplan/robustness_report.hpp"
#include "simplan/run_folder.hpp"

namespace simplan::cli {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// The ranges of another file: its `robustness:` section (a problem file, or a file of that section alone).
void replaceRanges(const std::string& path, const Model& model, Problem& problem) {
  const config::YamlReader r(path);
  const YAML::Node& root = r.root();
  if (!root.IsMap() || !root["robustness"]) r.fail(root, "robustness", "missing: the file must have a robustness section");
  RobustnessSettings st;
  config::readRobustness(r, root["robustness"], model, st);
  problem.robustness = st;
}

}  // namespace

void writeRobustnessCheck(const RobustnessArgs& args) {
  const std::string result_path = runResultPath(args.run_dir);
  json result = readRunResult(args.run_dir);
  const std::string problem_path = runProblemPath(args.run_dir, args.problem);
  const Model model = loadRobot(args.robot.empty() ? robotPathOf(problem_path) : args.robot, {});
  Problem problem = readProblem(problem_path, model);
  if (!args.ranges.empty()) replaceRanges(args.ranges, model, problem);
  if (!problem.robustness.perturbsAnything())
    throw Error(args.ranges.empty() ? problem_path : args.ranges, 0, "robustness",
                "perturbs nothing: give the problem a robustness section, or --ranges FILE");
  const MotionObjective objective(model, problem);
  const VecX gene = runGene(result, result_path, objective.dim());
  unsigned long long run_seed = 1;
  try {
    if (result.contains("seed")) run_seed = result.at("seed").get<unsigned long long>();
  } catch (const json::exception& e) {
    throw Error(result_path, 0, "seed", std::string("not a planning result: ") + e.what());
  }

  RobustnessCheckOptions o;
  o.scenarios = args.scenarios;
  o.seed = args.seed >= 0 ? static_cast<unsigned long long>(args.seed) : 0;
  o.run_seed = run_seed;
  o.mujoco = !args.no_mujoco;
  o.threads = args.threads;
  const RobustnessCheck c = checkRobustness(objective, gene, o);

  writeFileAtomically((fs::path(args.run_dir) / "robustness.csv").string(), robustnessCsv(c));
  const std::string section = robustnessJson(c);
  writeFileAtomically((fs::path(args.run_dir) / "robustness.json").string(), section + "\n");
  json summary = json::parse(section);
  summary.erase("worlds");
  if (!args.ranges.empty()) summary["ranges"] = args.ranges;
  if (!args.robot.empty()) summary["robot"] = args.robot;
  result["robustness"] = summary;
  writeFileAtomically(result_path, result.dump(2) + "\n");

  std::printf("robustness: reached the goal in %d of %d fresh worlds (%.0f%%, seed %llu)", c.reached,
              static_cast<int>(c.worlds.size()), 100 * c.success_rate, c.seed);
  if (c.mujoco_run) {
    std::printf("; MuJoCo: %s, root %.3f m from the goal", c.mujoco.reached ? "reached" : "NOT reached", c.mujoco.root_distance);
    if (c.mujoco.fell) std::printf(", fell at %.2f s", c.mujoco.fall_time);
  } else if (!c.mujoco_error.empty())
    std::printf("; MuJoCo could not replay it: %s", c.mujoco_error.c_str());
  std::printf("\n");
  std::string written = "robustness.csv, robustness.json";
  if (!args.no_pictures) {
    std::fflush(stdout);
    std::string note;
    const std::string png = (fs::path(args.run_dir) / "robustness.png").string();
    if (runMatlabExportScript("simplan_plot_robustness", {(fs::path(args.run_dir) / "robustness.csv").string(), png},
                              (fs::path(args.run_dir) / "robustness_plot.log").string(), {png}, note) > 0)
      written += ", robustness.png";
    else
      std::fprintf(stderr, "note: %s\n", note.c_str());
  }
  if (!args.quiet) std::printf("wrote %s in %s\n", written.c_str(), args.run_dir.c_str());
}

int runRobustness(const RobustnessArgs& args) {
  writeRobustnessCheck(args);
  return 0;
}

}  // namespace simplan::cli

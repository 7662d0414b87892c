// simplan replay: a planning run's motion replayed in MuJoCo, against simplan's own rollout.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cli/octave.hpp"
#include "cli/run_result.hpp"
#include "simplan/error.hpp"
#include "simplan/objective.hpp"
#include "simplan/problem.hpp"
#include "simplan/replay.hpp"
#include "simplan/run_folder.hpp"

namespace simplan::cli {

namespace {

namespace fs = std::filesystem;

// The three replay plots through octave-cli (matlab_export/simplan_replay_plots.m). Never fails the
// replay: its verdict and files stand without pictures. Returns how many were written, or -1 with a note.
int writeReplayPlots(const std::string& dir, std::string& note) {
  std::vector<std::string> pngs;
  for (const char* name : {"replay_root_attitude.png", "replay_joint_tracking.png", "replay_foot_forces.png"})
    pngs.push_back((fs::path(dir) / name).string());
  return runMatlabExportScript("simplan_replay_plots", {dir, dir}, (fs::path(dir) / "replay_plots.log").string(), pngs,
                               note);
}

void printEngine(const char* name, const EngineReplay& e, const ObjectiveParams& op) {
  std::printf("  %-8s %s: root %.3f m (soft %.3g), %.3f rad (soft %.3g) from the goal at the end", name,
              e.reached ? "reached" : "NOT reached", e.root_distance, op.root_position.soft, e.root_rotation,
              op.root_rotation.soft);
  if (e.fell) std::printf("; fell at %.3f s: %s", e.fall_time, e.fall_reason.c_str());
  std::printf("; tracking RMS %.4f rad\n", e.tracking_rms);
}

}  // namespace

int runReplay(const ReplayArgs& args) {
  if (args.engine != "mujoco") throw Error("", 0, "--engine", "unknown engine '" + args.engine + "' (known: mujoco)");
  if (args.targets != "gene" && args.targets != "csv")
    throw Error("", 0, "--targets", "must be gene or csv, got '" + args.targets + "'");
  const nlohmann::json result = readRunResult(args.run_dir);
  const std::string result_path = runResultPath(args.run_dir);
  const std::string problem_path = runProblemPath(args.run_dir, args.problem);
  const Model model = loadRobot(robotPathOf(problem_path), {});
  const Problem problem = readProblem(problem_path, model);
  const MotionObjective objective(model, problem);
  ReplayOptions o;
  o.record_every = args.record_every;
  o.fall_height_fraction = args.fall_height_fraction;

  ReplayResult r;
  if (args.targets == "gene") {
    r = replayGeneInMujoco(objective, runGene(result, result_path, objective.dim()), o);
  } else {
    // The recorded targets, one row per step (docs/formats.md), held after the last row.
    const CsvTable table = readCsvTable((std::filesystem::path(args.run_dir) / "best_trajectory.csv").string());
    std::vector<int> col;
    for (const Joint& j : model.joints) {
      col.push_back(table.column("qd_" + j.name));
      if (col.back() < 0) throw Error(table.path, 1, "qd_" + j.name, "no such column");
    }
    if (table.rows() == 0) throw Error(table.path, 2, "", "no rows");
    double tm = 0;
    if (result.contains("t_m") && result["t_m"].is_number()) tm = result["t_m"].get<double>();
    if (!(tm > 0)) throw Error(result_path, 0, "t_m", "needs the motion's duration t_m > 0");
    const long rows = static_cast<long>(table.rows());
    r = replayInMujoco(
        objective,
        [&](long k, double, VecX& qd) {
          const size_t row = static_cast<size_t>(std::min(k, rows - 1));
          for (int j = 0; j < model.nj(); ++j) qd[j] = table.at(row, col[j]);
        },
        tm, rows, o);
  }

  nlohmann::json info = {{"run_dir", args.run_dir}, {"problem", problem_path}, {"targets", args.targets}};
  writeReplay(objective, r, args.out, info.dump());
  const ObjectiveParams& op = problem.objective;
  std::printf("replay of %s in MuJoCo: %ld steps of %g s (t_m %.3f s)\n", args.run_dir.c_str(), r.steps, r.dt, r.t_m);
  printEngine("simplan", r.simplan, op);
  printEngine("MuJoCo", r.mujoco, op);
  std::printf("  MuJoCo - simplan: root position max %.3f m (RMS %.3f), attitude max %.3f rad (RMS %.3f), "
              "joints max %.3f rad (RMS %.3f), foot force RMS %.0f N (left) %.0f N (right)\n",
              r.root_position.max, r.root_position.rms, r.root_attitude.max, r.root_attitude.rms, r.joint_angle.max,
              r.joint_angle.rms, r.lfoot_force.rms, r.rfoot_force.rms);
  std::string written = "replay.csv, replay.json";
  if (!args.no_pictures) {
    std::fflush(stdout);
    std::string note;
    const int plots = writeReplayPlots(args.out, note);
    if (plots > 0) written += ", " + std::to_string(plots) + " PNG plots";
    else std::fprintf(stderr, "note: %s\n", note.c_str());
  }
  std::printf("wrote %s in %s\n", written.c_str(), args.out.c_str());
  return 0;
}

}  // namespace simplan::cli

// simplan: one binary, one subcommand per job.
#include <CLI/CLI.hpp>

#include <cstdlib>
#include <iostream>

#include "cli/commands.hpp"
#include "simplan/error.hpp"

namespace {

// CLI11's NonNegativeNumber states its range up to DBL_MAX in full, 300 digits, when a value is out.
const CLI::Validator kNonNegative(
    [](std::string& s) -> std::string {
      char* end = nullptr;
      const double x = std::strtod(s.c_str(), &end);
      if (end == s.c_str() || *end != '\0') return "'" + s + "' is not a number";
      return x < 0 ? "must not be negative, got " + s : std::string();
    },
    "NONNEGATIVE");

void addRobotOptions(CLI::App* cmd, simplan::cli::RobotArgs& r, bool allow_fixed_base) {
  cmd->add_option("robot", r.robot, "URDF file, robot overlay .yaml, or bundled robot name")->required();
  cmd->add_option("--package-path", r.package_paths, "resolve package://NAME/ to DIR (NAME=DIR, repeatable)");
  cmd->add_flag("--ignore-missing-meshes", r.ignore_missing_meshes,
                "treat a missing collision mesh as a warning instead of an error");
  if (allow_fixed_base) cmd->add_flag("--fixed-base", r.fixed_base, "fix the root link to the world");
  cmd->add_option("--max-vertices", r.max_vertices,
                  "keep at most N contact vertices per link (overrides the overlay's geometry.max_vertices)")
      ->check(CLI::PositiveNumber);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"simplan: whole-body multi-contact motion planning by simulation"};
  app.require_subcommand(1);

  simplan::cli::InfoArgs info;
  auto* info_cmd = app.add_subcommand("info", "load a robot and print what simplan makes of it");
  addRobotOptions(info_cmd, info.robot, true);
  info_cmd->add_flag("--json", info.json, "print one JSON object");

  simplan::cli::FdArgs fd;
  auto* fd_cmd = app.add_subcommand("fd", "forward dynamics at one state (JSON in, JSON out)");
  addRobotOptions(fd_cmd, fd.robot, true);
  fd_cmd->add_option("--state", fd.state_file, "STATE.json: {\"q\": {joint: value}, \"v\": ..., \"tau\": ...}")
      ->required();

  simplan::cli::InitRobotArgs initr;
  auto* init_cmd = app.add_subcommand("init-robot", "write a commented robot overlay for a URDF, checked by simulating it");
  addRobotOptions(init_cmd, initr.robot, false);
  init_cmd->add_option("--out", initr.out, "the overlay to write (NAME.yaml)")->required();
  init_cmd->add_option("--seconds", initr.seconds, "PD hold of the standing check [s]")->check(CLI::PositiveNumber);
  init_cmd->add_option("--armature", initr.armature,
                       "the servos' reflected rotor inertia [kg m^2] on joints whose URDF has none "
                       "(default: 0.01 per 30 kg of robot)")
      ->check(CLI::PositiveNumber);

  simplan::cli::SimArgs sim;
  auto* sim_cmd = app.add_subcommand("sim", "simulate under PD control and write the trajectory CSV");
  addRobotOptions(sim_cmd, sim.robot, true);
  bool hold_flag = false;
  auto* hold = sim_cmd->add_flag("--hold", hold_flag, "hold the initial posture (the default)");
  sim_cmd->add_option("--trajectory", sim.trajectory, "CSV of joint targets over time (docs/formats.md)")
      ->excludes(hold);
  sim_cmd->add_option("--posture", sim.posture, "overlay posture to start from (default: stand)");
  sim_cmd->add_option("--duration", sim.duration, "simulated time [s]")->required();
  sim_cmd->add_option("--out", sim.out, "output folder")->required();
  sim_cmd->add_option("--dt", sim.dt, "time step [s]")->check(CLI::PositiveNumber);
  sim_cmd->add_option("--drop", sim.drop, "start this high above the ground [m]");
  sim_cmd->add_option("--tilt", sim.tilt, "initial root pitch [rad]");
  sim_cmd->add_option("--record-every", sim.record_every, "record every N steps")->check(CLI::PositiveNumber);
  sim_cmd->add_flag("--anchor-drag", sim.anchor_drag, "drag sliding anchors instead of resetting them");

  simplan::cli::PlanArgs plan;
  auto* plan_cmd = app.add_subcommand("plan", "search a motion for a problem file (stage 1)");
  plan_cmd->add_option("problem", plan.problem, "problem YAML (docs/problems.md)")->required();
  plan_cmd->add_option("--out", plan.out, "output folder")->required();
  plan_cmd->add_option("--algorithm", plan.algorithm, "paper-ea, cmaes or nlopt:NAME (default: the problem's)");
  plan_cmd->add_option("--seed", plan.seed, "random seed (default: the problem's)")->check(kNonNegative);
  plan_cmd->add_option("--threads", plan.threads, "worker threads (default: all cores)")->check(kNonNegative);
  plan_cmd->add_option("--population", plan.population, "genes per generation (default: the problem's)")
      ->check(kNonNegative);
  auto* br = plan_cmd->add_option("--budget-rollouts", plan.budget_rollouts, "stop after N rollouts")
      ->check(kNonNegative);
  plan_cmd->add_option("--budget-seconds", plan.budget_seconds, "stop after S seconds of wall time")
      ->check(kNonNegative)->excludes(br);
  plan_cmd->add_flag("--resume", plan.resume, "continue the run whose checkpoint is in --out");
  plan_cmd->add_flag("--quiet", plan.quiet, "no progress lines");
  plan_cmd->add_flag("--refine", plan.refine, "then refine the best genes with Ipopt (stage 2)");
  plan_cmd->add_option("--refine-seeds", plan.refine_seeds, "genes to refine (default: the problem's refine.seeds)")
      ->check(CLI::PositiveNumber);
  plan_cmd->add_option("--refine-after-top", plan.refine_after_top,
                       "with --refine and a curriculum: stage 2 takes the rest of the budget once stage 1's top level held N "
                       "generations (and is skipped if it never does)")
      ->check(CLI::PositiveNumber);
  plan_cmd->add_flag("--no-pictures", plan.no_pictures,
                     "write no PNG plots, snapshot strip or viewer (run.mat is still written)");
  plan_cmd->add_flag("--no-robustness", plan.no_robustness,
                     "skip the robustness check at the end (simplan robustness on fresh worlds and in MuJoCo)");
  plan_cmd->add_option("--robot", plan.robot, "plan for this robot instead of the problem's (e.g. identify --robot-out)");
  plan_cmd->add_option("--from-identification", plan.from_identification,
                       "identified.yaml: the robustness ranges of its fitted parameters (docs/robustness.md)");
  plan_cmd->add_option("--sigmas", plan.sigmas, "half-width of those ranges in standard deviations (default 2)")
      ->check(CLI::PositiveNumber);
  plan_cmd->add_flag("--nominal", plan.nominal,
                     "plan on the nominal robot alone (robustness scenarios 1, goal margin 1); the final check keeps the problem's ranges");
  plan_cmd->add_option("--robustness-scenarios", plan.robustness_scenarios, "fresh worlds of the final check")
      ->check(CLI::Range(1, 100000));

  simplan::cli::RefineArgs refine;
  auto* refine_cmd = app.add_subcommand("refine", "stage 2: refine a planning run's best genes with Ipopt");
  refine_cmd->add_option("run_dir", refine.run_dir, "a planning run's output folder")->required();
  refine_cmd->add_option("--out", refine.out, "output folder")->required();
  refine_cmd->add_option("--seeds", refine.seeds, "the best K distinct genes of the run (default: the problem's)")
      ->check(CLI::PositiveNumber);
  refine_cmd->add_option("--problem", refine.problem, "problem YAML (default: the run's)");
  refine_cmd->add_option("--threads", refine.threads, "worker threads (default: all cores)")->check(kNonNegative);
  refine_cmd->add_option("--budget-seconds", refine.budget_seconds,
                         "wall budget over all seeds, best first (default: none; each seed has refine.max_seconds)")
      ->check(kNonNegative);
  refine_cmd->add_flag("--quiet", refine.quiet, "no progress lines");

  simplan::cli::SettleArgs settle;
  auto* settle_cmd = app.add_subcommand("settle", "the resting root pose of a posture on the ground");
  addRobotOptions(settle_cmd, settle.robot, false);
  settle_cmd->add_option("--posture", settle.posture, "overlay posture name or YAML file {joint: value}")->required();
  settle_cmd->add_option("--seconds", settle.seconds, "time to settle under PD hold [s]")->check(CLI::PositiveNumber);
  settle_cmd->add_option("--pitch", settle.pitch, "initial root pitch [rad]");
  settle_cmd->add_option("--yaw", settle.yaw, "root yaw [rad]");
  settle_cmd->add_flag("--json", settle.json, "print one JSON object");
  settle_cmd->add_option("--goal-for", settle.goal_for,
                         "START posture: print the problem's goal block for --posture, its support under START's")
      ->excludes("--json")
      ->excludes("--pitch");

  simplan::cli::ExportArgs exp;
  auto* export_cmd = app.add_subcommand("export", "write a planning run as a MATLAB .mat file (MAT5)");
  export_cmd->add_option("run_dir", exp.run_dir, "a planning run's output folder")->required();
  export_cmd->add_option("--mat", exp.mat, "output .mat file")->required();
  export_cmd->add_option("--problem", exp.problem, "problem YAML (default: the run's)");
  export_cmd->add_option("--identification", exp.identification,
                         "identification result to include (default: the run folder's identified.yaml)");
  export_cmd->add_option("--accuracy", exp.accuracy, "`simplan bench accuracy --json` output to include");

  simplan::cli::RenderArgs ren;
  auto* render_cmd = app.add_subcommand("render", "snapshot strip PNG and an offline HTML viewer of a planning run");
  render_cmd->add_option("run_dir", ren.run_dir, "a planning run's output folder")->required();
  render_cmd->add_option("--out", ren.out, "output folder")->required();
  render_cmd->add_option("--problem", ren.problem, "problem YAML (default: the run's)");
  render_cmd->add_option("--times", ren.times, "snapshot instants [s], comma-separated")->delimiter(',');
  render_cmd->add_option("--snapshots", ren.snapshots, "snapshots evenly spread over the motion (without --times)")
      ->check(CLI::PositiveNumber);
  render_cmd->add_option("--panel-width", ren.panel_width, "pixels per snapshot")->check(CLI::Range(64, 4000));
  render_cmd->add_option("--panel-height", ren.panel_height, "pixels per snapshot")->check(CLI::Range(64, 4000));
  render_cmd->add_option("--azimuth", ren.azimuth, "camera direction about z from +x [deg]");
  render_cmd->add_option("--elevation", ren.elevation, "camera elevation [deg]")->check(CLI::Range(1.0, 89.0));
  render_cmd->add_option("--fps", ren.fps, "frames per second kept in the viewer")->check(CLI::PositiveNumber);
  render_cmd->add_flag("--plots", ren.plots, "also the PNG plots (matlab_export/*.m in octave-cli)");

  simplan::cli::RobustnessArgs rob;
  auto* rob_cmd = app.add_subcommand("robustness", "a planning run's motion on fresh perturbed worlds and in MuJoCo");
  rob_cmd->add_option("run_dir", rob.run_dir, "a planning run's output folder")->required();
  rob_cmd->add_option("--scenarios", rob.scenarios, "fresh worlds to roll the motion out in")->check(CLI::Range(1, 100000));
  rob_cmd->add_option("--seed", rob.seed, "seed of the worlds (default: fresh, one the run's search never used)")
      ->check(kNonNegative);
  rob_cmd->add_option("--ranges", rob.ranges, "a YAML file whose robustness section replaces the problem's ranges");
  rob_cmd->add_option("--problem", rob.problem, "problem YAML (default: the run's)");
  rob_cmd->add_option("--robot", rob.robot,
                      "check the motion on this robot instead of the problem's (an overlay, e.g. simplan apply-params)");
  rob_cmd->add_option("--threads", rob.threads, "worker threads (default: all cores)")->check(kNonNegative);
  rob_cmd->add_flag("--no-mujoco", rob.no_mujoco, "skip the MuJoCo replay");
  rob_cmd->add_flag("--no-pictures", rob.no_pictures, "write no robustness.png");
  rob_cmd->add_flag("--quiet", rob.quiet, "only the line of what it found");

  simplan::cli::ReplayArgs rep;
  auto* replay_cmd = app.add_subcommand("replay", "replay a planning run's motion in MuJoCo and compare it with simplan's");
  replay_cmd->add_option("run_dir", rep.run_dir, "a planning run's output folder")->required();
  replay_cmd->add_option("--engine", rep.engine, "the independent engine (mujoco)");
  replay_cmd->add_option("--out", rep.out, "output folder (replay.csv, replay.json)")->required();
  replay_cmd->add_option("--problem", rep.problem, "problem YAML (default: the run's)");
  replay_cmd->add_option("--targets", rep.targets, "gene (result.json) or csv (best_trajectory.csv's qd_ columns)");
  replay_cmd->add_option("--record-every", rep.record_every, "replay.csv keeps every N-th step")->check(CLI::PositiveNumber);
  replay_cmd->add_option("--fall-height", rep.fall_height_fraction,
                         "a root below this fraction of the reference path's height counts as a fall")
      ->check(CLI::Range(0.0, 1.0));
  replay_cmd->add_flag("--no-pictures", rep.no_pictures, "write no PNG plots (replay.csv and replay.json only)");

  auto* bench_cmd = app.add_subcommand("bench", "benchmarks");
  bench_cmd->require_subcommand(1);
  simplan::cli::BenchSimArgs bsim;
  auto* bsim_cmd = bench_cmd->add_subcommand("sim", "time the topple scenario (reference Fig. 2)");
  bsim_cmd->add_option("--robot", bsim.robot.robot, "URDF, overlay .yaml or bundled robot name")->required();
  bsim_cmd->add_option("--package-path", bsim.robot.package_paths, "resolve package://NAME/ to DIR (NAME=DIR)");
  bsim_cmd->add_option("--max-vertices", bsim.robot.max_vertices, "keep at most N contact vertices per link")
      ->check(CLI::PositiveNumber);
  bsim_cmd->add_option("--steps", bsim.steps, "steps of 1 ms per run")->check(CLI::PositiveNumber);
  bsim_cmd->add_option("--repeats", bsim.repeats, "runs per engine; the median is reported")->check(CLI::PositiveNumber);
  bsim_cmd->add_option("--tilt", bsim.tilt, "initial forward pitch of the root [rad]");
  bsim_cmd->add_flag("--json", bsim.json, "print one JSON object");
  bsim_cmd->add_flag("--vs-mujoco", bsim.vs_mujoco, "run the same scenario in MuJoCo in the same process");
  simplan::cli::BenchAccuracyArgs bacc;
  auto* bacc_cmd = bench_cmd->add_subcommand("accuracy", "error against the time step (reference Fig. 4)");
  bacc_cmd->add_option("--robot", bacc.robot.robot, "robot with `stand` and `kneel` postures (default humanoid32)");
  bacc_cmd->add_option("--duration", bacc.duration, "simulated time of each scenario [s] (default 2 s knee contact, 1 s flight)")
      ->check(CLI::PositiveNumber);
  bacc_cmd->add_flag("--json", bacc.json, "print one JSON object");
  simplan::cli::BenchVerticesArgs bvert;
  auto* bvert_cmd = bench_cmd->add_subcommand(
      "vertices", "speed and accuracy at several geometry.max_vertices against the full contact geometry");
  bvert_cmd->add_option("robot", bvert.robot.robot, "URDF file, robot overlay .yaml, or bundled robot name")->required();
  bvert_cmd->add_option("--package-path", bvert.robot.package_paths, "resolve package://NAME/ to DIR (NAME=DIR, repeatable)");
  bvert_cmd->add_option("--max-vertices", bvert.budgets, "budgets per link, comma separated (default 16,32,64,128)")
      ->delimiter(',')
      ->check(CLI::PositiveNumber);
  bvert_cmd->add_option("--duration", bvert.duration, "simulated time per run [s]")->check(CLI::PositiveNumber);
  bvert_cmd->add_option("--repeats", bvert.repeats, "runs per budget; the median is reported")->check(CLI::PositiveNumber);
  bvert_cmd->add_option("--tilt", bvert.tilt, "initial forward pitch of the topple [rad]");
  bvert_cmd->add_flag("--json", bvert.json, "print one JSON object instead of the tables");

  simplan::cli::BenchSearchArgs bsearch;
  auto* bsearch_cmd = bench_cmd->add_subcommand("search", "planning runs at a fixed budget: problems x algorithms x seeds");
  bsearch_cmd->add_option("--problem", bsearch.problems, "problem YAML (repeatable; default: the three knee problems)");
  bsearch_cmd->add_option("--algorithm", bsearch.algorithms, "algorithms (repeatable)");
  bsearch_cmd->add_option("--seeds", bsearch.seeds, "seeds 1..N per algorithm")->check(CLI::PositiveNumber);
  bsearch_cmd->add_option("--budget-seconds", bsearch.budget_seconds, "wall budget per run")->check(CLI::PositiveNumber);
  bsearch_cmd->add_option("--threads", bsearch.threads, "worker threads (default: all cores)");
  bsearch_cmd->add_option("--out", bsearch.out, "folder for the runs' outputs");
  bsearch_cmd->add_flag("--json", bsearch.json, "print every run as JSON on stdout (the table goes to stderr)");

  simplan::cli::BenchRolloutsArgs brol;
  auto* brol_cmd = bench_cmd->add_subcommand("rollouts", "rollouts/s of a problem on 1 and on N threads");
  brol_cmd->add_option("problem", brol.problem, "problem YAML")->required();
  brol_cmd->add_option("--genes", brol.genes, "random genes per measurement")->check(CLI::PositiveNumber);
  brol_cmd->add_option("--repeats", brol.repeats, "measurements per thread count (median)")->check(CLI::PositiveNumber);
  brol_cmd->add_option("--threads", brol.threads, "threads to compare with 1 (default: all cores)");
  brol_cmd->add_flag("--json", brol.json, "print one JSON object");

  simplan::cli::BenchRefineArgs bref;
  auto* bref_cmd = bench_cmd->add_subcommand("refine", "stage 1 alone against stage 1 + Ipopt at the same wall budget");
  bref_cmd->add_option("--problem", bref.problems, "problem YAML (repeatable; default: the three knee problems)");
  bref_cmd->add_option("--seeds", bref.seeds, "seeds 1..N (from --first-seed on)")->check(CLI::PositiveNumber);
  bref_cmd->add_option("--first-seed", bref.first_seed, "the first seed")->check(CLI::PositiveNumber);
  bref_cmd->add_option("--budget-seconds", bref.budget_seconds, "wall budget per run")->check(CLI::PositiveNumber);
  bref_cmd->add_option("--threads", bref.threads, "worker threads (default: all cores)");
  bref_cmd->add_option("--handover", bref.handover,
                       "hand over to Ipopt once stage 1's top curriculum level held N generations (default: at half the budget)")
      ->check(CLI::NonNegativeNumber);
  bref_cmd->add_option("--scenarios", bref.scenarios, "fresh worlds that check both motions (with an ensemble)")
      ->check(CLI::PositiveNumber);
  bref_cmd->add_option("--out", bref.out, "folder for the runs' outputs");
  bref_cmd->add_flag("--json", bref.json, "print every run as JSON on stdout (the table goes to stderr)");

  simplan::cli::BenchIdentifyArgs bid;
  auto* bid_cmd = bench_cmd->add_subcommand(
      "identify", "identification on hidden values drawn at random, on exact-law and MuJoCo logs: errors against std");
  bid_cmd->add_option("--draws", bid.draws, "hidden value sets drawn")->check(CLI::PositiveNumber);
  bid_cmd->add_option("--seed", bid.seed, "seed of the draws")->check(kNonNegative);
  bid_cmd->add_option("--repeats", bid.repeats, "experiments per draw, each with its own noise")->check(CLI::PositiveNumber);
  bid_cmd->add_option("--engine", bid.engines, "simplan and/or mujoco (repeatable; default both)");
  bid_cmd->add_option("--range", bid.range, "hidden values within this fraction of the robot's own")->check(CLI::Range(0.0, 1.0));
  bid_cmd->add_option("--offset-range", bid.offset_range, "half-width of the joint offsets' draw [rad]")->check(kNonNegative);
  bid_cmd->add_option("--max-iterations", bid.max_iterations, "Ceres iterations (default: the ident files')")->check(kNonNegative);
  bid_cmd->add_option("--threads", bid.threads, "rollout threads (default: all cores)")->check(kNonNegative);
  bid_cmd->add_option("--out", bid.out, "folder for the fits (reused by a rerun) and the tables");
  bid_cmd->add_flag("--json", bid.json, "print the fits as JSON instead of the tables");

  simplan::cli::BenchReportArgs brep;
  auto* brep_cmd = bench_cmd->add_subcommand("report", "the Markdown tables of docs/benchmarks.md from a bench/run_all folder");
  brep_cmd->add_option("dir", brep.dir, "bench/run_all --out folder")->required();
  brep_cmd->add_option("--out", brep.out, "write the tables here (default: stdout)");
  brep_cmd->add_option("--update", brep.update, "rewrite the generated blocks of this document (docs/benchmarks.md)");

  simplan::cli::RecordArgs record;
  auto* record_cmd = app.add_subcommand("record", "simulate an experiment log with hidden parameters and sensor noise");
  record_cmd->add_option("source", record.source, "problem YAML or planning run folder")->required();
  record_cmd->add_option("--true-params", record.true_params, "hidden parameter values (YAML)")->required();
  record_cmd->add_option("--noise", record.noise, "sensor noise (YAML; default: none)");
  record_cmd->add_option("--targets", record.targets, "trajectory CSV whose qd_ columns are the motion");
  record_cmd->add_option("--out", record.out, "log NAME.csv (NAME.yaml is written beside it)")->required();
  record_cmd->add_option("--duration", record.duration, "seconds to record (default: the whole motion)")
      ->check(CLI::PositiveNumber);
  record_cmd->add_option("--sample-period", record.sample_period, "seconds between rows (a multiple of dt)")
      ->check(CLI::PositiveNumber);
  record_cmd->add_option("--smoothing", record.smoothing, "contact smoothing length [m] (0: the exact law)")
      ->check(kNonNegative);
  record_cmd->add_option("--noise-seed", record.noise_seed, "seed of the noise (default: noise.yaml's)")
      ->check(kNonNegative);
  record_cmd->add_option("--engine", record.engine, "the engine that plays the robot: simplan (default) or mujoco");

  simplan::cli::IdentifyArgs ident;
  auto* ident_cmd = app.add_subcommand("identify", "fit model parameters to experiment logs (Ceres)");
  ident_cmd->add_option("logs", ident.logs, "experiment logs (NAME.csv or NAME.yaml)")->required();
  ident_cmd->add_option("--params", ident.params, "ident.yaml: parameters, weights, solver")->required();
  ident_cmd->add_option("--out", ident.out, "identified.yaml to write")->required();
  ident_cmd->add_option("--robot-out", ident.robot_out, "also write the fitted robot overlay");
  ident_cmd->add_option("--truth", ident.truth, "true_params.yaml: print each parameter's error");
  ident_cmd->add_option("--threads", ident.threads, "rollout threads (default: ident.yaml's, else all cores)")
      ->check(kNonNegative);
  ident_cmd->add_option("--max-iterations", ident.max_iterations, "Ceres iterations")->check(kNonNegative);
  ident_cmd->add_flag("--progress", ident.progress, "print Ceres' iterations");

  simplan::cli::ExperimentArgs expt;
  auto* expt_cmd = app.add_subcommand("experiment", "design an identification experiment that keeps the robot standing");
  expt_cmd->add_option("problem", expt.problem, "problem YAML: robot, start posture, robustness ranges")->required();
  expt_cmd->add_option("--params", expt.params, "ident.yaml: the parameters to determine")->required();
  expt_cmd->add_option("--out", expt.out, "targets CSV to write (OUT.json gets every candidate)")->required();
  expt_cmd->add_option("--candidates", expt.candidates, "random candidate motions")->check(CLI::Range(1, 10000));
  expt_cmd->add_option("--seed", expt.seed, "seed of the candidates")->check(kNonNegative);
  expt_cmd->add_option("--keyframes", expt.keyframes, "random postures per candidate (default 4)")->check(CLI::Range(1, 100));
  expt_cmd->add_option("--threads", expt.threads, "worker threads (default: all cores)")->check(kNonNegative);

  simplan::cli::ApplyParamsArgs applyp;
  auto* applyp_cmd = app.add_subcommand("apply-params", "write a robot overlay with parameter values applied");
  applyp_cmd->add_option("robot", applyp.robot, "robot (overlay, URDF or bundled name)")->required();
  applyp_cmd->add_option("--params", applyp.params, "values: groups and parameters {name: value} (true_params.yaml form)")
      ->required();
  applyp_cmd->add_option("--out", applyp.out, "overlay YAML to write")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  try {
    if (*info_cmd) return simplan::cli::runInfo(info);
    if (*record_cmd) return simplan::cli::runRecord(record);
    if (*expt_cmd) return simplan::cli::runExperiment(expt);
    if (*applyp_cmd) return simplan::cli::runApplyParams(applyp);
    if (*ident_cmd) return simplan::cli::runIdentify(ident);
    if (*fd_cmd) return simplan::cli::runFd(fd);
    if (*sim_cmd) return simplan::cli::runSim(sim);
    if (*plan_cmd) return simplan::cli::runPlan(plan);
    if (*settle_cmd) return simplan::cli::runSettle(settle);
    if (*refine_cmd) return simplan::cli::runRefine(refine);
    if (*export_cmd) return simplan::cli::runExport(exp);
    if (*render_cmd) return simplan::cli::runRender(ren);
    if (*replay_cmd) return simplan::cli::runReplay(rep);
    if (*rob_cmd) return simplan::cli::runRobustness(rob);
    if (*bref_cmd) return simplan::cli::runBenchRefine(bref);
    if (*bid_cmd) return simplan::cli::runBenchIdentify(bid);
    if (*brep_cmd) return simplan::cli::runBenchReport(brep);
    if (*brol_cmd) return simplan::cli::runBenchRollouts(brol);
    if (*bsearch_cmd) return simplan::cli::runBenchSearch(bsearch);
    if (*bsim_cmd) return simplan::cli::runBenchSim(bsim);
    if (*bacc_cmd) return simplan::cli::runBenchAccuracy(bacc);
    if (*bvert_cmd) return simplan::cli::runBenchVertices(bvert);
    if (*init_cmd) return simplan::cli::runInitRobot(initr);
  } catch (const simplan::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

#pragma once
// One function per subcommand. main.cpp alone parses the command line (CLI11 is slow to compile),
// then calls these with plain argument structs. Each returns the process exit code; user errors
// throw simplan::Error, which main turns into one line on stderr and exit code 2.
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "simplan/robot_loader.hpp"

namespace simplan {
struct Problem;
struct RecordSpec;
}  // namespace simplan

namespace simplan::cli {

struct RobotArgs {
  std::string robot;
  std::vector<std::string> package_paths;  // NAME=DIR
  bool fixed_base = false;
  bool ignore_missing_meshes = false;
  std::optional<int> max_vertices;
  LoadOptions options() const;
};

// The median of the benchmarks' repeats (NaN for none).
double median(std::vector<double> x);
// A benchmark's figure for its JSON output: null where it is not finite (JSON has no NaN).
nlohmann::ordered_json jsonNumber(double x);

// The three bundled knee-contact problems (problems/*.yaml), the benchmarks' default.
std::vector<std::string> kneeProblems();

struct InfoArgs {
  RobotArgs robot;
  bool json = false;
};
int runInfo(const InfoArgs& args);

struct FdArgs {
  RobotArgs robot;
  std::string state_file;
};
int runFd(const FdArgs& args);

struct SimArgs {
  RobotArgs robot;
  std::string trajectory;  // empty: hold the initial posture
  std::string posture;     // overlay posture to start from (default "stand" when the overlay has one)
  std::string out;
  double duration = 1.0, dt = 1e-3;
  double drop = 0.0;   // start this high above the ground [m]
  double tilt = 0.0;   // initial root pitch [rad]
  int record_every = 1;
  bool anchor_drag = false;
};
int runSim(const SimArgs& args);

struct BenchSimArgs {
  RobotArgs robot;
  long steps = 10000;
  int repeats = 3;
  double tilt = 0.3;  // initial forward pitch of the root [rad]: enough to topple
  bool json = false;
  bool vs_mujoco = false;
};
int runBenchSim(const BenchSimArgs& args);

struct BenchAccuracyArgs {
  RobotArgs robot{"humanoid32", {}, false, false, {}};
  double duration = 0;  // simulated time of each scenario [s]; 0: 2 s knee contact, 1 s flight
  bool json = false;
};
int runBenchAccuracy(const BenchAccuracyArgs& args);

struct BenchVerticesArgs {
  RobotArgs robot;
  std::vector<int> budgets{16, 32, 64, 128};  // geometry.max_vertices values, each against the full geometry
  double duration = 3.0;                      // simulated time per run [s]
  int repeats = 3;
  double tilt = 0.3;  // the topple's initial forward pitch [rad]
  bool json = false;
};
int runBenchVertices(const BenchVerticesArgs& args);

}  // namespace simplan::cli

namespace simplan::cli {

struct PlanArgs {
  std::string problem;
  std::string out;
  std::string algorithm;          // empty: the problem's
  long long seed = -1;            // < 0: the problem's
  int threads = 0;
  int population = -1;            // < 0: the problem's
  long budget_rollouts = -1;      // < 0: the problem's
  double budget_seconds = -1;     // < 0: the problem's
  bool resume = false;
  bool quiet = false;
  bool refine = false;
  int refine_seeds = -1;          // < 0: the problem's
  int refine_after_top = 0;       // > 0: PlanOptions::refine_after_top_level
  bool no_pictures = false;       // skip the PNG plots, the snapshot strip and the viewer
  bool no_robustness = false;     // skip the robustness check at the end
  int robustness_scenarios = 50;
  // The problem on another robot (a fitted overlay), and its robustness ranges from a fit: plan
  // writes the problem so changed into --out as problem.yaml and plans that, so that every later
  // command on the run folder (robustness, replay, render) meets the same problem.
  std::string robot;
  std::string from_identification;
  double sigmas = -1;             // < 0: the problem's, else 2
  // Plan on the nominal robot alone (robustness.scenarios: 1 and goal_margin: 1, written into --out's
  // problem.yaml the same way); the check at the end still draws its fresh worlds from the problem's ranges.
  bool nominal = false;
};
int runPlan(const PlanArgs& args);

struct InitRobotArgs {
  RobotArgs robot;   // the URDF
  std::string out;   // NAME.yaml
  double seconds = 5.0;  // of PD hold in the standing check
  double armature = 0;   // [kg m^2] the servos' reflected rotor inertia; 0: a floor scaled by the mass
};
int runInitRobot(const InitRobotArgs& args);

struct SettleArgs {
  RobotArgs robot;
  std::string posture;  // an overlay posture name or a YAML file {joint: value}
  double seconds = 2.0;
  double pitch = 0.0;
  double yaw = 0.0;
  bool json = false;
  std::string goal_for;  // a start posture: print the goal block of `posture` from it
};
int runSettle(const SettleArgs& args);

struct BenchSearchArgs {
  std::vector<std::string> problems;    // default: the three knee problems
  std::vector<std::string> algorithms{"paper-ea", "cmaes", "nlopt:ISRES", "nlopt:CRS2_LM"};
  int seeds = 3;
  double budget_seconds = 300;          // per run
  int threads = 0;
  std::string out;                      // folder for each run's output (default: a temporary one)
  bool json = false;
};
int runBenchSearch(const BenchSearchArgs& args);

}  // namespace simplan::cli

namespace simplan::cli {

struct BenchRolloutsArgs {
  std::string problem;
  int genes = 256;    // random genes per measurement (the same set for every thread count)
  int repeats = 3;
  int threads = 0;    // compared with 1; 0: all cores
  bool json = false;
};
int runBenchRollouts(const BenchRolloutsArgs& args);

}  // namespace simplan::cli

namespace simplan::cli {

struct RefineArgs {
  std::string run_dir;
  std::string out;
  std::string problem;   // default: the run's problem
  int seeds = -1;        // < 0: the problem's refine.seeds
  int threads = 0;
  double budget_seconds = 0;  // wall budget over all seeds (RefineOptions::max_seconds); 0: none
  bool quiet = false;
};
int runRefine(const RefineArgs& args);

struct BenchRefineArgs {
  std::vector<std::string> problems;  // default: the three knee problems
  int seeds = 1;                      // seeds first_seed .. first_seed + seeds - 1
  int first_seed = 1;
  double budget_seconds = 120;        // per run: stage 1 alone, or half stage 1 and half Ipopt
  // > 0: the two-stage arm hands over once stage 1's top level held this many generations
  // (PlanOptions::refine_after_top_level) instead of at half the budget.
  int handover = 0;
  int threads = 0;
  int scenarios = 50;                 // fresh worlds of the robustness check of both motions
  std::string out;
  bool json = false;
};
int runBenchRefine(const BenchRefineArgs& args);

struct BenchReportArgs {
  std::string dir;     // a bench/run_all output folder
  std::string out;     // write the regenerated Markdown here (default: stdout unless --update)
  std::string update;  // rewrite the generated blocks of this document (docs/benchmarks.md)
};
int runBenchReport(const BenchReportArgs& args);

}  // namespace simplan::cli

namespace simplan::cli {

struct RecordArgs {
  std::string source;       // a problem YAML or a planning run's folder
  std::string targets;      // trajectory CSV whose qd_ columns replace the source's motion, or empty
  std::string true_params;  // hidden values
  std::string noise;        // empty: no noise
  std::string out;          // LOG: NAME.csv (and NAME.yaml beside it)
  double duration = 0;      // [s]; 0: the motion's own (t_m + settle)
  double sample_period = 1e-3;
  double smoothing = 0;     // contact smoothing length [m]; > 0 also drags anchors
  long long noise_seed = -1;  // < 0: noise.yaml's
  std::string engine = "simplan";  // simplan | mujoco: which engine plays the robot
};
int runRecord(const RecordArgs& args);
// What `record` runs: the problem's start, settle and simulation, under `trajectory`'s qd_ columns
// (linear between rows; empty: the problem's straight path start -> goal) for `duration` seconds
// (0: the motion's own), every `sample_period`; `smoothing` > 0 smooths the contact law.
RecordSpec recordSpecOf(const Model& model, const Problem& problem, const std::string& trajectory, double duration,
                        double sample_period, double smoothing);

struct BenchIdentifyArgs {
  int draws = 5;
  long long seed = 2027;
  int repeats = 2;                   // experiments per draw, each with its own noise seeds
  std::vector<std::string> engines;  // simplan and/or mujoco (default both)
  double range = 0.3;                // hidden values within this fraction of the robot's own
  double offset_range = 0.01;        // [rad or m] half-width of the joint offsets' draw
  int max_iterations = -1;           // < 0: the ident files'
  int threads = 0;
  std::string out;
  bool json = false;
};
int runBenchIdentify(const BenchIdentifyArgs& args);

struct IdentifyArgs {
  std::vector<std::string> logs;
  std::string params;       // ident.yaml
  std::string out;          // identified.yaml
  std::string robot_out;    // fitted overlay, or empty
  std::string truth;        // true_params.yaml to compare with, or empty
  int threads = -1;         // < 0: ident.yaml's
  int max_iterations = -1;  // < 0: ident.yaml's
  bool progress = false;
};
int runIdentify(const IdentifyArgs& args);

struct ExperimentArgs {
  std::string problem;      // its robot, start posture, environment and robustness ranges (safety)
  std::string params;       // ident.yaml: what the experiment should determine
  std::string out;          // targets CSV (and OUT.json, every candidate's figures)
  int candidates = 24;
  long long seed = 1;
  int keyframes = 0;        // 0: the default
  int threads = 0;
};
int runExperiment(const ExperimentArgs& args);

struct ApplyParamsArgs {
  std::string robot;
  std::string params;       // true_params.yaml form: groups and parameters {name: value}
  std::string out;          // the overlay to write
};
int runApplyParams(const ApplyParamsArgs& args);

struct ExportArgs {
  std::string run_dir;
  std::string mat;             // output .mat
  std::string problem;         // default: the run's
  std::string identification;  // default: the run folder's identified.yaml / identification.json
  std::string accuracy;        // `simplan bench accuracy --json` output to include
};
int runExport(const ExportArgs& args);

struct RenderArgs {
  std::string run_dir;
  std::string out;
  std::string problem;         // default: the run's
  std::vector<double> times;   // snapshot instants; empty: `snapshots` evenly spread
  int snapshots = 6;
  int panel_width = 300, panel_height = 380;
  double azimuth = -60, elevation = 12;
  double fps = 30;
  bool plots = false;          // also the PNG plots (matlab_export/*.m through octave-cli)
};
int runRender(const RenderArgs& args);

// What `plan` leaves beside result.json: run.mat always; with `pictures` also the PNG plots (when
// octave-cli is installed; a note otherwise), snapshots.png and viewer.html. Never fails the run:
// a failure here is reported on stderr and the planning result stands.
void writeRunExtras(const std::string& run_dir, bool pictures, bool quiet);

// The PNG plots of run.mat by matlab_export/simplan_plots.m in octave-cli. Returns the number of
// plots written, or -1 with `note` saying why none were (octave-cli or the scripts not found,
// or Octave failed).
int writeOctavePlots(const std::string& mat_path, const std::string& out_dir, std::string& note);

}  // namespace simplan::cli

namespace simplan::cli {

struct ReplayArgs {
  std::string run_dir;
  std::string engine = "mujoco";
  std::string out;
  std::string problem;              // default: the run's
  std::string targets = "gene";     // gene: result.json's gene; csv: best_trajectory.csv's qd_ columns
  int record_every = 1;
  double fall_height_fraction = 0.5;
  bool no_pictures = false;         // skip the PNG plots (matlab_export/simplan_replay_plots.m)
};
int runReplay(const ReplayArgs& args);

}  // namespace simplan::cli

namespace simplan::cli {

struct RobustnessArgs {
  std::string run_dir;
  std::string problem;      // default: the run's
  std::string ranges;       // a YAML file whose robustness section replaces the problem's
  std::string robot;        // the robot to check the motion on (default: the problem's), e.g. a hidden "real" one
  int scenarios = 50;
  long long seed = -1;      // < 0: fresh, from the run's seed
  int threads = 0;
  bool no_mujoco = false;
  bool no_pictures = false;
  bool quiet = false;
};
int runRobustness(const RobustnessArgs& args);

// The robustness check of a run folder's motion (after plan, or by simplan robustness): robustness.csv,
// robustness.json and robustness.png in the folder, and the `robustness` section of its result.json.
// Prints one line of what it found.
void writeRobustnessCheck(const RobustnessArgs& args);

}  // namespace simplan::cli

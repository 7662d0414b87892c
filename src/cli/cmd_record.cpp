// simplan record: a synthetic experiment log (docs/formats.md, "Experiment log") of a planning run's
// best motion, of a target CSV, or of a problem's straight path from start to goal, on the robot
// with hidden parameter values, sensor noise and biases.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/run_result.hpp"
#include "config/csv_reader.hpp"
#include "simplan/error.hpp"
#include "simplan/identify.hpp"
#include "simplan/mujoco_record.hpp"
#include "simplan/problem.hpp"
#include "simplan/trajectory.hpp"

namespace simplan::cli {

namespace fs = std::filesystem;

namespace {

// The qd_<joint> columns of a trajectory CSV, with their times.
void readTargets(const std::string& path, const Model& m, std::vector<double>& time, std::vector<VecX>& targets) {
  const config::CsvText csv = config::readCsvText(path);
  const auto& cols = csv.columns;
  std::vector<int> joint(cols.size(), -1);
  std::vector<char> seen(m.nj(), 0);
  for (size_t i = 0; i < cols.size(); ++i)
    if (cols[i].rfind("qd_", 0) == 0) {
      joint[i] = m.jointIndex(cols[i].substr(3));
      if (joint[i] < 0) throw Error(path, 1, cols[i], "no moving joint of that name in " + m.name);
      seen[joint[i]] = 1;
    }
  if (cols[0] != "time") throw Error(path, 1, "time", "first column must be 'time'");
  for (int j = 0; j < m.nj(); ++j)
    if (!seen[j]) throw Error(path, 1, "qd_" + m.joints[j].name, "missing column");
  for (const auto& row : csv.rows) {
    VecX t(m.nj());
    for (size_t i = 1; i < cols.size(); ++i)
      if (joint[i] >= 0) t[joint[i]] = csv.number(row, i);
    time.push_back(csv.number(row, 0));
    targets.push_back(t);
  }
  if (time.empty()) throw Error(path, 0, "", "no rows");
}

// When the robot fell during the experiment (its root more than 0.5 rad from its start attitude),
// the first time it did: a fit to such a log fits the fall, and on hardware the experiment is over.
double fallTime(const Model& m, const ExperimentLog& log) {
  if (!log.present[Channels::attitude(m)]) return -1;
  for (int r = 0; r < log.rows(); ++r)
    if (attitudeChange(m, log.measured, r) > 0.5) return log.time[r];
  return -1;
}

}  // namespace

RecordSpec recordSpecOf(const Model& model, const Problem& problem, const std::string& trajectory, double duration,
                        double sample_period, double smoothing) {
  RecordSpec spec;
  spec.start_joints = problem.start_joints;
  spec.start_pitch = problem.start_pitch;
  spec.settle_time = problem.start_settle_time;
  spec.environment = problem.environment;
  spec.sim = problem.sim;
  spec.sim.self_collision_every = 0;
  spec.sim.contact_smoothing = smoothing;
  if (smoothing > 0) spec.sim.anchor = AnchorMode::Drag;
  spec.sample_period = sample_period;

  // Targets as a function of time: the run's recorded q_d (linear between its rows), or the
  // straight path start -> goal over the shortest t_m of the problem, then the goal held.
  std::vector<double> tt;
  std::vector<VecX> tq;
  double natural = 0;
  std::unique_ptr<PostureTrajectory> straight;
  if (!trajectory.empty()) {
    readTargets(trajectory, model, tt, tq);
    natural = tt.back() + problem.sim.dt;
  } else {
    MatX control(2, model.nj());
    control.row(0) = problem.start_joints.transpose();
    control.row(1) = problem.goal_joints.transpose();
    straight = std::make_unique<PostureTrajectory>(Interpolation::Lagrange, control, problem.space.duration_min);
    natural = problem.space.duration_min + problem.space.settle_time;
  }
  const long rows = std::max(1L, std::lround((duration > 0 ? duration : natural) / sample_period));
  spec.targets.resize(rows, model.nj());
  VecX q(model.nj());
  for (long r = 0; r < rows; ++r) {
    const double t = r * sample_period;
    if (straight) {
      straight->at(t, q);
    } else {
      const auto it = std::upper_bound(tt.begin(), tt.end(), t);
      const size_t k = it - tt.begin();
      if (k == 0) q = tq.front();
      else if (k == tt.size()) q = tq.back();
      else {
        const double a = (t - tt[k - 1]) / (tt[k] - tt[k - 1]);
        q = (1 - a) * tq[k - 1] + a * tq[k];
      }
    }
    spec.targets.row(r) = q.transpose();
  }

  return spec;
}

int runRecord(const RecordArgs& args) {
  // A run folder names its problem in result.json.
  std::string problem_path = args.source, trajectory;
  if (fs::is_directory(args.source)) {
    problem_path = runProblem(args.source);
    trajectory = (fs::path(args.source) / "best_trajectory.csv").string();
  }
  if (!args.targets.empty()) trajectory = args.targets;
  const Model model = loadRobot(robotPathOf(problem_path), {});
  const Problem problem = readProblem(problem_path, model);
  VecX x_true;
  const ParameterSet truth = readTrueParameters(args.true_params, model, x_true);
  NoiseModel noise = args.noise.empty() ? NoiseModel{} : readNoise(args.noise);
  if (args.noise_seed >= 0) noise.seed = static_cast<unsigned long long>(args.noise_seed);
  if (!(args.sample_period > 0)) throw Error("", 0, "--sample-period", "must be positive");
  const bool mujoco = args.engine == "mujoco";
  if (!mujoco && args.engine != "simplan")
    throw Error("", 0, "--engine", "unknown engine '" + args.engine + "' (known: simplan, mujoco)");
  if (mujoco && args.smoothing > 0)
    throw Error("", 0, "--smoothing", "MuJoCo has its own contact; the smoothing is simplan's (drop one of the two)");

  const RecordSpec spec = recordSpecOf(model, problem, trajectory, args.duration, args.sample_period, args.smoothing);
  const long rows = spec.targets.rows();

  if (mujoco)
    for (const std::string& name : parametersWithoutMujocoCounterpart(truth))
      std::cout << "note: " << args.true_params << ": '" << name
                << "' has no counterpart in MuJoCo, whose contact is its own; it is not applied\n";
  ExperimentLog log = mujoco ? recordExperimentInMujoco(model, truth, x_true, noise, spec)
                             : recordExperiment(model, truth, x_true, noise, spec);
  log.csv_path = csvPathOf(args.out);
  log.sidecar_path = sidecarPathOf(args.out);
  const fs::path parent = fs::path(log.csv_path).parent_path();
  if (!parent.empty()) fs::create_directories(parent);
  std::ostringstream extra;
  extra << "synthetic:   # how simplan record made this log (not read by identify)\n"
        << "  source: " << fs::absolute(args.source).lexically_normal().string() << "\n"
        << "  true_params: " << fs::absolute(args.true_params).lexically_normal().string() << "\n"
        << "  noise: " << (args.noise.empty() ? std::string("none") : fs::absolute(args.noise).lexically_normal().string()) << "\n"
        << "  noise_seed: " << noise.seed << "\n"
        << "  engine: " << args.engine << "\n"
        << "  dt: " << spec.sim.dt << "\n";
  if (!mujoco)
    extra << "  contact_smoothing: " << spec.sim.contact_smoothing << "\n"
          << "  anchor: " << (spec.sim.anchor == AnchorMode::Drag ? "drag" : "reset") << "\n";
  writeLog(log, model, extra.str());
  std::cout << "recorded " << log.rows() << " rows (" << rows * args.sample_period << " s at " << args.sample_period
            << " s) of " << (trajectory.empty() ? "the straight path of " + problem_path : trajectory) << " with "
            << truth.size() << " hidden values" << (mujoco ? " in MuJoCo" : "") << "\nwrote " << log.csv_path << " and " << log.sidecar_path << "\n";
  if (const double t = fallTime(model, log); t >= 0)
    std::cout << "warning: the robot fell during the experiment (its root passed 0.5 rad of tilt at " << t
              << " s): a fit to this log fits the fall; design a gentler experiment\n";
  return 0;
}

}  // namespace simplan::cli

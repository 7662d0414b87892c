// simplan sim: simulate a robot under PD control (hold a posture, or follow a target trajectory) and
// write the trajectory CSV.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "cli/commands.hpp"
#include "config/csv_reader.hpp"
#include "simplan/error.hpp"
#include "simplan/planner.hpp"
#include "simplan/recording.hpp"
#include "simplan/simulator.hpp"

namespace simplan::cli {

namespace {

// Joint targets over time from a CSV: "time,<joint>,..." (absent joints hold the initial posture),
// or a simplan recording, whose qd_<joint> columns are used. Linear in between, held after the end.
struct TargetTrajectory {
  std::vector<double> time;
  std::vector<VecX> targets;

  static TargetTrajectory read(const std::string& path, const Model& m, const VecX& initial) {
    const config::CsvText csv = config::readCsvText(path);
    const auto& cols = csv.columns;
    bool recording = false;
    for (const auto& c : cols) recording = recording || c.rfind("qd_", 0) == 0;
    if (cols[0] != "time") throw Error(path, 1, cols[0], "first column must be 'time'");
    std::vector<int> joint_of(cols.size(), -1);
    for (size_t i = 1; i < cols.size(); ++i) {
      const std::string name = recording ? (cols[i].rfind("qd_", 0) == 0 ? cols[i].substr(3) : "") : cols[i];
      if (recording && name.empty()) continue;  // the recording's other columns
      joint_of[i] = m.jointIndex(name);
      if (joint_of[i] < 0) throw Error(path, 1, cols[i], "no moving joint of that name in " + m.name);
    }
    TargetTrajectory t;
    for (const auto& row : csv.rows) {
      VecX target = initial;
      const double time = csv.number(row, 0);
      for (size_t i = 1; i < cols.size(); ++i)
        if (joint_of[i] >= 0) target[joint_of[i]] = csv.number(row, i);
      if (!t.time.empty() && time <= t.time.back()) throw Error(path, row.line, "time", "times must increase");
      t.time.push_back(time);
      t.targets.push_back(target);
    }
    if (t.time.empty()) throw Error(path, 0, "", "no rows");
    return t;
  }

  void at(double time, VecX& out) const {
    if (time <= this->time.front()) {
      out = targets.front();
      return;
    }
    if (time >= this->time.back()) {
      out = targets.back();
      return;
    }
    const auto it = std::upper_bound(this->time.begin(), this->time.end(), time);
    const size_t k = it - this->time.begin();
    const double a = (time - this->time[k - 1]) / (this->time[k] - this->time[k - 1]);
    out = (1 - a) * targets[k - 1] + a * targets[k];
  }
};

// Refuses a recording that would not fit in memory or on the disk that holds `out`, before
// simulating for minutes and then failing to write it (a --duration of a day at every step).
void checkRecordingFits(const Model& m, long rows, const std::string& out) {
  const RecordingCost cost = recordingCost(m, rows);
  const auto gib = [](double bytes) { return bytes / 1073741824.0; };
  char msg[320];
  std::filesystem::path dir = std::filesystem::absolute(out);
  while (!dir.empty() && !std::filesystem::exists(dir) && dir != dir.parent_path()) dir = dir.parent_path();
  std::error_code ec;
  const std::filesystem::space_info space = std::filesystem::space(dir, ec);
  if (!ec && cost.disk_bytes > double(space.available)) {
    std::snprintf(msg, sizeof msg,
                  "recording %ld rows needs up to %.1f GiB on disk; %s has %.1f GiB free (raise --record-every or "
                  "shorten --duration)",
                  rows, gib(cost.disk_bytes), dir.string().c_str(), gib(double(space.available)));
    throw Error("", 0, "--record-every", msg);
  }
  if (const double available = availableMemoryBytes(); available > 0 && cost.memory_bytes > 0.8 * available) {
    std::snprintf(msg, sizeof msg,
                  "recording %ld rows needs up to %.1f GiB of memory; this machine has %.1f GiB available (raise "
                  "--record-every or shorten --duration)",
                  rows, gib(cost.memory_bytes), gib(available));
    throw Error("", 0, "--record-every", msg);
  }
}

}  // namespace

int runSim(const SimArgs& args) {
  const Model model = loadRobot(args.robot.robot, args.robot.options());
  if (!(args.duration > 0)) throw Error("", 0, "--duration", "must be positive");
  SimOptions opt;
  opt.dt = args.dt;
  opt.anchor = args.anchor_drag ? AnchorMode::Drag : AnchorMode::Reset;
  const Simulator sim(model, Environment::flatGround(), opt);

  VecX joints = VecX::Zero(model.nj());
  if (!args.posture.empty()) {
    auto it = model.postures.find(args.posture);
    if (it == model.postures.end()) throw Error(model.overlay_path, 0, "--posture", "no posture named '" + args.posture + "'");
    joints = it->second;
  } else if (auto it = model.postures.find("stand"); it != model.postures.end()) {
    joints = it->second;
  }
  const VecX q = configurationOnGround(model, joints, args.tilt, args.drop);

  TargetTrajectory traj;
  if (!args.trajectory.empty()) traj = TargetTrajectory::read(args.trajectory, model, joints);
  const long n = std::lround(args.duration / opt.dt);
  checkRecordingFits(model, (n + args.record_every - 1) / args.record_every, args.out);

  SimData d(sim);
  reset(sim, d, q, VecX::Zero(model.nv));
  Recording rec(model);
  VecX target = joints, q_before, v_before;
  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < n; ++k) {
    const double time = d.time;
    if (!args.trajectory.empty()) traj.at(time, target);
    const bool record = k % args.record_every == 0;
    if (record) q_before = d.q, v_before = d.v;
    step(sim, d, target);
    if (record) rec.add(time, target, q_before, v_before, d.sensors);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::filesystem::create_directories(args.out);
  const std::string path = (std::filesystem::path(args.out) / "trajectory.csv").string();
  rec.write(path);
  std::cout << "simulated " << n << " steps of " << opt.dt << " s in " << wall << " s (" << n / wall
            << " steps/s, recording included)\n"
            << "final root position " << d.q.head<3>().transpose() << "\n"
            << "wrote " << path << " (" << rec.rows() << " rows)\n";
  return 0;
}

}  // namespace simplan::cli

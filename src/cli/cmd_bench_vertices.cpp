// simplan bench vertices: what geometry.max_vertices costs in accuracy and gains in speed. One robot
// is loaded with its full contact geometry and at each budget; every model runs the same scenarios
// at 1 ms: the topple of `bench sim` and, when the robot has `stand` and `kneel` postures, the knee
// drop of `bench accuracy`. The error of each budget is measured against the full geometry's run of
// the same scenario, as `bench accuracy` measures a time step against its reference. The runs of all
// budgets alternate within each repeat, so that a shift of the shared machine's load hits them alike.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "simplan/error.hpp"
#include "simplan/simulator.hpp"
#include "simulator/accuracy.hpp"

namespace simplan::cli {

namespace {

struct Result {
  int budget = 0;  // 0: the full geometry
  int vertices = 0;
  double coverage = 0;
  std::vector<double> steps_per_s;
  accuracy::Trajectory last;
  accuracy::Errors errors;
  double root_rms = 0, root_end = 0;  // root position against the full geometry's [m]
};

}  // namespace

int runBenchVertices(const BenchVerticesArgs& args) {
  if (args.budgets.empty()) throw Error("", 0, "--max-vertices", "give at least one budget");
  std::vector<std::unique_ptr<Model>> models;
  std::vector<Result> results;
  std::vector<int> budgets{0};
  for (int b : args.budgets) budgets.push_back(b);
  for (int b : budgets) {
    LoadOptions o = args.robot.options();
    o.max_vertices.reset();
    if (b > 0) o.max_vertices = b;
    models.push_back(std::make_unique<Model>(loadRobot(args.robot.robot, o)));
    Result r;
    r.budget = b;
    r.vertices = models.back()->nvertex();
    for (const Frame& f : models.back()->frames) r.coverage = std::max(r.coverage, f.decimation_coverage);
    results.push_back(r);
  }
  const Model& full = *models[0];

  // The scenarios, one per model (a scenario points at its model).
  std::vector<std::string> names{"topple"};
  const bool knees = full.postures.count("stand") && full.postures.count("kneel");
  if (knees) names.push_back("knee drop");
  nlohmann::ordered_json out;
  out["robot"] = full.name;
  out["overlay"] = full.overlay_path;
  out["contact_law"] = full.contact_law == ContactLaw::Patch ? "patch" : "vertex";
  out["steps_per_run"] = std::lround(args.duration / 1e-3);
  out["repeats"] = args.repeats;
  for (const std::string& name : names) {
    std::vector<accuracy::Scenario> scenarios;
    for (const auto& m : models)
      scenarios.push_back(name == "topple" ? accuracy::toppleScenario(*m, args.duration, args.tilt)
                                           : accuracy::kneeContactScenario(*m, args.duration));
    std::vector<Result> rs = results;
    for (int rep = 0; rep < args.repeats; ++rep)
      for (size_t i = 0; i < scenarios.size(); ++i) {
        rs[i].last = accuracy::simulate(scenarios[i], 1e-3);
        rs[i].steps_per_s.push_back(rs[i].last.steps / std::max(rs[i].last.wall, 1e-12));
      }
    // The time step's own error, for scale: the full geometry at half the step against itself.
    Result half = rs[0];
    half.last = accuracy::simulate(scenarios[0], 5e-4);
    const accuracy::Trajectory& ref = rs[0].last;
    auto measure = [&](Result& r) {
      r.errors = accuracy::compare(full, ref, r.last);
      double s = 0;
      const size_t n = std::min(ref.q.size(), r.last.q.size());
      for (size_t k = 0; k < n; ++k) s += (r.last.q[k].head<3>() - ref.q[k].head<3>()).squaredNorm();
      const bool whole = !r.last.diverged && n == ref.q.size() && n > 0;
      r.root_rms = whole ? std::sqrt(s / n) : NAN;
      r.root_end = whole ? (r.last.q[n - 1].head<3>() - ref.q[n - 1].head<3>()).norm() : NAN;
    };
    for (Result& r : rs) measure(r);
    measure(half);

    const double base = median(rs[0].steps_per_s);
    // Text for a reader, or JSON alone for bench/run_all.
    auto say = [&](auto... a) {
      if (!args.json) std::printf(a...);
    };
    say("%s, %s: %.1f s at 1 ms, median of %d; errors against the full geometry's run, sampled every 10 ms\n",
                full.name.c_str(), name.c_str(), args.duration, args.repeats);
    say("  %12s  %8s  %13s  %10s  %7s  %13s  %13s  %17s  %15s\n", "max_vertices", "vertices",
                "coverage [mm]", "steps/s", "speed", "root end [m]", "root RMS [m]", "attitude RMS [rad]",
                "joint RMS [rad]");
    if (half.last.diverged)
      say("  %12s  diverged after %ld steps\n", "full, 0.5 ms", half.last.steps);
    else
      say("  %12s  %8d  %13s  %10s  %7s  %13.4f  %13.4f  %17.4f  %15.4f   (the time step's own error)\n",
                  "full, 0.5 ms", half.vertices, "", "", "", half.root_end, half.root_rms, half.errors.rms_attitude,
                  half.errors.rms_joint);
    out["half_step_errors"][name] = {{"root_end_error_m", jsonNumber(half.root_end)},
                                     {"root_rms_error_m", jsonNumber(half.root_rms)},
                                     {"rms_attitude_rad", jsonNumber(half.errors.rms_attitude)},
                                     {"rms_joint_rad", jsonNumber(half.errors.rms_joint)}};
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    for (const Result& r : rs) {
      const double sps = median(r.steps_per_s);
      say("  %12s  %8d  %13.1f  %10.0f  %6.2fx", r.budget ? std::to_string(r.budget).c_str() : "full",
                  r.vertices, 1000 * r.coverage, sps, sps / base);
      if (r.last.diverged)
        say("  diverged after %ld steps\n", r.last.steps);
      else
        say("  %13.4f  %13.4f  %17.4f  %15.4f\n", r.root_end, r.root_rms, r.errors.rms_attitude,
                    r.errors.rms_joint);
      nlohmann::ordered_json row;
      row["max_vertices"] = r.budget ? nlohmann::ordered_json(r.budget) : nlohmann::ordered_json(nullptr);
      row["vertices"] = r.vertices;
      row["coverage_m"] = r.coverage;
      row["steps_per_s"] = sps;
      row["speed_vs_full"] = sps / base;
      row["diverged"] = r.last.diverged;
      row["root_end_error_m"] = jsonNumber(r.root_end);
      row["root_rms_error_m"] = jsonNumber(r.root_rms);
      row["rms_attitude_rad"] = jsonNumber(r.errors.rms_attitude);
      row["rms_joint_rad"] = jsonNumber(r.errors.rms_joint);
      row["max_joint_rad"] = jsonNumber(r.errors.max_joint);
      rows.push_back(row);
    }
    out["scenarios"][name] = rows;
  }
  if (args.json) std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace simplan::cli

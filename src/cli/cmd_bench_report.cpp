// simplan bench report: the Markdown tables of docs/benchmarks.md from the outputs of bench/run_all.
// Each table is one section; docs/benchmarks.md holds each between <!-- bench:NAME begin --> and
// <!-- bench:NAME end -->, so that `--update` rewrites the figures and leaves the prose alone.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "simplan/error.hpp"

namespace simplan::cli {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::string fmt(const char* f, double v) {
  if (!std::isfinite(v)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}
std::string g3(double v) { return fmt("%.3g", v); }
std::string thousands(double v) {
  if (!std::isfinite(v)) return "-";
  const std::string digits = std::to_string(std::llabs(std::llround(v)));
  std::string s = v < 0 ? "-" : "";
  for (size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) s += ',';
    s += digits[i];
  }
  return s;
}

class Report {
 public:
  explicit Report(fs::path dir) : dir_(std::move(dir)) {
    const json m = read("meta.json");
    if (m.is_null()) throw Error(dir_.string(), 0, "meta.json", "not found: run bench/run_all --out DIR first");
    measured_ = "Measured " + m.value("date", "?") + " on " + std::to_string(m.value("cores", 0)) + " cores (" +
                m.value("cpu", "?") + ", " + std::to_string(m.value("memory_gib", 0)) + " GiB), `bench/run_all" +
                (m.value("mode", "full") == "full" ? std::string() : " --" + m.value("mode", std::string())) + "`.";
  }

  // The JSON of one output, or null where the run did not make it.
  json read(const std::string& name) const {
    std::ifstream in(dir_ / name);
    if (!in) return nullptr;
    try {
      return json::parse(in);
    } catch (const json::exception& e) {
      throw Error((dir_ / name).string(), 0, "json", e.what());
    }
  }
  std::string command(const std::string& name) const {
    std::ifstream in(dir_ / (name + ".cmd"));
    std::string line;
    std::getline(in, line);
    return line;
  }
  // The files NAME_*.json, sorted.
  std::vector<std::string> glob(const std::string& prefix) const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) {
      const std::string f = e.path().filename().string();
      if (f.rfind(prefix, 0) == 0 && e.path().extension() == ".json") out.push_back(e.path().stem().string());
    }
    std::sort(out.begin(), out.end());
    return out;
  }
  const fs::path& dir() const { return dir_; }
  const std::string& measured() const { return measured_; }

 private:
  fs::path dir_;
  std::string measured_;
};

struct Section {
  std::string name;
  std::string body;  // the table, then how it was measured
};

std::string footer(const Report& r, const std::vector<std::string>& commands) {
  std::string s = "\n" + r.measured() + " Command" + (commands.size() > 1 ? "s" : "") + ":\n\n```text\n";
  for (const auto& c : commands) s += c + "\n";
  return s + "```\n";
}

std::optional<Section> dynamics(const Report& r) {
  const json j = r.read("dynamics.json");
  if (j.is_null()) return std::nullopt;
  // name "aba/humanoid32_median" -> table[robot][aba]
  std::map<std::string, std::map<std::string, double>> t;
  std::vector<std::string> robots;
  for (const auto& b : j.at("benchmarks")) {
    if (b.value("aggregate_name", "") != "median") continue;
    const std::string run = b.at("run_name").get<std::string>();
    const auto slash = run.find('/');
    const std::string alg = run.substr(0, slash), robot = run.substr(slash + 1);
    const std::string unit = b.value("time_unit", "ns");
    const double scale = unit == "ns" ? 1e-3 : unit == "us" ? 1.0 : unit == "ms" ? 1e3 : 1e6;
    if (!t.count(robot)) robots.push_back(robot);
    t[robot][alg] = b.at("cpu_time").get<double>() * scale;
  }
  std::string s = "| robot | ABA [us] | RNEA [us] | CRBA [us] | FK (q, v) [us] |\n|---|---|---|---|---|\n";
  for (const auto& robot : robots) {
    auto v = [&](const char* a) { return t[robot].count(a) ? fmt("%.2f", t[robot][a]) : std::string("-"); };
    s += "| " + robot + " | " + v("aba") + " | " + v("rnea") + " | " + v("crba") + " | " + v("fk_qv") + " |\n";
  }
  s += "\nMedians of the repetitions, CPU time per call on one core, random states.\n";
  return Section{"dynamics", s + footer(r, {r.command("dynamics")})};
}

std::optional<Section> simulator(const Report& r) {
  const auto names = r.glob("sim_");
  if (names.empty()) return std::nullopt;
  std::string s =
      "| robot | DoF | vertices | simplan steps/s | MuJoCo steps/s | ratio | end root height, simplan / MuJoCo [m] |\n"
      "|---|---|---|---|---|---|---|\n";
  std::vector<std::string> cmds;
  for (const auto& n : names) {
    const json j = r.read(n + ".json");
    s += "| " + j.value("robot", n) + " | " + std::to_string(j.value("dof", 0)) + " | " +
         std::to_string(j.value("vertices", 0)) + " | " + thousands(j.value("steps_per_s", NAN)) + " | " +
         thousands(j.value("mujoco_steps_per_s", NAN)) + " | " + fmt("%.1f", j.value("ratio", NAN)) + " | " +
         fmt("%.3f", j.value("final_root_height", NAN)) + " / " + fmt("%.3f", j.value("mujoco_final_root_height", NAN)) +
         " |\n";
    cmds.push_back(r.command(n));
  }
  s += "\nThe topple from standing (root pitched 0.3 rad) under PD hold, 1 ms steps, one core, median of the "
       "repeats; MuJoCo in the same process on the same model.\n";
  return Section{"simulator", s + footer(r, cmds)};
}

std::optional<Section> accuracy(const Report& r) {
  const json j = r.read("accuracy.json");
  if (j.is_null()) return std::nullopt;
  std::string s = "| scenario | dt [ms] | RMS joint error [rad] | RMS attitude error [rad] | wall [s] |\n|---|---|---|---|---|\n";
  for (const char* key : {"knee_contact", "smooth_flight"}) {
    if (!j.contains(key)) continue;
    const json& sc = j.at(key);
    for (const auto& row : sc.at("rows")) {
      if (row.value("is_reference", false)) continue;
      s += "| " + sc.value("scenario", key) + " | " + g3(row.at("dt").get<double>() * 1e3) + " | " +
           (row.value("diverged", false) ? "diverged" : g3(row.value("rms_joint_rad", NAN))) + " | " +
           g3(row.value("rms_attitude_rad", NAN)) + " | " + g3(row.value("wall_s", NAN)) + " |\n";
    }
  }
  s += "\nErrors against simplan at dt = 1e-5 s (knee contact) and SUNDIALS CVODE (flight), RMS over samples "
       "every 10 ms.\n";
  return Section{"accuracy", s + footer(r, {r.command("accuracy")})};
}

// bench vertices: each robot overlay's budgets against its full contact geometry.
std::optional<Section> vertices(const Report& r) {
  const auto names = r.glob("vertices_");
  if (names.empty()) return std::nullopt;
  std::string s =
      "| robot | contact law | scenario | max_vertices | vertices | coverage [mm] | steps/s | speed | root end error [m] | "
      "root RMS error [m] | attitude RMS error [rad] | joint RMS error [rad] |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::vector<std::string> cmds;
  for (const auto& n : names) {
    const json j = r.read(n + ".json");
    for (const auto& [scenario, rows] : j.at("scenarios").items()) {
      const json half = j.at("half_step_errors").at(scenario);
      auto errors = [](const json& e) {
        return fmt("%.4f", e.value("root_end_error_m", NAN)) + " | " + fmt("%.4f", e.value("root_rms_error_m", NAN)) +
               " | " + fmt("%.4f", e.value("rms_attitude_rad", NAN)) + " | " + fmt("%.4f", e.value("rms_joint_rad", NAN));
      };
      const std::string head = "| " + j.value("robot", n) + " | " + j.value("contact_law", "?") + " | " + scenario + " | ";
      s += head + "full, dt 0.5 ms | | | | | " + errors(half) + " |\n";
      for (const auto& row : rows) {
        const bool full = row.at("max_vertices").is_null();
        s += head + (full ? std::string("full") : std::to_string(row.at("max_vertices").get<int>())) + " | " +
             thousands(row.value("vertices", 0)) + " | " + fmt("%.1f", 1000 * row.value("coverage_m", NAN)) + " | " +
             thousands(row.value("steps_per_s", NAN)) + " | " + fmt("%.2fx", row.value("speed_vs_full", NAN)) + " | " +
             (row.value("diverged", false) ? std::string("diverged | | |") : errors(row)) + " |\n";
      }
    }
    cmds.push_back(r.command(n));
  }
  s += "\nEach budget against the full contact geometry's run of the same scenario at 1 ms; \"full, dt 0.5 ms\" is the "
       "full geometry at half the step against the same run (the time step's own error). Coverage: the largest "
       "distance from a dropped vertex to the kept ones. Steps/s: one core, median of the repeats, the budgets "
       "alternating within each repeat.\n";
  return Section{"vertices", s + footer(r, cmds)};
}

// bench rollouts: 1 thread against N threads, or under mpirun 1 rank against N ranks of 1 thread.
std::optional<Section> rollouts(const Report& r, const std::string& name) {
  const json j = r.read(name + ".json");
  if (j.is_null()) return std::nullopt;
  const bool mpi = name == "mpi";
  const int n = mpi ? j.value("ranks", 0) : j.value("threads", 0);
  std::string s = std::string("| problem | genes | mean steps | 1 ") + (mpi ? "rank" : "thread") + " [rollouts/s] | " +
                  (mpi ? "ranks" : "threads") + " | rollouts/s | ratio |\n|---|---|---|---|---|---|---|\n";
  s += "| " + fs::path(j.value("problem", "")).stem().string() + " | " + std::to_string(j.value("genes", 0)) + " | " +
       fmt("%.0f", j.value("mean_steps", NAN)) + " | " + fmt("%.1f", j.value("rollouts_per_s_1", NAN)) + " | " +
       std::to_string(n) + " | " + fmt("%.1f", j.value("rollouts_per_s_n", NAN)) + " | " +
       fmt("%.2f", j.value("ratio", NAN)) + " |\n";
  s += std::string("\nThe same random genes in one run, median of the repeats") +
       (mpi ? "; every rank runs one thread, and every gene's objective is checked to be the same either way.\n" : ".\n");
  return Section{mpi ? "mpi" : "threads", s + footer(r, {r.command(name)})};
}

std::optional<Section> search(const Report& r) {
  const json j = r.read("search.json");
  if (j.is_null()) return std::nullopt;
  std::string s =
      "| problem | algorithm | seed | feasible in every world | worlds feasible | first feasible: s (rollouts) | "
      "robust objective | nominal objective | t_m [s] | rollouts per gene |\n|---|---|---|---|---|---|---|---|---|---|\n";
  double budget = 0;
  for (const auto& e : j) {
    // The run folder's result.json has the ensemble's side (bench search reports what it minimized).
    std::string alg = e.value("algorithm", "");
    std::replace(alg.begin(), alg.end(), ':', '_');
    const json run = r.read("search/" + e.value("problem", "") + "/" + alg + "/" + std::to_string(e.value("seed", 0)) +
                            "/result.json");
    const json ens = run.is_null() ? json() : run.value("ensemble", json());
    const double first = e.value("first_feasible_seconds", -1.0);
    budget = e.value("budget_seconds", 0.0);
    const bool robust = !ens.is_null();
    s += "| " + e.value("problem", "") + " | " + e.value("algorithm", "") + " | " + std::to_string(e.value("seed", 0)) +
         " | " + ((robust ? ens.value("feasible", false) : e.value("feasible", false)) ? "yes" : "no") + " | " +
         (robust ? std::to_string(ens.value("feasible_worlds", 0)) + " of " + std::to_string(ens.value("per_world", json::array()).size())
                 : std::string("-")) +
         " | " +
         (first < 0 ? std::string("-")
                    : fmt("%.1f", first) + " (" + std::to_string(e.value("first_feasible_rollouts", 0L)) + ")") +
         " | " + (robust ? g3(ens.value("objective", NAN)) : std::string("-")) + " | " +
         g3(run.is_null() ? e.value("best", NAN) : run.value("objective", NAN)) + " | " + fmt("%.2f", e.value("t_m", NAN)) +
         " | " + (run.is_null() ? std::string("-") : fmt("%.2f", run.value("rollouts_per_gene", NAN))) + " |\n";
  }
  s += "\nEach run a fixed " + fmt("%.0f", budget) +
       " s with no stagnation stop. The search minimizes the robust objective (the mean over the problem's worlds); "
       "feasible means feasible in every world, first feasible is when the search first found such a gene. The "
       "nominal objective is the best gene's on the nominal robot alone.\n";
  return Section{"search", s + footer(r, {r.command("search")})};
}

std::optional<Section> robustness(const Report& r) {
  const auto names = r.glob("robustness_");
  if (names.empty()) return std::nullopt;
  std::string s = "| run | fresh worlds reached | MuJoCo |\n|---|---|---|\n";
  std::vector<std::string> cmds;
  for (const auto& n : names) {
    const json j = r.read(n + ".json");
    const json& mj = j.value("mujoco", json::object());
    const int worlds = j.value("scenarios", 0);
    const std::string mujoco = mj.is_null() || mj.empty() ? "-"
                               : mj.value("reached", false) ? "reached"
                               : mj.value("fell", false) ? "fell at " + fmt("%.2f", mj.value("fall_time", NAN)) + " s"
                                                         : "ends " + fmt("%.2f", mj.value("root_distance", NAN)) + " m, " +
                                                               fmt("%.2f", mj.value("root_rotation", NAN)) + " rad from the goal";
    s += "| " + n.substr(std::string("robustness_").size()) + " | " + std::to_string(j.value("reached", 0)) + " of " +
         std::to_string(worlds) + " (" + fmt("%.0f", 100 * j.value("success_rate", NAN)) + "%) | " + mujoco + " |\n";
    cmds.push_back(r.command(n));
  }
  s += "\nReached: the root ends within the problem's soft limits of the goal and the robot did not fall.\n";
  return Section{"robustness", s + footer(r, cmds)};
}

std::optional<Section> replay(const Report& r) {
  const auto names = r.glob("replay_");
  if (names.empty()) return std::nullopt;
  std::string s = "| run | simplan | MuJoCo | MuJoCo - simplan: root max (RMS) [m] | joints max (RMS) [rad] |\n"
                  "|---|---|---|---|---|\n";
  auto verdict = [](const json& e) {
    if (e.value("reached", false))
      return "reached, " + fmt("%.3f", e.value("root_distance", NAN)) + " m, " + fmt("%.3f", e.value("root_rotation", NAN)) + " rad";
    if (e.value("fell", false)) return "fell at " + fmt("%.2f", e.value("fall_time", NAN)) + " s";
    return "not reached, " + fmt("%.3f", e.value("root_distance", NAN)) + " m, " + fmt("%.3f", e.value("root_rotation", NAN)) + " rad";
  };
  std::vector<std::string> cmds;
  for (const auto& n : names) {
    const json j = r.read(n + ".json");
    const json& d = j.at("differences");
    s += "| " + n.substr(std::string("replay_").size()) + " | " + verdict(j.at("simplan")) + " | " + verdict(j.at("mujoco")) +
         " | " + fmt("%.3f", d.at("root_position").value("max", NAN)) + " (" + fmt("%.3f", d.at("root_position").value("rms", NAN)) +
         ") | " + fmt("%.3f", d.at("joint_angle").value("max", NAN)) + " (" + fmt("%.3f", d.at("joint_angle").value("rms", NAN)) +
         ") |\n";
    cmds.push_back(r.command(n));
  }
  s += "\nEnd errors are the root's distance and rotation from the goal; a fall is the root beyond the hard limits "
       "around the start-to-goal path, or below half its height.\n";
  return Section{"replay", s + footer(r, cmds)};
}

std::optional<Section> refine(const Report& r) {
  const json j = r.read("refine.json");
  if (j.is_null()) return std::nullopt;
  std::string s = "| problem | seed | worlds | stage 1 alone | stage 1, first half | then Ipopt | two-stage against stage 1 "
                  "alone | fresh worlds reached, stage 1 alone / two stages | MuJoCo, stage 1 alone / two stages |\n"
                  "|---|---|---|---|---|---|---|---|---|\n";
  double budget = 0;
  auto obj = [](double f, bool feasible) { return g3(f) + (feasible ? " feasible" : " infeasible"); };
  auto reached = [](const json& e, const char* key) {
    return e.contains(key) ? std::string(e.value(key, false) ? "reached" : "not reached") : std::string("-");
  };
  for (const auto& e : j) {
    budget = e.value("budget_seconds", 0.0);
    const std::string rates = e.contains("stage1_success_rate")
                                  ? fmt("%.0f%%", 100 * e.value("stage1_success_rate", NAN)) + " / " +
                                        fmt("%.0f%%", 100 * e.value("two_stage_success_rate", NAN))
                                  : "-";
    s += "| " + e.value("problem", "") + " | " + std::to_string(e.value("seed", 0)) + " | " +
         std::to_string(e.value("worlds", 1)) + " | " + obj(e.value("stage1_objective", NAN), e.value("stage1_feasible", false)) +
         " | " + g3(e.value("half_stage1_objective", NAN)) + " | " +
         obj(e.value("two_stage_objective", NAN), e.value("two_stage_feasible", false)) + " | " +
         fmt("%+.1f%%", 100 * e.value("improvement", NAN)) + " | " + rates + " | " +
         reached(e, "stage1_mujoco_reached") + " / " + reached(e, "two_stage_mujoco_reached") + " |\n";
  }
  s += "\nStage 1 alone for " + fmt("%.0f", budget) +
       " s against stage 1 for half of it and Ipopt for the rest, same seed. Objectives and feasibility are what stage 1 "
       "minimizes: with an ensemble its robust score over all its worlds, which stage 2 minimizes smoothed and is "
       "judged on exactly. Fresh worlds: 50 drawn from a seed neither search used.\n";
  return Section{"refine", s + footer(r, {r.command("refine")})};
}

std::optional<Section> identification(const Report& r) {
  const fs::path p = r.dir() / "identify" / "identified.yaml";
  if (!fs::exists(p)) return std::nullopt;
  YAML::Node y;
  try {
    y = YAML::LoadFile(p.string());
  } catch (const YAML::Exception& e) {
    throw Error(p.string(), e.mark.line + 1, "yaml", e.msg);
  }
  std::string s = "| parameter | truth | fitted | relative error | error / std |\n|---|---|---|---|---|\n";
  for (const auto& kv : y["parameters"]) {
    const YAML::Node e = kv.second;
    const double v = e["value"].as<double>(), sd = e["std"].as<double>();
    const double t = e["truth"] ? e["truth"].as<double>() : NAN, err = v - t;
    s += "| " + kv.first.as<std::string>() + " | " + g3(t) + " | " + g3(v) + " | " + fmt("%.1e", t != 0 ? err / std::abs(t) : err) +
         " | " + (sd > 0 ? fmt("%.2g", err / sd) : std::string("-")) + " |\n";
  }
  s += "\n| signal | residual RMS before | after | unit |\n|---|---|---|---|\n";
  for (const auto& kv : y["residual_rms"])
    s += "| " + kv.first.as<std::string>() + " | " + g3(kv.second["before"].as<double>()) + " | " +
         g3(kv.second["after"].as<double>()) + " | " + kv.second["unit"].as<std::string>() + " |\n";
  const YAML::Node c = y["ceres"];
  s += "\n" + std::to_string(c["iterations"].as<int>()) + " Ceres iterations, " + std::to_string(c["rollouts"].as<long>()) +
       " rollouts, " + fmt("%.0f", c["wall_seconds"].as<double>()) + " s; two recordings of the sit-down with sensor noise "
       "and hidden parameters (problems/identify), fitted together.\n";
  return Section{"identification", s + footer(r, {r.command("record_1"), r.command("record_2"), r.command("identify")})};
}

// bench identify writes its own tables; they go in whole, under the command that made them.
std::optional<Section> identificationDraws(const Report& r) {
  const fs::path p = r.dir() / "identify_draws" / "bench_identify.md";
  std::ifstream in(p);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  return Section{"identification_draws", text.str() + footer(r, {r.command("identify_draws")})};
}

std::vector<Section> sections(const Report& r) {
  std::vector<Section> out;
  for (const auto& s : {dynamics(r), simulator(r), accuracy(r), vertices(r), rollouts(r, "rollouts"), rollouts(r, "mpi"),
                        search(r), robustness(r), replay(r), refine(r), identification(r),
                        identificationDraws(r)})
    if (s) out.push_back(*s);
  return out;
}

std::string begin(const std::string& n) { return "<!-- bench:" + n + " begin -->"; }
std::string end(const std::string& n) { return "<!-- bench:" + n + " end -->"; }

void writeAtomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream o(tmp);
    o << text;
    if (!o) throw Error(path.string(), 0, "write", "cannot write");
  }
  fs::rename(tmp, path);
}

// Replaces every generated block of the document by the section of that name; a section the document
// has no block for is an error, so that no regenerated table is dropped silently.
std::string updated(const std::string& doc_path, const std::string& doc, const std::vector<Section>& secs) {
  std::string out = doc;
  for (const auto& s : secs) {
    const auto b = out.find(begin(s.name)), e = out.find(end(s.name));
    if (b == std::string::npos || e == std::string::npos || e < b)
      throw Error(doc_path, 0, s.name, "has no block " + begin(s.name) + " ... " + end(s.name));
    const auto from = b + begin(s.name).size();
    out.replace(from, e - from, "\n" + s.body);
  }
  return out;
}

}  // namespace

int runBenchReport(const BenchReportArgs& args) {
  const Report report(args.dir);
  const std::vector<Section> secs = sections(report);
  if (secs.empty()) throw Error(args.dir, 0, "DIR", "holds no benchmark output");
  if (!args.update.empty()) {
    std::ifstream in(args.update);
    if (!in) throw Error(args.update, 0, "--update", "cannot read");
    std::stringstream ss;
    ss << in.rdbuf();
    writeAtomically(args.update, updated(args.update, ss.str(), secs));
    std::cerr << "bench report: " << secs.size() << " tables of " << args.update << " rewritten\n";
  }
  if (!args.out.empty() || args.update.empty()) {
    std::string text = "# Benchmarks, regenerated\n\n" + report.measured() + "\n";
    for (const auto& s : secs) text += "\n## " + s.name + "\n\n" + begin(s.name) + "\n" + s.body + end(s.name) + "\n";
    if (args.out.empty())
      std::cout << text;
    else
      writeAtomically(args.out, text);
  }
  return 0;
}

}  // namespace simplan::cli

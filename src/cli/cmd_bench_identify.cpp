// simplan bench identify: the identification example (problems/identify) on hidden values drawn at
// random around the robot's own, on logs that simplan's exact contact law and MuJoCo record: each
// parameter's error and its error in standard deviations, the residuals before and after, and
// whether the standard deviations cover the errors (checkStandardDeviations).
//
// Each fit's result is a JSON file written atomically under --out; a rerun reuses the fits already
// there (resume after a kill) when their hidden values match.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "simplan/error.hpp"
#include "simplan/identify.hpp"
#include "simplan/mujoco_record.hpp"
#include "simplan/problem.hpp"
#include "simplan/recording.hpp"

namespace simplan::cli {

namespace fs = std::filesystem;

namespace {

struct Fit {
  VecX truth, value, std, std_noise, std_law, std_start, std_exact, std_pd;
  VecX exact_step_reset, exact_step_drag;  // signed, empty when not measured
  VecX held;  // 1 where the fit held the parameter at its initial value (not determined by the logs)
  std::array<double, kSignalCount> rms_before{}, rms_after{};
  double seconds = 0, smoothing = -1;
  int iterations = 0;
  std::string termination;
};

nlohmann::json toJson(const VecX& v) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < v.size(); ++i) {
    if (std::isnan(v[i])) a.push_back(nullptr);
    else a.push_back(v[i]);
  }
  return a;
}

VecX fromJson(const nlohmann::json& a) {
  VecX v(static_cast<Eigen::Index>(a.size()));
  for (size_t i = 0; i < a.size(); ++i) v[i] = a[i].is_null() ? std::nan("") : a[i].get<double>();
  return v;
}

nlohmann::json toJson(const Fit& f) {
  return {{"truth", toJson(f.truth)},       {"value", toJson(f.value)},        {"std", toJson(f.std)},
          {"std_noise", toJson(f.std_noise)}, {"std_law", toJson(f.std_law)},
          {"std_start", toJson(f.std_start)},  {"std_exact", toJson(f.std_exact)}, {"std_pd", toJson(f.std_pd)},
          {"exact_step_reset", toJson(f.exact_step_reset)}, {"exact_step_drag", toJson(f.exact_step_drag)},
          {"held", toJson(f.held)},  {"rms_before", f.rms_before},
          {"rms_after", f.rms_after},       {"seconds", f.seconds},            {"smoothing", f.smoothing},
          {"iterations", f.iterations},     {"termination", f.termination}};
}

Fit fitFromJson(const nlohmann::json& j) {
  Fit f;
  f.truth = fromJson(j.at("truth"));
  f.value = fromJson(j.at("value"));
  f.std = fromJson(j.at("std"));
  f.std_noise = fromJson(j.at("std_noise"));
  f.std_law = fromJson(j.at("std_law"));
  f.std_start = fromJson(j.at("std_start"));
  // Fits written before these parts were measured have neither.
  f.std_exact = j.contains("std_exact") ? fromJson(j.at("std_exact")) : VecX::Zero(f.std.size());
  f.std_pd = j.contains("std_pd") ? fromJson(j.at("std_pd")) : VecX::Zero(f.std.size());
  if (j.contains("exact_step_reset")) f.exact_step_reset = fromJson(j.at("exact_step_reset"));
  if (j.contains("exact_step_drag")) f.exact_step_drag = fromJson(j.at("exact_step_drag"));
  f.held = fromJson(j.at("held"));
  f.rms_before = j.at("rms_before").get<std::array<double, kSignalCount>>();
  f.rms_after = j.at("rms_after").get<std::array<double, kSignalCount>>();
  f.seconds = j.at("seconds").get<double>();
  f.smoothing = j.at("smoothing").get<double>();
  f.iterations = j.at("iterations").get<int>();
  f.termination = j.at("termination").get<std::string>();
  return f;
}

// Parameters whose own value is 0: drawn within +-offset_range, and their errors given absolutely.
bool isOffset(const ParameterDef& p) { return p.kind == ParamKind::JointOffset || p.kind == ParamKind::ComOffset; }

// A uniform double in [0, 1) from the top 53 bits: the same on every standard library.
double uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// Hidden values around the robot's own: factors within +-range of each value, and offsets (whose own
// value is 0) within +-offset_range; inside the fit's bounds.
VecX drawHidden(const Model& model, const ParameterSet& set, double range, double offset_range, unsigned long long seed) {
  std::mt19937_64 rng(seed);
  VecX x(set.size());
  for (int i = 0; i < set.size(); ++i) {
    const ParameterDef& p = set.params[i];
    const double u = 2 * uniform(rng) - 1;
    if (p.kind == ParamKind::SensorBias)
      throw Error(set.path, p.line, p.name, "bench identify draws no sensor bias (fit it in your own study)");
    x[i] = isOffset(p) ? offset_range * u : currentValue(model, set, p) * (1 + range * u);
    x[i] = std::clamp(x[i], p.lower, p.upper);
  }
  return x;
}

std::string cell(const ParameterDef& p, double truth, double value, double stdev, bool held) {
  if (std::isnan(truth)) return "(no truth)";
  char buf[64];
  if (held) {
    std::snprintf(buf, sizeof buf, "held at %.3g (not determined)", value);
    return buf;
  }
  const double err = value - truth;
  const double z = stdev > 0 ? err / stdev : std::nan("");
  if (isOffset(p) || truth == 0)
    std::snprintf(buf, sizeof buf, "%+.4f (%.2g)", err, z);
  else
    std::snprintf(buf, sizeof buf, "%+.1f%% (%.2g)", 100 * err / std::abs(truth), z);
  return buf;
}

}  // namespace

int runBenchIdentify(const BenchIdentifyArgs& args) {
  if (args.draws < 1 || args.repeats < 1) throw Error("", 0, "--draws", "draws and repeats must be at least 1");
  if (!(args.range > 0 && args.range < 1)) throw Error("", 0, "--range", "must be in (0, 1)");
  std::vector<std::string> engines = args.engines.empty() ? std::vector<std::string>{"simplan", "mujoco"} : args.engines;
  for (const std::string& e : engines)
    if (e != "simplan" && e != "mujoco") throw Error("", 0, "--engine", "unknown engine '" + e + "' (known: simplan, mujoco)");
  const std::string src = SIMPLAN_SOURCE_DIR;
  const std::string problem_path = src + "/problems/sit_down.yaml", id = src + "/problems/identify";
  const std::string out = args.out.empty() ? (fs::temp_directory_path() / "simplan-bench-identify").string() : args.out;
  const Model model = loadRobot(robotPathOf(problem_path), {});
  const Problem problem = readProblem(problem_path, model);
  const NoiseModel noise0 = readNoise(id + "/noise.yaml");

  std::ostringstream md;
  nlohmann::json all = nlohmann::json::object();
  for (const std::string& engine : engines) {
    const bool mujoco = engine == "mujoco";
    const std::string params_path = id + (mujoco ? "/ident_mujoco.yaml" : "/ident.yaml");
    // The examples' experiments (problems/identify/README.md) at 1 ms, the exact contact law in
    // simplan's recording: 2 s of the sit-down, and for MuJoCo the 3 s squat, on which the two
    // engines agree at the hidden values.
    const std::string experiment = mujoco ? "squat" : "sit_down";
    const double duration = mujoco ? 3.0 : 2.0;
    const RecordSpec spec = recordSpecOf(model, problem, id + "/" + experiment + "_targets.csv", duration, 1e-3, 0.0);
    IdentifyConfig cfg = readIdentifyConfig(params_path, model);
    cfg.options.threads = args.threads;
    if (args.max_iterations >= 0) cfg.options.max_iterations = args.max_iterations;
    const ParameterSet& set = cfg.params;
    const std::vector<std::string> absent = mujoco ? parametersWithoutMujocoCounterpart(set) : std::vector<std::string>{};
    std::vector<std::string> names;
    for (const ParameterDef& p : set.params) names.push_back(p.name);

    std::vector<Fit> fits;
    std::vector<std::string> labels;
    for (int d = 0; d < args.draws; ++d) {
      const VecX hidden = drawHidden(model, set, args.range, args.offset_range, static_cast<unsigned long long>(args.seed) + d);
      for (int r = 0; r < args.repeats; ++r) {
        const std::string label = std::to_string(d + 1) + std::string(1, static_cast<char>('a' + r));
        const fs::path file = fs::path(out) / engine / ("fit_" + label + ".json");
        Fit fit;
        bool reused = false;
        if (std::ifstream in(file); in) {
          try {
            fit = fitFromJson(nlohmann::json::parse(in));
            VecX t = fit.truth;
            for (int i = 0; i < t.size(); ++i)
              if (std::isnan(t[i])) t[i] = hidden[i];
            reused = t.size() == hidden.size() && (t - hidden).cwiseAbs().maxCoeff() <= 1e-12 * (1 + hidden.cwiseAbs().maxCoeff());
          } catch (const std::exception&) {
            reused = false;  // a stale or foreign file: fit again
          }
        }
        if (!reused) {
          fs::create_directories(file.parent_path());
          std::vector<ExperimentLog> logs;
          for (int k = 1; k <= 2; ++k) {
            NoiseModel noise = noise0;
            // Seeds of their own: the example uses 1 and 2.
            noise.seed = 1000ULL * static_cast<unsigned long long>(d + 1) + 2ULL * static_cast<unsigned long long>(r) + k;
            logs.push_back(mujoco ? recordExperimentInMujoco(model, set, hidden, noise, spec)
                                  : recordExperiment(model, set, hidden, noise, spec));
            // Kept for a closer look (simplan identify reads them as a user's logs).
            ExperimentLog& log = logs.back();
            log.csv_path = (file.parent_path() / ("log_" + label + "_" + std::to_string(k) + ".csv")).string();
            log.sidecar_path = sidecarPathOf(log.csv_path);
            writeLog(log, model, "synthetic: {engine: " + engine + ", noise_seed: " + std::to_string(noise.seed) + "}\n");
          }
          std::fprintf(stderr, "bench identify: %s, draw %d, experiment %c: fitting ...\n", engine.c_str(), d + 1, 'a' + r);
          const IdentifySummary s = identify(model, logs, set, cfg.options);
          const int P = set.size();
          fit.truth = hidden;
          for (int i = 0; i < P; ++i)
            if (std::find(absent.begin(), absent.end(), set.params[i].name) != absent.end()) fit.truth[i] = std::nan("");
          fit.value = s.x;
          fit.std.resize(P), fit.std_noise.resize(P), fit.std_law.resize(P), fit.std_start.resize(P), fit.held.resize(P);
          fit.std_exact.resize(P), fit.std_pd.resize(P);
          fit.exact_step_reset = s.exact_step_reset, fit.exact_step_drag = s.exact_step_drag;
          for (int i = 0; i < P; ++i) {
            const ParameterEstimate& e = s.estimates[i];
            fit.std[i] = e.std, fit.std_noise[i] = e.std_noise, fit.std_law[i] = e.std_law, fit.std_start[i] = e.std_start;
            fit.std_exact[i] = e.std_exact, fit.std_pd[i] = e.std_pd;
            fit.held[i] = e.held.empty() ? 0.0 : 1.0;
          }
          fit.rms_before = s.rms_before, fit.rms_after = s.rms_after;
          fit.seconds = s.wall_seconds, fit.smoothing = s.smoothing, fit.iterations = s.iterations;
          fit.termination = s.termination;
          writeFileAtomically(file.string(), toJson(fit).dump(1) + "\n");
        }
        std::fprintf(stderr, "bench identify: %s, draw %d, experiment %c: %s in %.0f s (%d iterations)\n", engine.c_str(),
                     d + 1, 'a' + r, reused ? "reused" : "fitted", fit.seconds, fit.iterations);
        fits.push_back(fit);
        labels.push_back(label);
      }
    }

    // The table: one row per fit, each cell the error (relative, or absolute for offsets) and, in
    // brackets, the error in standard deviations.
    md << "#### Logs recorded by " << (mujoco ? "MuJoCo" : "simplan (exact contact law)") << ", the "
       << (mujoco ? "squat" : "sit-down") << "\n\n"
       << "Fit: `" << fs::path(params_path).lexically_relative(src).string() << "`. Cells: error (error / std).\n\n| fit |";
    for (const std::string& n : names) md << " " << n << " |";
    md << "\n|---|";
    for (size_t i = 0; i < names.size(); ++i) md << "---|";
    md << "\n";
    std::vector<VecX> truth, value, stdev;
    for (size_t f = 0; f < fits.size(); ++f) {
      md << "| " << labels[f] << " |";
      for (int i = 0; i < set.size(); ++i)
        md << " " << cell(set.params[i], fits[f].truth[i], fits[f].value[i], fits[f].std[i], fits[f].held[i] != 0) << " |";
      md << "\n";
      // A held parameter was not fitted, so its error says nothing of the std: left out of the check.
      VecX t = fits[f].truth;
      for (int i = 0; i < set.size(); ++i)
        if (fits[f].held[i] != 0) t[i] = std::nan("");
      truth.push_back(t), value.push_back(fits[f].value), stdev.push_back(fits[f].std);
    }
    md << "| largest error |";
    for (int i = 0; i < set.size(); ++i) {
      double worst = -1;
      const bool relative = !isOffset(set.params[i]);
      for (const Fit& f : fits)
        if (!std::isnan(f.truth[i]) && f.held[i] == 0)
          worst = std::max(worst, std::abs(f.value[i] - f.truth[i]) / (relative && f.truth[i] != 0 ? std::abs(f.truth[i]) : 1.0));
      char buf[64];
      if (worst < 0) std::snprintf(buf, sizeof buf, "-");
      else if (relative) std::snprintf(buf, sizeof buf, "%.1f%%", 100 * worst);
      else std::snprintf(buf, sizeof buf, "%.4f", worst);
      md << " " << buf << " |";
    }
    md << "\n";
    const StdCheck check = checkStandardDeviations(names, truth, value, stdev);
    md << "\n```text\n" << check.report() << "```\n\n";

    // Residual RMS per signal: the nominal model (before) against the fitted one (after), medians
    // over the fits, and in how many fits the fitted model is the closer.
    md << "| signal | residual RMS, nominal model | fitted model | fits where the fitted model is closer |\n|---|---|---|---|\n";
    for (int k = 0; k < kSignalCount; ++k) {
      std::vector<double> b, a;
      int closer = 0;
      for (const Fit& f : fits) {
        if (f.rms_before[k] < 0) continue;
        b.push_back(f.rms_before[k]), a.push_back(f.rms_after[k]);
        closer += f.rms_after[k] < f.rms_before[k];
      }
      if (b.empty()) continue;
      std::nth_element(b.begin(), b.begin() + b.size() / 2, b.end());
      std::nth_element(a.begin(), a.begin() + a.size() / 2, a.end());
      char buf[160];
      std::snprintf(buf, sizeof buf, "| %s | %.3g | %.3g | %d of %zu |\n", signalName(static_cast<Signal>(k)), b[b.size() / 2],
                    a[a.size() / 2], closer, b.size());
      md << buf;
    }
    double seconds = 0;
    for (const Fit& f : fits) seconds += f.seconds;
    char buf[200];
    std::snprintf(buf, sizeof buf, "\n%zu fits, %.0f s of fitting in all.\n\n", fits.size(), seconds);
    md << buf;

    nlohmann::json je = nlohmann::json::array();
    for (size_t f = 0; f < fits.size(); ++f) {
      nlohmann::json j = toJson(fits[f]);
      j["fit"] = labels[f];
      je.push_back(j);
    }
    all[engine] = {{"parameters", names}, {"fits", je}, {"std_check_passed", check.passed}};
  }
  std::ostringstream head;
  head << "Hidden values: " << args.draws << " draws (seed " << args.seed << ") within " << 100 * args.range
       << "% of the robot's own, joint offsets within " << args.offset_range << "; " << args.repeats
       << " experiments per draw, each two noisy recordings fitted together: simplan records the sit-down's first "
          "2 s, MuJoCo the 3 s squat.\n\n";
  const std::string text = head.str() + md.str();
  fs::create_directories(out);
  writeFileAtomically((fs::path(out) / "bench_identify.md").string(), text);
  writeFileAtomically((fs::path(out) / "bench_identify.json").string(), all.dump(1) + "\n");
  if (args.json) std::cout << all.dump(2) << "\n";
  else std::cout << text;
  std::fprintf(stderr, "wrote %s/bench_identify.md and .json\n", out.c_str());
  return 0;  // a benchmark: the verdict is in its tables
}

}  // namespace simplan::cli

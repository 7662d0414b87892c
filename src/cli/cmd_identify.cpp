// simplan identify: fit model parameters to experiment logs (docs/formats.md, "Identification").
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "cli/commands.hpp"
#include "simplan/error.hpp"
#include "simplan/identify.hpp"

namespace simplan::cli {

int runIdentify(const IdentifyArgs& args) {
  if (args.logs.empty()) throw Error("", 0, "LOG", "give at least one log");
  const std::string robot = robotOfLog(args.logs.front());
  const Model model = loadRobot(robot, {});
  std::vector<ExperimentLog> logs;
  for (const std::string& p : args.logs) {
    if (robotOfLog(p) != robot)
      throw Error(sidecarPathOf(p), 0, "robot", "names " + robotOfLog(p) + ", the first log " + robot);
    logs.push_back(readLog(p, model));
  }
  IdentifyConfig cfg = readIdentifyConfig(args.params, model);
  if (args.threads >= 0) cfg.options.threads = args.threads;
  if (args.max_iterations >= 0) cfg.options.max_iterations = args.max_iterations;
  cfg.options.progress = args.progress;

  std::vector<std::optional<double>> truth;
  if (!args.truth.empty()) {
    VecX xt;
    const ParameterSet ts = readTrueParameters(args.truth, model, xt);
    for (const ParameterDef& p : cfg.params.params) {
      const int k = ts.find(p.name);
      // A parameter the hidden set leaves alone has the robot's own value.
      truth.push_back(k >= 0 ? xt[k] : currentValue(model, cfg.params, p));
    }
  }

  long rows = 0;
  for (const auto& l : logs) rows += l.rows();
  std::cerr << "identify: " << cfg.params.size() << " parameters from " << logs.size() << " logs (" << rows
            << " rows) on " << model.name << "\n";
  const IdentifySummary s = identify(model, logs, cfg.params, cfg.options);
  std::cout << s.report();
  if (!truth.empty()) {
    std::cout << "parameter                           truth          fitted     rel. error   error/std\n";
    for (size_t i = 0; i < s.estimates.size(); ++i) {
      const auto& e = s.estimates[i];
      const double t = *truth[i], err = e.value - t;
      char buf[256];
      std::snprintf(buf, sizeof buf, "%-30s %12.6g  %14.8g  %11.3e  %10.3g\n", e.name.c_str(), t, e.value,
                    t != 0 ? err / std::abs(t) : err, e.std > 0 ? err / e.std : 0.0);
      std::cout << buf;
    }
  }
  const std::filesystem::path parent = std::filesystem::path(args.out).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  writeIdentified(args.out, s, args.logs, truth.empty() ? nullptr : &truth);
  std::cout << "wrote " << args.out << "\n";
  if (!args.robot_out.empty()) {
    // A held parameter was not fitted: the overlay keeps its value and does not call it fitted.
    ParameterSet fitted = cfg.params;
    fitted.params.clear();
    std::vector<double> fx;
    for (int i = 0; i < cfg.params.size(); ++i)
      if (s.estimates[i].held.empty()) fitted.params.push_back(cfg.params.params[i]), fx.push_back(s.x[i]);
    writeFittedOverlay(args.robot_out, model, fitted, Eigen::Map<const VecX>(fx.data(), static_cast<Eigen::Index>(fx.size())));
    std::cout << "wrote " << args.robot_out << " (the fitted robot overlay)\n";
  }
  return s.usable ? 0 : 1;
}

}  // namespace simplan::cli

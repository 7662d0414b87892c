// simplan experiment: designs an identification experiment for a problem's robot and start posture
// (docs/identification.md, "Designing the experiment") and writes its targets as a CSV that
// `simplan record --targets` and a real robot's controller can play.
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "cli/commands.hpp"
#include "simplan/error.hpp"
#include "simplan/experiment.hpp"
#include "simplan/problem.hpp"
#include "simplan/recording.hpp"

namespace simplan::cli {

int runExperiment(const ExperimentArgs& args) {
  const Model model = loadRobot(robotPathOf(args.problem), {});
  const Problem problem = readProblem(args.problem, model);
  const IdentifyConfig cfg = readIdentifyConfig(args.params, model);
  ExperimentOptions o;
  o.candidates = args.candidates;
  o.seed = static_cast<unsigned long long>(args.seed);
  o.threads = args.threads;
  if (args.keyframes > 0) o.keyframes = args.keyframes;
  RecordSpec start = recordSpecOf(model, problem, "", o.sample_period, o.sample_period, 0.0);
  const ExperimentDesign d = designExperiment(model, start, cfg.params, cfg.options, problem.robustness, o);

  const int P = cfg.params.size();
  nlohmann::json report;
  report["problem"] = args.problem;
  report["params"] = args.params;
  report["duration"] = d.duration;
  report["rollouts"] = d.rollouts;
  report["wall_seconds"] = d.wall_seconds;
  report["best"] = d.best;
  for (size_t i = 0; i < d.candidates.size(); ++i) {
    const ExperimentCandidate& c = d.candidates[i];
    nlohmann::json j;
    j["safe"] = c.safe;
    if (!c.safe) j["unsafe"] = c.unsafe_reason;
    j["min_foot_load"] = c.min_foot_load;
    j["max_tilt"] = c.max_tilt;
    if (c.safe) {
      j["min_eigenvalue"] = c.min_eigenvalue;
      for (int p = 0; p < P; ++p)
        j["cramer_rao_std"][cfg.params.params[p].name] = std::isfinite(c.cramer_rao_std[p]) ? c.cramer_rao_std[p] : -1.0;
    }
    report["candidates"].push_back(j);
  }
  const std::string report_path = args.out + ".json";
  if (const auto dir = std::filesystem::path(args.out).parent_path(); !dir.empty()) std::filesystem::create_directories(dir);
  writeFileAtomically(report_path, report.dump(2) + "\n");
  if (d.best < 0) {
    std::printf("experiment: none of %d candidates stayed standing with both feet loaded (first: %s); wrote %s\n",
                o.candidates, d.candidates[0].unsafe_reason.c_str(), report_path.c_str());
    return 1;
  }

  const ExperimentCandidate& best = d.candidates[d.best];
  std::ostringstream csv;
  csv << "time";
  for (const Joint& j : model.joints) csv << ",qd_" << j.name;
  csv << "\n";
  char buf[64];
  for (long r = 0; r < best.targets.rows(); ++r) {
    std::snprintf(buf, sizeof buf, "%.3f", r * o.sample_period);
    csv << buf;
    for (int j = 0; j < model.nj(); ++j) {
      std::snprintf(buf, sizeof buf, ",%.9g", best.targets(r, j));
      csv << buf;
    }
    csv << "\n";
  }
  writeFileAtomically(args.out, csv.str());

  // What the experiment determines: Cramer-Rao std against the bounds; as wide as a tenth of them
  // is left to the fit's prior, not to the log.
  std::string determined, undetermined;
  for (int p = 0; p < P; ++p) {
    const ParameterDef& def = cfg.params.params[p];
    const double sd = best.cramer_rao_std[p], range = def.upper - def.lower;
    std::snprintf(buf, sizeof buf, "%s %.3g", def.name.c_str(), sd);
    std::string& list = sd < 0.1 * range ? determined : undetermined;
    list += (list.empty() ? "" : ", ") + std::string(buf);
  }
  std::printf("experiment: candidate %d of %d (%d safe), %.1f s, smallest eigenvalue %.3g; Cramer-Rao std: %s%s%s; "
              "wrote %s and %s\n",
              d.best, o.candidates, d.safe(), d.duration, best.min_eigenvalue, determined.empty() ? "none" : determined.c_str(),
              undetermined.empty() ? "" : "; NOT determined by it (std above a tenth of the bounds): ",
              undetermined.c_str(), args.out.c_str(), report_path.c_str());
  return 0;
}

}  // namespace simplan::cli

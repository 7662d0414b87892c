#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"

namespace simplan::cli {

LoadOptions RobotArgs::options() const {
  LoadOptions o;
  for (const auto& p : package_paths) addPackagePath(o, p);
  if (fixed_base) o.fixed_base = true;
  o.ignore_missing_meshes = ignore_missing_meshes;
  o.max_vertices = max_vertices;
  return o;
}

double median(std::vector<double> x) {
  if (x.empty()) return NAN;
  std::sort(x.begin(), x.end());
  const size_t n = x.size();
  return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

nlohmann::ordered_json jsonNumber(double x) {
  return std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr);
}

std::vector<std::string> kneeProblems() {
  std::vector<std::string> out;
  for (const char* p : {"sit_down", "stand_up", "rotate_on_knees"})
    out.push_back(std::string(SIMPLAN_SOURCE_DIR) + "/problems/" + p + ".yaml");
  return out;
}

}  // namespace simplan::cli

#include "cli/run_result.hpp"

#include <filesystem>
#include <fstream>
#include <vector>

#include "simplan/error.hpp"

namespace simplan::cli {

std::string runResultPath(const std::string& run_dir) { return (std::filesystem::path(run_dir) / "result.json").string(); }

nlohmann::json readRunResult(const std::string& run_dir) {
  const std::string path = runResultPath(run_dir);
  std::ifstream in(path);
  if (!in) throw Error(path, 0, "", "cannot open file (is this a planning run's folder?)");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(path, 0, "", std::string("not JSON: ") + e.what());
  }
}

std::string runProblem(const std::string& run_dir) {
  const nlohmann::json result = readRunResult(run_dir);
  try {
    return result.at("problem").get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(runResultPath(run_dir), 0, "problem", std::string("not a planning result: ") + e.what());
  }
}

VecX runGene(const nlohmann::json& result, const std::string& result_path, int dim) {
  std::vector<double> g;
  try {
    g = result.at("gene").get<std::vector<double>>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(result_path, 0, "gene", std::string("not a planning result: ") + e.what());
  }
  if (static_cast<int>(g.size()) != dim)
    throw Error(result_path, 0, "gene",
                "has " + std::to_string(g.size()) + " values but the problem has " + std::to_string(dim) +
                    " genes: the run was made for another problem");
  return Eigen::Map<const VecX>(g.data(), static_cast<Eigen::Index>(g.size()));
}

}  // namespace simplan::cli

#pragma once
// A planning run's result.json as the commands that take a run folder read it (replay, robustness, record, refine).
#include <nlohmann/json.hpp>

#include <string>

#include "simplan/spatial.hpp"

namespace simplan::cli {

// RUN_DIR/result.json, parsed; an Error naming the file when it is missing or not JSON.
nlohmann::json readRunResult(const std::string& run_dir);
// The path of that file.
std::string runResultPath(const std::string& run_dir);
// The problem file that result.json names; an Error naming the file when it names none.
std::string runProblem(const std::string& run_dir);
// result.json's best gene, checked against the problem's `dim` genes; an Error naming the file when
// it is absent or was planned for another problem.
VecX runGene(const nlohmann::json& result, const std::string& result_path, int dim);

}  // namespace simplan::cli

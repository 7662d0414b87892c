#pragma once
// Shared test helpers: where the test data lives, random states, running the CLI.
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "simplan/model.hpp"

namespace simplan::test {

// ../shared/robots beside the project, or "" when absent (tests then GTEST_SKIP with a message).
std::string sharedRobotsDir();

// The bundled robots (problems/robots/NAME/NAME.yaml).
std::vector<std::string> bundledRobots();

// A state with joint values inside their limits (continuous joints in [-pi, pi]), velocities of a
// few rad/s, a random root pose and twist; deterministic for a given seed.
struct State {
  VecX q, v, tau;
};
State randomState(const Model& model, std::mt19937& rng);

// Runs `command` in a shell; returns the exit code and stderr+stdout.
struct CommandResult {
  int exit_code;
  std::string output;
};
CommandResult run(const std::string& command);

// Starts argv (argv[0]: the program) in a child process and kills it without warning (SIGKILL) once
// out_dir/checkpoint.json records `generations` generations, or after about 30 s. Returns the
// generations the last checkpoint recorded (0: none appeared).
int runAndKillAfterGenerations(const std::vector<std::string>& argv, const std::filesystem::path& out_dir,
                               int generations);

// `simplan plan problem` run whole into dir/whole, and run into dir/killed, killed after 3
// checkpointed generations and resumed, with the same extra arguments `args` (a budget in rollouts
// and --threads 1, so that both end at the same place). Test failures are reported in the caller's
// test; the result.json of each is returned (null where one is missing).
struct ResumedRun {
  nlohmann::json whole, resumed;
};
ResumedRun planWholeAndKilledThenResumed(const std::string& problem, const std::filesystem::path& dir,
                                         const std::vector<std::string>& args);

// Max |a - b| / max(|b|, floor) over entries.
double maxRelativeError(const VecX& a, const VecX& b, double floor = 1.0);

// The message of the simplan::Error that f throws, or "" when it throws none.
std::string errorOf(const std::function<void()>& f);

// A fresh, empty folder TMP/simplan_<suite>_<pid>/<name> for one test's files.
std::filesystem::path freshTempDir(const std::string& suite, const std::string& name);

}  // namespace simplan::test

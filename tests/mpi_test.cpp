// MPI across ranks: `mpirun -np 2 simplan plan` ends at the same result.json as one process, and
// `bench rollouts` under mpirun compares 1 rank with 2. Skipped, with a message, when simplan was
// built without MPI or mpirun is not installed.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "test_util.hpp"

namespace fs = std::filesystem;

namespace simplan {
namespace {

const std::string kHumanoid = std::string(SIMPLAN_SOURCE_DIR) + "/problems/robots/humanoid32/humanoid32.yaml";

fs::path tempDir(const std::string& name) { return test::freshTempDir("mpi", name); }

// "" when the test can run, else why not.
std::string whyNoMpi() {
#ifndef SIMPLAN_TESTS_WITH_MPI
  return "simplan was built without MPI (SIMPLAN_WITH_MPI=OFF)";
#else
  if (test::run("command -v mpirun").exit_code != 0) return "mpirun not found (scripts/setup installs openmpi-bin)";
  return "";
#endif
}

// Root is refused by Open MPI without --allow-run-as-root; two ranks on fewer cores need --oversubscribe.
// Under AddressSanitizer (SANITIZE=1 scripts/test), LeakSanitizer reports Open MPI's own allocations
// at MPI_Finalize from plugins already unloaded ("<unknown module>"), which no suppression can name;
// memory errors are still caught.
const std::string kMpirun = "ASAN_OPTIONS=detect_leaks=0 mpirun -np 2 --oversubscribe --allow-run-as-root ";

// The small knee problem of search_test.cpp, with a population that two ranks share unevenly.
std::string smallProblem(const fs::path& dir) {
  const std::string path = (dir / "small.yaml").string();
  std::ofstream(path) << "robot: " << kHumanoid << R"(
start: {posture: stand, settle_time: 0.2}
goal: {posture: kneel, root: {position: [0.21, 0, 0.524]}}
search_space: {symmetric: true, duration: [1.0, 1.4], settle_time: 0.3}
search: {population: 13, seed: 5}
)";
  return path;
}

TEST(Mpi, TwoRanksGiveTheSameResultAsOneProcess) {
  if (const std::string why = whyNoMpi(); !why.empty()) GTEST_SKIP() << why;
  const fs::path dir = tempDir("plan");
  const std::string problem = smallProblem(dir);
  const std::string bin = SIMPLAN_BINARY;
  const std::string args = " --budget-rollouts 39 --threads 1 --quiet --no-pictures";
  auto r = test::run(bin + " plan " + problem + " --out " + (dir / "one").string() + args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::run(kMpirun + bin + " plan " + problem + " --out " + (dir / "two").string() + args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("2 ranks x 1 threads"), std::string::npos) << r.output;
  const auto a = nlohmann::json::parse(std::ifstream(dir / "one" / "result.json"));
  const auto b = nlohmann::json::parse(std::ifstream(dir / "two" / "result.json"));
  EXPECT_EQ(a["gene"], b["gene"]);
  EXPECT_EQ(a["objective"], b["objective"]);
  EXPECT_EQ(a["terms"], b["terms"]);
  EXPECT_EQ(a["rollouts"], b["rollouts"]);
  EXPECT_EQ(a["generations"], b["generations"]);
  EXPECT_EQ(a["elite"], b["elite"]);
  EXPECT_EQ(a["ranks"].get<int>(), 1);
  EXPECT_EQ(b["ranks"].get<int>(), 2);
  // Rank 0 alone writes the run folder.
  for (const char* f : {"history.csv", "best_trajectory.csv", "checkpoint.json", "run.mat"})
    EXPECT_TRUE(fs::exists(dir / "two" / f)) << f;
  std::ifstream ha(dir / "one" / "history.csv"), hb(dir / "two" / "history.csv");
  std::string la, lb;
  int lines = 0;
  // Per generation: the same best, generation best and median (seconds and rates differ).
  while (std::getline(ha, la) && std::getline(hb, lb)) {
    ++lines;
    auto cells = [](const std::string& s) {
      std::vector<std::string> c;
      std::stringstream ss(s);
      for (std::string x; std::getline(ss, x, ',');) c.push_back(x);
      return c;
    };
    const auto ca = cells(la), cb = cells(lb);
    ASSERT_EQ(ca.size(), cb.size());
    for (size_t k : {0, 1, 3, 4, 5, 6}) EXPECT_EQ(ca[k], cb[k]) << "history line " << lines << " column " << k;
  }
  EXPECT_EQ(lines, 5);  // the header and 4 generations: 13, then 12 (paper-ea), 12, 2 to fit the budget
}

// Robust planning sends every racing round across the ranks: the result must still be one process's.
TEST(Mpi, TwoRanksGiveTheSameRobustResultAsOneProcess) {
  if (const std::string why = whyNoMpi(); !why.empty()) GTEST_SKIP() << why;
  const fs::path dir = tempDir("robust");
  const std::string problem = smallProblem(dir);
  // Every world from the first generation on, so that a small budget spreads worlds across ranks.
  std::ofstream(problem, std::ios::app) << R"(robustness:
  scenarios: 4
  curriculum: false
  joint_groups: {legs: ["*_hip_?", "*_knee_p", "*_ankle_?"]}
  perturb:
    contact.*.mu: {scale: [0.7, 1.3]}
    kp_scale.legs: {range: [0.85, 1.15]}
    joint_offset.*: {range: [-0.005, 0.005]}
    control.latency_steps: {range: [0, 2]}
  carry_start_anchors_probability: 0.5
)";
  const std::string bin = SIMPLAN_BINARY;
  const std::string args = " --budget-rollouts 150 --threads 1 --quiet --no-pictures --no-robustness";
  auto r = test::run(bin + " plan " + problem + " --out " + (dir / "one").string() + args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::run(kMpirun + bin + " plan " + problem + " --out " + (dir / "two").string() + args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto a = nlohmann::json::parse(std::ifstream(dir / "one" / "result.json"));
  const auto b = nlohmann::json::parse(std::ifstream(dir / "two" / "result.json"));
  EXPECT_EQ(a["gene"], b["gene"]);
  EXPECT_EQ(a["ensemble"], b["ensemble"]);
  EXPECT_EQ(a["rollouts"], b["rollouts"]);
  EXPECT_EQ(a["evaluations"], b["evaluations"]);
  EXPECT_GT(a["rollouts"].get<long>(), a["evaluations"].get<long>());
  EXPECT_EQ(b["ranks"].get<int>(), 2);
}

TEST(Mpi, BenchRolloutsComparesOneRankWithTwo) {
  if (const std::string why = whyNoMpi(); !why.empty()) GTEST_SKIP() << why;
  const fs::path dir = tempDir("bench");
  const std::string problem = smallProblem(dir);
  const auto r = test::run(kMpirun + SIMPLAN_BINARY + " bench rollouts " + problem +
                           " --genes 3 --repeats 1 --threads 1 --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const size_t brace = r.output.find('{');
  ASSERT_NE(brace, std::string::npos) << r.output;
  const auto j = nlohmann::json::parse(r.output.substr(brace, r.output.find('}', brace) - brace + 1));
  EXPECT_EQ(j["ranks"].get<int>(), 2);
  EXPECT_EQ(j["threads_per_rank"].get<int>(), 1);
  EXPECT_GT(j["rollouts_per_s_1"].get<double>(), 0);
  EXPECT_GT(j["rollouts_per_s_n"].get<double>(), 0);
}

}  // namespace
}  // namespace simplan

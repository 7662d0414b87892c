// The binary as a user meets it: exit codes, one-line errors, and `fd` agreeing with the library.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <tuple>
#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include "simplan/dynamics.hpp"
#include "simplan/recording.hpp"
#include "simplan/robot_loader.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

namespace simplan {
namespace {

const std::string kBin = SIMPLAN_BINARY;

std::string tempFile(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / ("simplan_cli_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  return (dir / name).string();
}

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

void expectOneLineError(const test::CommandResult& r, const std::string& must_contain) {
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(lines(r.output), 1) << r.output;
  EXPECT_EQ(r.output.rfind("error: ", 0), 0u) << r.output;
  EXPECT_NE(r.output.find(must_contain), std::string::npos) << r.output;
}

TEST(Cli, InfoPrintsCountsOfABundledRobot) {
  const auto r = test::run(kBin + " info humanoid32 --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  const Model m = loadRobot("humanoid32");
  EXPECT_EQ(j["dof"], m.nj());
  EXPECT_EQ(j["vertices"], m.nvertex());
  EXPECT_NEAR(j["total_mass"].get<double>(), m.totalMass(), 1e-12);
  const auto text = test::run(kBin + " info humanoid32");
  EXPECT_EQ(text.exit_code, 0);
  EXPECT_NE(text.output.find("DoF          " + std::to_string(m.nj())), std::string::npos) << text.output;
}

TEST(Cli, MalformedUrdfIsOneLineWithFileAndLine) {
  const std::string f = tempFile("bad.urdf", "<robot name=\"x\">\n<link name=\"a\">\n</robot>\n");
  expectOneLineError(test::run(kBin + " info " + f), f + ":");
}

TEST(Cli, MissingFileIsOneLine) {
  expectOneLineError(test::run(kBin + " info /no/such/robot.urdf"), "/no/such/robot.urdf");
  expectOneLineError(test::run(kBin + " info no_such_robot_name"), "no bundled robot");
}

TEST(Cli, BadOverlayKeyIsOneLineWithLineAndKey) {
  const Model m = loadRobot("biped12");
  const std::string f = tempFile("bad.yaml", "urdf: " + m.urdf_path + "\ncontact:\n  default: {mu: 0.5, muu: 1}\n");
  expectOneLineError(test::run(kBin + " info " + f), f + ":3: 'contact.default.muu'");
}

TEST(Cli, UnknownOptionExitsWithTwo) {
  const auto r = test::run(kBin + " info humanoid32 --no-such-flag");
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

TEST(Cli, NegativeCountIsOneShortLine) {
  const auto r = test::run(kBin + " refine some_run --out x --threads -1");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--threads: must not be negative, got -1"), std::string::npos) << r.output;
  EXPECT_LT(r.output.size(), 200u) << r.output;
}

// `settle --goal-for` writes the goal block that the bundled sit-down and stand-up derived by hand
// (their comments show the arithmetic): the new posture's support under the old one's middle.
TEST(Cli, SettleGoalForGivesTheBundledProblemsHandDerivedGoals) {
  for (const auto& [problem, goal, start] : {std::tuple<std::string, std::string, std::string>{"sit_down", "kneel", "stand"},
                                             {"stand_up", "stand", "kneel"}}) {
    SCOPED_TRACE(problem);
    const auto r = test::run(kBin + " settle humanoid32 --posture " + goal + " --goal-for " + start);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const YAML::Node printed = YAML::Load(r.output);
    const YAML::Node bundled = YAML::LoadFile(std::string(SIMPLAN_SOURCE_DIR) + "/problems/" + problem + ".yaml");
    EXPECT_EQ(printed["goal"]["posture"].as<std::string>(), goal);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(printed["goal"]["root"]["position"][k].as<double>(),
                  bundled["goal"]["root"]["position"][k].as<double>(), 0.002) << "position " << k << "\n" << r.output;
    EXPECT_NEAR(printed["goal"]["root"]["rotation"][1].as<double>(),
                bundled["goal"]["root"]["rotation"][1].as<double>(), 0.002) << r.output;
  }
  const auto bad = test::run(kBin + " settle humanoid32 --posture kneel --goal-for nope");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("nope"), std::string::npos) << bad.output;
}

TEST(Cli, FdMatchesLibraryAba) {
  const Model m = loadRobot("biped12");
  std::mt19937 rng(11);
  const auto s = test::randomState(m, rng);
  nlohmann::json state;
  for (const Joint& j : m.joints) {
    state["q"][j.name] = s.q[j.q_index];
    state["v"][j.name] = s.v[j.v_index];
    state["tau"][j.name] = s.tau[j.v_index];
  }
  const Eigen::Quaterniond quat(s.q[6], s.q[3], s.q[4], s.q[5]);
  state["base"] = {{"position", {s.q[0], s.q[1], s.q[2]}},
                   {"quaternion_wxyz", {quat.w(), quat.x(), quat.y(), quat.z()}},
                   {"linear_velocity", {s.v[0], s.v[1], s.v[2]}},
                   {"angular_velocity", {s.v[3], s.v[4], s.v[5]}}};
  const std::string f = tempFile("state.json", state.dump());
  const auto r = test::run(kBin + " fd biped12 --state " + f + " 2>/dev/null");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto out = nlohmann::json::parse(r.output);

  VecX tau = s.tau;
  tau.head<6>().setZero();
  for (const Joint& j : m.joints) tau[j.v_index] -= j.damping * s.v[j.v_index];
  Data d(m);
  const VecX qdd = aba(m, d, s.q, s.v, tau);
  // fd renormalises the quaternion it reads, which moves the last bits.
  for (const Joint& j : m.joints)
    EXPECT_NEAR(out["qdd"][j.name].get<double>(), qdd[j.v_index], 1e-10 * std::max(1.0, std::abs(qdd[j.v_index])))
        << j.name;
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(out["base"]["linear_acceleration_root"][i].get<double>(), qdd[i], 1e-10 * std::max(1.0, std::abs(qdd[i])));

  const std::string bad = tempFile("badstate.json", R"({"q": {"no_such_joint": 1}})");
  expectOneLineError(test::run(kBin + " fd biped12 --state " + bad), "q.no_such_joint");
  const std::string typo = tempFile("typo.json", R"({"qq": {}})");
  expectOneLineError(test::run(kBin + " fd biped12 --state " + typo), "'qq'");
}

}  // namespace
}  // namespace simplan

namespace simplan {
namespace {

std::vector<std::string> splitLine(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string c;
  while (std::getline(ss, c, ',')) out.push_back(c);
  return out;
}

TEST(Cli, SimWritesTheDocumentedTrajectoryCsv) {
  const fs::path out = fs::temp_directory_path() / ("simplan_cli_sim_" + std::to_string(::getpid()));
  const auto r = test::run(kBin + " sim biped12 --hold --duration 0.25 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(out / "trajectory.csv");
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  const auto header = splitLine(line);
  const Model m = loadRobot("biped12");
  EXPECT_EQ(header.size(), 1 + 4 * m.nj() + 6 + 12 + 6u);
  EXPECT_EQ(header[0], "time");
  EXPECT_EQ(header[1], "qd_" + m.joints[0].name);
  int rows = 0;
  double last_time = -1;
  while (std::getline(in, line)) {
    const auto cells = splitLine(line);
    ASSERT_EQ(cells.size(), header.size());
    const double t = std::stod(cells[0]);
    EXPECT_GT(t, last_time);
    last_time = t;
    ++rows;
  }
  EXPECT_EQ(rows, 250);

  // The recording replays as a target file; a broken target file is one line naming row and column.
  const auto replay = test::run(kBin + " sim biped12 --trajectory " + (out / "trajectory.csv").string() +
                                " --duration 0.05 --out " + (out / "replay").string());
  EXPECT_EQ(replay.exit_code, 0) << replay.output;
  const std::string bad = tempFile("targets.csv", "time,l_knee_p\n0,0.1\n0.5,nan\n");
  expectOneLineError(test::run(kBin + " sim biped12 --trajectory " + bad + " --duration 0.1 --out " + out.string()),
                     bad + ":3: 'l_knee_p'");
  const std::string unknown = tempFile("targets2.csv", "time,no_joint\n0,0.1\n");
  expectOneLineError(
      test::run(kBin + " sim biped12 --trajectory " + unknown + " --duration 0.1 --out " + out.string()),
      "'no_joint'");
  fs::remove_all(out);
}

// A population that cannot fit is refused before anything is allocated, with the estimate and where
// the number came from; one that fits starts.
TEST(Cli, APopulationThatCannotFitIsRefusedWithTheEstimate) {
  const std::string robot = std::string(SIMPLAN_SOURCE_DIR) + "/problems/robots/humanoid32/humanoid32.yaml";
  const std::string body = "robot: " + robot +
                           "\nstart: {posture: stand}\ngoal: {posture: kneel, root: {position: [0, 0, 0.6]}}\n"
                           "search:\n  budget_rollouts: 8\n  population: ";
  const std::string huge = tempFile("huge.yaml", body + "1000000000\n");
  const fs::path out = fs::temp_directory_path() / ("simplan_cli_mem_" + std::to_string(::getpid()));
  const auto r = test::run(kBin + " plan " + huge + " --out " + out.string() + " --no-robustness --quiet");
  expectOneLineError(r, huge + ":6: 'search.population': a generation of 1000000000 genes");
  EXPECT_NE(r.output.find("GiB of memory; this machine has"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "result.json"));
  // The same from the command line names the option.
  const std::string small = tempFile("small.yaml", body + "8\n");
  expectOneLineError(test::run(kBin + " plan " + small + " --population 1000000000 --out " + out.string() + " --quiet"),
                     "'--population': a generation of 1000000000 genes");
  const auto ok = test::run(kBin + " plan " + small + " --out " + out.string() + " --no-robustness --no-pictures --quiet");
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  fs::remove_all(out);
}

// --nominal plans a robust problem on its nominal robot alone, and the check at the end still meets
// fresh worlds drawn from the problem's ranges; the run's problem.yaml says so for later commands.
TEST(Cli, NominalPlansInOneWorldAndTheCheckKeepsTheProblemsRanges) {
  const std::string robot = std::string(SIMPLAN_SOURCE_DIR) + "/problems/robots/humanoid32/humanoid32.yaml";
  const std::string problem = tempFile(
      "ensemble.yaml", "robot: " + robot +
                           "\nstart: {posture: stand}\ngoal: {posture: kneel, root: {position: [0, 0, 0.6]}}\n"
                           "search: {budget_rollouts: 16, population: 8}\n"
                           "robustness:\n  scenarios: 3\n  goal_margin: 0.7\n  perturb:\n    contact.*.mu: {scale: [0.7, 1.3]}\n");
  auto json = [](const fs::path& f) { return nlohmann::json::parse(std::ifstream(f)); };
  for (const bool nominal : {false, true}) {
    SCOPED_TRACE(nominal);
    const fs::path out = fs::temp_directory_path() / ("simplan_cli_nominal_" + std::to_string(::getpid()));
    fs::remove_all(out);
    const auto r = test::run(kBin + " plan " + problem + " --out " + out.string() +
                             " --robustness-scenarios 3 --no-pictures --quiet" + (nominal ? " --nominal" : ""));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(json(out / "result.json")["ensemble"]["worlds"], nominal ? 1 : 3) << r.output;
    EXPECT_EQ(json(out / "robustness.json")["scenarios"], 3) << r.output;
    EXPECT_EQ(fs::exists(out / "problem.yaml"), nominal);
    if (nominal) {
      const YAML::Node written = YAML::LoadFile((out / "problem.yaml").string())["robustness"];
      EXPECT_EQ(written["scenarios"].as<int>(), 1);
      EXPECT_EQ(written["goal_margin"].as<double>(), 1.0) << "the goal's own limits, as without the section";
    }
    fs::remove_all(out);
  }
}

// A recording is sized before it is simulated: its estimate bounds the file a short run writes, and
// one that cannot fit the disk, or memory, is refused naming the option, with nothing written.
TEST(Cli, ARecordingThatCannotFitIsRefusedBeforeItRuns) {
  const fs::path out = fs::temp_directory_path() / ("simplan_cli_rec_" + std::to_string(::getpid()));
  const auto ok = test::run(kBin + " sim humanoid32 --hold --duration 0.2 --out " + out.string());
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  const double written = double(fs::file_size(out / "trajectory.csv"));
  const RecordingCost cost = recordingCost(loadRobot("humanoid32"), 200);
  EXPECT_LE(written, cost.disk_bytes);
  EXPECT_GE(written, 0.3 * cost.disk_bytes) << "the estimate is far above what is written";
  fs::remove_all(out);

  // A year at every step: more than any disk holds.
  const auto r = test::run(kBin + " sim humanoid32 --hold --duration 3.2e7 --out " + out.string());
  expectOneLineError(r, "'--record-every': recording 32000000000 rows needs up to");
  EXPECT_NE(r.output.find("GiB on disk"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "trajectory.csv"));

  // What fits the disk but not memory (where this machine's disk has room for such a case).
  std::ifstream meminfo("/proc/meminfo");
  std::string key, unit;
  double kib = 0, available = 0;
  while (meminfo >> key >> kib >> unit)
    if (key == "MemAvailable:") available = kib * 1024;
  const RecordingCost per_row = recordingCost(loadRobot("humanoid32"), 1);
  const long rows = static_cast<long>(available / per_row.memory_bytes) + 1;
  if (available <= 0 || double(fs::space(fs::temp_directory_path()).available) < 1.5 * rows * per_row.disk_bytes)
    GTEST_SKIP() << "this disk is too small to separate the memory check from the disk check";
  const auto m = test::run(kBin + " sim humanoid32 --hold --duration " + std::to_string(rows * 0.001) + " --out " +
                           out.string());
  expectOneLineError(m, "'--record-every': recording ");
  EXPECT_NE(m.output.find("GiB of memory; this machine has"), std::string::npos) << m.output;
}

}  // namespace
}  // namespace simplan

// Files from other tools: Windows line endings (CRLF), a UTF-8 byte-order mark, spaces around cells
// and trailing empty lines read exactly as the plain file does, for every bundled file of every kind
// simplan reads; an invisible character that remains is named in the error.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "config/csv_reader.hpp"
#include "simplan/error.hpp"
#include "simplan/identify.hpp"
#include "simplan/objective.hpp"
#include "simplan/problem.hpp"
#include "simplan/robot_loader.hpp"
#include "simplan/robustness.hpp"
#include "simplan/run_folder.hpp"
#include "simplan/search.hpp"
#include "simplan/settle.hpp"
#include "test_util.hpp"

namespace simplan {
namespace {

namespace fs = std::filesystem;
const fs::path kSource = SIMPLAN_SOURCE_DIR;

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void writeText(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

// The file as Windows tools write it: a byte-order mark, CRLF line ends, and empty lines at the end.
std::string windowsVariant(const std::string& text) {
  std::string out = "\xEF\xBB\xBF";
  for (char c : text) {
    if (c == '\n') out += '\r';
    out += c;
  }
  return out + "\r\n\r\n";
}

// A folder in which `dir`'s entries appear under their own names (symlinks), except `files`, which
// are their Windows variants; relative paths inside them resolve as they do from `dir`.
fs::path windowsCopyOf(const fs::path& dir, const std::vector<std::string>& files, const std::string& name) {
  const fs::path out = test::freshTempDir("Files", name);
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string f = e.path().filename().string();
    if (std::find(files.begin(), files.end(), f) != files.end())
      writeText(out / f, windowsVariant(readText(e.path())));
    else
      fs::create_symlink(fs::absolute(e.path()), out / f);
  }
  return out;
}

// Everything a loaded robot's behaviour depends on, exactly.
std::string fingerprint(const Model& m) {
  std::ostringstream s;
  s.precision(17);
  s << m.name << ' ' << m.nq << ' ' << m.nv << ' ' << m.floating_base << ' ' << m.left_foot << ' ' << m.right_foot << '\n';
  for (const Body& b : m.bodies)
    s << b.name << ' ' << b.parent << ' ' << b.mass << ' ' << b.com.transpose() << ' ' << b.inertia.reshaped().transpose()
      << ' ' << b.tree.p.transpose() << ' ' << b.vertex_begin << ' ' << b.vertex_end << '\n';
  for (const Joint& j : m.joints)
    s << j.name << ' ' << j.lower << ' ' << j.upper << ' ' << j.velocity_limit << ' ' << j.effort_limit << ' ' << j.armature
      << ' ' << j.damping << ' ' << j.kp << ' ' << j.kd << ' ' << j.mirror << ' ' << j.mirror_sign << '\n';
  for (const Vec3& v : m.vertices) s << v.transpose() << ';';
  for (int g : m.vertex_group) s << g;
  for (const auto& g : m.contact_groups)
    s << g.name << ' ' << g.params.kp << ' ' << g.params.kd << ' ' << g.params.kp_h << ' ' << g.params.kd_h << ' '
      << g.params.mu << '\n';
  for (int f : m.env_collision_frames) s << f << ',';
  for (const auto& [name, q] : m.postures) s << name << ' ' << q.transpose() << '\n';
  return s.str();
}

TEST(CsvReader, WindowsAndSpreadsheetQuirksReadAsThePlainFile) {
  const fs::path dir = test::freshTempDir("Files", "csv_quirks");
  writeText(dir / "plain.csv", "time,a,b\n0,1,2\n0.1,3,-4.5e-3\n");
  writeText(dir / "quirks.csv", "\xEF\xBB\xBF time , a,b\r\n0, 1 ,2\r\n\r\n0.1,\t3,-4.5e-3 \r\n\r\n  \r\n");
  const auto plain = config::readCsvText((dir / "plain.csv").string());
  const auto quirks = config::readCsvText((dir / "quirks.csv").string());
  ASSERT_EQ(quirks.columns, plain.columns);
  ASSERT_EQ(quirks.rows.size(), plain.rows.size());
  for (size_t r = 0; r < plain.rows.size(); ++r)
    for (size_t i = 0; i < plain.columns.size(); ++i)
      EXPECT_EQ(quirks.number(quirks.rows[r], i), plain.number(plain.rows[r], i));
  // Line numbers stay the file's, empty lines counted, for messages.
  EXPECT_EQ(quirks.rows[1].line, 4);
}

TEST(CsvReader, NamesAnInvisibleCharacterThatRemains) {
  const fs::path dir = test::freshTempDir("Files", "csv_invisible");
  writeText(dir / "zwsp.csv", "time,l_knee\xE2\x80\x8Bp\n0,1\n");
  const std::string e1 = test::errorOf([&] { config::readCsvText((dir / "zwsp.csv").string()); });
  EXPECT_NE(e1.find("zwsp.csv:1"), std::string::npos) << e1;
  EXPECT_NE(e1.find("U+200B (zero-width space) at byte 7"), std::string::npos) << e1;

  writeText(dir / "nbsp.csv", "time,a\n0,1\n0.1,2\xC2\xA0\n");
  const auto t = config::readCsvText((dir / "nbsp.csv").string());
  const std::string e2 = test::errorOf([&] { t.number(t.rows[1], 1); });
  EXPECT_NE(e2.find("nbsp.csv:3: 'a': not a number"), std::string::npos) << e2;
  EXPECT_NE(e2.find("U+00A0 (no-break space)"), std::string::npos) << e2;

  writeText(dir / "short.csv", "time,a,b\n0,1,2\n0.1,2\n");
  const std::string e3 = test::errorOf([&] { config::readCsvText((dir / "short.csv").string()); });
  EXPECT_NE(e3.find("short.csv:3: 2 cells where the header has 3"), std::string::npos) << e3;

  writeText(dir / "twice.csv", "time,a,a\n0,1,2\n");
  EXPECT_NE(test::errorOf([&] { config::readCsvText((dir / "twice.csv").string()); }).find("'a': column given twice"),
            std::string::npos);
}

// The reported case: a target CSV saved by Excel or Python's csv module (CRLF) was refused with
// "'l_knee_p': no moving joint of that name". `simplan record` with both files must write the same log.
TEST(BundledFiles, TargetCsvWithWindowsLineEndsRecordsTheSameLog) {
  const fs::path id = kSource / "problems" / "identify";
  const fs::path win = windowsCopyOf(id, {"sit_down_targets.csv"}, "targets_crlf");
  const fs::path out = test::freshTempDir("Files", "targets_logs");
  auto record = [&](const fs::path& targets, const std::string& name) {
    const auto r = test::run(std::string(SIMPLAN_BINARY) + " record " + (kSource / "problems" / "sit_down.yaml").string() +
                             " --targets " + targets.string() + " --true-params " + (id / "true_params.yaml").string() +
                             " --duration 0.05 --out " + (out / name).string() + " 2>&1");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return readText(out / name);
  };
  const std::string plain = record(id / "sit_down_targets.csv", "plain.csv");
  ASSERT_FALSE(plain.empty());
  EXPECT_EQ(record(win / "sit_down_targets.csv", "windows.csv"), plain);
  // And the trajectory reader of `simplan render` and `replay`.
  const CsvTable a = readCsvTable((id / "sit_down_targets.csv").string());
  const CsvTable b = readCsvTable((win / "sit_down_targets.csv").string());
  EXPECT_EQ(b.columns, a.columns);
  EXPECT_EQ(b.data, a.data);
}

TEST(BundledFiles, RobotsWithWindowsLineEndsLoadIdentically) {
  for (const std::string& robot : test::bundledRobots()) {
    SCOPED_TRACE(robot);
    const fs::path overlay = kSource / "problems" / "robots" / robot / (robot + ".yaml");
    const fs::path win = windowsCopyOf(overlay.parent_path(), {robot + ".yaml", robot + ".urdf"}, "robot_" + robot);
    ASSERT_TRUE(fs::exists(win / (robot + ".urdf"))) << "the overlay's URDF is expected beside it";
    EXPECT_EQ(fingerprint(loadRobot((win / (robot + ".yaml")).string())), fingerprint(loadRobot(overlay.string())));
  }
}

TEST(BundledFiles, ProblemsWithWindowsLineEndsReadIdentically) {
  const fs::path dir = kSource / "problems";
  std::vector<std::string> problems;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".yaml") problems.push_back(e.path().filename().string());
  ASSERT_GE(problems.size(), 3u);
  const fs::path win = windowsCopyOf(dir, problems, "problems");
  for (const std::string& p : problems) {
    SCOPED_TRACE(p);
    const Model model = loadRobot(robotPathOf((dir / p).string()));
    const Problem a = readProblem((dir / p).string(), model), b = readProblem((win / p).string(), model);
    EXPECT_EQ(b.search.algorithm, a.search.algorithm);
    EXPECT_EQ(b.search.population, a.search.population);
    EXPECT_EQ(b.search.budget_seconds, a.search.budget_seconds);
    EXPECT_EQ(b.robustness.scenarios, a.robustness.scenarios);
    EXPECT_EQ(b.robustness.goal_margin, a.robustness.goal_margin);
    // Every drawn world the same.
    const auto wa = drawScenarios(a.robustness, a.sim.anchor, a.robustness.scenarios, 7);
    const auto wb = drawScenarios(b.robustness, b.sim.anchor, b.robustness.scenarios, 7);
    ASSERT_EQ(wb.size(), wa.size());
    for (size_t k = 0; k < wa.size(); ++k) EXPECT_EQ(wb[k].values, wa[k].values);
    // And the motion: start, goal, search space, objective, environment and simulation settings.
    const MotionObjective oa(model, a), ob(model, b);
    ASSERT_EQ(ob.dim(), oa.dim());
    auto da = oa.makeRolloutData(), db = ob.makeRolloutData();
    const double fa = oa.evaluate(oa.straightGene(2.0), *da).objective, fb = ob.evaluate(ob.straightGene(2.0), *db).objective;
    EXPECT_EQ(fb, fa);
  }
}

// A posture held on flat ground under the default simulation, from `pitch`.
RestingPose restOnFlatGround(const Model& m, const std::string& posture, double pitch, double seconds) {
  return settlePosture(m, Environment::flatGround(), SimOptions{}, m.postures.at(posture), pitch, 0, seconds);
}

// The public robot's bundled problems (problems/unitree_g1/): its overlay's postures come to rest
// upright, kneeling also when placed pitched by 0.1 rad either way (the overlay says so), standing
// when placed within the robustness section's start.pitch range (0.02 rad), and each problem's
// goal, relative to its start, rests at the goal posture's own height.
TEST(BundledFiles, TheUnitreeG1PosturesRestAndItsProblemsRead) {
  const std::string shared = test::sharedRobotsDir();
  if (shared.empty() || !fs::is_directory(shared + "/unitree_g1")) GTEST_SKIP() << "../shared/robots/unitree_g1 is absent";
  const Model m = loadRobot((kSource / "problems/robots/unitree_g1/unitree_g1.yaml").string());
  std::map<std::string, double> height;
  for (const char* name : {"stand", "kneel"})
    for (double pitch : {-1.0, 0.0, 1.0}) {
      const bool stand = name == std::string("stand");
      pitch *= stand ? 0.02 : 0.1;
      SCOPED_TRACE(std::string(name) + " placed at pitch " + std::to_string(pitch));
      // Kneeling from -0.1 rad, the toes rock onto the ankles' plantar stops and take 4 s to rest.
      const RestingPose r = restOnFlatGround(m, name, pitch, stand ? 8.0 : 5.0);
      EXPECT_LT(r.speed, 0.01);  // standing on its soles' corners, G1 sways for seconds before it rests
      EXPECT_LT(std::abs(rotationVector(r.root.R).y()), 0.1);
      EXPECT_TRUE(std::isfinite(r.supportMiddle())) << "the feet touch";
      if (pitch == 0) height[name] = r.root.p.z();
    }
  EXPECT_GT(height["stand"] - height["kneel"], 0.2);
  for (const auto& [problem, goal] : {std::pair<const char*, const char*>{"sit_down", "kneel"}, {"stand_up", "stand"}}) {
    SCOPED_TRACE(problem);
    const Problem p = readProblem((kSource / "problems/unitree_g1" / (std::string(problem) + ".yaml")).string(), m);
    EXPECT_NEAR(p.goal_root.p.z(), height[goal], 0.005);
    EXPECT_GT(std::abs(p.goal_root.p.x()), 0.2) << "the new support under the old one's middle";
  }
}

// H1's overlay adds a sphere at each knee (geometry.add), which its URDF leaves bare; on them its
// `kneel` comes to rest upright from placements pitched -0.05 to 0.1 rad (the overlay says so).
// Without them the same posture falls on its face.
TEST(BundledFiles, TheUnitreeH1KneelsOnTheKneesItsOverlayAddsAndItsProblemsRead) {
  const std::string shared = test::sharedRobotsDir();
  if (shared.empty() || !fs::is_directory(shared + "/unitree_h1")) GTEST_SKIP() << "../shared/robots/unitree_h1 is absent";
  const fs::path overlay = kSource / "problems/robots/unitree_h1/unitree_h1.yaml";
  const Model m = loadRobot(overlay.string());
  for (double pitch : {-0.05, 0.0, 0.05, 0.1}) {
    SCOPED_TRACE(pitch);
    const RestingPose r = restOnFlatGround(m, "kneel", pitch, 3.0);
    EXPECT_LT(r.speed, 0.01);
    EXPECT_LT(std::abs(rotationVector(r.root.R).y()), 0.1);
    EXPECT_GT(r.root.p.z(), 0.5);
  }
  // The same overlay without its `geometry:` block.
  std::stringstream kept;
  std::ifstream in(overlay);
  bool skipping = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("geometry:", 0) == 0) skipping = true;
    else if (skipping && !line.empty() && line[0] != ' ') skipping = false;
    if (!skipping) kept << line << "\n";
  }
  const fs::path bare = test::freshTempDir("Files", "h1_bare") / "h1.yaml";
  std::string text = kept.str();
  const std::string from = "urdf: ../../../../shared/robots", to = "urdf: " + shared;
  text.replace(text.find(from), from.size(), to);
  writeText(bare, text);
  const Model without = loadRobot(bare.string());
  EXPECT_LT(without.nvertex(), m.nvertex());
  const RestingPose fell = restOnFlatGround(without, "kneel", 0.05, 3.0);
  EXPECT_GT(std::abs(rotationVector(fell.root.R).y()), 1.0) << "without the knees it falls";
  // Under servo-stable gains the stand sways for some seconds after it is set down: the sit-down
  // settles its start for longer than that, and the problems place their goals at the goal
  // postures' own heights (a goal posture that still sways after 2 s gets 10 s).
  const Problem sit = readProblem((kSource / "problems/unitree_h1/sit_down.yaml").string(), m);
  EXPECT_LT(restOnFlatGround(m, "stand", 0, sit.start_settle_time).speed, 0.01);
  for (const auto& [problem, goal] : {std::pair<const char*, const char*>{"sit_down", "kneel"}, {"stand_up", "stand"}}) {
    SCOPED_TRACE(problem);
    const Problem p = readProblem((kSource / "problems/unitree_h1" / (std::string(problem) + ".yaml")).string(), m);
    RestingPose g = restOnFlatGround(m, goal, 0, 2.0);
    if (g.speed >= 0.01) g = restOnFlatGround(m, goal, 0, 10.0);
    EXPECT_LT(g.speed, 0.01);
    EXPECT_NEAR(p.goal_root.p.z(), g.root.p.z(), 1e-9);
  }
}

TEST(BundledFiles, IdentificationFilesAndLogsWithWindowsLineEndsReadIdentically) {
  const fs::path id = kSource / "problems" / "identify";
  const fs::path win = windowsCopyOf(id, {"ident.yaml", "true_params.yaml", "noise.yaml"}, "identify");
  const Model model = loadRobot("humanoid32");
  const IdentifyConfig a = readIdentifyConfig((id / "ident.yaml").string(), model);
  const IdentifyConfig b = readIdentifyConfig((win / "ident.yaml").string(), model);
  ASSERT_EQ(b.params.size(), a.params.size());
  for (size_t i = 0; i < a.params.params.size(); ++i) {
    EXPECT_EQ(b.params.params[i].name, a.params.params[i].name);
    EXPECT_EQ(b.params.params[i].lower, a.params.params[i].lower);
    EXPECT_EQ(b.params.params[i].upper, a.params.params[i].upper);
  }
  VecX xa, xb;
  readTrueParameters((id / "true_params.yaml").string(), model, xa);
  readTrueParameters((win / "true_params.yaml").string(), model, xb);
  EXPECT_EQ(xb, xa);
  const NoiseModel na = readNoise((id / "noise.yaml").string()), nb = readNoise((win / "noise.yaml").string());
  EXPECT_EQ(nb.q, na.q);
  EXPECT_EQ(nb.imu_gyro, na.imu_gyro);
  EXPECT_EQ(nb.force_relative, na.force_relative);

  // An experiment log (CSV and its YAML sidecar), recorded with noise so that every signal is there.
  const fs::path logs = test::freshTempDir("Files", "logs");
  const auto r = test::run(std::string(SIMPLAN_BINARY) + " record " + (kSource / "problems" / "sit_down.yaml").string() +
                           " --targets " + (id / "sit_down_targets.csv").string() + " --true-params " +
                           (id / "true_params.yaml").string() + " --noise " + (id / "noise.yaml").string() +
                           " --duration 0.05 --out " + (logs / "log.csv").string() + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const fs::path wlogs = windowsCopyOf(logs, {"log.csv", "log.yaml"}, "logs_crlf");
  const ExperimentLog la = readLog((logs / "log.csv").string(), model), lb = readLog((wlogs / "log.csv").string(), model);
  EXPECT_EQ(lb.time, la.time);
  EXPECT_EQ(lb.qd, la.qd);
  EXPECT_EQ(lb.measured.array().isNaN().count(), la.measured.array().isNaN().count());
  EXPECT_TRUE((lb.measured.array() == la.measured.array() || la.measured.array().isNaN()).all());
  EXPECT_EQ(lb.sample_period, la.sample_period);
}

// What scripts/fuzz found, each a minimal case of its finding: every one escaped as an internal error.
TEST(FuzzFindings, AListOrAMapAsAYamlKeyIsAnErrorNamingTheLine) {
  const fs::path dir = test::freshTempDir("Files", "fuzz_yaml_keys");
  const Model model = loadRobot("humanoid32");
  // fuzz_problem: "{normal: 0,[ 0, 1], offset: 0}" made [0, 1] a key of the plane.
  writeText(dir / "p.yaml", "robot: humanoid32\nenvironment:\n  planes: [{normal: [0, 0, 1], [0, 1]: x}]\n");
  const std::string e1 = test::errorOf([&] { readProblem((dir / "p.yaml").string(), model); });
  EXPECT_NE(e1.find("p.yaml:3: 'environment.planes': a key must be a name"), std::string::npos) << e1;
  // fuzz_identify: "? [a, b]" as a parameter's name.
  writeText(dir / "ident.yaml", "parameters:\n  ? [a, b]\n  : {lower: 1, upper: 2}\n");
  const std::string e2 = test::errorOf([&] { readIdentifyConfig((dir / "ident.yaml").string(), model); });
  EXPECT_NE(e2.find("ident.yaml:2: 'parameters': a key must be a name"), std::string::npos) << e2;
}

// The error of resuming a search from checkpoint `j` (written into `dir`), or "" when it resumes.
std::string resumeError(const nlohmann::json& j, const fs::path& dir) {
  writeText(dir / "checkpoint.json", j.dump());
  SearchOptions o;
  o.checkpoint = (dir / "checkpoint.json").string();
  o.resume = true;
  o.seed = j.at("seed").get<unsigned long long>();
  o.population = j.at("population").get<int>();
  o.budget_rollouts = j.at("rollouts").get<long>() + 8;
  return test::errorOf([&] {
    minimize(j.at("dim").get<int>(), [](const std::vector<VecX>& x, std::vector<Evaluation>& out) { out.assign(x.size(), {}); }, o);
  });
}

nlohmann::json bundledCheckpoint() {
  std::ifstream in(kSource / "tests" / "fuzz" / "checkpoint.json");
  return nlohmann::json::parse(in);
}

TEST(FuzzFindings, ACheckpointMissingAKeyIsAnErrorNamingTheFile) {
  // fuzz_checkpoint: a real checkpoint without its best_x.
  nlohmann::json j = bundledCheckpoint();
  j.erase("best_x");
  const std::string e = resumeError(j, test::freshTempDir("Files", "fuzz_checkpoint"));
  EXPECT_NE(e.find("checkpoint.json: unreadable checkpoint"), std::string::npos) << e;
  EXPECT_NE(e.find("best_x"), std::string::npos) << e;
}

// fuzz_checkpoint: a checkpoint whose population held a point two values short. paper-ea read past
// its end in the next ask(); every size in an algorithm's state is now checked when it is loaded.
TEST(FuzzFindings, ACheckpointWithAShortPointIsAnErrorNamingTheFile) {
  const nlohmann::json original = bundledCheckpoint();
  const fs::path dir = test::freshTempDir("Files", "fuzz_checkpoint_short");
  auto resume = [&](const nlohmann::json& j) { return resumeError(j, dir); };
  nlohmann::json shortPoint = original;
  auto& x2 = shortPoint["state"]["x"][2];
  x2.erase(x2.end() - 2, x2.end());
  const std::string e1 = resume(shortPoint);
  EXPECT_NE(e1.find("checkpoint.json: 'state': unreadable checkpoint: a point has 31 values, not 33"), std::string::npos) << e1;
  nlohmann::json fewer = original;
  fewer["state"]["f"].erase(fewer["state"]["f"].begin());
  const std::string e2 = resume(fewer);
  EXPECT_NE(e2.find("unreadable checkpoint: the population holds 8 points, 7 values"), std::string::npos) << e2;
  // The run's own elite too (found in the second 10-minute run, after the fix above).
  nlohmann::json shortElite = original;
  ASSERT_FALSE(shortElite["elite"].empty());
  auto& ex = shortElite["elite"][0]["x"];
  ex.erase(ex.end() - 1, ex.end());
  const std::string e3 = resume(shortElite);
  EXPECT_NE(e3.find("unreadable checkpoint: an elite point has 32 values, not 33"), std::string::npos) << e3;
  EXPECT_EQ(resume(original), "") << "the checkpoint as written resumes";
}

// fuzz_urdf: Unitree H1 with a sphere of radius 5.05 m where 0.05 m was meant took 9.5 s to load (its
// surface sampled into 205,316 contact vertices), and larger ones would not end. A primitive that
// would pass 100,000 vertices is refused, naming its link and line; the intended one loads.
TEST(FuzzFindings, APrimitiveTooLargeToSampleIsAnErrorNamingItsLink) {
  const fs::path dir = test::freshTempDir("Files", "fuzz_urdf_large");
  auto urdf = [](const std::string& geometry) {
    return std::string(R"(<robot name="r">
  <link name="base"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
    <collision><geometry>)") + geometry + R"(</geometry></collision></link>
</robot>
)";
  };
  struct Case {
    std::string geometry, sampler;
  };
  const std::vector<Case> cases = {{R"(<sphere radius="5.05"/>)", "sampleSphere"},
                                   {R"(<box size="30 30 0.1"/>)", "sampleBox"},
                                   {R"(<cylinder radius="0.05" length="1e9"/>)", "sampleCylinder"},
                                   {R"(<sphere radius="1e300"/>)", "sampleSphere"}};
  for (size_t i = 0; i < cases.size(); ++i) {
    const fs::path f = dir / ("large" + std::to_string(i) + ".urdf");
    writeText(f, urdf(cases[i].geometry));
    const std::string e = test::errorOf([&] { loadRobot(f.string()); });
    EXPECT_NE(e.find("large" + std::to_string(i) + ".urdf:3: 'base': " + cases[i].sampler + ": about "), std::string::npos) << e;
    EXPECT_NE(e.find("more than 100000 per primitive"), std::string::npos) << e;
  }
  writeText(dir / "small.urdf", urdf(R"(<sphere radius="0.05"/>)"));
  EXPECT_GT(loadRobot((dir / "small.urdf").string()).nvertex(), 0);
}

// fuzz_urdf: a joint whose child was its own parent. urdfdom linked the link into its own children
// and leaked the cycle when it then found no root; a loop is refused before urdfdom sees it, with the
// joint that closes it. (Under AddressSanitizer a leak here fails the test run.)
TEST(FuzzFindings, AKinematicLoopIsAnErrorNamingItsJoint) {
  const fs::path dir = test::freshTempDir("Files", "fuzz_urdf_loop");
  const std::string link = R"(<inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>)";
  auto joint = [](const std::string& name, const std::string& parent, const std::string& child) {
    return "  <joint name=\"" + name + "\" type=\"revolute\"><parent link=\"" + parent + "\"/><child link=\"" + child +
           "\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n";
  };
  auto urdf = [&](const std::string& joints) {
    return "<robot name=\"r\">\n  <link name=\"a\">" + link + "</link>\n  <link name=\"b\">" + link +
           "</link>\n  <link name=\"c\">" + link + "</link>\n" + joints + "</robot>\n";
  };
  struct Case {
    std::string joints, expected;
  };
  const std::vector<Case> cases = {
      {joint("j1", "a", "b") + joint("j2", "b", "b"), "self.urdf:6: 'j2': the joint connects link 'b' to itself"},
      {joint("j1", "a", "b") + joint("j2", "b", "c") + joint("j3", "c", "b"),
       "two.urdf:7: 'j3': link 'b' is already the child of joint 'j1'"},
      {joint("j1", "b", "c") + joint("j2", "c", "b"), "loop.urdf:"},
  };
  const char* names[] = {"self.urdf", "two.urdf", "loop.urdf"};
  for (size_t i = 0; i < cases.size(); ++i) {
    writeText(dir / names[i], urdf(cases[i].joints));
    const std::string e = test::errorOf([&] { loadRobot((dir / names[i]).string()); });
    EXPECT_NE(e.find(cases[i].expected), std::string::npos) << e;
  }
  const std::string loop = test::errorOf([&] { loadRobot((dir / "loop.urdf").string()); });
  EXPECT_NE(loop.find("the joints form a loop through link"), std::string::npos) << loop;
  // The tree without the closing joint loads.
  writeText(dir / "tree.urdf", urdf(joint("j1", "a", "b") + joint("j2", "b", "c")));
  EXPECT_EQ(loadRobot((dir / "tree.urdf").string()).nbody(), 3);
}

}  // namespace
}  // namespace simplan

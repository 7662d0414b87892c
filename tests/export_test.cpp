// MATLAB export, the .m plots, the snapshot strip and the HTML viewer, checked from the outside:
// Octave reads the .mat and compares it with the CSV and JSON it reads itself, the PNGs are decoded
// by a reader of the tests' own, and headless Chromium opens the viewer. Each test plans its own
// tiny run (16 rollouts, well under a second) so that ctest can run them in any order.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "png_reader.hpp"
#include "simplan/error.hpp"
#include "simplan/mat_export.hpp"
#include "simplan/run_folder.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

namespace simplan {
namespace {

const std::string kBin = SIMPLAN_BINARY;
const std::string kSrc = SIMPLAN_SOURCE_DIR;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("simplan_export_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string q(const std::string& s) { return "'" + s + "'"; }

bool haveProgram(const std::string& name) { return test::run("command -v " + name + " >/dev/null").exit_code == 0; }

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A planning run of the sit-down problem small enough to take a fraction of a second (with its
// robustness check on 4 fresh worlds).
fs::path planRun(const std::string& name, const std::string& extra = "--no-pictures") {
  const fs::path dir = scratch(name) / "run";
  const auto r = test::run(kBin + " plan " + q(kSrc + "/problems/sit_down.yaml") + " --out " + q(dir.string()) +
                           " --budget-rollouts 16 --population 8 --threads 1 --quiet --robustness-scenarios 4 " + extra);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return dir;
}

// Runs an Octave script; its last line must print SIMPLAN_OK.
void runOctave(const fs::path& dir, const std::string& script) {
  const fs::path file = dir / "check_script.m";
  std::ofstream(file) << script << "\ndisp('SIMPLAN_OK');\n";
  const auto r = test::run("cd " + q(dir.string()) + " && octave-cli --norc --quiet --no-history check_script.m");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("SIMPLAN_OK"), std::string::npos) << r.output;
}

// A PNG that reads back, of a plausible size, with more than a handful of colours (not blank).
void expectPicture(const fs::path& p, int min_w = 200, int min_h = 150) {
  ASSERT_TRUE(fs::exists(p)) << p;
  EXPECT_GT(fs::file_size(p), 1000u) << p;
  const test::PngImage img = test::readPng(p.string());
  ASSERT_EQ(img.error, "") << p;
  EXPECT_GE(img.width, min_w) << p;
  EXPECT_GE(img.height, min_h) << p;
  std::set<int> colours;
  for (size_t i = 0; i + 2 < img.rgb.size() && colours.size() < 50; i += 3)
    colours.insert(img.rgb[i] << 16 | img.rgb[i + 1] << 8 | img.rgb[i + 2]);
  EXPECT_GE(colours.size(), 8u) << p << " looks blank";
}

void expectOneLineError(const test::CommandResult& r, const std::string& must_contain) {
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output.rfind("error: ", 0), 0u) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_NE(r.output.find(must_contain), std::string::npos) << r.output;
}

TEST(MatValue, FieldNamesAreValidMatlabIdentifiers) {
  EXPECT_EQ(mat::fieldName("l_knee_p"), "l_knee_p");
  EXPECT_EQ(mat::fieldName("l-knee.p"), "l_knee_p");
  EXPECT_EQ(mat::fieldName("1st"), "x1st");
  EXPECT_EQ(mat::fieldName(""), "x");
  EXPECT_EQ(mat::fieldName(std::string(80, 'a')).size(), 63u);
}

TEST(MatValue, JsonBecomesMatrixStructArrayCellAndScalars) {
  const mat::Value v = mat::fromJson(
      R"({"row":[1,2,3],"m":[[1,2],[3,4],[5,6]],"sa":[{"x":1},{"x":2}],"mixed":[{"x":1},{"y":2}],
          "n":null,"b":true,"s":"text","a-b":1,"a_b":2})",
      "inline");
  ASSERT_EQ(v.kind, mat::Value::Kind::Struct);
  const mat::Value* row = v.get("row");
  ASSERT_TRUE(row);
  EXPECT_EQ(row->rows, 1u);
  EXPECT_EQ(row->cols, 3u);
  const mat::Value* m = v.get("m");
  ASSERT_TRUE(m);
  EXPECT_EQ(m->rows, 3u);
  EXPECT_EQ(m->cols, 2u);
  EXPECT_EQ(m->numbers, (std::vector<double>{1, 3, 5, 2, 4, 6}));  // column-major
  EXPECT_EQ(v.get("sa")->kind, mat::Value::Kind::StructArray);
  EXPECT_EQ(v.get("mixed")->kind, mat::Value::Kind::Cell);
  EXPECT_EQ(v.get("n")->rows, 0u);
  EXPECT_EQ(v.get("b")->kind, mat::Value::Kind::Logical);
  EXPECT_EQ(v.get("s")->text, "text");
  // Two keys that sanitize alike both survive.
  ASSERT_TRUE(v.get("a_b"));
  ASSERT_TRUE(v.get("a_b_2"));
  EXPECT_THROW(mat::fromJson("{", "broken.json"), Error);
}

TEST(MatValue, YamlScalarsReadAsNumbersBooleansOrText) {
  const mat::Value v = mat::fromYaml("a: 1.5\nb: true\nc: hello\nd: '2'\ne: [1, 2]\n", "inline.yaml");
  EXPECT_EQ(v.get("a")->numbers, std::vector<double>{1.5});
  EXPECT_EQ(v.get("b")->kind, mat::Value::Kind::Logical);
  EXPECT_EQ(v.get("c")->text, "hello");
  EXPECT_EQ(v.get("d")->kind, mat::Value::Kind::String);  // quoted: text
  EXPECT_EQ(v.get("e")->cols, 2u);
}

TEST(RunFolder, CsvErrorsNameFileRowAndColumn) {
  const fs::path dir = scratch("csv");
  std::ofstream(dir / "bad.csv") << "time,a\n0,1\n0.1,x\n";
  try {
    readCsvTable((dir / "bad.csv").string());
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string s = e.what();
    EXPECT_NE(s.find("bad.csv:3"), std::string::npos) << s;
    EXPECT_NE(s.find("'a'"), std::string::npos) << s;
  }
  std::ofstream(dir / "short.csv") << "time,a\n0\n";
  EXPECT_THROW(readCsvTable((dir / "short.csv").string()), Error);
  EXPECT_THROW(readCsvTable((dir / "absent.csv").string()), Error);
}

TEST(RunFolder, RollPitchYawInvertsZyxComposition) {
  for (double roll : {-0.4, 0.0, 0.3})
    for (double pitch : {-1.2, 0.1, 0.7})
      for (double yaw : {-2.5, 0.0, 1.0}) {
        const Mat3 R = (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
                        Eigen::AngleAxisd(roll, Vec3::UnitX()))
                           .toRotationMatrix();
        const Eigen::AngleAxisd aa(R);
        const Vec3 rpy = rollPitchYaw(rotationFromVector(aa.angle() * aa.axis()));
        EXPECT_NEAR(rpy[0], roll, 1e-12);
        EXPECT_NEAR(rpy[1], pitch, 1e-12);
        EXPECT_NEAR(rpy[2], yaw, 1e-12);
      }
}

TEST(Export, OctaveReadsTheMatAndFindsTheCsvAndJsonValues) {
  if (!haveProgram("octave-cli")) GTEST_SKIP() << "octave-cli not installed (scripts/setup installs it)";
  const fs::path run = planRun("octave");
  const fs::path mat = run.parent_path() / "exported.mat";
  const auto r = test::run(kBin + " export " + q(run.string()) + " --mat " + q(mat.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The CSVs through dlmread, result.json through jsondecode: neither passes through simplan.
  runOctave(run.parent_path(), R"(
m = load(')" + mat.string() + R"(');
csv = ')" + (run / "best_trajectory.csv").string() + R"(';
fid = fopen(csv); header = strsplit(fgetl(fid), ','); fclose(fid);
data = dlmread(csv, ',', 1, 0);
tr = m.trajectory;
same = @(a, b) isequal(size(a), size(b)) && all(abs(a(:) - b(:)) <= 1e-12 * max(1, abs(b(:))));
col = @(name) data(:, find(strcmp(header, name), 1));
assert(size(data, 1) == numel(tr.time) && size(data, 1) > 10, 'row count');
assert(same(tr.time, col('time')), 'time');
qcols = header(strncmp(header, 'q_', 2));
assert(numel(tr.joint_names) == numel(qcols) && numel(qcols) > 10, 'joint count');
pre = {'qd_', 'q_', 'qdot_', 'tau_'}; fields = {'qd', 'q', 'qdot', 'tau'};
for j = 1:numel(tr.joint_names)
  assert(strcmp(['q_' tr.joint_names{j}], qcols{j}), 'joint order');
  for k = 1:4
    assert(same(tr.(fields{k})(:, j), col([pre{k} tr.joint_names{j}])), [fields{k} ' of ' tr.joint_names{j}]);
  end
end
xyz = {'x', 'y', 'z'};
for k = 1:3
  assert(same(tr.root_position(:, k), col(['root_' xyz{k}])), 'root position');
  assert(same(tr.root_rotation(:, k), col(['root_r' xyz{k}])), 'root rotation');
end
w = {'fx', 'fy', 'fz', 'mx', 'my', 'mz'};
for k = 1:6
  assert(same(tr.lfoot_wrench(:, k), col(['lfoot_' w{k}])), 'left wrench');
  assert(same(tr.rfoot_wrench(:, k), col(['rfoot_' w{k}])), 'right wrench');
end
c = {'touching', 'sticking', 'sliding', 'env_collisions', 'self_collisions', 'clamped'};
for k = 1:numel(c)
  assert(same(tr.(c{k}), col(c{k})), c{k});
end
% Roll, pitch, yaw recomputed here from the rotation vectors (Rodrigues, then ZYX angles).
for i = 1:size(data, 1)
  r = tr.root_rotation(i, :)'; a = norm(r);
  if a < 1e-300, R = eye(3); else
    k = r / a; K = [0 -k(3) k(2); k(3) 0 -k(1); -k(2) k(1) 0];
    R = eye(3) + sin(a) * K + (1 - cos(a)) * K * K;
  end
  rpy = [atan2(R(3,2), R(3,3)), asin(-R(3,1)), atan2(R(2,1), R(1,1))];
  assert(max(abs(rpy - tr.root_rpy(i, :))) < 1e-9, 'root_rpy');
end
hcsv = ')" + (run / "history.csv").string() + R"(';
fid = fopen(hcsv); hh = strsplit(fgetl(fid), ','); fclose(fid);
hd = dlmread(hcsv, ',', 1, 0);
for k = 1:numel(hh)
  assert(same(m.history.(hh{k}), hd(:, k)), ['history ' hh{k}]);
end
j = jsondecode(fileread(')" + (run / "result.json").string() + R"('));
assert(same(m.result.objective, j.objective), 'objective');
assert(same(m.result.gene(:), j.gene(:)), 'gene');
assert(strcmp(m.result.algorithm, j.algorithm) && strcmp(m.result.problem, j.problem), 'strings');
assert(islogical(m.result.feasible) && m.result.feasible == j.feasible, 'feasible');
names = fieldnames(j.terms);
for k = 1:numel(names)
  v = j.terms.(names{k});
  if isnumeric(v), assert(same(m.result.terms.(names{k}), v), ['term ' names{k}]); end
end
assert(numel(m.result.elite) == numel(j.elite), 'elite');
assert(isequal(m.problem.joint_names, tr.joint_names), 'problem joint names');
assert(strcmp(m.problem.file.robot, 'robots/humanoid32/humanoid32.yaml'), 'problem file');
assert(m.problem.dt > 0, 'dt');
)");
}

TEST(Export, IdentificationAndAccuracyAreIncluded) {
  if (!haveProgram("octave-cli")) GTEST_SKIP() << "octave-cli not installed (scripts/setup installs it)";
  const fs::path run = planRun("ident");
  std::ofstream(run / "identified.yaml") << "parameters:\n  contact_kp: {value: 21000.5, std: 120}\n"
                                            "  mass_scale_legs: {value: 1.02, std: 0.004}\nrms_before: 0.05\n";
  const fs::path acc = run.parent_path() / "accuracy.json";
  std::ofstream(acc) << R"({"knee_contact":{"rows":[{"dt":1e-5,"is_reference":true,"rms_joint_rad":0},
                           {"dt":0.001,"is_reference":false,"rms_joint_rad":0.002}]}})";
  const fs::path mat = run.parent_path() / "with_ident.mat";
  const auto r = test::run(kBin + " export " + q(run.string()) + " --mat " + q(mat.string()) + " --accuracy " +
                           q(acc.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  runOctave(run.parent_path(), "m = load('" + mat.string() + R"(');
assert(m.identification.parameters.contact_kp.value == 21000.5, 'kp');
assert(m.identification.parameters.mass_scale_legs.std == 0.004, 'std');
assert(numel(m.accuracy.knee_contact.rows) == 2 && m.accuracy.knee_contact.rows(2).dt == 0.001, 'accuracy');
)");
}

TEST(Export, SameRunGivesTheSameBytes) {
  const fs::path run = planRun("bytes");
  const fs::path a = run.parent_path() / "a.mat", b = run.parent_path() / "b.mat";
  ASSERT_EQ(test::run(kBin + " export " + q(run.string()) + " --mat " + q(a.string())).exit_code, 0);
  ASSERT_EQ(test::run(kBin + " export " + q(run.string()) + " --mat " + q(b.string())).exit_code, 0);
  EXPECT_GT(fs::file_size(a), 10000u);
  EXPECT_TRUE(readFile(a) == readFile(b)) << "two exports of one run differ";
  const fs::path ra = run.parent_path() / "ra", rb = run.parent_path() / "rb";
  ASSERT_EQ(test::run(kBin + " render " + q(run.string()) + " --out " + q(ra.string())).exit_code, 0);
  ASSERT_EQ(test::run(kBin + " render " + q(run.string()) + " --out " + q(rb.string())).exit_code, 0);
  EXPECT_TRUE(readFile(ra / "snapshots.png") == readFile(rb / "snapshots.png"));
  EXPECT_TRUE(readFile(ra / "viewer.html") == readFile(rb / "viewer.html"));
}

TEST(Export, UserErrorsNameTheFile) {
  const fs::path dir = scratch("errors");
  expectOneLineError(test::run(kBin + " export " + q((dir / "absent").string()) + " --mat x.mat"), "absent");
  expectOneLineError(test::run(kBin + " render " + q((dir / "absent").string()) + " --out " + q(dir.string())), "absent");
  const fs::path run = planRun("errors_run");
  // A copy of the run with one cell of the trajectory spoiled.
  const fs::path bad = dir / "bad";
  fs::create_directories(bad);
  fs::copy_file(run / "result.json", bad / "result.json");
  {
    std::ifstream in(run / "best_trajectory.csv");
    std::ofstream out(bad / "best_trajectory.csv");
    std::string line;
    for (int row = 1; std::getline(in, line); ++row) {
      if (row == 3) line = "oops" + line.substr(line.find(','));
      out << line << "\n";
    }
  }
  expectOneLineError(test::run(kBin + " export " + q(bad.string()) + " --mat " + q((dir / "x.mat").string())),
                     "best_trajectory.csv:3: 'time'");
  expectOneLineError(test::run(kBin + " render " + q(bad.string()) + " --out " + q((dir / "r").string())),
                     "best_trajectory.csv:3");
  fs::remove(bad / "best_trajectory.csv");
  expectOneLineError(test::run(kBin + " export " + q(bad.string()) + " --mat " + q((dir / "x.mat").string())),
                     "best_trajectory.csv");
  expectOneLineError(test::run(kBin + " render " + q(run.string()) + " --out " + q((dir / "r").string()) +
                               " --times 0,99"),
                     "--times");
}

TEST(MatlabScripts, EachScriptWritesAPngHeadlessInOctave) {
  if (!haveProgram("octave-cli")) GTEST_SKIP() << "octave-cli not installed (scripts/setup installs it)";
  const fs::path run = planRun("scripts");  // --no-pictures: run.mat only
  ASSERT_TRUE(fs::exists(run / "run.mat"));
  const fs::path out = run.parent_path() / "png";
  fs::create_directories(out / "default");
  std::ofstream(out / "accuracy.json") << R"({"knee_contact":{"rows":[
      {"dt":1e-5,"is_reference":true,"diverged":false,"rms_joint_rad":0,"rms_attitude_rad":0},
      {"dt":1e-4,"is_reference":false,"diverged":false,"rms_joint_rad":1e-4,"rms_attitude_rad":5e-5},
      {"dt":1e-3,"is_reference":false,"diverged":false,"rms_joint_rad":2e-3,"rms_attitude_rad":1e-3},
      {"dt":5e-3,"is_reference":false,"diverged":true,"rms_joint_rad":null,"rms_attitude_rad":null}]},
    "smooth_flight":{"rows":[
      {"dt":1e-4,"is_reference":false,"diverged":false,"rms_joint_rad":1e-6,"rms_attitude_rad":1e-6},
      {"dt":1e-3,"is_reference":false,"diverged":false,"rms_joint_rad":1e-5,"rms_attitude_rad":2e-5}]}})";
  const std::string o = out.string() + "/";
  runOctave(out, "addpath('" + kSrc + "/matlab_export');\nrun = simplan_load_run('" + run.string() + "');\n" +
                     "simplan_plot_objective(run, '" + o + "objective.png');\n" +
                     "simplan_plot_root_attitude('" + (run / "run.mat").string() + "', '" + o + "root_attitude.png');\n" +
                     "simplan_plot_joint_tracking(run, 'r_knee_p', '" + o + "joint_tracking.png');\n" +
                     "simplan_plot_foot_forces(run, '" + o + "foot_forces.png', 'left');\n" +
                     "simplan_plot_accuracy('" + o + "accuracy.json', '" + o + "accuracy.png');\n" +
                     "cd('" + o + "default'); simplan_plot_foot_forces(run);\n");
  for (const char* name : {"objective.png", "root_attitude.png", "joint_tracking.png", "foot_forces.png", "accuracy.png",
                           "default/foot_forces.png"})
    expectPicture(out / name);
}

TEST(PlanPictures, PlanWritesMatPlotsStripAndViewerByDefault) {
  const fs::path run = planRun("pictures", "");
  EXPECT_TRUE(fs::exists(run / "run.mat"));
  expectPicture(run / "snapshots.png");
  const std::string html = readFile(run / "viewer.html");
  EXPECT_GT(html.size(), 10000u);
  // Offline: nothing loaded from anywhere.
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  // simplan_plots.m, through octave-cli, made these.
  if (!haveProgram("octave-cli")) GTEST_SKIP() << "octave-cli not installed: plan writes no PNG plots";
  for (const char* name : {"objective.png", "root_attitude.png", "joint_tracking.png", "foot_forces.png"})
    expectPicture(run / name);
  // The robustness check's panels, one per perturbed quantity of the problem.
  EXPECT_TRUE(fs::exists(run / "robustness.csv"));
  expectPicture(run / "robustness.png", 600, 400);
}

TEST(PlanPictures, NoPicturesWritesTheMatOnly) {
  const fs::path run = planRun("nopictures", "--no-pictures");
  EXPECT_TRUE(fs::exists(run / "run.mat"));
  for (const char* name : {"snapshots.png", "viewer.html", "objective.png", "foot_forces.png"})
    EXPECT_FALSE(fs::exists(run / name)) << name;
}

bool isRed(const std::uint8_t* p) { return p[0] > 170 && p[1] < 90 && p[2] < 90; }
// Shades of the three body colours of src/render/render.cpp: blue-grey, orange, grey, all far
// from the near-white background and the pale ground.
bool isRobot(const std::uint8_t* p) {
  const int r = p[0], g = p[1], b = p[2];
  const bool pale = r > 200 && g > 200 && b > 195;
  return !pale && !isRed(p) && (std::abs(b - r) > 30 || (r < 195 && std::abs(r - g) < 12 && std::abs(g - b) < 14));
}

TEST(Render, StripShowsTheRobotInEveryPanelAndContactsWhereTheSimulatorHadThem) {
  const fs::path run = planRun("strip");
  const fs::path out = run.parent_path() / "render";
  const auto r = test::run(kBin + " render " + q(run.string()) + " --out " + q(out.string()) +
                           " --snapshots 4 --panel-width 200 --panel-height 260");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const test::PngImage img = test::readPng((out / "snapshots.png").string());
  ASSERT_EQ(img.error, "");
  ASSERT_EQ(img.width, 4 * 200 + 3 * 2);
  ASSERT_EQ(img.height, 260);
  // The simulator's own contact count at the rows the panels show (evenly spread, nearest row).
  const CsvTable t = readCsvTable((run / "best_trajectory.csv").string());
  const auto time = t.values("time"), touching = t.values("touching");
  for (int k = 0; k < 4; ++k) {
    const double want = time.front() + (time.back() - time.front()) * k / 3;
    size_t row = 0;
    for (size_t i = 0; i < time.size(); ++i)
      if (std::abs(time[i] - want) < std::abs(time[row] - want)) row = i;
    int robot = 0, red = 0;
    for (int y = 30; y < img.height; ++y)
      for (int x = k * 202; x < k * 202 + 200; ++x) {
        robot += isRobot(img.at(x, y));
        red += isRed(img.at(x, y));
      }
    EXPECT_GT(robot, 2000) << "panel " << k << ": no robot";
    if (touching[row] > 0) EXPECT_GT(red, 10) << "panel " << k << ": " << touching[row] << " touching, none marked";
    else EXPECT_EQ(red, 0) << "panel " << k << ": contacts marked where the simulator had none";
  }
}

std::string chromium() {
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"})
    if (haveProgram(name)) return name;
  return "";
}

test::CommandResult runChromium(const std::string& bin, const fs::path& profile, const std::string& args,
                                const std::string& url) {
  return test::run(bin + " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
                   "--disable-background-networking --disable-component-update --disable-sync --hide-scrollbars "
                   "--user-data-dir=" + q(profile.string()) + " --enable-logging=stderr --v=0 " + args + " " + q(url));
}

TEST(Render, ViewerOpensInHeadlessChromiumWithoutErrorsAndShowsTheRobot) {
  const std::string bin = chromium();
  if (bin.empty()) GTEST_SKIP() << "chromium not installed (scripts/setup installs it)";
  const fs::path run = planRun("viewer");
  const fs::path out = run.parent_path() / "render";
  ASSERT_EQ(test::run(kBin + " render " + q(run.string()) + " --out " + q(out.string())).exit_code, 0);
  const std::string url = "file://" + fs::absolute(out / "viewer.html").string();

  const std::string size = "--window-size=900,650";
  const auto a = runChromium(bin, out / "profile2", size + " --screenshot=" + q((out / "with.png").string()), url + "#t=0.5");
  const auto b = runChromium(bin, out / "profile3", size + " --screenshot=" + q((out / "without.png").string()),
                             url + "#t=0.5&hide=robot");
  // Chromium logs every console message, an uncaught exception included, as ":CONSOLE".
  EXPECT_EQ(a.output.find(":CONSOLE"), std::string::npos) << a.output;
  EXPECT_EQ(b.output.find(":CONSOLE"), std::string::npos) << b.output;
  const test::PngImage with = test::readPng((out / "with.png").string());
  const test::PngImage without = test::readPng((out / "without.png").string());
  ASSERT_EQ(with.error, "");
  ASSERT_EQ(without.error, "");
  ASSERT_EQ(with.width, without.width);
  ASSERT_EQ(with.height, without.height);
  // The robot stands where the camera looks, the middle of the drawing area (above the 62-pixel
  // control bar): there the two screenshots must differ, and in robot colours.
  int differ = 0, robot = 0;
  for (int y = with.height / 6; y < with.height - 62 - with.height / 8; ++y)
    for (int x = with.width / 3; x < 2 * with.width / 3; ++x) {
      const std::uint8_t *p = with.at(x, y), *o = without.at(x, y);
      if (std::abs(p[0] - o[0]) + std::abs(p[1] - o[1]) + std::abs(p[2] - o[2]) > 30) {
        ++differ;
        robot += isRobot(p);
      }
    }
  EXPECT_GT(differ, 3000) << "the robot is missing from the middle of the view";
  EXPECT_GT(robot, differ / 2) << "what differs is not in the robot's colours";
}

}  // namespace
}  // namespace simplan

// Identification: logs read and written (recorded by simplan and by MuJoCo), parameters applied,
// hidden values recovered by the fit.
// Synthetic logs on biped12 stay short (well under a second) so that each fit takes seconds.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <fstream>
#include <random>
#include <sstream>

#include "simplan/error.hpp"
#include "simplan/identify.hpp"
#include "simplan/mujoco_record.hpp"
#include "simplan/robot_loader.hpp"
#include "simplan/trajectory.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

namespace simplan {
namespace {

fs::path tempDir() {
  const fs::path dir = fs::temp_directory_path() / ("simplan_identify_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

std::string writeText(const std::string& name, const std::string& text) {
  const fs::path p = tempDir() / name;
  std::ofstream(p) << text;
  return p.string();
}

const Model& biped() {
  static const Model m = loadRobot("biped12");
  return m;
}

// The groups every test's files share.
const char* kGroups =
    "link_groups: {trunk: [pelvis]}\n"
    "joint_groups: {legs: [\"*_hip_?\", \"*_knee_p\", \"*_ankle_?\"]}\n";

// A squat that rocks the robot forward: stand, bend the knees and hips, come back, in `seconds`.
RecordSpec squat(const Model& m, double seconds, double sample_period = 0.002, double smoothing = 0.002) {
  RecordSpec s;
  s.start_joints = m.postures.at("stand");
  VecX deep = s.start_joints;
  for (const char* side : {"l_", "r_"}) {
    deep[m.jointIndex(std::string(side) + "knee_p")] = 1.1;
    deep[m.jointIndex(std::string(side) + "hip_p")] = -0.75;
    deep[m.jointIndex(std::string(side) + "ankle_p")] = -0.45;
  }
  MatX control(3, m.nj());
  control.row(0) = s.start_joints.transpose();
  control.row(1) = deep.transpose();
  control.row(2) = s.start_joints.transpose();
  const PostureTrajectory traj(Interpolation::Lagrange, control, seconds);
  const long rows = std::lround(seconds / sample_period);
  s.targets.resize(rows, m.nj());
  VecX q(m.nj());
  for (long r = 0; r < rows; ++r) {
    traj.at(r * sample_period, q);
    s.targets.row(r) = q.transpose();
  }
  s.sample_period = sample_period;
  s.settle_time = 0.2;
  s.sim.self_collision_every = 0;
  s.sim.contact_smoothing = smoothing;
  if (smoothing > 0) s.sim.anchor = AnchorMode::Drag;
  return s;
}

IdentifyConfig config(const std::string& params, const std::string& extra = "") {
  return readIdentifyConfig(writeText("ident.yaml", std::string(kGroups) + "parameters:\n" + params + extra), biped());
}

ParameterSet hidden(const std::string& values, VecX& x) {
  return readTrueParameters(writeText("true.yaml", std::string(kGroups) + "parameters: {" + values + "}\n"), biped(), x);
}

void useSmoothSim(IdentifyOptions& o, double eps = 0.002) {
  o.sim.contact_smoothing = eps;
  o.sim.anchor = AnchorMode::Drag;
  o.sim.self_collision_every = 0;
  o.threads = 2;
}

TEST(Identify, ApplyParametersScalesMassAndRecomputesDerivedFields) {
  const Model& m = biped();
  VecX x;
  const ParameterSet set = hidden("mass_scale.trunk: 1.5, com_offset.trunk.x: 0.02, contact.knees.mu: 0.3, kp_scale.legs: 2", x);
  const Model f = applyParameters(m, set, x.data());
  const int pelvis = m.bodyIndex("pelvis");
  EXPECT_NEAR(f.totalMass() - m.totalMass(), 0.5 * m.bodies[pelvis].mass, 1e-12);
  EXPECT_NEAR(f.bodies[pelvis].com.x() - m.bodies[pelvis].com.x(), 0.02, 1e-15);
  EXPECT_TRUE(f.bodies[pelvis].jinertia.isApprox(1.5 * m.bodies[pelvis].jinertia));
  EXPECT_NEAR((f.bodies[pelvis].jQ * f.bodies[pelvis].jcom - f.bodies[pelvis].com).norm(), 0, 1e-15);
  EXPECT_EQ(f.contact_groups[1].params.mu, 0.3);
  EXPECT_EQ(f.contact_groups[0].params.mu, m.contact_groups[0].params.mu);
  EXPECT_EQ(f.joints[m.jointIndex("l_knee_p")].kp, 2 * m.joints[m.jointIndex("l_knee_p")].kp);
}

TEST(Identify, LogRoundTripsThroughCsvAndSidecar) {
  const Model& m = biped();
  VecX x;
  const ParameterSet set = hidden("bias.lfoot_fz: 3", x);
  ExperimentLog log = recordExperiment(m, set, x, NoiseModel{}, squat(m, 0.1));
  log.csv_path = (tempDir() / "roundtrip.csv").string();
  log.sidecar_path = sidecarPathOf(log.csv_path);
  writeLog(log, m);
  const ExperimentLog back = readLog(log.sidecar_path, m);
  ASSERT_EQ(back.rows(), log.rows());
  EXPECT_EQ(back.qd, log.qd);
  EXPECT_TRUE(back.measured.cwiseEqual(log.measured).all());
  ASSERT_TRUE(back.initial.has_value());
  EXPECT_EQ(back.initial->q, log.initial->q);
  EXPECT_EQ(back.initial->v, log.initial->v);
  EXPECT_EQ(back.imu_frame, log.imu_frame);
}

// A recorded log with one CSV cell replaced, or one column dropped, read back.
std::string corruptLog(const std::string& name, const std::function<void(std::vector<std::string>&)>& edit,
                       const std::string& sidecar_extra = "") {
  const Model& m = biped();
  VecX x;
  const ParameterSet set = hidden("bias.lfoot_fz: 3", x);
  ExperimentLog log = recordExperiment(m, set, x, NoiseModel{}, squat(m, 0.05));
  log.csv_path = (tempDir() / (name + ".csv")).string();
  log.sidecar_path = sidecarPathOf(log.csv_path);
  writeLog(log, m, sidecar_extra);
  std::ifstream in(log.csv_path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  in.close();
  edit(lines);
  std::ofstream out(log.csv_path);
  for (const auto& l : lines) out << l << "\n";
  return log.csv_path;
}

std::string readError(const std::string& path) {
  try {
    readLog(path, biped());
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// Replaces cell `col` of CSV line `line` (0: header).
void setCell(std::vector<std::string>& lines, size_t line, int col, const std::string& value) {
  std::vector<std::string> cells;
  std::stringstream ss(lines[line]);
  for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
  cells[col] = value;
  std::string s;
  for (size_t i = 0; i < cells.size(); ++i) s += (i ? "," : "") + cells[i];
  lines[line] = s;
}

int columnOf(const std::vector<std::string>& lines, const std::string& name) {
  std::stringstream ss(lines[0]);
  int i = 0;
  for (std::string c; std::getline(ss, c, ','); ++i)
    if (c == name) return i;
  return -1;
}

TEST(Identify, MissingColumnIsAnErrorNamingIt) {
  const std::string p = corruptLog("missing", [](std::vector<std::string>& lines) {
    const int c = columnOf(lines, "imu_wy");
    for (auto& l : lines) {
      std::vector<std::string> cells;
      std::stringstream ss(l);
      for (std::string x; std::getline(ss, x, ',');) cells.push_back(x);
      cells.erase(cells.begin() + c);
      std::string s;
      for (size_t i = 0; i < cells.size(); ++i) s += (i ? "," : "") + cells[i];
      l = s;
    }
  });
  const std::string e = readError(p);
  EXPECT_NE(e.find("missing.csv:1: 'imu_wy': missing column"), std::string::npos) << e;
}

TEST(Identify, MissingTargetColumnIsAnError) {
  const std::string p = corruptLog("noqd", [](std::vector<std::string>& lines) {
    setCell(lines, 0, columnOf(lines, "qd_l_knee_p"), "qd_l_knee_x");
  });
  const std::string e = readError(p);
  EXPECT_NE(e.find("'qd_l_knee_x': no moving joint"), std::string::npos) << e;
}

TEST(Identify, NaNIsAnErrorNamingRowAndColumn) {
  const std::string p = corruptLog("nan", [](std::vector<std::string>& lines) {
    setCell(lines, 7, columnOf(lines, "lfoot_fz"), "nan");
  });
  const std::string e = readError(p);
  EXPECT_NE(e.find("nan.csv:8: 'lfoot_fz': NaN in data row 7"), std::string::npos) << e;
}

TEST(Identify, BadNumberIsAnErrorNamingRowAndColumn) {
  const std::string p = corruptLog("bad", [](std::vector<std::string>& lines) {
    setCell(lines, 3, columnOf(lines, "q_r_hip_p"), "0.1x");
  });
  const std::string e = readError(p);
  EXPECT_NE(e.find("bad.csv:4: 'q_r_hip_p': not a number: '0.1x'"), std::string::npos) << e;
}

TEST(Identify, GapInTimeIsAnError) {
  const std::string p = corruptLog("gap", [](std::vector<std::string>& lines) { lines.erase(lines.begin() + 5); });
  const std::string e = readError(p);
  EXPECT_NE(e.find("gap.csv:6: 'time': advances by"), std::string::npos) << e;
}

TEST(Identify, NaNIsMaskedWhenTheSidecarSaysSo) {
  const std::string p = corruptLog("masked", [](std::vector<std::string>& lines) {
    setCell(lines, 7, columnOf(lines, "lfoot_fz"), "");
    setCell(lines, 9, columnOf(lines, "q_l_knee_p"), "nan");
  });
  {
    // writeLog wrote `missing: error`; a user edits it.
    const std::string side = sidecarPathOf(p);
    std::ifstream in(side);
    std::stringstream s;
    s << in.rdbuf();
    std::string text = s.str();
    text.replace(text.find("missing: error"), 14, "missing: mask");
    std::ofstream(side) << text;
  }
  const ExperimentLog log = readLog(p, biped());
  EXPECT_EQ(log.masked_cells, 2);
  EXPECT_TRUE(std::isnan(log.measured(6, Channels::foot(biped(), 0) + 2)));
  // A NaN in a target is an error even then.
  std::vector<std::string> lines;
  {
    std::ifstream in(p);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
  }
  setCell(lines, 2, columnOf(lines, "qd_l_knee_p"), "nan");
  {
    std::ofstream out(p);
    for (const auto& l : lines) out << l << "\n";
  }
  EXPECT_NE(readError(p).find("'qd_l_knee_p': NaN in data row 2 (time and q_d must be complete)"), std::string::npos)
      << readError(p);
}

// Reading ident.yaml with these parameters (and extra sections) is an Error naming `fragment`.
void expectConfigError(const std::string& params, const std::string& extra, const std::string& fragment) {
  try {
    config(params, extra);
    ADD_FAILURE() << "no error for " << params << extra;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(Identify, UnknownKeysAndParametersAreErrors) {
  const std::string kp = "  contact.default.kp: {lower: 1.0e3, upper: 1.0e5}\n";
  expectConfigError("  contact.default.kp: {lower: 1.0e3, upper: 1.0e5, sigma: 3}\n", "",
                    "'parameters.contact.default.kp.sigma': unknown key");
  expectConfigError("  mass_scale.arms: {lower: 0.5, upper: 2}\n", "", "no link group 'arms'");
  expectConfigError(kp, "solver: {max_iteration: 3}\n", "'solver.max_iteration': unknown key");
  for (const char* pd : {"semi", "[implicit, implicit]", "[explicit]"})
    expectConfigError(kp, std::string("simulation: {pd: ") + pd + "}\n", "'simulation.pd'");
  expectConfigError(kp, "solver: {determined_std: -1}\n", "'solver.determined_std'");
}

// The noise-free fit: the log and the fit share the smoothed contact law, so the residual is exactly
// zero at the hidden values.
TEST(Identify, NoiseFreeLogGivesBackTheHiddenValues) {
  const Model& m = biped();
  VecX xt;
  const ParameterSet truth = hidden(
      "contact.default.kp: 2.6e4, contact.default.mu: 0.65, mass_scale.trunk: 1.12, kp_scale.legs: 0.9, "
      "joint_offset.l_knee_p: 0.01, bias.rfoot_fz: 4",
      xt);
  const ExperimentLog log = recordExperiment(m, truth, xt, NoiseModel{}, squat(m, 0.6));
  IdentifyConfig cfg = config(
      "  contact.default.kp: {lower: 1.0e4, upper: 5.0e4}\n"
      "  contact.default.mu: {lower: 0.3, upper: 1.2}\n"
      "  mass_scale.trunk: {lower: 0.7, upper: 1.4}\n"
      "  kp_scale.legs: {lower: 0.5, upper: 1.5}\n"
      "  joint_offset.l_knee_p: {lower: -0.05, upper: 0.05}\n"
      "  bias.rfoot_fz: {lower: -20, upper: 20}\n");
  useSmoothSim(cfg.options);
  const IdentifySummary s = identify(m, {log}, cfg.params, cfg.options);
  ASSERT_TRUE(s.usable) << s.report();
  for (int i = 0; i < truth.size(); ++i) {
    const double t = xt[i], v = s.x[cfg.params.find(truth.params[i].name)];
    EXPECT_LT(std::abs(v - t), 1e-4 * std::max(std::abs(t), 1.0)) << truth.params[i].name << "\n" << s.report();
  }
  EXPECT_LT(s.rms_after[0], 1e-3 * s.rms_before[0]) << s.report();
}

// A noise-free squat of the exact contact law (reset anchors) on hidden contact stiffness, trunk
// mass and leg gains, and a fit of those three (`extra`: more of ident.yaml).
struct ExactLawSquat {
  VecX xt;
  ParameterSet truth;
  ExperimentLog log;
  IdentifyConfig cfg;
};
ExactLawSquat exactLawSquat(const std::string& extra = "") {
  ExactLawSquat f;
  f.truth = hidden("contact.default.kp: 2.6e4, mass_scale.trunk: 1.12, kp_scale.legs: 0.9", f.xt);
  f.log = recordExperiment(biped(), f.truth, f.xt, NoiseModel{}, squat(biped(), 0.6, 0.002, 0.0));
  f.cfg = config(
      "  contact.default.kp: {lower: 1.0e4, upper: 5.0e4}\n"
      "  mass_scale.trunk: {lower: 0.7, upper: 1.4}\n"
      "  kp_scale.legs: {lower: 0.5, upper: 1.5}\n",
      extra);
  f.cfg.options.threads = 2;
  return f;
}

// The exact (piecewise) contact law in both log and fit: rollouts have kinks in the parameters, but
// the residual still vanishes at the hidden values.
TEST(Identify, NoiseFreeLogWithTheExactContactLaw) {
  const Model& m = biped();
  auto [xt, truth, log, cfg] = exactLawSquat();
  const IdentifySummary s = identify(m, {log}, cfg.params, cfg.options);
  for (int i = 0; i < truth.size(); ++i)
    EXPECT_LT(std::abs(s.x[i] - xt[i]), 1e-4 * std::abs(xt[i])) << truth.params[i].name << "\n" << s.report();
}

// Realistic noise: 0.1 degree encoders, 1 degree IMU, 5% force sensors.
NoiseModel realisticNoise(unsigned long long seed) {
  NoiseModel n;
  n.seed = seed;
  n.q = 0.1 * M_PI / 180;
  n.imu_attitude = M_PI / 180;
  n.imu_gyro = M_PI / 180;
  n.force_absolute = 0.5;
  n.force_relative = 0.05;
  n.moment_absolute = 0.05;
  n.moment_relative = 0.05;
  return n;
}

const char* kNoisyParams =
    "  contact.default.kp: {lower: 1.0e4, upper: 5.0e4}\n"
    "  contact.default.mu: {lower: 0.3, upper: 1.2}\n"
    "  mass_scale.trunk: {lower: 0.7, upper: 1.4}\n";
const char* kNoisyTruth = "contact.default.kp: 2.6e4, contact.default.mu: 0.65, mass_scale.trunk: 1.12";
const char* kNoisySignals =
    "signals: {q: {sigma: 0.001745}, imu_attitude: {sigma: 0.01745}, imu_gyro: {sigma: 0.01745},"
    " foot_force: {sigma: 10}, foot_moment: {sigma: 1}}\n";

// The noisy fits' shared set-up: the hidden values and the fit's configuration, smoothed law.
struct NoisyFit {
  VecX xt;
  ParameterSet truth;
  IdentifyConfig cfg;
};
NoisyFit noisyFit() {
  NoisyFit f;
  f.truth = hidden(kNoisyTruth, f.xt);
  f.cfg = config(kNoisyParams, kNoisySignals);
  useSmoothSim(f.cfg.options);
  return f;
}

TEST(Identify, RealisticNoiseStaysWithinThreePercent) {
  const Model& m = biped();
  VecX xt;
  const ParameterSet truth = hidden(kNoisyTruth, xt);
  const ExperimentLog log = recordExperiment(m, truth, xt, realisticNoise(3), squat(m, 0.6));
  IdentifyConfig cfg = config(kNoisyParams, kNoisySignals);
  useSmoothSim(cfg.options);
  const IdentifySummary s = identify(m, {log}, cfg.params, cfg.options);
  ASSERT_TRUE(s.usable) << s.report();
  for (int i = 0; i < truth.size(); ++i) {
    const double t = xt[i], v = s.x[i];
    EXPECT_LT(std::abs(v - t) / std::abs(t), 0.03) << truth.params[i].name << "\n" << s.report();
    EXPECT_GT(s.estimates[i].std, 0) << s.report();
  }
}

TEST(Identify, StandardDeviationsShrinkWithMoreData) {
  const Model& m = biped();
  auto [xt, truth, cfg] = noisyFit();
  const RecordSpec spec = squat(m, 0.6);
  const ExperimentLog a = recordExperiment(m, truth, xt, realisticNoise(5), spec);
  const ExperimentLog b = recordExperiment(m, truth, xt, realisticNoise(6), spec);
  const ExperimentLog c = recordExperiment(m, truth, xt, realisticNoise(7), spec);
  const IdentifySummary one = identify(m, {a}, cfg.params, cfg.options);
  const IdentifySummary three = identify(m, {a, b, c}, cfg.params, cfg.options);
  for (int i = 0; i < cfg.params.size(); ++i) {
    ASSERT_GT(one.estimates[i].std, 0);
    // Three times the data: about 1/sqrt(3) of the spread.
    EXPECT_LT(three.estimates[i].std, 0.75 * one.estimates[i].std) << cfg.params.params[i].name;
  }
}

// The correlation time against closed forms: white noise 1, an AR(1) process with coefficient a
// (1 + a) / (1 - a), a constant bias the block length (every sample of a block is the same).
TEST(Identify, CorrelationTimeMatchesClosedForms) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int n = 40000;  // blocks of 200
  std::vector<VecX> white(4, VecX(n)), ar(4, VecX(n)), bias(1, VecX::Constant(n, 0.3));
  const double a = 0.8;
  for (int s = 0; s < 4; ++s) {
    double x = 0;
    for (int t = 0; t < n; ++t) {
      white[s][t] = normal(rng);
      x = a * x + normal(rng);
      ar[s][t] = x;
    }
  }
  EXPECT_NEAR(correlationTime(white), 1.0, 0.15);
  EXPECT_NEAR(correlationTime(ar), (1 + a) / (1 - a), 0.15 * (1 + a) / (1 - a));
  EXPECT_NEAR(correlationTime(bias), 200.0, 1e-9);
  EXPECT_EQ(correlationTime({}), 1.0);
}

// Model error leaves residuals correlated in time, which the standard deviations take into account: a
// log recorded with the exact contact law and fitted with the smoothed one shows a correlation time
// well above that of a log recorded with the very law of the fit.
TEST(Identify, StandardDeviationsGrowWithTheResidualsCorrelationInTime) {
  const Model& m = biped();
  auto [xt, truth, cfg] = noisyFit();
  const ExperimentLog same = recordExperiment(m, truth, xt, realisticNoise(3), squat(m, 0.6));
  const ExperimentLog exact = recordExperiment(m, truth, xt, realisticNoise(3), squat(m, 0.6, 0.002, 0.0));
  const IdentifySummary a = identify(m, {same}, cfg.params, cfg.options);
  const IdentifySummary b = identify(m, {exact}, cfg.params, cfg.options);
  std::printf("correlation time: same law %.3g, exact-law log %.3g; reduced chi-square %.3g, %.3g\n", a.correlation_time,
              b.correlation_time, a.reduced_chi2, b.reduced_chi2);
  EXPECT_LT(a.correlation_time, 1.5) << a.report();
  EXPECT_GT(b.correlation_time, 3.0) << b.report();
  EXPECT_GT(b.reduced_chi2, a.reduced_chi2);
}

// A smoothed law leaves a bias that a fit under it cannot see; the exact law's residuals at the fit
// can. On a noisy log of the exact law with reset anchors, fitted under a 0.5 mm smoothing, the
// chord steps that the exact law with reset anchors asks for bring the values closer to the truth
// in the data's own metric (each error over its noise std: what the log determines well counts
// most), by more than half, and the std covers them. Not every value need move toward its truth:
// the fit stops at Ceres' iteration cap on a rough cost (its cost the same to five digits after 150
// iterations). A 0.2 mm smoothing was the test's until the exact law rubbed on a vertex's first step
// down, as the smoothed one does: the two then agree so well at 0.2 mm that the exact law's cost
// has no chord step down from the fit. (From a 2 mm fit the steps overshoot: they are local.)
TEST(Identify, TheExactLawsStepPointsFromASmoothedFitTowardTheTruth) {
  auto [xt, truth, log, cfg] = exactLawSquat(kNoisySignals);
  useSmoothSim(cfg.options, 0.0005);
  const IdentifySummary s = identify(biped(), {log}, cfg.params, cfg.options);
  ASSERT_TRUE(s.exact_measured) << s.report();
  ASSERT_EQ(s.exact_step_reset.size(), 3) << s.report();
  int biased = 0;
  double before = 0, after = 0;
  for (int i = 0; i < truth.size(); ++i) {
    const ParameterEstimate& e = s.estimates[i];
    const double error = e.value - xt[i];
    std::printf("%s: error %.4g, exact law's step %.4g (reset anchors) %.4g (dragged), std %.4g (noise %.4g)\n",
                e.name.c_str(), error, s.exact_step_reset[i], s.exact_step_drag[i], e.std, e.std_noise);
    EXPECT_EQ(e.std_exact, std::max(std::abs(s.exact_step_reset[i]), std::abs(s.exact_step_drag[i]))) << e.name;
    EXPECT_GE(e.std, e.std_exact) << e.name;
    ASSERT_GT(e.std_noise, 0) << e.name;
    before += std::pow(error / e.std_noise, 2);
    after += std::pow((error + s.exact_step_reset[i]) / e.std_noise, 2);
    if (std::abs(error) >= 1e-5 * (e.upper - e.lower)) ++biased;
  }
  EXPECT_GE(biased, 2) << "the smoothed law should bias the fit\n" << s.report();
  std::printf("error over the noise std, squared and summed: %.4g at the fit, %.4g after the steps\n", before, after);
  EXPECT_LT(after, 0.5 * before) << s.report();
  EXPECT_NE(s.report().find("(noise, exact law)"), std::string::npos) << s.report();
}

// A smoothing schedule fits each length in turn from the last one's result and keeps the law that
// explains the logs best: on a log of the 2 mm law, the 2 mm fit; on a log of the exact law, the
// sharpest. Either way the kept fit is the schedule's lowest cost, and its std take in how far the
// values move with the law and with the start.
TEST(Identify, ASmoothingScheduleKeepsTheLawThatExplainsTheLogBest) {
  const Model& m = biped();
  VecX xt;
  const ParameterSet truth = hidden(kNoisyTruth, xt);
  IdentifyConfig cfg = config(kNoisyParams, kNoisySignals + std::string("simulation: {contact_smoothing: [0.002, 0.0002], anchor: drag}\n"));
  ASSERT_EQ(cfg.options.smoothing_schedule, (std::vector<double>{0.002, 0.0002}));
  cfg.options.threads = 2;
  cfg.options.max_iterations = 20;  // per fit: enough to tell the laws apart, and nine fits stay cheap
  for (const double law : {0.002, 0.0}) {
    SCOPED_TRACE(law);
    const ExperimentLog log = recordExperiment(m, truth, xt, realisticNoise(3), squat(m, 0.6, 0.002, law));
    const IdentifySummary s = identify(m, {log}, cfg.params, cfg.options);
    ASSERT_EQ(s.stages.size(), 3u) << s.report();  // two smoothings and the second start
    EXPECT_EQ(s.smoothing, law > 0 ? 0.002 : 0.0002) << s.report();
    // On the 2 mm log the kept fit is the first, which single fits repeat: 2 mm from the robot's
    // values, 0.2 mm from there, and 2 mm again from that (the second start). The law's part of the
    // std is the change to the 0.2 mm fit, the start's the distance between the two 2 mm fits.
    if (law > 0) {
      IdentifyOptions one = cfg.options;
      one.smoothing_schedule.clear();
      auto fitFrom = [&](double eps, const VecX& x0) {
        ParameterSet from = cfg.params;
        for (int i = 0; i < from.size(); ++i) from.params[i].initial = x0[i];
        one.sim.contact_smoothing = eps;
        return identify(m, {log}, from, one);
      };
      const IdentifySummary first = fitFrom(0.002, cfg.params.initial());
      const IdentifySummary next = fitFrom(0.0002, first.x);
      const IdentifySummary again = fitFrom(0.002, next.x);
      const IdentifySummary& kept = again.final_cost < first.final_cost ? again : first;
      EXPECT_EQ(s.final_cost, kept.final_cost);
      ASSERT_TRUE(s.law_measured);
      for (int i = 0; i < truth.size(); ++i) {
        const ParameterEstimate& e = s.estimates[i];
        EXPECT_EQ(e.value, kept.x[i]) << e.name;
        EXPECT_EQ(e.std_law, std::abs(next.x[i] - kept.x[i])) << e.name;
        EXPECT_EQ(e.std_start, std::abs(again.x[i] - first.x[i])) << e.name;
        EXPECT_EQ(e.std_noise, kept.estimates[i].std_noise) << e.name;
        EXPECT_DOUBLE_EQ(e.std, std::sqrt(e.std_noise * e.std_noise + e.std_law * e.std_law + e.std_exact * e.std_exact +
                                          e.std_start * e.std_start))
            << e.name;
      }
    }
    for (int i = 0; i < truth.size(); ++i)
      EXPECT_EQ(s.estimates[i].initial, cfg.params.params[i].initial) << "the report starts from the robot's values";
  }
}

// The check of standard deviations against known truths, on errors drawn from a normal law: the
// std they were drawn with pass, a tenth of them fails, a missing std fails, an unknown truth is
// left out.
TEST(Identify, TheStdCheckPassesTrueSpreadsAndFailsOverconfidentOnes) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal(0.0, 1.0);
  const std::vector<std::string> names{"a", "b"};
  const VecX sigma = (VecX(2) << 0.1, 3.0).finished();
  std::vector<VecX> truth, value, honest, overconfident;
  for (int f = 0; f < 20; ++f) {
    const VecX t = (VecX(2) << 1.0 + f, -2.0).finished();
    truth.push_back(t);
    value.push_back(t + (VecX(2) << sigma[0] * normal(rng), sigma[1] * normal(rng)).finished());
    honest.push_back(sigma);
    overconfident.push_back(sigma / 10);
  }
  const StdCheck good = checkStandardDeviations(names, truth, value, honest);
  EXPECT_TRUE(good.passed) << good.report();
  for (const auto& r : good.rows) EXPECT_NEAR(r.rms_z, 1.0, 0.4) << r.name;
  EXPECT_FALSE(checkStandardDeviations(names, truth, value, overconfident).passed);

  std::vector<VecX> missing = honest, unknown = truth;
  missing[3][1] = -1;
  const StdCheck without = checkStandardDeviations(names, truth, value, missing);
  EXPECT_FALSE(without.passed);
  EXPECT_EQ(without.rows[1].without_std, 1);
  for (VecX& t : unknown) t[1] = std::nan("");
  const StdCheck partial = checkStandardDeviations(names, unknown, value, overconfident);
  EXPECT_EQ(partial.rows[1].fits, 0);
  EXPECT_FALSE(partial.passed) << "parameter a is still overconfident";
  EXPECT_THROW(checkStandardDeviations(names, truth, {value[0]}, honest), Error);
}

// Nothing slides in a squat, so under the exact law the log does not depend on friction: the fit
// holds it at its initial value, says why, and fits the rest. With the hold switched off the same
// fit moves friction, so it is the hold that kept it.
TEST(Identify, AParameterTheLogsDoNotDetermineIsHeldWithTheReason) {
  const Model& m = biped();
  VecX xt;
  const ParameterSet truth = hidden("contact.default.mu: 0.65, mass_scale.trunk: 1.12", xt);
  const ExperimentLog log = recordExperiment(m, truth, xt, realisticNoise(7), squat(m, 0.6, 0.002, 0.0));
  IdentifyConfig cfg = config(
      "  contact.default.mu: {lower: 0.3, upper: 1.2}\n  mass_scale.trunk: {lower: 0.7, upper: 1.4}\n",
      kNoisySignals + std::string("simulation: {contact_smoothing: [0.0005, 0.0002], anchor: drag}\n"));
  cfg.options.threads = 2;
  const int mu = cfg.params.find("contact.default.mu"), mass = cfg.params.find("mass_scale.trunk");
  const IdentifySummary s = identify(m, {log}, cfg.params, cfg.options);
  ASSERT_FALSE(s.estimates[mu].held.empty()) << s.report();
  EXPECT_EQ(s.x[mu], cfg.params.params[mu].initial) << s.report();
  EXPECT_TRUE(s.estimates[mass].held.empty()) << s.report();
  EXPECT_LT(std::abs(s.x[mass] - 1.12), 0.02) << s.report();
  // The report names it and why; its std is no smaller than a tenth of its bounds.
  EXPECT_NE(s.report().find("held: contact.default.mu"), std::string::npos) << s.report();
  EXPECT_GT(s.estimates[mu].std, 0.1 * (1.2 - 0.3)) << s.report();

  IdentifyOptions all = cfg.options;
  all.determined_std = 0;
  all.smoothing_schedule = {0.0002};
  const IdentifySummary free = identify(m, {log}, cfg.params, all);
  EXPECT_TRUE(free.estimates[mu].held.empty());
  EXPECT_NE(free.x[mu], cfg.params.params[mu].initial) << free.report();
}

// The servo law is part of the model. A log whose servo closes its loop on the measured state (the
// explicit PD, as MuJoCo's and a robot's do), read by a fit under the simulator's implicit PD, gives
// a gain biased by the implicit law's extra dt Kp of damping. Comparing the two laws keeps the log's
// own, brings the gain back, and counts the change in the std; a log of the implicit law keeps that.
TEST(Identify, ComparingServoLawsKeepsTheLogsOwnAndCountsTheOtherInTheStd) {
  const Model& m = biped();
  VecX xt;
  const ParameterSet truth = hidden("kp_scale.legs: 0.9, mass_scale.trunk: 1.12", xt);
  IdentifyConfig cfg = config("  kp_scale.legs: {lower: 0.5, upper: 1.5}\n  mass_scale.trunk: {lower: 0.7, upper: 1.4}\n");
  useSmoothSim(cfg.options);
  const int gain = cfg.params.find("kp_scale.legs");
  RecordSpec spec = squat(m, 0.6);
  spec.sim.implicit_pd = false;
  const ExperimentLog explicit_log = recordExperiment(m, truth, xt, NoiseModel{}, spec);
  const IdentifySummary implicit_only = identify(m, {explicit_log}, cfg.params, cfg.options);
  const double bias = std::abs(implicit_only.x[gain] - 0.9);
  EXPECT_GT(bias, 2e-3) << implicit_only.report();  // the wrong servo law does bias the gain

  IdentifyOptions both = cfg.options;
  both.compare_pd_laws = true;
  both.smoothing_schedule = {both.sim.contact_smoothing};
  const IdentifySummary s = identify(m, {explicit_log}, cfg.params, both);
  ASSERT_TRUE(s.pd_measured) << s.report();
  EXPECT_FALSE(s.implicit_pd) << s.report();
  EXPECT_LT(std::abs(s.x[gain] - 0.9), 0.1 * bias) << s.report();
  EXPECT_GT(s.estimates[gain].std_pd, 0.5 * bias) << s.report();
  EXPECT_GE(s.estimates[gain].std, s.estimates[gain].std_pd) << s.report();
  EXPECT_NE(s.report().find("kept the explicit PD"), std::string::npos) << s.report();

  spec.sim.implicit_pd = true;
  const ExperimentLog implicit_log = recordExperiment(m, truth, xt, NoiseModel{}, spec);
  const IdentifySummary t = identify(m, {implicit_log}, cfg.params, both);
  EXPECT_TRUE(t.implicit_pd) << t.report();
  EXPECT_LT(std::abs(t.x[gain] - 0.9), 0.1 * bias) << t.report();
}

// The uncertainty check on real fits: the same experiment repeated with other noise seeds, logs of
// the exact contact law fitted with a schedule of smoothed ones. Their standard deviations cover
// the errors; shrunk tenfold, as a fit that ignored its model error would report, they do not.
TEST(Identify, RepeatedExperimentsFailADeliberatelyOverconfidentCovariance) {
  const Model& m = biped();
  VecX xt;
  // Friction is left out: nothing slides in a squat, so the fits of it scatter over the flat cost's
  // ripples (0.74 to 0.85 against a true 0.65 here), farther than its std say.
  const ParameterSet truth = hidden("contact.default.kp: 2.6e4, mass_scale.trunk: 1.12", xt);
  IdentifyConfig cfg = config(
      "  contact.default.kp: {lower: 1.0e4, upper: 5.0e4}\n  mass_scale.trunk: {lower: 0.7, upper: 1.4}\n",
      kNoisySignals + std::string("simulation: {contact_smoothing: [0.0005, 0.0002], anchor: drag}\n"));
  cfg.options.threads = 2;
  std::vector<std::string> names;
  for (const ParameterDef& p : cfg.params.params) names.push_back(p.name);
  std::vector<VecX> truths, values, stds, shrunk;
  for (unsigned long long seed = 41; seed < 45; ++seed) {
    const ExperimentLog log = recordExperiment(m, truth, xt, realisticNoise(seed), squat(m, 0.6, 0.002, 0.0));
    const IdentifySummary s = identify(m, {log}, cfg.params, cfg.options);
    VecX sd(s.x.size());
    for (int i = 0; i < sd.size(); ++i) sd[i] = s.estimates[i].std;
    truths.push_back(xt), values.push_back(s.x), stds.push_back(sd), shrunk.push_back(sd / 10);
  }
  const StdCheck honest = checkStandardDeviations(names, truths, values, stds);
  const StdCheck overconfident = checkStandardDeviations(names, truths, values, shrunk);
  std::printf("%s%s", honest.report().c_str(), overconfident.report().c_str());
  EXPECT_TRUE(honest.passed) << honest.report();
  EXPECT_FALSE(overconfident.passed) << overconfident.report();
}

// Logs recorded in MuJoCo: another engine plays the robot, read by simplan's sensors.

// RMS of a - b over the columns [col0, col0 + ncol).
double rms(const MatX& a, const MatX& b, int col0, int ncol) {
  return std::sqrt((a.middleCols(col0, ncol) - b.middleCols(col0, ncol)).squaredNorm() / double(a.rows() * ncol));
}

// Standing still, the feet's sensors carry the robot's weight with the hidden mass applied: MuJoCo's
// contact forces, turned into simplan's foot frames, against m g of the hidden robot.
TEST(MujocoRecord, TheFeetCarryTheHiddenWeight) {
  const Model& m = biped();
  VecX x;
  const ParameterSet set = hidden("mass_scale.trunk: 1.5", x);
  const double weight = 9.81 * applyParameters(m, set, x.data()).totalMass();
  ASSERT_GT(weight - 9.81 * m.totalMass(), 0.05 * weight) << "the hidden mass must be visible in the weight";

  RecordSpec spec = squat(m, 0.6, 0.002, 0.0);
  spec.targets.rowwise() = spec.start_joints.transpose();  // hold the stand
  const ExperimentLog log = recordExperimentInMujoco(m, set, x, NoiseModel{}, spec);
  const int l = Channels::foot(m, 0), r = Channels::foot(m, 1);
  double fz = 0;
  int n = 0;
  for (int row = log.rows() / 2; row < log.rows(); ++row, ++n) fz += log.measured(row, l + 2) + log.measured(row, r + 2);
  EXPECT_NEAR(fz / n, weight, 0.02 * weight);
  // Left and right share it: the foot frames and sides are the right way round.
  EXPECT_NEAR(log.measured(log.rows() - 1, l + 2), log.measured(log.rows() - 1, r + 2), 0.1 * weight);
}

// A squat recorded by both engines: the same robot under the same servos, so joints and attitude
// agree closely, while the contact forces come from two different contact models.
TEST(MujocoRecord, IsTheSameExperimentInAnotherEngine) {
  const Model& m = biped();
  VecX x;
  const ParameterSet set = hidden("mass_scale.trunk: 1.1, kp_scale.legs: 0.9, contact.default.mu: 0.7", x);
  const RecordSpec spec = squat(m, 0.8, 0.002, 0.0);
  const ExperimentLog mj = recordExperimentInMujoco(m, set, x, NoiseModel{}, spec);
  const ExperimentLog sp = recordExperiment(m, set, x, NoiseModel{}, spec);
  ASSERT_EQ(mj.rows(), sp.rows());
  ASSERT_TRUE(mj.initial.has_value());
  const double q_rms = rms(mj.measured, sp.measured, 0, m.nj());
  const double att_rms = rms(mj.measured, sp.measured, Channels::attitude(m), 3);
  const double f_rms = rms(mj.measured, sp.measured, Channels::foot(m, 0), 3);
  const double m_rms = rms(mj.measured, sp.measured, Channels::foot(m, 0) + 3, 3);
  std::printf("MuJoCo against simplan: joints %.3g rad, attitude %.3g rad, left foot force %.3g N, moment %.3g N m RMS\n",
              q_rms, att_rms, f_rms, m_rms);
  EXPECT_LT(q_rms, 0.01);
  EXPECT_LT(att_rms, 0.02);
  EXPECT_GT(f_rms, 1.0) << "the log must come from MuJoCo's contact, not simplan's";
  EXPECT_LT(f_rms, 0.2 * 9.81 * m.totalMass());
  // About the foot frame's origin, as simplan's sensor reads it: about the world origin instead, the
  // half weight on a foot 0.1 m to the side would add about 25 N m.
  EXPECT_LT(m_rms, 8.0);
}

// The fit on logs another engine made: a squat recorded in MuJoCo, fitted with simplan's nearly exact
// law, gives back the hidden values MuJoCo shares with simplan. Contact stiffness and damping are
// fitted as well, with no truth: they let simplan's contact come close to MuJoCo's.
TEST(MujocoRecord, AFitOnMujocoSquatLogsGivesBackTheSharedValues) {
  const Model& m = biped();
  VecX xt;
  const ParameterSet truth = hidden("mass_scale.trunk: 1.12, kp_scale.legs: 0.88", xt);
  const ExperimentLog log = recordExperimentInMujoco(m, truth, xt, realisticNoise(9), squat(m, 0.8, 0.002, 0.0));
  IdentifyConfig cfg = config(
      "  contact.default.kp: {lower: 5.0e3, upper: 2.0e5}\n  contact.default.kd: {lower: 100, upper: 1.0e4}\n"
      "  mass_scale.trunk: {lower: 0.7, upper: 1.4}\n  kp_scale.legs: {lower: 0.6, upper: 1.4}\n",
      kNoisySignals);
  useSmoothSim(cfg.options, 0.0005);
  cfg.options.max_iterations = 25;
  const IdentifySummary s = identify(m, {log}, cfg.params, cfg.options);
  for (int i = 0; i < truth.size(); ++i) {
    const int k = cfg.params.find(truth.params[i].name);
    EXPECT_LT(std::abs(s.x[k] - xt[i]) / xt[i], 0.05) << truth.params[i].name << "\n" << s.report();
  }
  // The fitted model moves closer to MuJoCo's motion; the foot forces of the two contact models
  // differ by about 29 N RMS either way on this robot.
  for (const Signal k : {Signal::JointAngle, Signal::ImuAttitude, Signal::ImuGyro})
    EXPECT_LT(s.rms_after[static_cast<int>(k)], s.rms_before[static_cast<int>(k)]) << signalName(k) << "\n" << s.report();
}

TEST(MujocoRecord, NamesTheParametersMujocoCannotTake) {
  VecX x;
  const ParameterSet set = hidden("contact.default.kp: 3.0e4, contact.default.kd: 500, contact.default.mu: 0.7, mass_scale.trunk: 1.1", x);
  const std::vector<std::string> names = parametersWithoutMujocoCounterpart(set);
  EXPECT_EQ(names, (std::vector<std::string>{"contact.default.kp", "contact.default.kd"}));
}

TEST(MujocoRecord, AnUnknownEngineIsAnErrorNamingTheOption) {
  const fs::path src(SIMPLAN_SOURCE_DIR);
  const auto r = test::run(std::string(SIMPLAN_BINARY) + " record " + (src / "problems" / "sit_down.yaml").string() +
                           " --true-params " + (src / "problems" / "identify" / "true_params.yaml").string() +
                           " --out " + (fs::temp_directory_path() / "simplan_mjrec_x.csv").string() + " --engine bullet");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("'--engine': unknown engine 'bullet'"), std::string::npos) << r.output;
}

// Spikes on one force channel (a loose connector, say): a robust loss keeps them from pulling the fit.
TEST(Identify, RobustLossResistsOutliers) {
  const Model& m = biped();
  VecX xt;
  const ParameterSet truth = hidden("contact.default.kp: 2.6e4, mass_scale.trunk: 1.12", xt);
  ExperimentLog log = recordExperiment(m, truth, xt, realisticNoise(11), squat(m, 0.6));
  const int fz = Channels::foot(m, 0) + 2;
  for (int r = 7; r < log.rows(); r += 23) log.measured(r, fz) += 400;
  IdentifyConfig cfg = config("  contact.default.kp: {lower: 1.0e4, upper: 5.0e4}\n"
                              "  mass_scale.trunk: {lower: 0.7, upper: 1.4}\n",
                              kNoisySignals);
  useSmoothSim(cfg.options);
  const IdentifySummary plain = identify(m, {log}, cfg.params, cfg.options);
  cfg.options.loss = "huber";
  cfg.options.loss_scale = 3.0;
  const IdentifySummary robust = identify(m, {log}, cfg.params, cfg.options);
  const double plain_err = std::abs(plain.x[1] - xt[1]) / xt[1], robust_err = std::abs(robust.x[1] - xt[1]) / xt[1];
  // Huber bounds an outlier's pull without removing it: the robust fit is not noise-free either.
  EXPECT_LT(robust_err, 0.02) << robust.report();
  EXPECT_GT(plain_err, 3 * robust_err) << plain.report();
}

TEST(Identify, SameResultWhateverTheThreadCount) {
  const Model& m = biped();
  VecX xt;
  const ParameterSet truth = hidden("contact.default.kp: 2.6e4, mass_scale.trunk: 1.12", xt);
  const ExperimentLog log = recordExperiment(m, truth, xt, realisticNoise(9), squat(m, 0.3));
  IdentifyConfig cfg = config("  contact.default.kp: {lower: 1.0e4, upper: 5.0e4}\n"
                              "  mass_scale.trunk: {lower: 0.7, upper: 1.4}\n");
  useSmoothSim(cfg.options);
  cfg.options.max_iterations = 4;
  cfg.options.threads = 1;
  const IdentifySummary one = identify(m, {log}, cfg.params, cfg.options);
  cfg.options.threads = 2;
  const IdentifySummary two = identify(m, {log}, cfg.params, cfg.options);
  EXPECT_EQ(one.x, two.x);
  EXPECT_EQ(one.final_cost, two.final_cost);
}

TEST(Identify, FittedOverlayLoadsAsTheFittedModel) {
  const Model& m = biped();
  VecX x;
  const ParameterSet set = hidden(
      "contact.default.kp: 2.6e4, contact.knees.mu: 0.3, mass_scale.trunk: 1.1, com_offset.trunk.y: 0.01, kd_scale.legs: 1.2",
      x);
  const std::string path = (tempDir() / "fitted.yaml").string();
  writeFittedOverlay(path, m, set, x);
  const Model loaded = loadRobot(path);
  const Model expected = applyParameters(m, set, x.data());
  ASSERT_EQ(loaded.nbody(), expected.nbody());
  EXPECT_NEAR(loaded.totalMass(), expected.totalMass(), 1e-12);
  for (int b = 0; b < loaded.nbody(); ++b) {
    EXPECT_NEAR((loaded.bodies[b].com - expected.bodies[b].com).norm(), 0, 1e-15) << b;
    EXPECT_TRUE(loaded.bodies[b].inertia.isApprox(expected.bodies[b].inertia, 1e-14)) << b;
  }
  for (int j = 0; j < loaded.nj(); ++j) {
    EXPECT_EQ(loaded.joints[j].kp, expected.joints[j].kp) << j;
    EXPECT_NEAR(loaded.joints[j].kd, expected.joints[j].kd, 1e-12) << j;
    EXPECT_EQ(loaded.joints[j].armature, expected.joints[j].armature) << j;
  }
  for (size_t g = 0; g < loaded.contact_groups.size(); ++g) {
    EXPECT_EQ(loaded.contact_groups[g].params.kp, expected.contact_groups[g].params.kp) << g;
    EXPECT_EQ(loaded.contact_groups[g].params.mu, expected.contact_groups[g].params.mu) << g;
  }
}

TEST(Identify, CliRejectsABadLogWithOneLine) {
  const std::string p = corruptLog("cli", [](std::vector<std::string>& lines) {
    setCell(lines, 4, columnOf(lines, "imu_rx"), "nan");
  });
  const std::string params = writeText("cli_ident.yaml", std::string(kGroups) +
                                                              "parameters: {mass_scale.trunk: {lower: 0.5, upper: 2}}\n");
  const auto r = test::run(std::string(SIMPLAN_BINARY) + " identify " + p + " --params " + params + " --out " +
                           (tempDir() / "out.yaml").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("cli.csv:5: 'imu_rx': NaN in data row 4"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace simplan

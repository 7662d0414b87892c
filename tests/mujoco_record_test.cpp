// Experiment logs recorded in MuJoCo: another engine plays the robot, read by simplan's sensors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "simplan/identify.hpp"
#include "simplan/mujoco_record.hpp"
#include "simplan/robot_loader.hpp"
#include "simplan/trajectory.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

namespace simplan {
namespace {

const Model& biped() {
  static const Model m = loadRobot("biped12");
  return m;
}

ParameterSet hidden(const std::string& values, VecX& x) {
  const fs::path p = fs::temp_directory_path() / ("simplan_mjrec_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(p) << "link_groups: {trunk: [pelvis]}\njoint_groups: {legs: [\"*_hip_?\", \"*_knee_p\", \"*_ankle_?\"]}\n"
                   << "parameters: {" << values << "}\n";
  ParameterSet set = readTrueParameters(p.string(), biped(), x);
  fs::remove(p);
  return set;
}

// Stand, bend the knees to `knee` and come back over `seconds` (knee = the stand's own: hold).
RecordSpec squat(double seconds, double knee) {
  const Model& m = biped();
  RecordSpec s;
  s.start_joints = m.postures.at("stand");
  VecX deep = s.start_joints;
  for (const char* side : {"l_", "r_"}) {
    const double k0 = deep[m.jointIndex(std::string(side) + "knee_p")];
    deep[m.jointIndex(std::string(side) + "knee_p")] = knee;
    deep[m.jointIndex(std::string(side) + "hip_p")] -= (knee - k0) / 2;
    deep[m.jointIndex(std::string(side) + "ankle_p")] -= (knee - k0) / 2;
  }
  MatX control(3, m.nj());
  control.row(0) = s.start_joints.transpose();
  control.row(1) = deep.transpose();
  control.row(2) = s.start_joints.transpose();
  const PostureTrajectory traj(Interpolation::Lagrange, control, seconds);
  s.sample_period = 0.002;
  const long rows = std::lround(seconds / s.sample_period);
  s.targets.resize(rows, m.nj());
  VecX q(m.nj());
  for (long r = 0; r < rows; ++r) {
    traj.at(r * s.sample_period, q);
    s.targets.row(r) = q.transpose();
  }
  s.settle_time = 0.3;
  s.sim.self_collision_every = 0;
  return s;
}

double totalMass(const Model& m) {
  double sum = 0;
  for (const Body& b : m.bodies) sum += b.mass;
  return sum;
}

double rms(const MatX& a, const MatX& b, int col0, int ncol) {
  return std::sqrt((a.middleCols(col0, ncol) - b.middleCols(col0, ncol)).squaredNorm() / double(a.rows() * ncol));
}

// Standing still, the feet's sensors carry the robot's weight with the hidden mass applied: MuJoCo's
// contact forces, turned into simplan's foot frames, against m g of the hidden robot.
TEST(MujocoRecord, TheFeetCarryTheHiddenWeight) {
  const Model& m = biped();
  VecX x;
  const ParameterSet set = hidden("mass_scale.trunk: 1.5", x);
  const double weight = 9.81 * totalMass(applyParameters(m, set, x.data()));
  ASSERT_GT(weight - 9.81 * totalMass(m), 0.05 * weight) << "the hidden mass must be visible in the weight";

  const RecordSpec spec = squat(0.6, m.postures.at("stand")[m.jointIndex("l_knee_p")]);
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
  const RecordSpec spec = squat(0.8, 1.0);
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
  EXPECT_LT(f_rms, 0.2 * 9.81 * totalMass(m));
  // About the foot frame's origin, as simplan's sensor reads it: about the world origin instead, the
  // half weight on a foot 0.1 m to the side would add about 25 N m.
  EXPECT_LT(m_rms, 8.0);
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

}  // namespace
}  // namespace simplan

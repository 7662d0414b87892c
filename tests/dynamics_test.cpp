// Dynamics checked against itself through independent identities (ABA inverts RNEA, CRBA columns are
// RNEA differences, J^T f by finite differences) and against physics (conservation laws).
#include <gtest/gtest.h>

#include <cmath>

#include "dynamics/sincos.hpp"
#include "simplan/dynamics.hpp"
#include "simplan/error.hpp"
#include "simplan/robot_loader.hpp"
#include "test_util.hpp"

namespace simplan {
namespace {

struct RobotCase {
  std::string name;
  std::string spec;  // bundled name or a path under ../shared/robots
  std::map<std::string, std::string> packages;
  bool fixed_base = false;
};

// Keeps ctest's test names readable (gtest would print the struct's bytes).
void PrintTo(const RobotCase& c, std::ostream* os) { *os << c.name; }

std::vector<RobotCase> robotCases() {
  std::vector<RobotCase> cases;
  for (const auto& n : test::bundledRobots()) cases.push_back({n, n, {}});
  cases.push_back({"humanoid32_fixed", "humanoid32", {}, true});
  const std::string branchy = std::string(SIMPLAN_SOURCE_DIR) + "/tests/data/branchy_tree.urdf";
  cases.push_back({"branchy_tree", branchy, {}});
  cases.push_back({"branchy_tree_fixed", branchy, {}, true});
  cases.push_back({"talos_reduced", "@talos/urdf/talos_reduced.urdf", {{"talos_data", "@talos"}}});
  cases.push_back({"unitree_h1", "@unitree_h1/robots/h1_description/urdf/h1.urdf", {}});
  return cases;
}

// Loads a case or explains why it cannot run here.
bool loadCase(const RobotCase& c, Model& model, std::string& why) {
  const std::string shared = test::sharedRobotsDir();
  auto expand = [&](const std::string& s) { return s[0] == '@' ? shared + "/" + s.substr(1) : s; };
  if (c.spec[0] == '@' && shared.empty()) {
    why = "../shared/robots is absent";
    return false;
  }
  LoadOptions o;
  o.ignore_missing_meshes = false;
  for (const auto& [k, v] : c.packages) o.package_paths[k] = expand(v);
  if (c.fixed_base) o.fixed_base = true;
  model = loadRobot(expand(c.spec), o);
  return true;
}

class DynamicsTest : public ::testing::TestWithParam<RobotCase> {
 protected:
  void SetUp() override {
    std::string why;
    if (!loadCase(GetParam(), model_, why)) GTEST_SKIP() << why;
  }
  Model model_;
};

TEST_P(DynamicsTest, AbaInvertsRnea) {
  Data data(model_);
  std::mt19937 rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    const auto s = test::randomState(model_, rng);
    const VecX qdd = aba(model_, data, s.q, s.v, s.tau);
    const VecX tau = rnea(model_, data, s.q, s.v, qdd);
    EXPECT_LT(test::maxRelativeError(tau, s.tau, 1.0), 1e-9) << "trial " << trial;
  }
}

TEST_P(DynamicsTest, MassMatrixTimesAbaPlusBiasIsTau) {
  Data data(model_);
  std::mt19937 rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    const auto s = test::randomState(model_, rng);
    const VecX qdd = aba(model_, data, s.q, s.v, s.tau);
    const MatX M = crba(model_, data, s.q);
    const VecX h = rnea(model_, data, s.q, s.v, VecX::Zero(model_.nv));
    const VecX lhs = M * qdd + h;
    EXPECT_LT(test::maxRelativeError(lhs, s.tau, 1.0), 1e-9) << "trial " << trial;
    EXPECT_LT((M - M.transpose()).norm(), 1e-12 * M.norm());
  }
}

TEST_P(DynamicsTest, CrbaColumnsAreRneaDifferences) {
  Data data(model_);
  std::mt19937 rng(3);
  const auto s = test::randomState(model_, rng);
  const VecX zero = VecX::Zero(model_.nv);
  const MatX M = crba(model_, data, s.q);
  const VecX g = rnea(model_, data, s.q, zero, zero);
  for (int i = 0; i < model_.nv; ++i) {
    VecX e = zero;
    e[i] = 1.0;
    const VecX col = rnea(model_, data, s.q, zero, e) - g;
    EXPECT_LT(test::maxRelativeError(col, M.col(i), 1.0), 1e-9) << "column " << i;
  }
}

TEST_P(DynamicsTest, AbaWithExternalForcesMatchesRnea) {
  Data data(model_);
  std::mt19937 rng(4);
  std::normal_distribution<double> n(0.0, 50.0);
  for (int trial = 0; trial < 10; ++trial) {
    const auto s = test::randomState(model_, rng);
    std::vector<Vec6> fext(model_.nbody());
    for (auto& f : fext) f = Vec6(n(rng), n(rng), n(rng), n(rng), n(rng), n(rng));
    const VecX qdd = aba(model_, data, s.q, s.v, s.tau, &fext);
    const VecX tau = rnea(model_, data, s.q, s.v, qdd, &fext);
    EXPECT_LT(test::maxRelativeError(tau, s.tau, 1.0), 1e-9) << "trial " << trial;
    // The forces must matter: without them the same qdd does not balance tau.
    const VecX tau_nof = rnea(model_, data, s.q, s.v, qdd);
    EXPECT_GT((tau_nof - s.tau).norm(), 1e-3);
  }
}

// A point force f at a world point x on body b acts as J(q)^T f on the generalized coordinates, where J
// is the point's velocity Jacobian; J is taken here by finite differences of the point's position
// along each generalized velocity, independently of the spatial-force algebra.
TEST_P(DynamicsTest, ExternalPointForceActsAsJacobianTranspose) {
  Data data(model_);
  std::mt19937 rng(5);
  const auto s = test::randomState(model_, rng);
  const int b = model_.nbody() - 1;
  const Vec3 local(0.03, -0.02, 0.05);
  const Vec3 f(12.0, -7.0, 30.0);
  forwardKinematics(model_, data, s.q);
  const Vec3 x = data.oMb[b] * local;
  std::vector<Vec6> fext(model_.nbody(), Vec6::Zero());
  fext[b] = pointForce(x, f);
  const VecX zero = VecX::Zero(model_.nv);
  // rnea returns a reference into data: take a copy before calling it again.
  const VecX without = rnea(model_, data, s.q, zero, zero);
  const VecX gen = without - rnea(model_, data, s.q, zero, zero, &fext);

  const double eps = 1e-6;
  VecX Jtf(model_.nv);
  for (int i = 0; i < model_.nv; ++i) {
    VecX dv = zero;
    dv[i] = 1.0;
    VecX qp, qm;
    integrate(model_, s.q, dv, eps, qp);
    integrate(model_, s.q, dv, -eps, qm);
    forwardKinematics(model_, data, qp);
    const Vec3 xp = data.oMb[b] * local;
    forwardKinematics(model_, data, qm);
    const Vec3 xm = data.oMb[b] * local;
    Jtf[i] = ((xp - xm) / (2 * eps)).dot(f);
  }
  EXPECT_LT(test::maxRelativeError(gen, Jtf, 1.0), 1e-6) << gen.transpose() << "\n" << Jtf.transpose();
}

TEST_P(DynamicsTest, KineticEnergyIsHalfVtMv) {
  Data data(model_);
  std::mt19937 rng(6);
  for (int trial = 0; trial < 5; ++trial) {
    const auto s = test::randomState(model_, rng);
    const MatX M = crba(model_, data, s.q);
    const double e_m = 0.5 * s.v.dot(M * s.v);
    const double e_b = kineticEnergy(model_, data, s.q, s.v);
    EXPECT_NEAR(e_m, e_b, 1e-10 * std::max(1.0, e_b));
  }
}

// Classical RK4 on (q, v); the quaternion's derivative is 0.5 quat * (0, w) in the root frame.
void rk4Step(const Model& model, Data& data, VecX& q, VecX& v, double dt) {
  auto deriv = [&](const VecX& qq, const VecX& vv, VecX& dq, VecX& dv) {
    dq = VecX::Zero(model.nq);
    if (model.floating_base) {
      const Eigen::Quaterniond quat(qq[6], qq[3], qq[4], qq[5]);
      dq.head<3>() = quat.normalized().toRotationMatrix() * vv.head<3>();
      const Vec3 w = vv.segment<3>(3);
      const Eigen::Quaterniond qw = quat * Eigen::Quaterniond(0, w.x(), w.y(), w.z());
      dq.segment<4>(3) = 0.5 * qw.coeffs();
    }
    for (const Joint& jt : model.joints) dq[jt.q_index] = vv[jt.v_index];
    dv = aba(model, data, qq, vv, VecX::Zero(model.nv));
  };
  VecX k1q, k1v, k2q, k2v, k3q, k3v, k4q, k4v;
  deriv(q, v, k1q, k1v);
  deriv(q + 0.5 * dt * k1q, v + 0.5 * dt * k1v, k2q, k2v);
  deriv(q + 0.5 * dt * k2q, v + 0.5 * dt * k2v, k3q, k3v);
  deriv(q + dt * k3q, v + dt * k3v, k4q, k4v);
  q += dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
  v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
  if (model.floating_base) q.segment<4>(3).normalize();
}

TEST_P(DynamicsTest, PassiveRobotInZeroGravityConservesEnergyAndMomentum) {
  Model m = model_;
  m.gravity.setZero();
  Data data(m);
  std::mt19937 rng(7);
  auto s = test::randomState(m, rng);
  s.v *= 0.3;
  VecX q = s.q, v = s.v;
  const double e0 = kineticEnergy(m, data, q, v);
  const Vec6 h0 = momentum(m, data, q, v);
  for (int k = 0; k < 1000; ++k) rk4Step(m, data, q, v, 2e-4);
  const double e1 = kineticEnergy(m, data, q, v);
  const Vec6 h1 = momentum(m, data, q, v);
  EXPECT_GT(e0, 1e-3);
  EXPECT_NEAR(e1, e0, 1e-6 * e0);
  // A fixed base takes up momentum; only a floating robot keeps it.
  if (m.floating_base) {
    EXPECT_LT((h1 - h0).norm(), 1e-6 * std::max(1.0, h0.norm()));
  }
}

TEST_P(DynamicsTest, FreeFallGainsMomentumAtMassTimesGravity) {
  if (!model_.floating_base) GTEST_SKIP() << "fixed base";
  Data data(model_);
  std::mt19937 rng(8);
  auto s = test::randomState(model_, rng);
  VecX q = s.q, v = 0.3 * s.v;
  const Vec6 h0 = momentum(model_, data, q, v);
  const double dt = 2e-4;
  const int n = 500;
  for (int k = 0; k < n; ++k) rk4Step(model_, data, q, v, dt);
  const Vec6 h1 = momentum(model_, data, q, v);
  const Vec3 expected = model_.totalMass() * model_.gravity * (n * dt);
  EXPECT_LT((h1.tail<3>() - h0.tail<3>() - expected).norm(), 1e-6 * expected.norm());
}

TEST_P(DynamicsTest, DataIsReusableAcrossCalls) {
  // Results depend only on inputs, not on what an earlier call left in Data.
  Data d1(model_), d2(model_);
  std::mt19937 rng(9);
  const auto a = test::randomState(model_, rng);
  const auto b = test::randomState(model_, rng);
  aba(model_, d1, a.q, a.v, a.tau);
  crba(model_, d1, a.q);
  const VecX qdd1 = aba(model_, d1, b.q, b.v, b.tau);
  const VecX qdd2 = aba(model_, d2, b.q, b.v, b.tau);
  EXPECT_EQ(qdd1, qdd2);
}

INSTANTIATE_TEST_SUITE_P(Robots, DynamicsTest, ::testing::ValuesIn(robotCases()),
                         [](const auto& info) { return info.param.name; });

TEST(Integrate, KeepsQuaternionUnitAndMatchesExponentialMap) {
  Model m = loadRobot("biped12");
  VecX q = m.neutral(), v = VecX::Zero(m.nv), out;
  v.segment<3>(3) = Vec3(0, 0, M_PI);  // yaw rate
  integrate(m, q, v, 0.5, out);
  const Eigen::Quaterniond quat(out[6], out[3], out[4], out[5]);
  EXPECT_NEAR(quat.norm(), 1.0, 1e-15);
  EXPECT_NEAR(quat.toRotationMatrix()(0, 1), -1.0, 1e-12);  // rotated by pi/2 about z
}

}  // namespace
}  // namespace simplan

namespace simplan {
namespace {

TEST(SincosBatch, MatchesLibmToAnUlp) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-60.0, 60.0);
  std::vector<double> x(20000), s(x.size()), c(x.size());
  for (double& xi : x) xi = u(rng);
  // Quadrant boundaries and signed zero, where a reduction error would show first.
  for (int k = -8; k <= 8; ++k) x.push_back(k * M_PI / 4), x.push_back(std::nextafter(k * M_PI / 4, 1e9));
  x.push_back(-0.0);
  s.resize(x.size()), c.resize(x.size());
  detail::sincosBatch(x.data(), s.data(), c.data(), static_cast<int>(x.size()));
  for (size_t i = 0; i < x.size(); ++i) {
    EXPECT_NEAR(s[i], std::sin(x[i]), 2.3e-16) << x[i];
    EXPECT_NEAR(c[i], std::cos(x[i]), 2.3e-16) << x[i];
  }
}

}  // namespace
}  // namespace simplan

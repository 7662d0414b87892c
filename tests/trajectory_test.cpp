// The time warp T and the Lagrange / B-spline trajectories against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "simplan/trajectory.hpp"

namespace simplan {
namespace {

TEST(TimeWarp, EndpointsAndZeroDerivativesAtBothEnds) {
  for (double tm : {0.7, 1.45, 4.99}) {
    EXPECT_EQ(timeWarp(0, tm), 0);
    EXPECT_DOUBLE_EQ(timeWarp(tm, tm), 1);
    EXPECT_DOUBLE_EQ(timeWarp(tm / 2, tm), 0.5);
    EXPECT_EQ(timeWarp(-1, tm), 0);
    EXPECT_EQ(timeWarp(tm + 1, tm), 1);
    // Just inside the ends, T' ~ (2 pi^2 / tm^3) t^2 and T'' ~ (4 pi^2 / tm^3) t: both go to 0.
    const double e = 1e-4 * tm;
    EXPECT_NEAR(timeWarpRate(e, tm), 0, 1e-6);
    EXPECT_NEAR(timeWarpRate(tm - e, tm), 0, 1e-6);
    EXPECT_NEAR(timeWarpAccel(e, tm), 0, 1e-2);
    EXPECT_NEAR(timeWarpAccel(tm - e, tm), 0, 1e-2);
    EXPECT_NEAR(timeWarpRate(e, tm), 2 * std::numbers::pi * std::numbers::pi * e * e / (tm * tm * tm), 1e-9);
  }
}

TEST(TimeWarp, DerivativesMatchFiniteDifferencesAndTIsMonotone) {
  const double tm = 1.3, h = 1e-6;
  double prev = -1;
  for (double t = 0.01; t < tm; t += 0.01) {
    EXPECT_NEAR(timeWarpRate(t, tm), (timeWarp(t + h, tm) - timeWarp(t - h, tm)) / (2 * h), 1e-7);
    EXPECT_NEAR(timeWarpAccel(t, tm), (timeWarpRate(t + h, tm) - timeWarpRate(t - h, tm)) / (2 * h), 1e-5);
    EXPECT_GT(timeWarp(t, tm), prev);
    prev = timeWarp(t, tm);
  }
}

MatX randomPostures(int m, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  MatX c(m, n);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) c(i, j) = u(rng);
  return c;
}

TEST(LagrangeTrajectory, PassesThroughEveryControlPostureAtItsNode) {
  for (int m : {2, 3, 4, 6}) {
    const MatX c = randomPostures(m, 5, 7 + m);
    const double tm = 2.0;
    const PostureTrajectory traj(Interpolation::Lagrange, c, tm);
    VecX q(5);
    for (int i = 0; i < m; ++i) {
      // Node i sits at warped time s_i = i / (M - 1); find t with T(t) = s_i by bisection.
      const double s = double(i) / (m - 1);
      double lo = 0, hi = tm;
      for (int it = 0; it < 200; ++it) {
        const double mid = 0.5 * (lo + hi);
        (timeWarp(mid, tm) < s ? lo : hi) = mid;
      }
      traj.at(0.5 * (lo + hi), q);
      EXPECT_LT((q - c.row(i).transpose()).cwiseAbs().maxCoeff(), 1e-9) << "M " << m << " node " << i;
    }
  }
}

TEST(LagrangeTrajectory, ThreePointsIsTheQuadraticThroughThem) {
  // M = 3: L(s) = q0 (1-2s)(1-s) + q1 4s(1-s) + q2 s(2s-1).
  const MatX c = randomPostures(3, 4, 3);
  const PostureTrajectory traj(Interpolation::Lagrange, c, 1.45);
  VecX q(4);
  for (double t = 0; t <= 1.45; t += 0.05) {
    const double s = timeWarp(t, 1.45);
    const VecX expect = (c.row(0) * (1 - 2 * s) * (1 - s) + c.row(1) * 4 * s * (1 - s) + c.row(2) * s * (2 * s - 1)).transpose();
    traj.at(t, q);
    EXPECT_LT((q - expect).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Trajectories, StartAndEndAtRestAndHoldTheLastPosture) {
  for (Interpolation kind : {Interpolation::Lagrange, Interpolation::BSpline}) {
    const MatX c = randomPostures(5, 3, 11);
    const double tm = 1.7, h = 1e-4;
    const PostureTrajectory traj(kind, c, tm);
    VecX a(3), b(3), q(3);
    traj.at(0, a);
    EXPECT_LT((a - c.row(0).transpose()).norm(), 1e-12);
    traj.at(tm, a);
    EXPECT_LT((a - c.row(4).transpose()).norm(), 1e-12);
    traj.at(tm + 3, b);
    EXPECT_LT((b - c.row(4).transpose()).norm(), 1e-12);
    // Velocity by central differences is O(h^2) at both ends (the warp's rate is ~ t^2 there).
    traj.at(h, a);
    traj.at(-h, b);
    EXPECT_LT((a - b).norm() / (2 * h), 1e-5);
    traj.at(tm + h, a);
    traj.at(tm - h, b);
    EXPECT_LT((a - b).norm() / (2 * h), 1e-5);
    // ... and the acceleration, O(h).
    traj.at(h, a);
    traj.at(2 * h, b);
    traj.at(0, q);
    EXPECT_LT((b - 2 * a + q).norm() / (h * h), 0.05);
  }
}

TEST(BSplineTrajectory, WeightsArePositiveAndSumToOneAndCurveStaysInTheHull) {
  for (int m : {2, 3, 4, 7, 16}) {
    const PostureTrajectory traj(Interpolation::BSpline, randomPostures(m, 2, m), 1.0);
    double w[kMaxControlPostures];
    for (double s = 0; s <= 1.0; s += 1.0 / 64) {
      traj.weights(s, w);
      double sum = 0;
      for (int i = 0; i < m; ++i) {
        EXPECT_GE(w[i], -1e-15);
        sum += w[i];
      }
      EXPECT_NEAR(sum, 1, 1e-12) << "M " << m << " s " << s;
    }
  }
  // Runge: with many equally spaced nodes, Lagrange overshoots its control postures; the B-spline
  // does not.
  const int m = 11;  // degree 10: the classic example, overshooting to about 1.9
  MatX c(m, 1);
  for (int i = 0; i < m; ++i) {
    const double x = -1 + 2.0 * i / (m - 1);
    c(i, 0) = 1 / (1 + 25 * x * x);
  }
  const PostureTrajectory lag(Interpolation::Lagrange, c, 1.0), bsp(Interpolation::BSpline, c, 1.0);
  double lag_max = 0, bsp_max = 0;
  VecX q(1);
  for (double t = 0; t <= 1; t += 1e-3) {
    lag.at(t, q);
    lag_max = std::max(lag_max, std::abs(q[0]));
    bsp.at(t, q);
    bsp_max = std::max(bsp_max, std::abs(q[0]));
  }
  EXPECT_GT(lag_max, 1.5);
  EXPECT_LE(bsp_max, 1.0 + 1e-12);
}

TEST(Trajectories, RejectBadArguments) {
  EXPECT_THROW(PostureTrajectory(Interpolation::Lagrange, MatX::Zero(1, 3), 1.0), std::exception);
  EXPECT_THROW(PostureTrajectory(Interpolation::Lagrange, MatX::Zero(3, 3), 0.0), std::exception);
  EXPECT_THROW(parseInterpolation("spline"), std::exception);
}

}  // namespace
}  // namespace simplan

// Stage 2's NLP layer: finite differences against analytic derivatives, Ipopt on HS071 through the
// finite-difference TNLP, and an infeasible problem reported, not crashed on.
#include <gtest/gtest.h>

#include <cmath>

#include "simplan/nlp.hpp"

namespace simplan {
namespace {

// f = sum (x_i - 0.3)^2 sin(1 + x_{i+1}) and g = [x0 x1 - 0.2, exp(x2) - 2] with their derivatives.
VecX smooth(const VecX& x) {
  VecX r(3);
  r[0] = 0;
  for (int i = 0; i + 1 < x.size(); ++i) r[0] += std::pow(x[i] - 0.3, 2) * std::sin(1 + x[i + 1]);
  r[1] = x[0] * x[1] - 0.2;
  r[2] = std::exp(x[2]) - 2;
  return r;
}

MatX smoothJacobian(const VecX& x) {
  const int n = static_cast<int>(x.size());
  MatX J = MatX::Zero(3, n);
  for (int i = 0; i + 1 < n; ++i) {
    J(0, i) += 2 * (x[i] - 0.3) * std::sin(1 + x[i + 1]);
    J(0, i + 1) += std::pow(x[i] - 0.3, 2) * std::cos(1 + x[i + 1]);
  }
  J(1, 0) = x[1];
  J(1, 1) = x[0];
  J(2, 2) = std::exp(x[2]);
  return J;
}

NlpBatchFunction batch(VecX (*fn)(const VecX&)) {
  return [fn](const std::vector<VecX>& x, std::vector<VecX>& out) {
    out.clear();
    for (const VecX& p : x) out.push_back(fn(p));
  };
}

TEST(FiniteDifferences, MatchAnalyticDerivativesToTheOrderOfTheScheme) {
  VecX x(4);
  x << 0.1, 0.55, 0.9, 0.999995;  // the last one near the upper bound: the stencil shifts inward
  const MatX exact = smoothJacobian(x);
  long evals = 0;
  const MatX central = finiteDifferenceJacobian(batch(smooth), x, 2, 1e-4, true, &evals);
  EXPECT_EQ(evals, 8);
  const MatX forward = finiteDifferenceJacobian(batch(smooth), x, 2, 1e-4, false, &evals);
  EXPECT_EQ(evals, 8 + 5);
  // O(h^2) where the stencil is centred, O(h) where it had to shift inside the box (x3) and for
  // forward differences.
  const double ec = (central - exact).leftCols(3).cwiseAbs().maxCoeff();
  const double es = (central - exact).col(3).cwiseAbs().maxCoeff();
  const double ef = (forward - exact).cwiseAbs().maxCoeff();
  EXPECT_LT(ec, 1e-7);
  EXPECT_LT(es, 1e-3);
  EXPECT_LT(ef, 1e-3);
  EXPECT_GT(ef, 10 * ec);
  // Halving h: central error drops about 4x where the stencil is centred.
  const MatX c2 = finiteDifferenceJacobian(batch(smooth), x, 2, 5e-5, true);
  EXPECT_LT(std::abs(c2(0, 1) - exact(0, 1)), 0.5 * std::abs(central(0, 1) - exact(0, 1)) + 1e-12);
}

// HS071 (Hock and Schittkowski), the problem of Ipopt's own tutorial, on x = 1 + 4u, u in [0, 1]^4:
// min x0 x3 (x0 + x1 + x2) + x2  s.t.  x0 x1 x2 x3 >= 25,  sum x^2 = 40.  f* = 17.0140173.
VecX hs071(const VecX& u) {
  const VecX x = (1 + 4 * u.array()).matrix();
  VecX r(3);
  r[0] = x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2];
  r[1] = 25 - x[0] * x[1] * x[2] * x[3];
  r[2] = x.squaredNorm() - 40;
  return r;
}

TEST(Ipopt, SolvesHs071WithFiniteDifferenceDerivatives) {
  VecX u0(4);
  u0 << 0, 1, 1, 0;  // x = (1, 5, 5, 1), the tutorial's start
  NlpOptions o;
  o.max_iterations = 200;
  o.fd_step = 1e-6;
  o.tolerance = 1e-8;
  const NlpSummary s = minimizeNlp(4, 2, batch(hs071), u0, o, {0, 1});
  EXPECT_TRUE(s.success) << s.status;
  EXPECT_NEAR(s.f_final, 17.0140173, 1e-4);
  const VecX x = (1 + 4 * s.x.array()).matrix();
  EXPECT_NEAR(x[0], 1.0, 1e-3);
  EXPECT_NEAR(x[1], 4.743, 2e-3);
  EXPECT_NEAR(x[2], 3.821, 2e-3);
  EXPECT_NEAR(x[3], 1.379, 2e-3);
  EXPECT_LT(s.g_final[0], 1e-5);
  EXPECT_NEAR(s.g_final[1], 0, 1e-5);
  EXPECT_GT(s.iterations, 3);
  EXPECT_GT(s.evaluations, 8 * s.iterations);
}

VecX impossible(const VecX& u) {
  VecX r(2);
  r[0] = u.squaredNorm();
  r[1] = 2 - u[0];  // u0 >= 2 in the unit box: never
  return r;
}

TEST(Ipopt, AnInfeasibleProblemReportsItsStatus) {
  NlpOptions o;
  o.max_iterations = 100;
  NlpSummary s;
  ASSERT_NO_THROW(s = minimizeNlp(3, 1, batch(impossible), VecX::Constant(3, 0.5), o));
  EXPECT_FALSE(s.success);
  EXPECT_FALSE(s.status.empty());
  EXPECT_NE(s.status, "Solve_Succeeded");
  EXPECT_GT(s.g_final[0], 0);
}

TEST(Ipopt, BadOptionsAreErrors) {
  NlpOptions o;
  o.fd_step = 0;
  EXPECT_THROW(minimizeNlp(3, 1, batch(impossible), VecX::Constant(3, 0.5), o), std::exception);
}

}  // namespace
}  // namespace simplan

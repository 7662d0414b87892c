#include "simplan/trajectory.hpp"

#include <cmath>
#include <numbers>

#include "simplan/error.hpp"

namespace simplan {

double timeWarp(double t, double tm) {
  if (t <= 0) return 0;
  if (t >= tm) return 1;
  const double u = t / tm;
  return u - std::sin(2 * std::numbers::pi * u) / (2 * std::numbers::pi);
}

double timeWarpRate(double t, double tm) {
  if (t <= 0 || t >= tm) return 0;
  return (1 - std::cos(2 * std::numbers::pi * t / tm)) / tm;
}

double timeWarpAccel(double t, double tm) {
  if (t <= 0 || t >= tm) return 0;
  return 2 * std::numbers::pi * std::sin(2 * std::numbers::pi * t / tm) / (tm * tm);
}

Interpolation parseInterpolation(const std::string& name) {
  if (name == "lagrange") return Interpolation::Lagrange;
  if (name == "bspline") return Interpolation::BSpline;
  throw Error("", 0, "interpolation", "expected 'lagrange' or 'bspline', got '" + name + "'");
}

const char* interpolationName(Interpolation i) { return i == Interpolation::Lagrange ? "lagrange" : "bspline"; }

PostureTrajectory::PostureTrajectory(Interpolation kind, MatX control, double tm)
    : kind_(kind), control_(std::move(control)), tm_(tm) {
  if (control_.rows() < 2 || control_.rows() > kMaxControlPostures)
    throw Error("", 0, "control_postures", "must be between 2 and " + std::to_string(kMaxControlPostures));
  if (!(tm_ > 0) || !std::isfinite(tm_)) throw Error("", 0, "duration", "must be positive");
}

void PostureTrajectory::weights(double s, double* w) const {
  const int m = controlPostures();
  if (kind_ == Interpolation::Lagrange) {
    for (int i = 0; i < m; ++i) {
      const double xi = double(i) / (m - 1);
      double p = 1;
      for (int j = 0; j < m; ++j)
        if (j != i) p *= (s - double(j) / (m - 1)) / (xi - double(j) / (m - 1));
      w[i] = p;
    }
    return;
  }
  // Clamped uniform B-spline of degree p = min(3, M - 1): knots 0 (p+1 times), M-p-1 evenly spaced
  // interior knots, 1 (p+1 times). Cox-de Boor on the one non-zero span.
  const int p = std::min(3, m - 1);
  const int spans = m - p;  // number of non-empty knot intervals
  double knot[kMaxControlPostures + 4];
  for (int k = 0; k < m + p + 1; ++k) knot[k] = std::clamp(double(k - p) / spans, 0.0, 1.0);
  int span = std::min(int(s * spans), spans - 1) + p;  // knot[span] <= s < knot[span + 1]
  span = std::max(span, p);
  double n[4] = {1, 0, 0, 0}, left[4], right[4];
  for (int d = 1; d <= p; ++d) {
    left[d] = s - knot[span + 1 - d];
    right[d] = knot[span + d] - s;
    double saved = 0;
    for (int r = 0; r < d; ++r) {
      const double tmp = n[r] / (right[r + 1] + left[d - r]);
      n[r] = saved + right[r + 1] * tmp;
      saved = left[d - r] * tmp;
    }
    n[d] = saved;
  }
  for (int i = 0; i < m; ++i) w[i] = 0;
  for (int r = 0; r <= p; ++r) w[span - p + r] = n[r];
}

void PostureTrajectory::at(double t, VecX& out) const {
  const double s = timeWarp(t, tm_);
  double w[kMaxControlPostures];
  weights(s, w);
  out.noalias() = control_.row(0).transpose() * w[0];
  for (int i = 1; i < controlPostures(); ++i) out.noalias() += control_.row(i).transpose() * w[i];
}

}  // namespace simplan

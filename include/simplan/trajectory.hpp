#pragma once
// Joint-target trajectories of the search (the reference's Eq. 1 and 2).
//
// A trajectory runs through M control postures Q_0 .. Q_{M-1} over a motion of duration t_m:
//   q(t) = C(Q; s),  s = T(t) = t/t_m - sin(2 pi t/t_m) / (2 pi)   (0 before t = 0, 1 after t_m),
// where C is either the Lagrange polynomial through the postures at evenly spaced nodes
// s_i = i / (M - 1) (the reference's nodes x = [0, t_m/2, t_m] for M = 3, taken in the warped time
// t_m s, since T(t_m/2) = 1/2), or a clamped uniform B-spline with the postures as control points.
// dT/dt and d2T/dt2 vanish at t = 0 and t = t_m, so the targets start and end at rest whatever C is.
// After t_m the target holds Q_{M-1}.
//
// Lagrange polynomials through many nodes oscillate between them (Runge's phenomenon); the
// reference kept M = 3. The B-spline stays within the convex hull of its control postures for any
// M, but passes only through the first and the last.
#include <string>

#include "simplan/spatial.hpp"

namespace simplan {

// T(t) for a motion of duration tm > 0, with its first and second time derivatives.
double timeWarp(double t, double tm);
double timeWarpRate(double t, double tm);
double timeWarpAccel(double t, double tm);

enum class Interpolation { Lagrange, BSpline };
// "lagrange" or "bspline"; throws Error otherwise.
Interpolation parseInterpolation(const std::string& name);
const char* interpolationName(Interpolation i);

constexpr int kMaxControlPostures = 16;

class PostureTrajectory {
 public:
  // control: M x nj, one posture per row, 2 <= M <= kMaxControlPostures; tm > 0.
  PostureTrajectory(Interpolation kind, MatX control, double tm);

  int controlPostures() const { return static_cast<int>(control_.rows()); }
  double duration() const { return tm_; }
  const MatX& control() const { return control_; }

  // Weights w_i(s) of the control postures at warped time s in [0, 1] (M of them); sum to 1.
  void weights(double s, double* w) const;
  // The joint targets at time t (out: nj), allocation-free once `out` has its size.
  void at(double t, VecX& out) const;

 private:
  Interpolation kind_;
  MatX control_;
  double tm_;
};

}  // namespace simplan

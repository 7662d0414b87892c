#pragma once
// Fixed-size types and spatial-vector algebra used in the hot loops.
//
// Convention (Featherstone, Plucker coordinates): a spatial motion vector is [angular; linear] and a
// spatial force vector is [moment; force]. Unless a name says otherwise, spatial vectors are expressed
// in the world frame at the world origin ("world-frame spatial vectors"): for a body with angular velocity
// w, the linear part is the velocity of the body point that coincides with the world origin. Working at
// one common point lets the dynamics sum inertias and forces of different bodies without transforming them.
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace simplan {

using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix3d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;

inline Mat3 skew(const Vec3& a) {
  Mat3 s;
  s << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return s;
}

// Motion cross product v x m (how a motion vector m changes when carried by velocity v).
inline Vec6 crossMotion(const Vec6& v, const Vec6& m) {
  const Vec3 w = v.head<3>(), vo = v.tail<3>();
  const Vec3 mw = m.head<3>(), mv = m.tail<3>();
  Vec6 r;
  r.head<3>() = w.cross(mw);
  r.tail<3>() = w.cross(mv) + vo.cross(mw);
  return r;
}

// Force cross product v x* f.
inline Vec6 crossForce(const Vec6& v, const Vec6& f) {
  const Vec3 w = v.head<3>(), vo = v.tail<3>();
  const Vec3 n = f.head<3>(), fl = f.tail<3>();
  Vec6 r;
  r.head<3>() = w.cross(n) + vo.cross(fl);
  r.tail<3>() = w.cross(fl);
  return r;
}

// Spatial inertia at the world origin of a rigid body of mass m whose centre of mass is at c (world)
// and whose rotational inertia about c, in world axes, is Ic.
inline Mat6 spatialInertia(double m, const Vec3& c, const Mat3& Ic) {
  const Mat3 cx = skew(c);
  Mat6 I;
  I.topLeftCorner<3, 3>() = Ic - m * cx * cx;
  I.topRightCorner<3, 3>() = m * cx;
  I.bottomLeftCorner<3, 3>() = -m * cx;
  I.bottomRightCorner<3, 3>() = m * Mat3::Identity();
  return I;
}

// The exponential map, rotation vector (axis * angle) to rotation matrix, and its inverse (angle in
// [0, pi]).
inline Mat3 rotationFromVector(const Vec3& r) {
  const double angle = r.norm();
  if (angle < 1e-300) return Mat3::Identity();
  return Eigen::AngleAxisd(angle, r / angle).toRotationMatrix();
}

inline Vec3 rotationVector(const Mat3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

// The same from a quaternion, either sign (the simulator's root state): angle 2 atan2(|v|, |w|)
// about sign(w) v, without the matrix's round trip back to a quaternion.
inline Vec3 rotationVector(const Eigen::Quaterniond& quat) {
  const Eigen::Quaterniond u = quat.normalized();
  const double vn = u.vec().norm(), aw = std::abs(u.w());
  const double scale = vn > 1e-12 ? 2 * std::atan2(vn, aw) / vn : 2 / aw;
  return std::copysign(scale, u.w()) * u.vec();
}

// A rigid transform: x_parent = R * x_child + p.
struct Pose {
  Mat3 R = Mat3::Identity();
  Vec3 p = Vec3::Zero();

  Pose() = default;
  Pose(const Mat3& R_, const Vec3& p_) : R(R_), p(p_) {}
  Pose operator*(const Pose& o) const { return Pose(R * o.R, R * o.p + p); }
  Vec3 operator*(const Vec3& x) const { return R * x + p; }
  Pose inverse() const { return Pose(R.transpose(), -(R.transpose() * p)); }
};

// The point force f applied at world point x, as a world-frame spatial force.
inline Vec6 pointForce(const Vec3& x, const Vec3& f) {
  Vec6 r;
  r.head<3>() = x.cross(f);
  r.tail<3>() = f;
  return r;
}

}  // namespace simplan

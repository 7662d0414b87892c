#pragma once
// The position and velocity pass shared by every algorithm: body poses, joint axes S and spatial
// velocities in the world frame. velocityKinematics runs bodyPose()'s arithmetic in SIMD lanes
// (kinematics.cpp); rnea and forwardKinematics of q alone keep the scalar bodyPose(), inline so that
// each fuses it into its own first loop (and so that rnea checks the lanes independently).
#include <cmath>

#include "dynamics/sincos.hpp"
#include "simplan/dynamics.hpp"

namespace simplan::detail {

// Root pose from q and the map from root-frame base velocity [v; w] to a world spatial velocity.
// Also takes sin and cos of every joint value, for bodyPose().
inline void rootPose(const Model& model, Data& data, const VecX& q) {
  sincosBatch(q.data() + model.nbase_q, data.sin_q.data(), data.cos_q.data(), model.nj());
  Pose& X = data.oMj[0];
  if (!model.floating_base) {
    X = Pose();
    return;
  }
  const Eigen::Quaterniond quat(q[6], q[3], q[4], q[5]);
  X.R = quat.normalized().toRotationMatrix();
  X.p = q.head<3>();
  // v_O = [R w; R v + p x (R w)]; columns are ordered (v, w) like the generalized velocity.
  data.S_root.setZero();
  data.S_root.topRightCorner<3, 3>() = X.R;
  data.S_root.bottomLeftCorner<3, 3>() = X.R;
  data.S_root.bottomRightCorner<3, 3>() = skew(X.p) * X.R;
}

// Joint-frame pose and world joint axis of body b (b >= 1) from its parent's joint frame.
inline void bodyPose(const Model& model, Data& data, const VecX& q, int b) {
  const Body& body = model.bodies[b];
  const Joint& jt = model.joints[body.joint];
  const Pose& P = data.oMj[body.parent];
  Pose& X = data.oMj[b];
  const double qj = q[jt.q_index];
  const Mat3 M = P.R * body.jtree.R;  // the joint frame at q = 0
  X.p = P.R * body.jtree.p + P.p;
  const Vec3 a = M.col(2);
  Vec6& S = data.S[b];
  if (jt.type == JointType::Prismatic) {
    X.R = M;
    X.p += a * qj;
    S.head<3>().setZero();
    S.tail<3>() = a;
  } else {
    const double s = data.sin_q[body.joint], c = data.cos_q[body.joint];
    X.R.col(0) = c * M.col(0) + s * M.col(1);
    X.R.col(1) = c * M.col(1) - s * M.col(0);
    X.R.col(2) = a;
    S.head<3>() = a;
    S.tail<3>() = X.p.cross(a);
  }
}

// The body's spatial inertia at the world origin, from its joint-frame pose X, written block by block: cheaper than forming
// the skew products of spatialInertia().
inline void worldInertia(const Body& body, const Pose& X, Mat6& I) {
  const double m = body.mass;
  const Vec3 c = X.R * body.jcom + X.p;
  const Mat3 RI = X.R * body.jinertia;
  Mat3 Ic;  // R I R^T, upper triangle computed, lower copied
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) Ic(i, j) = RI.row(i).dot(X.R.row(j));
  Ic(1, 0) = Ic(0, 1), Ic(2, 0) = Ic(0, 2), Ic(2, 1) = Ic(1, 2);
  const Vec3 mc = m * c;
  I.topLeftCorner<3, 3>() = Ic - mc * c.transpose();
  I.topLeftCorner<3, 3>().diagonal().array() += mc.dot(c);
  I(0, 3) = 0, I(0, 4) = -mc.z(), I(0, 5) = mc.y();
  I(1, 3) = mc.z(), I(1, 4) = 0, I(1, 5) = -mc.x();
  I(2, 3) = -mc.y(), I(2, 4) = mc.x(), I(2, 5) = 0;
  I.bottomLeftCorner<3, 3>() = I.topRightCorner<3, 3>().transpose();
  I.bottomRightCorner<3, 3>() = m * Mat3::Identity();
}

// worldInertia() and the bias force v x* (I v), the latter from the body's momentum about its com,
// which needs no 6x6 product. T is double, or a SIMD lane of bodies (aba.cpp). R is row-major; J is
// the inertia about the com in joint-frame axes (00 01 02 11 12 22); I is the lower triangle, row by row.
template <typename T>
inline void inertiaAndBias(T m, const T* jcom, const T* J, const T* R, const T* p, const T* vel, T* I, T* bias) {
  T c[3], RJ[9];
  for (int i = 0; i < 3; ++i) {
    c[i] = R[3 * i] * jcom[0] + R[3 * i + 1] * jcom[1] + R[3 * i + 2] * jcom[2] + p[i];
    const T r0 = R[3 * i], r1 = R[3 * i + 1], r2 = R[3 * i + 2];
    RJ[3 * i] = r0 * J[0] + r1 * J[1] + r2 * J[2];
    RJ[3 * i + 1] = r0 * J[1] + r1 * J[3] + r2 * J[4];
    RJ[3 * i + 2] = r0 * J[2] + r1 * J[4] + r2 * J[5];
  }
  // Ic = R J R^T, symmetric: six entries.
  const auto ic = [&](int i, int j) { return RJ[3 * i] * R[3 * j] + RJ[3 * i + 1] * R[3 * j + 1] + RJ[3 * i + 2] * R[3 * j + 2]; };
  const T mx = m * c[0], my = m * c[1], mz = m * c[2];
  const T mcc = mx * c[0] + my * c[1] + mz * c[2];
  // A = Ic + m (|c|^2 I - c c^T), the rotational block about the world origin.
  const T a00 = ic(0, 0) + mcc - mx * c[0], a11 = ic(1, 1) + mcc - my * c[1], a22 = ic(2, 2) + mcc - mz * c[2];
  const T a01 = ic(1, 0) - mx * c[1], a02 = ic(2, 0) - mx * c[2], a12 = ic(2, 1) - my * c[2];
  // Bottom left -m [c]x, top right its transpose, bottom right m 1.
  const T zero{};
  I[0] = a00;
  I[1] = a01, I[2] = a11;
  I[3] = a02, I[4] = a12, I[5] = a22;
  I[6] = zero, I[7] = mz, I[8] = -my, I[9] = m;
  I[10] = -mz, I[11] = zero, I[12] = mx, I[13] = zero, I[14] = m;
  I[15] = my, I[16] = -mx, I[17] = zero, I[18] = zero, I[19] = zero, I[20] = m;

  // Bias v x* (I v) from the momentum: h = I v = [A w + mc x vo; m vo - mc x w].
  const T wx = vel[0], wy = vel[1], wz = vel[2], vx = vel[3], vy = vel[4], vz = vel[5];
  const T hx = a00 * wx + a01 * wy + a02 * wz + (my * vz - mz * vy);
  const T hy = a01 * wx + a11 * wy + a12 * wz + (mz * vx - mx * vz);
  const T hz = a02 * wx + a12 * wy + a22 * wz + (mx * vy - my * vx);
  const T px = m * vx - (my * wz - mz * wy);
  const T py = m * vy - (mz * wx - mx * wz);
  const T pz = m * vz - (mx * wy - my * wx);
  bias[0] = wy * hz - wz * hy + vy * pz - vz * py;
  bias[1] = wz * hx - wx * hz + vz * px - vx * pz;
  bias[2] = wx * hy - wy * hx + vx * py - vy * px;
  bias[3] = wy * pz - wz * py;
  bias[4] = wz * px - wx * pz;
  bias[5] = wx * py - wy * px;
}

inline Mat6 worldInertia(const Body& body, const Pose& X) {
  Mat6 I;
  worldInertia(body, X, I);
  return I;
}

// Joint frames, axes and spatial velocities (oMj, S, vel, S_root) of (q, v), also kept in
// Data::lane_slots for abaAfterKinematics; not the body frames.
void velocityKinematics(const Model& model, Data& data, const VecX& q, const VecX& v);

// The body (URDF link) frames oMb from the joint frames oMj.
void bodyFrames(const Model& model, Data& data);

// Velocity-proportional forces on the bodies taken implicitly: body b feels f = -C_b (vel_b + dt acc_b),
// C_b a symmetric positive semi-definite world-frame 6x6 (a damper), with dt C_b given here. The
// implicit part acts like extra inertia, so ABA carries it without any other change; the explicit
// part -C_b vel_b belongs in fext.
struct ImplicitBodyDamping {
  const Mat6* dtC = nullptr;      // (nbody) dt C_b
  const char* active = nullptr;   // (nbody) whether dtC[b] is non-zero
  // (nbody, may be null) external forces that are zero wherever active[b] is not, read only where it
  // is: the simulator's contact forces, so that ABA need not gather every body's (pass no fext then).
  const Vec6* force = nullptr;
};

// ABA's three passes once velocityKinematics has run for (q, v). extra_diag (nj, may be null) adds to
// each joint's diagonal of M, as the simulator's implicit PD terms do.
const VecX& abaAfterKinematics(const Model& model, Data& data, const VecX& v, const VecX& tau,
                               const std::vector<Vec6>* fext, const double* extra_diag,
                               const ImplicitBodyDamping* damping = nullptr);

}  // namespace simplan::detail

#pragma once
// The position and velocity pass shared by every algorithm: body poses, joint axes S and spatial
// velocities in the world frame. Inline so each algorithm fuses it into its own first loop.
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
// which needs no 6x6 product.
inline void worldInertiaAndBias(const Body& body, const Pose& X, const Vec6& v, Mat6& I, Vec6& bias) {
  const double m = body.mass;
  const Mat3& R = X.R;
  const Vec3 c = R * body.jcom + X.p;
  const Mat3 RJ = R * body.jinertia;
  // Ic = R J R^T, symmetric: six entries.
  const double i00 = RJ.row(0).dot(R.row(0)), i01 = RJ.row(0).dot(R.row(1)), i02 = RJ.row(0).dot(R.row(2));
  const double i11 = RJ.row(1).dot(R.row(1)), i12 = RJ.row(1).dot(R.row(2)), i22 = RJ.row(2).dot(R.row(2));
  const double mx = m * c.x(), my = m * c.y(), mz = m * c.z();
  const double mcc = mx * c.x() + my * c.y() + mz * c.z();
  // A = Ic + m (|c|^2 I - c c^T), the rotational block about the world origin.
  const double a00 = i00 + mcc - mx * c.x(), a11 = i11 + mcc - my * c.y(), a22 = i22 + mcc - mz * c.z();
  const double a01 = i01 - mx * c.y(), a02 = i02 - mx * c.z(), a12 = i12 - my * c.z();
  // Off-diagonal blocks: top right m [c]x, bottom left its transpose -m [c]x.
  double* o = I.data();  // column-major
  o[0] = a00, o[1] = a01, o[2] = a02, o[3] = 0, o[4] = -mz, o[5] = my;
  o[6] = a01, o[7] = a11, o[8] = a12, o[9] = mz, o[10] = 0, o[11] = -mx;
  o[12] = a02, o[13] = a12, o[14] = a22, o[15] = -my, o[16] = mx, o[17] = 0;
  o[18] = 0, o[19] = mz, o[20] = -my, o[21] = m, o[22] = 0, o[23] = 0;
  o[24] = -mz, o[25] = 0, o[26] = mx, o[27] = 0, o[28] = m, o[29] = 0;
  o[30] = my, o[31] = -mx, o[32] = 0, o[33] = 0, o[34] = 0, o[35] = m;

  // Bias v x* (I v) from the momentum: h = I v = [A w + mc x vo; m vo - mc x w].
  const double wx = v[0], wy = v[1], wz = v[2], vx = v[3], vy = v[4], vz = v[5];
  const double hx = a00 * wx + a01 * wy + a02 * wz + (my * vz - mz * vy);
  const double hy = a01 * wx + a11 * wy + a12 * wz + (mz * vx - mx * vz);
  const double hz = a02 * wx + a12 * wy + a22 * wz + (mx * vy - my * vx);
  const double px = m * vx - (my * wz - mz * wy);
  const double py = m * vy - (mz * wx - mx * wz);
  const double pz = m * vz - (mx * wy - my * wx);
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

// Joint frames, axes and spatial velocities (oMj, S, vel, S_root) of (q, v); not the body frames.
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
};

// ABA's three passes once velocityKinematics has run for (q, v). extra_diag (nj, may be null) adds to
// each joint's diagonal of M, as the simulator's implicit PD terms do.
const VecX& abaAfterKinematics(const Model& model, Data& data, const VecX& v, const VecX& tau,
                               const std::vector<Vec6>* fext, const double* extra_diag,
                               const ImplicitBodyDamping* damping = nullptr);

}  // namespace simplan::detail

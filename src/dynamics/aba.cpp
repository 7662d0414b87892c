// Articulated-body algorithm in world-frame spatial coordinates (Featherstone 2008, ch. 7, with
// every quantity at the world origin). Articulated inertias then pass from child to parent by plain
// addition, which saves the 6x6 coordinate transform per body of the body-frame formulation.
//
// Gravity enters as a fictitious upward acceleration of the world, a_w = -[0; g]; the body
// accelerations in data.acc keep that offset (true acceleration = acc - a_w).
#include "dynamics/tree_pass.hpp"

namespace simplan {

namespace detail {

namespace {

// x = A^-1 b for a symmetric positive definite 6x6 A (the root's articulated inertia), by Cholesky
// with every loop of fixed length: Eigen's LLT runs its unblocked kernel over dynamic blocks even at
// 6x6, a few percent of a whole simulation step.
Vec6 solveSpd6(const Mat6& A, const Vec6& b) {
  double L[6][6];  // lower triangle, L[i][j] for j <= i
  double inv_diag[6];
#pragma GCC unroll 6
  for (int j = 0; j < 6; ++j) {
    double d = A(j, j);
#pragma GCC unroll 6
    for (int k = 0; k < j; ++k) d -= L[j][k] * L[j][k];
    const double ljj = std::sqrt(d);
    inv_diag[j] = 1.0 / ljj;
    L[j][j] = ljj;
#pragma GCC unroll 6
    for (int i = j + 1; i < 6; ++i) {
      double s = A(i, j);
#pragma GCC unroll 6
      for (int k = 0; k < j; ++k) s -= L[i][k] * L[j][k];
      L[i][j] = s * inv_diag[j];
    }
  }
  Vec6 y;
#pragma GCC unroll 6
  for (int i = 0; i < 6; ++i) {
    double s = b[i];
#pragma GCC unroll 6
    for (int k = 0; k < i; ++k) s -= L[i][k] * y[k];
    y[i] = s * inv_diag[i];
  }
  Vec6 x;
#pragma GCC unroll 6
  for (int i = 5; i >= 0; --i) {
    double s = y[i];
#pragma GCC unroll 6
    for (int k = i + 1; k < 6; ++k) s -= L[k][i] * x[k];
    x[i] = s * inv_diag[i];
  }
  return x;
}

}  // namespace

const VecX& abaAfterKinematics(const Model& model, Data& data, const VecX& v, const VecX& tau,
                               const std::vector<Vec6>* fext, const double* extra_diag,
                               const ImplicitBodyDamping* damping) {
  const int nb = model.nbody();
  Vec6 a_w = Vec6::Zero();
  a_w.tail<3>() = -model.gravity;
  for (int b = 0; b < nb; ++b) {
    const Body& body = model.bodies[b];
    if (b > 0) data.c[b] = crossMotion(data.vel[b], data.S[b] * v[model.joints[body.joint].v_index]);
    detail::worldInertiaAndBias(body, data.oMj[b], data.vel[b], data.IA[b], data.pA[b]);
    if (fext) data.pA[b] -= (*fext)[b];
    if (damping && damping->active[b]) {
      // -dt C acc_true with acc_true = acc - a_w: dt C joins the inertia, dt C a_w the bias.
      data.IA[b] += damping->dtC[b];
      data.pA[b].noalias() -= damping->dtC[b] * a_w;
    }
  }

  for (int b = nb - 1; b > 0; --b) {
    const Body& body = model.bodies[b];
    const Joint& jt = model.joints[body.joint];
    const Vec6& S = data.S[b];
    const Mat6& IA = data.IA[b];
    Vec6& U = data.U[b];
    U.noalias() = IA * S;
    const double D = S.dot(U) + jt.armature + (extra_diag ? extra_diag[body.joint] : 0.0);
    const double Dinv = 1.0 / D;
    const double u = tau[jt.v_index] - S.dot(data.pA[b]);
    data.D[b] = D;
    data.u[b] = u;
    // Ia = IA - U U^T / D; the parent gets Ia and pA + Ia c + U u / D, with Ia c expanded so that
    // Ia is never formed on its own.
    const Vec6& cb = data.c[b];
    const Vec6 IAc = IA * cb;
    const double k = (u - U.dot(cb)) * Dinv;
    data.pA[body.parent] += data.pA[b] + IAc + U * k;
    // One pass over the parent's matrix: IA_parent += IA - (U / D) U^T.
    const Vec6 UD = U * Dinv;
    Mat6& P = data.IA[body.parent];
    for (int j = 0; j < 6; ++j) P.col(j) += IA.col(j) - UD * U[j];
  }

  if (model.floating_base) {
    // The free joint's axes are the columns of S0 (invertible): S0^T IA S0 qdd = tau_b - S0^T (pA + IA a_w)
    // gives y = a_w + S0 qdd = IA^-1 (S0^-T tau_b - pA), one symmetric 6x6 solve.
    const Mat3& R = data.oMj[0].R;
    const Vec3& p = data.oMj[0].p;
    Vec6 f;  // S0^-T tau_b: the root-frame wrench [force; moment] as a world spatial force
    f.tail<3>() = R * tau.head<3>();
    f.head<3>() = R * tau.segment<3>(3) + p.cross(f.tail<3>());
    const Vec6 y = solveSpd6(data.IA[0], f - data.pA[0]);
    data.acc[0] = y;
    // qdd = S0^-1 (y - a_w): w = R^T ang, v = R^T (lin - p x ang).
    const Vec6 a = y - a_w;
    data.qdd.segment<3>(3) = R.transpose() * a.head<3>();
    data.qdd.head<3>() = R.transpose() * (a.tail<3>() - p.cross(a.head<3>()));
  } else {
    data.acc[0] = a_w;
  }

  for (int b = 1; b < nb; ++b) {
    const Body& body = model.bodies[b];
    const int vi = model.joints[body.joint].v_index;
    const Vec6 a = data.acc[body.parent] + data.c[b];
    const double qdd = (data.u[b] - data.U[b].dot(a)) / data.D[b];
    data.qdd[vi] = qdd;
    data.acc[b] = a + data.S[b] * qdd;
  }
  return data.qdd;
}

}  // namespace detail

const VecX& aba(const Model& model, Data& data, const VecX& q, const VecX& v, const VecX& tau,
                const std::vector<Vec6>* fext) {
  detail::velocityKinematics(model, data, q, v);
  return detail::abaAfterKinematics(model, data, v, tau, fext, nullptr);
}

}  // namespace simplan

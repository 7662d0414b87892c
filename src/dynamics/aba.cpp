// Articulated-body algorithm in world-frame spatial coordinates (Featherstone 2008, ch. 7, with
// every quantity at the world origin). Articulated inertias then pass from child to parent by plain
// addition, which saves the 6x6 coordinate transform per body of the body-frame formulation.
//
// Gravity enters as a fictitious upward acceleration of the world, a_w = -[0; g]; the body
// accelerations in data.acc keep that offset (true acceleration = acc - a_w).
#include <Eigen/Cholesky>

#include "dynamics/tree_pass.hpp"

namespace simplan {

const VecX& aba(const Model& model, Data& data, const VecX& q, const VecX& v, const VecX& tau,
                const std::vector<Vec6>* fext) {
  const int nb = model.nbody();

  detail::rootPose(model, data, q);
  data.vel[0] = model.floating_base ? Vec6(data.S_root * v.head<6>()) : Vec6::Zero();
  for (int b = 0; b < nb; ++b) {
    const Body& body = model.bodies[b];
    if (b > 0) {
      detail::bodyPose(model, data, q, b);
      const Vec6 vj = data.S[b] * v[model.joints[body.joint].v_index];
      data.vel[b] = data.vel[body.parent] + vj;
      data.c[b] = crossMotion(data.vel[b], vj);
    }
    data.I[b] = detail::worldInertia(body, data.oMb[b]);
    data.IA[b] = data.I[b];
    data.pA[b] = crossForce(data.vel[b], data.I[b] * data.vel[b]);
    if (fext) data.pA[b] -= (*fext)[b];
  }

  for (int b = nb - 1; b > 0; --b) {
    const Body& body = model.bodies[b];
    const Joint& jt = model.joints[body.joint];
    const Vec6& S = data.S[b];
    data.U[b] = data.IA[b] * S;
    data.D[b] = S.dot(data.U[b]) + jt.armature;
    data.u[b] = tau[jt.v_index] - S.dot(data.pA[b]);
    const double Dinv = 1.0 / data.D[b];
    const Mat6 Ia = data.IA[b] - data.U[b] * (data.U[b].transpose() * Dinv);
    data.IA[body.parent] += Ia;
    data.pA[body.parent] += data.pA[b] + Ia * data.c[b] + data.U[b] * (data.u[b] * Dinv);
  }

  Vec6 a_w = Vec6::Zero();
  a_w.tail<3>() = -model.gravity;
  if (model.floating_base) {
    // The free joint's axes are the columns of S_root; qdd_base = D0^-1 (tau_base - S0^T (pA + IA a_w)).
    const Eigen::Matrix<double, 6, 6> U0 = data.IA[0] * data.S_root;
    const Eigen::Matrix<double, 6, 6> D0 = data.S_root.transpose() * U0;
    const Vec6 u0 = tau.head<6>() - data.S_root.transpose() * (data.pA[0] + data.IA[0] * a_w);
    data.qdd.head<6>() = D0.llt().solve(u0);
    data.acc[0] = a_w + data.S_root * data.qdd.head<6>();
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

}  // namespace simplan

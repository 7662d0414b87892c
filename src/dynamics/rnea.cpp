// Recursive Newton-Euler in world-frame spatial coordinates; gravity as in aba.cpp.
#include "dynamics/tree_pass.hpp"

namespace simplan {

const VecX& rnea(const Model& model, Data& data, const VecX& q, const VecX& v, const VecX& a,
                 const std::vector<Vec6>* fext) {
  const int nb = model.nbody();
  Vec6 a_w = Vec6::Zero();
  a_w.tail<3>() = -model.gravity;

  detail::rootPose(model, data, q);
  if (model.floating_base) {
    data.vel[0] = data.S_root * v.head<6>();
    data.acc[0] = a_w + data.S_root * a.head<6>();
  } else {
    data.vel[0].setZero();
    data.acc[0] = a_w;
  }
  for (int b = 0; b < nb; ++b) {
    const Body& body = model.bodies[b];
    if (b > 0) {
      detail::bodyPose(model, data, q, b);
      const int vi = model.joints[body.joint].v_index;
      const Vec6 vj = data.S[b] * v[vi];
      data.vel[b] = data.vel[body.parent] + vj;
      data.acc[b] = data.acc[body.parent] + data.S[b] * a[vi] + crossMotion(data.vel[b], vj);
    }
    data.I[b] = detail::worldInertia(body, data.oMj[b]);
    data.f[b] = data.I[b] * data.acc[b] + crossForce(data.vel[b], data.I[b] * data.vel[b]);
    if (fext) data.f[b] -= (*fext)[b];
  }

  for (int b = nb - 1; b > 0; --b) {
    const Body& body = model.bodies[b];
    const Joint& jt = model.joints[body.joint];
    data.tau[jt.v_index] = data.S[b].dot(data.f[b]) + jt.armature * a[jt.v_index];
    data.f[body.parent] += data.f[b];
  }
  if (model.floating_base) data.tau.head<6>() = data.S_root.transpose() * data.f[0];
  return data.tau;
}

}  // namespace simplan

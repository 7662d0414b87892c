// Composite-rigid-body algorithm in world-frame spatial coordinates: composite inertias add up
// without transforms, and the force F = Ic S of a joint stays valid all the way up its ancestors.
#include "dynamics/tree_pass.hpp"

namespace simplan {

const MatX& crba(const Model& model, Data& data, const VecX& q) {
  const int nb = model.nbody();
  forwardKinematics(model, data, q);
  for (int b = 0; b < nb; ++b) data.Ic[b] = detail::worldInertia(model.bodies[b], data.oMj[b]);

  MatX& M = data.M;
  for (int b = nb - 1; b > 0; --b) {
    const Body& body = model.bodies[b];
    const Joint& jt = model.joints[body.joint];
    const int i = jt.v_index;
    const Vec6 F = data.Ic[b] * data.S[b];
    M(i, i) = data.S[b].dot(F) + jt.armature;
    for (int k = body.parent; k > 0; k = model.bodies[k].parent) {
      const int vk = model.joints[model.bodies[k].joint].v_index;
      M(vk, i) = M(i, vk) = data.S[k].dot(F);
    }
    if (model.floating_base) {
      const Vec6 col = data.S_root.transpose() * F;
      M.block<6, 1>(0, i) = col;
      M.block<1, 6>(i, 0) = col.transpose();
    }
    data.Ic[body.parent] += data.Ic[b];
  }
  if (model.floating_base) M.topLeftCorner<6, 6>() = data.S_root.transpose() * data.Ic[0] * data.S_root;
  return M;
}

}  // namespace simplan

// Whole-body quantities: centre of mass, momentum, energies.
#include "dynamics/tree_pass.hpp"

namespace simplan {

const Vec3& centerOfMass(const Model& model, Data& data, const VecX& q) {
  forwardKinematics(model, data, q);
  Vec3 moment = Vec3::Zero();
  double mass = 0;
  for (int b = 0; b < model.nbody(); ++b) {
    const Body& body = model.bodies[b];
    moment += body.mass * (data.oMj[b] * body.jcom);
    mass += body.mass;
  }
  data.mass = mass;
  data.com = mass > 0 ? Vec3(moment / mass) : Vec3::Zero();
  return data.com;
}

const Vec6& momentum(const Model& model, Data& data, const VecX& q, const VecX& v) {
  forwardKinematics(model, data, q, v);
  data.momentum.setZero();
  for (int b = 0; b < model.nbody(); ++b)
    data.momentum += detail::worldInertia(model.bodies[b], data.oMj[b]) * data.vel[b];
  return data.momentum;
}

double kineticEnergy(const Model& model, Data& data, const VecX& q, const VecX& v) {
  forwardKinematics(model, data, q, v);
  double e = 0;
  for (int b = 0; b < model.nbody(); ++b)
    e += 0.5 * data.vel[b].dot(detail::worldInertia(model.bodies[b], data.oMj[b]) * data.vel[b]);
  for (const Joint& jt : model.joints) e += 0.5 * jt.armature * v[jt.v_index] * v[jt.v_index];
  return e;
}

double potentialEnergy(const Model& model, Data& data, const VecX& q) {
  const Vec3& c = centerOfMass(model, data, q);
  return -data.mass * model.gravity.dot(c);
}

}  // namespace simplan

#include "dynamics/tree_pass.hpp"

namespace simplan {

Data::Data(const Model& model) {
  const int nb = model.nbody();
  oMb.resize(nb);
  oMj.resize(nb);
  S.assign(nb, Vec6::Zero());
  sin_q.assign(model.nj(), 0.0);
  cos_q.assign(model.nj(), 1.0);
  vel.assign(nb, Vec6::Zero());
  S_root.setZero();
  I.assign(nb, Mat6::Zero());
  IA.assign(nb, Mat6::Zero());
  Ic.assign(nb, Mat6::Zero());
  pA.assign(nb, Vec6::Zero());
  U.assign(nb, Vec6::Zero());
  c.assign(nb, Vec6::Zero());
  acc.assign(nb, Vec6::Zero());
  f.assign(nb, Vec6::Zero());
  D.assign(nb, 0.0);
  u.assign(nb, 0.0);
  qdd = VecX::Zero(model.nv);
  tau = VecX::Zero(model.nv);
  M = MatX::Zero(model.nv, model.nv);
}

namespace detail {

void bodyFrames(const Model& model, Data& data) {
  for (int b = 0; b < model.nbody(); ++b)
    data.oMb[b] = Pose(data.oMj[b].R * model.bodies[b].jQ.transpose(), data.oMj[b].p);
}

void velocityKinematics(const Model& model, Data& data, const VecX& q, const VecX& v) {
  rootPose(model, data, q);
  data.vel[0] = model.floating_base ? Vec6(data.S_root * v.head<6>()) : Vec6::Zero();
  for (int b = 1; b < model.nbody(); ++b) {
    bodyPose(model, data, q, b);
    const Body& body = model.bodies[b];
    data.vel[b] = data.vel[body.parent] + data.S[b] * v[model.joints[body.joint].v_index];
  }
}

}  // namespace detail

void forwardKinematics(const Model& model, Data& data, const VecX& q) {
  detail::rootPose(model, data, q);
  for (int b = 1; b < model.nbody(); ++b) detail::bodyPose(model, data, q, b);
  detail::bodyFrames(model, data);
}

void forwardKinematics(const Model& model, Data& data, const VecX& q, const VecX& v) {
  detail::velocityKinematics(model, data, q, v);
  detail::bodyFrames(model, data);
}

Pose framePose(const Model& model, const Data& data, int frame) {
  const Frame& f = model.frames[frame];
  return data.oMb[f.body] * f.placement;
}

void integrate(const Model& model, const VecX& q, const VecX& v, double dt, VecX& q_out) {
  if (&q_out != &q) q_out = q;  // the simulator integrates in place
  if (model.floating_base) {
    const Eigen::Quaterniond quat = Eigen::Quaterniond(q[6], q[3], q[4], q[5]).normalized();
    q_out.head<3>() = q.head<3>() + quat.toRotationMatrix() * v.head<3>() * dt;
    const Vec3 w = v.segment<3>(3) * dt;
    const double angle = w.norm();
    const Eigen::Quaterniond dq =
        angle > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, w / angle)) : Eigen::Quaterniond::Identity();
    const Eigen::Quaterniond out = (quat * dq).normalized();
    q_out[3] = out.x();
    q_out[4] = out.y();
    q_out[5] = out.z();
    q_out[6] = out.w();
  }
  for (const Joint& jt : model.joints) q_out[jt.q_index] = q[jt.q_index] + v[jt.v_index] * dt;
}

}  // namespace simplan

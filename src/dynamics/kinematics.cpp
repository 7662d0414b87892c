#include "dynamics/lanes.hpp"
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
  Ic.assign(nb, Mat6::Zero());
  acc.assign(nb, Vec6::Zero());
  f.assign(nb, Vec6::Zero());
  root_IA.setZero();
  root_pA.setZero();
  lane_schedule = detail::laneSchedule(model);
  lane_slots.resize(lane_schedule.size());
  qdd = VecX::Zero(model.nv);
  tau = VecX::Zero(model.nv);
  M = MatX::Zero(model.nv, model.nv);
}

namespace detail {

void bodyFrames(const Model& model, Data& data) {
  for (int b = 0; b < model.nbody(); ++b)
    data.oMb[b] = Pose(data.oMj[b].R * model.bodies[b].jQ.transpose(), data.oMj[b].p);
}

// bodyPose() and the velocity pass in lanes, from the root outward. The slots keep the results for
// aba; oMj, S and vel get them for everyone else.
void velocityKinematics(const Model& model, Data& data, const VecX& q, const VecX& v) {
  rootPose(model, data, q);
  data.vel[0] = model.floating_base ? Vec6(data.S_root * v.head<6>()) : Vec6::Zero();
  const Pose& root = data.oMj[0];
  const std::vector<LaneSlotModel>& sched = data.lane_schedule;
  std::vector<LaneSlot>& slots = data.lane_slots;
  for (int s = static_cast<int>(sched.size()) - 1; s >= 0; --s) {
    const LaneSlotModel& sm = sched[s];
    LaneSlot& slot = slots[s];
    // The parents' poses and velocities: the next slot's, lane for lane, where the chain goes on;
    // the root's or another slot's lane at a chain's top.
    alignas(32) double parent[18][kLanes];  // R (9), p (3), vel (6)
    if (sm.any_cont) {
      const Lane cont = lane(sm.cont);
      const LaneSlot& next = slots[s + 1];
      for (int e = 0; e < 9; ++e) lane(parent[e]) = cont * lane(next.R[e]);
      for (int i = 0; i < 3; ++i) lane(parent[9 + i]) = cont * lane(next.p[i]);
      for (int i = 0; i < 6; ++i) lane(parent[12 + i]) = cont * lane(next.vel[i]);
    } else {
      for (int e = 0; e < 18; ++e) lane(parent[e]) = Lane{};
    }
    if (sm.any_out)
      for (int l = 0; l < kLanes; ++l) {
        const int from = sm.out_slot[l];
        if (from == -2) continue;
        if (from == -1) {
          for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) parent[3 * i + j][l] = root.R(i, j);
            parent[9 + i][l] = root.p[i];
          }
          for (int i = 0; i < 6; ++i) parent[12 + i][l] = data.vel[0][i];
        } else {
          const LaneSlot& ps = slots[from];
          const int pl = sm.out_lane[l];
          for (int e = 0; e < 9; ++e) parent[e][l] = ps.R[e][pl];
          for (int i = 0; i < 3; ++i) parent[9 + i][l] = ps.p[i][pl];
          for (int i = 0; i < 6; ++i) parent[12 + i][l] = ps.vel[i][pl];
        }
      }
    const Lane* PR = lanes(parent);
    const Lane* Pp = PR + 9;
    const Lane* Pv = PR + 12;
    const Lane* jR = lanes(sm.jtree_R);
    const Lane* jp = lanes(sm.jtree_p);
    const int* qi = sm.q_index;
    const int* ji = sm.joint;
    const Lane rev = lane(sm.revolute), pri = splat(1.0) - rev;
    const Lane sn = rev * Lane{data.sin_q[ji[0]], data.sin_q[ji[1]], data.sin_q[ji[2]], data.sin_q[ji[3]]};
    const Lane cs = rev * Lane{data.cos_q[ji[0]], data.cos_q[ji[1]], data.cos_q[ji[2]], data.cos_q[ji[3]]} + pri;
    const Lane qj{q[qi[0]], q[qi[1]], q[qi[2]], q[qi[3]]};
    const int* vi = sm.v_index;
    const Lane qd{v[vi[0]], v[vi[1]], v[vi[2]], v[vi[3]]};
    Lane* R = lanes(slot.R);
    Lane* p = lanes(slot.p);
    Lane a[3];
#pragma GCC unroll 3
    for (int i = 0; i < 3; ++i) {
      // Row i of M = P.R jtree.R, the joint frame at q = 0; the joint turns it about its z axis.
      Lane m[3];
#pragma GCC unroll 3
      for (int j = 0; j < 3; ++j) m[j] = PR[3 * i] * jR[j] + PR[3 * i + 1] * jR[3 + j] + PR[3 * i + 2] * jR[6 + j];
      a[i] = m[2];
      R[3 * i] = cs * m[0] + sn * m[1];
      R[3 * i + 1] = cs * m[1] - sn * m[0];
      R[3 * i + 2] = m[2];
      p[i] = PR[3 * i] * jp[0] + PR[3 * i + 1] * jp[1] + PR[3 * i + 2] * jp[2] + Pp[i] + pri * qj * m[2];
    }
    // S = [a; p x a] for a revolute joint about the world axis a, [0; a] for a prismatic one.
    Lane* S = lanes(slot.S);
    S[0] = rev * a[0], S[1] = rev * a[1], S[2] = rev * a[2];
    S[3] = rev * (p[1] * a[2] - p[2] * a[1]) + pri * a[0];
    S[4] = rev * (p[2] * a[0] - p[0] * a[2]) + pri * a[1];
    S[5] = rev * (p[0] * a[1] - p[1] * a[0]) + pri * a[2];
    Lane* vel = lanes(slot.vel);
    for (int i = 0; i < 6; ++i) vel[i] = Pv[i] + S[i] * qd;
    for (int l = 0; l < kLanes; ++l) {
      if (!sm.active[l]) continue;
      const int b = sm.body[l];
      Pose& X = data.oMj[b];
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) X.R(i, j) = slot.R[3 * i + j][l];
        X.p[i] = slot.p[i][l];
      }
      for (int i = 0; i < 6; ++i) data.S[b][i] = slot.S[i][l], data.vel[b][i] = slot.vel[i][l];
    }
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

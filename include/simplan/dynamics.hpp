#pragma once
// Rigid-body algorithms as free functions over (Model, Data), after Featherstone's "Rigid Body
// Dynamics Algorithms" (2008). Each writes named fields of Data and returns the main one.
// None allocates once Data is built.
//
// All spatial quantities in Data are world-frame spatial vectors at the world origin (spatial.hpp).
// q and v follow the layout in model.hpp. External forces `fext` are one world-frame spatial force
// per body (moment about the world origin; pointForce() builds one from a point force).
#include <vector>

#include "simplan/model.hpp"

namespace simplan {

namespace detail {

// The kinematics and ABA run up to four bodies at once, one per SIMD lane (src/dynamics/lanes.hpp).
// The tree is cut into unbranched chains; a slot holds the k-th body from the tip of up to four
// chains that do not depend on each other, so that a body's parent is, in most lanes, the same lane
// of the next slot. Backward passes run the slots in order, forward passes in reverse.
constexpr int kLanes = 4;

struct alignas(32) LaneSlot {
  double R[9][kLanes], p[3][kLanes];  // joint frame in world (R row-major), as oMj
  double vel[6][kLanes];              // spatial velocity
  double S[6][kLanes];                // joint axis
  double IA[21][kLanes];              // articulated inertia, lower triangle row by row
  double pA[6][kLanes];               // articulated bias force
  double c[6][kLanes];                // velocity-product acceleration
  double U[6][kLanes];                // IA S
  double acc[6][kLanes];              // spatial acceleration (with the gravity offset)
  double Dinv[kLanes], u[kLanes];
};

// What a slot holds, fixed by the model. Idle lanes repeat an active lane's body and pass nothing on.
struct alignas(32) LaneSlotModel {
  double jtree_R[9][kLanes] = {}, jtree_p[3][kLanes] = {};  // Body::jtree, R row-major
  double mass[kLanes] = {}, jcom[3][kLanes] = {}, jinertia[6][kLanes] = {};  // 00 01 02 11 12 22
  double armature[kLanes] = {};
  double revolute[kLanes] = {};  // 1 for a revolute joint, 0 for a prismatic one
  double cont[kLanes] = {};      // 1 where the parent is the same lane of the next slot
  int body[kLanes] = {};
  int joint[kLanes] = {};
  int q_index[kLanes] = {}, v_index[kLanes] = {};
  char active[kLanes] = {};      // whether the lane holds a body
  bool any_cont = false;         // whether any lane goes on in the next slot
  bool any_out = false;          // whether any lane is a chain's top
  // A chain's top's parent: its slot and lane, slot -1 for the root; -2 where the lane has its
  // parent in the next slot, or is idle.
  int out_slot[kLanes] = {}, out_lane[kLanes] = {};
};

std::vector<LaneSlotModel> laneSchedule(const Model& model);

}  // namespace detail

struct Data {
  explicit Data(const Model& model);

  // forwardKinematics writes oMb; every algorithm writes oMj, S and (given v) vel.
  std::vector<Pose> oMb;  // (nbody) body (URDF link) frame in world
  std::vector<Pose> oMj;  // (nbody) joint frame in world (Body::jQ; for the root, the root frame)
  std::vector<Vec6> S;    // (nbody) joint motion axis of each body's joint, world frame (root: unused)
  std::vector<double> sin_q, cos_q;  // (nj) of the joint values (prismatic entries unused)
  std::vector<Vec6> vel;  // (nbody) spatial velocity
  Mat6 S_root;            // (6 x 6) maps root-frame base velocity to world frame (floating base)

  // aba / rnea / crba scratch and results
  std::vector<Mat6> I;   // (nbody) body inertia in world frame
  std::vector<Vec6> acc; // (nbody) rnea's spatial accelerations; aba's root acceleration in acc[0]
                         // (both with the gravity offset, see aba.cpp)
  std::vector<Vec6> f;   // (nbody) rnea body forces / crba composite columns
  std::vector<Mat6> Ic;  // (nbody) composite inertia (crba)
  Mat6 root_IA;          // aba: the root's articulated inertia and bias force (the other bodies'
  Vec6 root_pA;          // are in lane_slots)
  std::vector<detail::LaneSlotModel> lane_schedule;  // the lanes (above)
  std::vector<detail::LaneSlot> lane_slots;

  VecX qdd;  // (nv) aba result
  VecX tau;  // (nv) rnea result
  MatX M;    // (nv x nv) crba result (full symmetric)

  Vec3 com = Vec3::Zero();  // centerOfMass result (world)
  double mass = 0;
  Vec6 momentum = Vec6::Zero();  // [angular about the world origin; linear], world frame
};

// Poses of every body (and S) from q; the second overload adds spatial velocities from v.
void forwardKinematics(const Model& model, Data& data, const VecX& q);
void forwardKinematics(const Model& model, Data& data, const VecX& q, const VecX& v);

// World pose of a URDF link frame after forwardKinematics.
Pose framePose(const Model& model, const Data& data, int frame);

// Articulated-body algorithm: qdd from M(q) qdd + h(q, v) = tau + J^T fext. Joint armature enters M;
// damping does not (pass it in tau). With a floating base the first 6 entries of tau are the
// root-frame wrench [force; moment] on the root, normally zero.
const VecX& aba(const Model& model, Data& data, const VecX& q, const VecX& v, const VecX& tau,
                const std::vector<Vec6>* fext = nullptr);

// Recursive Newton-Euler: tau = M(q) a + h(q, v) - J^T fext (armature included).
const VecX& rnea(const Model& model, Data& data, const VecX& q, const VecX& v, const VecX& a,
                 const std::vector<Vec6>* fext = nullptr);

// Composite-rigid-body algorithm: the joint-space mass matrix M(q) (armature included).
const MatX& crba(const Model& model, Data& data, const VecX& q);

// Total mass and centre of mass (world) at q.
const Vec3& centerOfMass(const Model& model, Data& data, const VecX& q);

// Spatial momentum at the world origin at (q, v).
const Vec6& momentum(const Model& model, Data& data, const VecX& q, const VecX& v);

// Kinetic energy 0.5 v^T M v (armature included) and gravitational potential energy.
double kineticEnergy(const Model& model, Data& data, const VecX& q, const VecX& v);
double potentialEnergy(const Model& model, Data& data, const VecX& q);

// q (+) v dt: the root moves by its root-frame twist (position and orientation integrated
// separately, orientation by the exponential map), joints by v dt. The quaternion stays normalised.
void integrate(const Model& model, const VecX& q, const VecX& v, double dt, VecX& q_out);

}  // namespace simplan

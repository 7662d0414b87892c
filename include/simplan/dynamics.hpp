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
  std::vector<Mat6> IA;  // (nbody) articulated-body inertia
  std::vector<Vec6> pA;  // (nbody) articulated bias force
  std::vector<Vec6> U;   // (nbody) IA * S
  std::vector<Vec6> c;   // (nbody) velocity-product acceleration
  std::vector<Vec6> acc; // (nbody) spatial acceleration (with the gravity offset, see aba.cpp)
  std::vector<Vec6> f;   // (nbody) rnea body forces / crba composite columns
  std::vector<double> D, u;  // (nbody)
  std::vector<Mat6> Ic;  // (nbody) composite inertia (crba)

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

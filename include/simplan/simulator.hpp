#pragma once
// The simulator (the reference's Algorithm 2): PD position control, linear compliant contact per
// vertex with a friction anchor, floating-base forward dynamics, semi-implicit Euler.
//
// Simulator is immutable (model, environment, options, derived tables) and shared read-only by
// every thread; each rollout owns a SimData. step() allocates nothing.
//
// Time stepping, per step of dt:
//   1. kinematics at (q, v): joint frames and spatial velocities of all bodies;
//   2. contact forces of every vertex below an environment surface, for bodies whose joint-frame
//      bounding box reaches a plane or whose bounding sphere reaches a static box (the others are
//      skipped whole, their anchors forgotten);
//   3. PD torques tau = Kp (q_d - q) - Kd qdot, clamped at each joint's effort limit, and each
//      joint's hard stop where it is past its position limits (Joint::limit_kp);
//   4. ABA with the contact forces as external forces;
//   5. v += dt qdd, then q moves by v dt (semi-implicit Euler).
// The PD terms are implicit in v (options.implicit_pd): with v+ = v + dt qdd the joint torque is
// Kp (q_d - q - dt v+) - Kd v+, whose v+ part moves to the left-hand side as an extra diagonal
// term dt (Kd + dt Kp) of the mass matrix, like an armature. It is what keeps life-size gains on
// light joints stable at 1 ms. A joint whose torque is clamped is explicit in that step.
// Contact damping is implicit the same way, per body: the dampers of a body's contact vertices sum to
// a 6x6 matrix C (velocity to spatial force), and f = -C (v + dt a) puts dt C beside the body's inertia
// in ABA. Explicit contact damping would bound kd by m/dt of the lightest touching link (a 2 kg foot
// on 20 vertices: 100 N s/m per vertex), far too little to damp a robot rocking on its soles.
#include <array>
#include <string>
#include <vector>

#include "simplan/dynamics.hpp"
#include "simplan/model.hpp"
#include "simplan/self_collision.hpp"

namespace simplan {

// Solid half-space {x : n.x <= offset}; its surface is n.x = offset, n a unit outward normal.
struct Plane {
  Vec3 normal = Vec3::UnitZ();
  double offset = 0;
};

// A static solid box.
struct StaticBox {
  Pose pose;                       // box frame in world; the box is centred at its origin
  Vec3 half_extents = Vec3::Ones();
};

struct Environment {
  std::vector<Plane> planes;
  std::vector<StaticBox> boxes;
  static Environment flatGround() { return Environment{{Plane{}}, {}}; }
};

enum class AnchorMode {
  Reset,  // a sliding vertex's anchor moves to where the vertex is (the reference's Algorithm 2)
  Drag,   // the anchor is dragged behind the vertex at the distance where the spring force is mu f_n
};

struct SimOptions {
  double dt = 1e-3;                        // time step [s]
  AnchorMode anchor = AnchorMode::Reset;   // what a sliding vertex does to its anchor
  bool implicit_pd = true;                 // PD (and joint damping) implicit in the new velocity
  // Check self-collision every N steps (0: never). A check costs about two steps on humanoid32, so
  // the default looks every 10 ms; Sensors::self_collisions holds the last check's count.
  int self_collision_every = 10;
  // Smoothing length [m] of the smoothed contact law (stage 2 differentiates rollouts by finite
  // differences, which the exact law's switches would defeat); 0: the exact law. With eps > 0 the
  // normal force is softplus-smoothed in depth and force (never pulling), the damper is gated by a
  // sigmoid of depth / eps, the friction cap mu f_n is a smooth minimum over an anchor stretch of
  // eps, and the anchor is dragged continuously so that its spring carries the capped force. It
  // approaches the exact law with AnchorMode::Drag as eps -> 0, and acts up to 8 eps above a surface.
  // The servos' effort clamp becomes a smooth minimum too (over 5% of the limit).
  double contact_smoothing = 0;
  // Returns "" when valid, else why not.
  std::string validate() const;
};

// Readings written by every step, for the state at the start of that step.
struct Sensors {
  std::array<Vec6, 2> foot_wrench{Vec6::Zero(), Vec6::Zero()};  // left, right: [force; moment] in the foot frame
  VecX tau;            // (nv) joint torques applied by the PD servos (root entries 0)
  int clamped = 0;     // joints whose torque was clamped at the effort limit
  Vec3 root_position = Vec3::Zero();
  Vec3 root_rotation = Vec3::Zero();  // rotation vector (axis * angle) of the root frame
  Vec3 imu_gyro = Vec3::Zero();       // root angular velocity, root frame
  Vec3 imu_accel = Vec3::Zero();      // root-origin proper acceleration (gravity included), root frame
  int touching = 0, sticking = 0, sliding = 0;  // vertices below a surface, of which held or slipping
  int env_collisions = 0;   // vertices of the collision-checked links below a surface
  double env_collision_depth = 0;  // their summed depth [m] (smoothed under contact_smoothing)
  int self_collisions = 0;  // body pairs whose hulls intersect, at the last check
  // The magnitudes of the touching bodies' contact forces, summed (springs and friction; the implicit
  // damping is not in it) [N]: what tells a diverged contact from a hard landing.
  double contact_force = 0;
};

class Simulator {
 public:
  // Keeps a reference to `model`, which must outlive the Simulator; throws Error on bad options or
  // environment.
  Simulator(const Model& model, Environment env, SimOptions options = {});
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  const Model& model() const { return model_; }
  const Environment& environment() const { return env_; }
  const SimOptions& options() const { return options_; }

  // Per vertex: 1 if it belongs to a link whose ground contact counts as a collision.
  const std::vector<char>& envCollisionVertex() const { return env_collision_vertex_; }
  // Frames of the feet (Model::left_foot, right_foot) and the bodies carrying them, or -1.
  int footBody(int side) const { return foot_body_[side]; }
  // Where ABA's lanes hold a body's acceleration (slot -1: the root's, Data::acc[0]).
  struct Lane {
    int slot = -1, lane = 0;
  };
  const Lane& bodyLane(int body) const { return body_lane_[body]; }
  // Model::jvertices as three coordinate arrays (axis 0, 1, 2), so that the plane test of a cluster's
  // vertices runs as vector arithmetic.
  const double* jvertexAxis(int axis) const { return jvertex_axis_[axis].data(); }
  // Bounding boxes, in the joint frame, of each body's vertices and of each vertex cluster's
  // (Model::clusters). Vertices sampled on a face make flat clusters, for which a box rejects far
  // more than a sphere does. The cluster boxes are kept as six arrays (centre x, y, z, half x, y, z),
  // padded by four entries, so that four clusters are tested against the planes at once.
  struct Box {
    Vec3 center = Vec3::Zero();
    Vec3 half = Vec3::Zero();  // half extents
  };
  const std::vector<Box>& bodyBoxes() const { return body_box_; }
  const double* clusterBoxAxis(int k) const { return cluster_box_axis_[k].data(); }
  // Body pairs checked for self-collision: non-adjacent, not in the overlay's ignore list, and not
  // already intersecting at the neutral posture.
  const SelfCollisionPairs& selfCollisionPairs() const { return self_pairs_; }

 private:
  const Model& model_;
  Environment env_;
  SimOptions options_;
  std::vector<char> env_collision_vertex_;
  std::array<int, 2> foot_body_{-1, -1};
  std::vector<Lane> body_lane_;
  std::array<std::vector<double>, 3> jvertex_axis_;
  std::vector<Box> body_box_;
  std::array<std::vector<double>, 6> cluster_box_axis_;
  SelfCollisionPairs self_pairs_;
};

// One rollout's state and scratch, sized once for its Simulator.
struct SimData {
  explicit SimData(const Simulator& sim);

  VecX q, v;        // (nq), (nv)
  double time = 0;
  long steps = 0;
  Data dyn;         // dynamics scratch
  std::vector<Vec3> anchor;    // (nvertex) friction anchor, valid where anchored
  std::vector<char> anchored;  // (nvertex)
  std::vector<char> body_touching;  // (nbody) some vertex of the body was below a surface last step
  std::vector<char> cluster_touching;  // (nclusters) likewise per vertex cluster
  std::vector<Vec6> fext;      // (nbody) contact forces, world-frame spatial
  std::vector<Mat6> damping_dtC;  // (nbody) dt x contact damping matrix, taken implicitly (simulator.cpp)
  // (nbody) per touching body, for the friction cone check after the solve: sums over its vertices
  // that press, from which the rare body that passes the cone rebuilds its friction wrench (the
  // contact wrench less the normal forces') and its tangential dampers.
  struct BodyFriction {
    Vec3 fn_x = Vec3::Zero();     // sum of f_n x (explicit normal forces, world frame)
    Vec3 normal = Vec3::UnitZ();  // the surface normal of its vertices
    double mu_fn = 0, fn = 0;     // sums of mu f_n and f_n
    double a0 = 0;                // the isotropic dampers a_i: sum of a_i, a_i x_i, a_i x_i x_i^T
    Vec3 a1 = Vec3::Zero();
    std::array<double, 6> a2{};   // xx, xy, xz, yy, yz, zz
    bool one_normal = false, have_normal = false;
  };
  std::vector<BodyFriction> friction;
  VecX tau;                    // (nv) scratch: explicit joint torques
  VecX extra_diag;             // (nj) scratch: implicit PD, stop and damping diagonal
  std::vector<char> servo_implicit;  // (nj) scratch: the servo was implicit (not clamped) this step
  Sensors sensors;
};

// Sets the state and forgets every anchor.
void reset(const Simulator& sim, SimData& d, const VecX& q, const VecX& v);

// Advances one step toward the joint targets q_desired (nj). Mimic joints follow their master's target.
void step(const Simulator& sim, SimData& d, const VecX& q_desired);

// Root height at which the lowest contact vertex of posture q (root orientation as in q) touches z = 0.
double groundedRootHeight(const Model& model, const VecX& q);

// The configuration with joint values `joints` (nj) and, for a floating base, the root pitched by
// `pitch` about y and placed above the origin so that its lowest contact vertex is `clearance` above
// z = 0.
VecX configurationOnGround(const Model& model, const VecX& joints, double pitch = 0, double clearance = 0);

}  // namespace simplan

#pragma once
// The robot model: an immutable description shared read-only by every thread and rollout.
//
// Bodies are the rigid bodies that remain after every fixed URDF joint is merged into its parent;
// body 0 is the root. Every other body hangs from its parent by exactly one 1-DoF joint, and joint j
// belongs to body j + 1, so bodies and joints share one depth-first order (URDF file order among
// siblings): a body's parent always has a smaller index.
//
// Generalized coordinates. Floating base (the default):
//   q = [ p (3, world position of the root frame), quat (4, x y z w, root orientation), joint values (nj) ]
//   v = [ linear velocity of the root-frame origin (3), angular velocity (3), joint rates (nj) ]
//   with both root velocity parts expressed in the ROOT frame (Pinocchio's free-flyer convention).
//   The root entries of a derivative of v (qdd) are the time derivatives of those root-frame components.
// Fixed base: q = joint values, v = joint rates; the root frame sits at the world origin.
#include <map>
#include <string>
#include <vector>

#include "simplan/geometry.hpp"
#include "simplan/spatial.hpp"

namespace simplan {

enum class JointType { Revolute, Continuous, Prismatic };
const char* toString(JointType t);

struct Joint {
  std::string name;
  JointType type = JointType::Revolute;
  int body = -1;     // the child body this joint moves
  int q_index = -1;  // into q
  int v_index = -1;  // into v
  // From the URDF. Unlimited position (continuous joints) is +-inf; an absent or zero velocity or
  // effort limit is +inf: URDF writes 0 where it means "not given".
  double lower = 0, upper = 0;
  double velocity_limit = 0, effort_limit = 0;
  // From the robot overlay (0 unless set there).
  double armature = 0;  // reflected rotor inertia added to the joint's diagonal of M
  double damping = 0;   // viscous friction: tau_damping = -damping * qdot
  double kp = 0, kd = 0;  // position-control gains
  // The hard stop at [lower, upper]: a one-sided spring and damper that push the joint back into its
  // range and never pull, beyond the servo's effort clamp (the structure carries it, not the motor).
  // Without it a load past the effort limit bends a joint anywhere, as a kneeling robot's toes bend
  // its ankle, and a motion planned so fails on any robot or engine with stops. The loader sets
  // 10 kp and sqrt(10) kd unless the overlay gives them (the servo's damping ratio at ten times its
  // stiffness); 0 and 0: no stop.
  double limit_kp = 0, limit_kd = 0;
  // Encoder reading minus true angle, as the robot's calibration knows it: the servo closes its loop
  // on q + encoder_offset, so a joint holds q_d - encoder_offset. A fitted overlay (simplan identify
  // --robot-out) carries the fitted offsets here, so that a plan on it compensates them.
  double encoder_offset = 0;
  // URDF <mimic>: kept as an independent DoF in the dynamics (as MuJoCo does); controllers set its
  // target to multiplier * target(mimic_of) + offset.
  int mimic_of = -1;
  double mimic_multiplier = 1, mimic_offset = 0;
  // Left/right mirror map from the overlay: q_mirror[mirror] = mirror_sign * q[this]. A joint on the
  // plane of symmetry mirrors onto itself.
  int mirror = -1;
  double mirror_sign = 1;
};

// A few contact vertices close together: the simulator tests a bound of the cluster before its vertices.
struct VertexCluster {
  int begin = 0, end = 0;          // vertices [begin, end) of one body
  Vec3 center = Vec3::Zero();      // in the body frame
  double radius = 0;
  Vec3 jcenter = Vec3::Zero();     // derived by Model::finalize(): centre in the joint frame
};

struct Body {
  std::string name;  // the URDF link whose frame is this body's frame
  int parent = -1;   // -1 for the root
  int joint = -1;    // index into Model::joints; -1 for the root
  Pose tree;         // the body frame in its parent's frame with the joint at zero
  Vec3 axis = Vec3::UnitZ();  // joint axis, unit, in the body frame
  // Inertia of everything merged into this body, in the body frame.
  double mass = 0;
  Vec3 com = Vec3::Zero();
  Mat3 inertia = Mat3::Zero();  // about com
  // Contact vertices of this body are Model::vertices[vertex_begin, vertex_end).
  int vertex_begin = 0, vertex_end = 0;
  int cluster_begin = 0, cluster_end = 0;  // Model::clusters of this body
  geometry::Sphere bound;     // encloses the vertices (broad phase)
  geometry::ConvexHull hull;  // of the vertices (self-collision)

  // Derived by Model::finalize(): the body seen from its joint frame, whose origin is the body
  // origin and whose z axis is the joint axis. The dynamics work in joint frames because a rotation
  // about z costs 12 multiplications where one about a general axis costs a full 3x3 product.
  Mat3 jQ = Mat3::Identity();  // joint-frame axes in the body frame (jQ e_z = axis)
  Pose jtree;                  // joint frame in the parent's joint frame with the joint at zero
  Vec3 jcom = Vec3::Zero();    // com in the joint frame
  Mat3 jinertia = Mat3::Zero();  // inertia about com in joint-frame axes
  Vec3 jbound_center = Vec3::Zero();  // bound.center in the joint frame
};

// Every URDF link, merged or not, keeps a named frame on the body that carries it.
struct Frame {
  std::string name;
  int body = -1;
  Pose placement;  // the link frame in the body frame
  // Contact vertices its collision geometry gave, before `geometry.max_vertices`, and the largest
  // distance from a dropped one to those kept (0 when none was dropped) [m].
  int geometry_vertices = 0;
  double decimation_coverage = 0;
};

// Defaults serve a robot that has no overlay; a robot's overlay normally sets its own.
struct ContactParams {
  double kp = 2.0e4;   // normal stiffness per vertex [N/m]
  double kd = 5.0e2;   // normal damping per vertex [N s/m]
  double kp_h = 2.0e4; // tangential anchor stiffness [N/m]
  double kd_h = 5.0e2; // tangential damping [N s/m]
  double mu = 0.8;     // Coulomb friction coefficient
};

struct ContactGroup {
  std::string name;
  ContactParams params;
};

// How a body's vertices share its contact stiffness and damping.
//  - Vertex: every vertex is a spring and damper of its own (ContactParams per vertex), so a body's
//    stiffness grows with the number of its vertices that touch: a foot on the two vertices of its
//    toe edge is ten times softer than on the twenty of its sole.
//  - Patch: ContactParams are the body's whole contact patch. Vertex i of the body's touching
//    vertices takes the fraction w_i = d_i / sum_j d_j of them (d: penetration depth), so a patch
//    pressed in evenly by d carries kp d however many vertices it has, a vertex that starts or stops
//    touching (d = 0) changes nothing abruptly, and the body's stiffness never exceeds 2 kp.
enum class ContactLaw { Vertex, Patch };

// What the URDF itself says, counted before any merging: for `simplan info` and for tests.
struct UrdfCounts {
  int links = 0;
  std::map<std::string, int> joints_by_type;  // "revolute", "fixed", ...
  int mimic_joints = 0;
  int collision_geometries = 0;
  double total_mass = 0;
};

struct Model {
  std::string name;
  std::string urdf_path;
  std::string overlay_path;  // empty when none was used
  // Identification parameters whose fitted values this overlay already carries (its `fitted:` map,
  // written by simplan identify --robot-out), by name: a robustness section that takes its ranges
  // from that fit centres them on this model instead of applying the values a second time.
  std::vector<std::pair<std::string, double>> fitted_parameters;

  bool floating_base = true;
  int nq = 0, nv = 0;
  int nbase_q = 0, nbase_v = 0;  // 7 and 6 with a floating base, else 0
  Vec3 gravity = Vec3(0, 0, -9.81);

  std::vector<Body> bodies;    // (nbody)
  std::vector<Joint> joints;   // (nj = nbody - 1)
  std::vector<Frame> frames;   // (number of URDF links)

  // Contact vertices, grouped by body (see Body::vertex_begin), in body-frame coordinates.
  std::vector<Vec3> vertices;    // (nvertex)
  std::vector<int> vertex_body;  // (nvertex)
  std::vector<int> vertex_frame; // (nvertex) the URDF link whose collision geometry made it
  std::vector<int> vertex_group; // (nvertex) index into contact_groups
  std::vector<ContactGroup> contact_groups;  // group 0 is "default"
  ContactLaw contact_law = ContactLaw::Vertex;
  std::vector<Vec3> jvertices;   // (nvertex) derived by finalize(): vertices in their body's joint frame
  std::vector<VertexCluster> clusters;  // grouped by body (Body::cluster_begin)

  // Collision checks for the objective (overlay `collision`). Frames whose vertices below an
  // environment surface count as collisions; empty means the default: every link off the legs
  // (the chains from the root to the feet), or none when the overlay names no feet.
  std::vector<int> env_collision_frames;
  std::vector<std::pair<int, int>> self_collision_ignore;  // body pairs never checked
  double vertex_spacing = 0.04;  // primitive sampling spacing used [m]

  int left_foot = -1, right_foot = -1;  // frame indices from the overlay, or -1

  // Named joint postures from the overlay: (nj) joint values, absent joints 0.
  std::map<std::string, VecX> postures;

  UrdfCounts urdf;
  std::vector<std::string> warnings;

  int nbody() const { return static_cast<int>(bodies.size()); }
  int nj() const { return static_cast<int>(joints.size()); }
  int nvertex() const { return static_cast<int>(vertices.size()); }
  double totalMass() const;
  VecX encoderOffsets() const;  // (nj) every joint's encoder_offset

  // -1 when absent.
  int jointIndex(const std::string& name) const;
  int frameIndex(const std::string& name) const;
  int bodyIndex(const std::string& name) const;

  // Recomputes the derived joint-frame fields of every body; call after editing bodies.
  void finalize();

  // The neutral configuration: root at the origin with identity orientation, every joint at 0
  // (clamped into its limits).
  VecX neutral() const;
};

}  // namespace simplan

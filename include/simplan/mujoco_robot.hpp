#pragma once
// A simplan Model rebuilt in MuJoCo 2.2.2, as an independent peer simulator: the same robot, the
// same PD control law, MuJoCo's own dynamics, collision and contact solver. Used to compare speed
// and behaviour with simplan's simulator and to replay planned motions.
//
// The MuJoCo model is written as MJCF straight from the Model (not from the URDF), so both
// simulators see the very same merged bodies, inertias, joint axes, limits, armature and damping:
//  - one MuJoCo body per simplan body, in simplan's order, placed by Body::tree; each inertia is
//    written in its principal axes (diagonalised here in double precision, so MuJoCo has nothing
//    left to diagonalise with its iterative eigen solver, whose ~1e-9 absolute stop would show as
//    ~1e-6 relative error in the accelerations);
//  - a free joint at the root for a floating base; a fixed base welds the root at the world origin;
//  - one hinge (revolute, continuous) or slide (prismatic) joint per simplan joint, with the Model's
//    armature and damping, and limited="true" with the URDF range when both limits are finite;
//  - contact geometry: per body and contact group, one convex mesh geom whose vertices are the hull
//    of that body's contact vertices of that group (MuJoCo collides meshes through their convex
//    hull anyway), so that a body carrying two groups (a shank with its knee pad) keeps both
//    friction coefficients. A vertex set without volume (a point, a line, a flat patch) becomes
//    small spheres at its hull vertices instead, since MuJoCo rejects a mesh of zero volume. Robot
//    geoms collide only with the ground plane z = 0, never with each other: simplan's simulator
//    has no self-collision in its step either.
//
// Contact itself is MuJoCo's (soft constraints with its default solref/solimp, pyramidal friction
// cones, condim 3); the Model's penalty stiffness and damping have no MuJoCo counterpart and are not
// used. Friction: each robot geom has its group's mu and a higher contact priority than the ground,
// so MuJoCo uses the geom's mu rather than the max of the pair; the ground has the default group's mu.
//
// Control: one <motor> actuator (gear 1) per joint. step() computes simplan's law itself,
//   tau = Kp (q_desired - q) - Kd qdot, clamped to +-effort_limit,
// from the state at the start of the step and writes it to ctrl, so that the control law is exactly
// simplan's (MuJoCo's <position> actuator would be Kp only, with Kd turned into joint damping that
// its Euler integrator treats implicitly, a different discretisation). The Model's joint damping is
// a passive MuJoCo joint damping (MuJoCo's Euler integrator makes it implicit in velocity).
//
// Coordinates follow simplan (model.hpp): q = [p, quat x y z w, joints], v = [root-frame linear
// velocity of the root origin, root-frame angular velocity, joint rates]. MuJoCo's free joint has
// qpos quat w x y z and qvel = [world-frame linear velocity, body-frame angular velocity];
// setState() and getState() convert. Joints are matched to MuJoCo's by name.
//
// Not thread-safe per instance; separate instances may be used from separate threads.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "simplan/model.hpp"
#include "simplan/simulator.hpp"
#include "simplan/spatial.hpp"

// MuJoCo's own declarations (mjmodel.h, mjdata.h), so that including this header does not pull in
// MuJoCo's; code that reads fields of mjModel / mjData includes <mujoco/mujoco.h> itself.
struct mjModel_;
struct mjData_;
typedef struct mjModel_ mjModel;
typedef struct mjData_ mjData;

namespace simplan {

struct MujocoOptions {
  // MuJoCo's timestep [s] (mjOption::timestep); the integrator is MuJoCo's default semi-implicit Euler.
  double dt = 1e-3;
  // Robot-ground contacts; when false MuJoCo's contact stage is disabled (mjDSBL_CONTACT) but the
  // geoms are still built, so a caller may switch contacts back on through model()->opt.
  bool contacts = true;
  // One motor per joint driven by step(q_desired) with simplan's PD law; when false the model has
  // no actuators and only step() (unactuated) is available.
  bool pd_actuators = true;
  // A ground plane at z = 0 whose friction is the mu of the Model's default contact group
  // (contact_groups[0]).
  bool ground = true;
  // When set, the environment's solid planes and static boxes replace `ground` (a problem's
  // environment, for replays). Their friction is the default group's mu, as the ground's: simplan's
  // environment has no friction of its own, each contact takes its robot vertex's group mu.
  std::optional<Environment> environment;
  // Radius [m] of the spheres that stand in for contact vertex sets without volume: small, so that
  // the contact point stays within this distance of the vertex.
  double point_radius = 0.005;
  // Sizes of MuJoCo 2.2.2's preallocated constraint rows (<size njmax>) and contacts
  // (<size nconmax>): its defaults are far too small for a humanoid lying on the ground.
  int njmax = 2000;
  int nconmax = 500;
  // Lower bounds MuJoCo's compiler puts on every body's mass [kg] and principal moments [kg m^2]
  // (<compiler boundmass boundinertia>). MuJoCo refuses a moving body below mjMINVAL (1e-15), which
  // simplan accepts (a massless link between two joints, carried by its children or an armature);
  // raising these makes such a model load at the price of slightly different dynamics. 0: exact.
  double bound_mass = 0;
  double bound_inertia = 0;
};

class MujocoRobot {
 public:
  // Builds and compiles the MJCF model of `model` and its data, at the Model's neutral state
  // (forward() done).
  // Throws simplan::Error with MuJoCo's message when MuJoCo refuses the model.
  explicit MujocoRobot(const Model& model, const MujocoOptions& options = {});
  ~MujocoRobot();
  MujocoRobot(const MujocoRobot&) = delete;
  MujocoRobot& operator=(const MujocoRobot&) = delete;
  // A moved-from MujocoRobot may only be destroyed or assigned to.
  MujocoRobot(MujocoRobot&& other) noexcept;
  MujocoRobot& operator=(MujocoRobot&& other) noexcept;

  // The MJCF text that was compiled (for inspection and for writing the model out).
  static std::string mjcf(const Model& model, const MujocoOptions& options = {});

  // Writes (q, v) in simplan's layout into qpos / qvel, nothing else: body poses, contacts and
  // accelerations in data() still describe the previous state until forward() or a step. (Running
  // mj_forward here would renormalise the quaternion in qpos in place, so that getState() would no
  // longer return exactly what was set.) Throws simplan::Error on wrong sizes.
  void setState(const VecX& q, const VecX& v);
  // mj_forward: brings everything in data() (poses, contacts, ncon(), qacc) up to the state.
  void forward();
  // Reads the current state back in simplan's layout (q and v are resized).
  void getState(VecX& q, VecX& v) const;

  // One MuJoCo step under PD control towards q_desired_joints (nj, in simplan's joint order). A
  // mimic joint's target is taken from its leader (mimic_multiplier * target + mimic_offset), as
  // model.hpp asks of controllers. Throws simplan::Error on a wrong size, when the model was built
  // without PD actuators, or when MuJoCo found a bad number in the state and reset it.
  void step(const VecX& q_desired_joints);
  // One MuJoCo step with ctrl and qfrc_applied as they are (zero unless the caller wrote them).
  void step();
  // Last PD torques written to ctrl (nj, simplan's joint order).
  const VecX& jointTorques() const { return tau_; }

  mjModel* model() { return m_.get(); }
  const mjModel* model() const { return m_.get(); }
  mjData* data() { return d_.get(); }
  const mjData* data() const { return d_.get(); }

  // Active contacts found by the last forward() / step() (a step finds them at its start).
  int ncon() const;
  // The root body frame in the world (identity for a fixed base), read from qpos, so that it is
  // current right after setState() too.
  Pose rootPose() const;
  double time() const;

  // Index maps from simplan to MuJoCo: per simplan body its MuJoCo body id, per simplan joint its
  // qpos and dof address; the free joint's qpos / dof address (-1 for a fixed base).
  const std::vector<int>& bodyIds() const { return body_id_; }
  const std::vector<int>& jointQposAdr() const { return qadr_; }
  const std::vector<int>& jointDofAdr() const { return dadr_; }
  int freeQposAdr() const { return free_q_; }
  int freeDofAdr() const { return free_v_; }

  // The pose in the world of simplan body `body` (its body frame, not its joint frame) as of the last
  // forward() / step(): a step leaves the poses of the state at its start, where its contacts were
  // found, so that they go with contactWrench().
  Pose bodyPose(int body) const;
  // Sum of the contact forces the environment exerts on simplan body `body` at the active contacts
  // of the last forward() / step() (mj_contactForce), in world axes, with the moment about the world
  // origin.
  void contactWrench(int body, Vec3& force, Vec3& moment) const;
  // The same on the body that carries `frame`, in the frame's axes with the moment about its origin:
  // [force; moment] as simplan's foot sensors read it (Sensors::foot_wrench).
  Vec6 frameWrench(const Frame& frame) const;

  // What MuJoCo's compiler warned about while loading (empty normally).
  const std::string& loadWarnings() const { return load_warnings_; }

 private:
  void checkMujocoWarnings() const;

  struct DeleteModel {
    void operator()(mjModel* m) const;
  };
  struct DeleteData {
    void operator()(mjData* d) const;
  };
  // m_ before d_: members are destroyed in reverse order, and the data goes first.
  std::unique_ptr<mjModel, DeleteModel> m_;
  std::unique_ptr<mjData, DeleteData> d_;
  int nq_ = 0, nv_ = 0;
  bool floating_ = true;
  bool pd_ = true;
  std::vector<int> body_id_, qadr_, dadr_;
  std::vector<int> q_index_, v_index_;  // per joint, into simplan's q and v
  int free_q_ = -1, free_v_ = -1;
  // Per joint, copied out of the Model so that a MujocoRobot does not keep a reference to it.
  VecX kp_, kd_, effort_;
  std::vector<int> mimic_of_;
  VecX mimic_mult_, mimic_offset_;
  VecX target_, tau_;
  std::string load_warnings_;
};

}  // namespace simplan

#pragma once
// URDF preparation for MuJoCo 2.2.2 used as an independent dynamics oracle.
//
// Independent of simplan's loader on purpose: it reads the URDF with tinyxml2 itself and does its
// own merging in Eigen, so a mistake in simplan's loader cannot hide behind the same mistake here.
//
// Two ways to hand a URDF to MuJoCo:
//  - mergedUrdfForMujoco(): the exact copy. Every fixed joint's child is merged into its parent in
//    double precision (parallel-axis theorem), every remaining inertia is written diagonal with its
//    principal axes as the inertial origin rpy, and everything but links, joints and their
//    kinematic/inertial data is dropped. MuJoCo then has nothing left to fuse or diagonalize with its
//    iterative eigen solver (which stops near 1e-9 absolute, see shared/docs/dependencies.md), so its
//    masses, inertias, poses and axes match the URDF to about 1e-15.
//  - originalUrdfForMujoco(): the original file with only <collision>, <visual> and the <mujoco>
//    block removed (and world + floating joint added for a floating base). MuJoCo fuses the fixed
//    links and diagonalizes the inertias itself, with up to about 5e-5 relative error in the
//    accelerations; this checks the preprocessor's merging against MuJoCo's.
//
// A floating base gets `<link name="world"/>` and a `floating` joint from world to the root: the URDF
// importer of MuJoCo 2.2.2 makes a link named "world" its world body and a floating joint a free
// joint; without them the root is welded to the world (a fixed base).
#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <string>
#include <vector>

namespace simplan::oracle {

struct MergedUrdf {
  std::string xml;   // URDF text for MuJoCo
  std::string root;  // the root link
  // Sum of every <link><inertial><mass> of the original file, in double precision.
  double total_mass = 0;
  // Mass of the root body after merging (what MuJoCo welds to its world body with a fixed base).
  double root_mass = 0;
  int bodies = 0;  // bodies written (root + one per moving joint)
  // Moving bodies (root included with a floating base) whose merged mass or smallest principal
  // inertia is below mjMINVAL: MuJoCo refuses such a model ("mass and inertia of moving bodies
  // must be larger than mjMINVAL"). Empty for a model MuJoCo can load.
  std::vector<std::string> massless_bodies;
  // Largest |R - R(rpy(R))| over the inertial frames written (checked < 1e-13).
  double max_rpy_roundtrip_error = 0;
};

// Throws std::runtime_error with the file and the reason on a URDF it cannot use.
MergedUrdf mergedUrdfForMujoco(const std::string& urdf_path, bool floating_base);

// The original URDF as MuJoCo should see it for the looser check. Throws std::runtime_error.
std::string originalUrdfForMujoco(const std::string& urdf_path, bool floating_base);

// Loads URDF (or MJCF) text into MuJoCo through a virtual file system. Returns nullptr and sets
// *error to MuJoCo's message on failure. Warnings MuJoCo prints while compiling are captured into
// *warnings (when given) instead of reaching stdout.
mjModel* loadMujocoFromString(const std::string& xml, std::string* error,
                              std::string* warnings = nullptr);

// While alive, MuJoCo's warnings go into text() instead of stdout; restores the previous handler.
class MujocoWarningCapture {
 public:
  MujocoWarningCapture();
  ~MujocoWarningCapture();
  MujocoWarningCapture(const MujocoWarningCapture&) = delete;
  MujocoWarningCapture& operator=(const MujocoWarningCapture&) = delete;
  const std::string& text() const;

 private:
  void (*previous_)(const char*);
};

// Helpers exposed for the preprocessor's own checks.
// URDF rpy (fixed-axis roll about x, then pitch about y, then yaw about z): R = Rz Ry Rx.
Eigen::Matrix3d rpyToMatrix(const Eigen::Vector3d& rpy);
// One rpy of a proper rotation (det +1); at pitch = +-pi/2 the yaw is taken as 0.
Eigen::Vector3d matrixToRpy(const Eigen::Matrix3d& R);

}  // namespace simplan::oracle

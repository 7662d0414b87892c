#pragma once
// First guesses of a robot overlay from a bare URDF (`simplan init-robot`): mirror pairs, feet,
// servo gains and contact values. Each guess carries the reason it was made, so that the overlay
// can say what it was based on; what cannot be decided is said, never filled with a silent default.
// Model-level code: it reads a model loaded without an overlay and simulates nothing (the command
// checks the written overlay by simulating it).
#include <string>
#include <vector>

#include "simplan/model.hpp"

namespace simplan::init {

// Left/right joint pairs found from the names alone: a name whose tokens (split at '_', '-', '.'
// and at lower-to-upper case changes) contain left/right, l/r or L/R, or start with L/R before a
// capital or digit (LLEG_JOINT0, LF_HAA), paired with the joint whose name has the other side. One
// token says the side: a side word if there is one, else the first such token (in l_hip_r the
// second r is the roll axis). Both names must be joints of the model.
struct MirrorPair {
  std::string left, right;
};
std::vector<MirrorPair> mirrorPairsByName(const Model& model);
// The same name with its side swapped, or "" when the name has no side.
std::string otherSide(const std::string& name);

// The two links that stand on the ground: with the robot in its zero posture, its lowest vertex on
// flat ground, the links whose vertices lie within `tolerance` of the lowest one, one on each side of
// the root's x-z plane (left: +y). `left`/`right` are frame indices, -1 when undecided, and `why`
// says what was found either way.
// `standing` lists every link found within the tolerance (a quadruped's four feet, a foot and the
// adapter above it), which is what the gains below take for legs.
struct Feet {
  int left = -1, right = -1;
  std::vector<int> standing;
  std::string why;
};
Feet findFeet(const Model& model, double tolerance = 0.01);

// Servo gains for position control under PD hold, for every moving joint:
//   kp = max(factor * m g l, I (2 pi f_min)^2)
// where m g l is the largest gravity torque per radian the joint meets standing: for a joint on a
// chain from the root to a standing link (a leg), the weight of the robot above both legs' joints at that depth
// (everything but the joint's subtree and, on a biped, its counterpart's on the other leg) times the distance to
// that part's centre of mass; for any other joint, its subtree's weight times the distance to the
// subtree's centre of mass. I is the joint's diagonal of the joint-space
// inertia at the zero posture (with the armature), f_min the lowest natural frequency allowed.
//   kd = 2 zeta sqrt(kp (I + I_c)): critically damped at zeta = 1, where I_c, for a revolute leg
// joint, is the part it carries (as above) taken as a point mass at that part's centre of mass,
// m r^2 with r its distance from the joint axis; 0 for any other joint.
// `factor` (a safety margin over gravity) covers the leg joints acting in series: with 3 joints in a
// leg and both legs carrying the weight, a factor of 1.5 only just holds the robot up.
// Armature: a joint whose URDF gives none (URDF has no field for it) gets `armature_per_30kg`
// times the robot's mass over 30 kg, standing in for a servo's reflected rotor inertia (a 1e-5 kg m^2
// rotor geared 30:1 is 0.009; bigger robots have bigger drives). It also keeps light links stable at
// 1 ms: the contact stiffness is sized by the robot's weight, so a hand meeting it is a stiff spring
// on a tiny inertia without it (ATLAS's wrist, 5e-4 kg m^2, blew up in a fall at 0.01 kg m^2 and
// held at 0.05). Scaled with the mass, the ratio of the two stays the same on every robot.
struct GainOptions {
  double factor = 6;
  double armature_per_30kg = 0.01;  // [kg m^2]
  double armature = 0;              // [kg m^2] the servos' own, when known; replaces the floor above
  double min_frequency = 5;  // [Hz]
  double zeta = 1;
  // A servo closes its loop once per step dt, so its PD is explicit there: semi-implicit Euler on
  // I q'' = -kp q - kd q' is stable for a + 2 b < 4 (a = kp dt^2 / I, b = kd dt / I), with I the
  // inertia the joint meets with every other joint and the root free (the least it can meet); for
  // the coupled robot, the largest generalized eigenvalue of (dt^2 Kp + 2 dt Kd, M) below 4. kd is
  // held so that it stays below 4 `servo_margin`: the damping a standing leg's carried body asks for
  // can exceed the bound many times, and MuJoCo (explicit PD) and a real servo at dt then chatter
  // and fall where simplan's implicit PD does not.
  double dt = 1e-3;            // [s] the servo period
  double servo_margin = 0.5;
};
struct Gains {
  double kp = 0, kd = 0;
  double gravity_stiffness = 0;  // m g l [N m/rad]
  double inertia = 0;            // I [kg m^2], the armature included
  double carried_inertia = 0;    // I_c [kg m^2]: what a leg joint swings standing, beside I
  double armature = 0;           // to add to the model's [kg m^2]
  double free_inertia = 0;       // [kg m^2] what the joint meets with every other joint and the root free
  double kd_wanted = 0;          // kd before the servo bound; kd < kd_wanted where it held kd
  bool on_leg = false;           // on a chain from the root to a foot
};
// Every joint's gains, and what the servo bound came to for the robot as a whole.
struct ServoGains {
  std::vector<Gains> joints;  // (nj)
  double servo_mode = 0;      // the largest mode of (dt^2 Kp + 2 dt Kd, M); stable below 4
  double dt = 0;              // [s] the servo period it was taken at (GainOptions::dt)
};
ServoGains servoGains(const Model& model, const Feet& feet, const GainOptions& options = {});

}  // namespace simplan::init

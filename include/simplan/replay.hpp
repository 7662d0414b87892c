#pragma once
// Replaying a planned motion in MuJoCo, an independent physics engine (simplan replay; format:
// docs/formats.md): the same robot (MujocoRobot), the problem's environment and time step, the same
// PD law and effort limits, the same settled start state and the same joint targets, but MuJoCo's
// own dynamics, collision detection and soft-constraint contact with its default solver. simplan's
// own rollout runs alongside, step for step, so that both engines' signals can be compared the way
// the reference compared simulation with the real robot (root attitude, joint tracking, foot
// forces).
//
// A replay judges each engine the same way:
//   fell     at some step the root left the hard limits the objective enforces (per axis, around the
//            straight path from the start pose to the goal pose on the motion's time warp), or its
//            height dropped below `fall_height_fraction` of that path's height (the hard position
//            limit, 1 m by default, does not catch a humanoid lying down), or the engine diverged;
//   reached  not fallen, and at the end the root lies within the problem's soft limits of the goal
//            (largest per-axis position error and rotation-vector component).
#include <functional>
#include <string>
#include <vector>

#include "simplan/objective.hpp"

namespace simplan {

struct ReplayOptions {
  int record_every = 1;              // replay.csv keeps every N-th step
  double fall_height_fraction = 0.5; // see `fell` above
};

// Joint targets per step: fills qd (nj) for step k at time t = k dt.
using TargetFunction = std::function<void(long k, double t, VecX& qd)>;

struct EngineReplay {
  bool reached = false;
  bool fell = false;
  std::string fall_reason;  // empty unless fell
  double fall_time = -1;    // [s], -1 unless fell
  bool diverged = false;    // the engine's state became unusable; its signals end there
  double root_distance = 0, root_rotation = 0;  // at the end, from the goal: largest per-axis [m], [rad]
  Vec3 root_position = Vec3::Zero(), root_rotation_vector = Vec3::Zero();  // at the end
  double root_speed = 0, root_angular_speed = 0;  // at the end [m/s], [rad/s]
  double tracking_rms = 0, tracking_max = 0;      // q_d - q over joints and steps [rad]
  double min_root_height = 0;                     // [m]
};

// max |x| and sqrt(mean x^2) of a difference over the steps (and joints).
struct Difference {
  double max = 0, rms = 0;
};

struct ReplayResult {
  double t_m = 0;       // the motion's duration (the reference path's time warp)
  // simplan's own objective of the motion (replayGeneInMujoco only; have_terms says so)
  bool have_terms = false;
  RolloutTerms terms;
  double dt = 0;
  long steps = 0;
  double duration = 0;  // steps x dt
  EngineReplay simplan, mujoco;
  // MuJoCo minus simplan: root position (distance), root attitude (angle of the relative rotation)
  // and its roll, pitch and yaw, joint angles (over every joint), tracking error, each foot's force
  // (norm of the difference of the force vectors, foot frame).
  Difference root_position, root_attitude, roll, pitch, yaw, joint_angle, tracking_error, lfoot_force, rfoot_force;
  std::vector<double> joint_max_difference;  // (nj) max |q_mujoco - q_simplan| per joint
  // replay.csv (docs/formats.md)
  std::vector<std::string> columns;
  std::vector<double> rows;  // row-major
};

// Replays `targets` for `steps` steps from objective.startQ() / startV() in both engines; t_m is the
// motion's duration, for the reference path of the fall check. Throws Error when MuJoCo refuses the
// model.
ReplayResult replayInMujoco(const MotionObjective& objective, const TargetFunction& targets, double t_m, long steps,
                            const ReplayOptions& options = {});

// The planned motion of a gene: its trajectory for as long as simplan's rollout of it lasted (the
// objective's settle rule), or t_m + settle_time when that rollout stopped at a hard limit.
ReplayResult replayGeneInMujoco(const MotionObjective& objective, const VecX& gene, const ReplayOptions& options = {});

// simplan alone: `objective`'s own rollout of a gene (its model, latency, offsets and start anchors)
// for `steps` steps, judged as a replay judges an engine.
EngineReplay judgeGene(const MotionObjective& objective, const VecX& gene, long steps, SimData& d,
                       const ReplayOptions& options = {});

// replay.csv and replay.json into dir (created), atomically. `info` is merged into the JSON's top level.
void writeReplay(const MotionObjective& objective, const ReplayResult& result, const std::string& dir,
                 const std::string& info_json = "{}");

}  // namespace simplan

#pragma once
// A motion problem, as scripted in a YAML file (format and defaults: docs/problems.md): the robot,
// its environment, where the motion starts and what it must reach, the search space, the objective's
// weights and limits (the reference's Tables II and III by default) and the search's settings.
// Every key is checked: an unknown key, a wrong type or a joint the robot lacks is an Error naming
// the file, the line and the key.
#include <optional>
#include <string>
#include <vector>

#include "simplan/model.hpp"
#include "simplan/robustness.hpp"
#include "simplan/simulator.hpp"
#include "simplan/trajectory.hpp"

namespace simplan {

// A soft and a hard maximum of |value| (the reference's v- and v+).
struct Limit {
  double soft = 0, hard = 0;
};

// How a limit penalty (P_f, P_e) is taken over the motion: the reference's Eq. 4 does not say.
enum class PenaltyAccumulation {
  Worst,     // the largest value reached at any step (default: one bad instant is one bad instant)
  Integral,  // the time integral over the motion divided by its length (the mean over time)
};

struct ObjectiveParams {
  // Table II.
  double w_t = 10, w_e = 1;
  double W_t = 1e6, W_r = 1e6, W_f = 1e3, W_e = 1e6, W_c = 1e6;
  // Table III.
  Limit root_position{0.1, 1.0};              // [m] per axis, from the goal
  Limit root_rotation{0.2, 0.5 * 3.14159265358979323846};  // [rad] per rotation-vector component
  Limit foot_force{2000, 4000};               // [N] per component, each foot
  Limit foot_moment{50, 100};                 // [N m] per component, each foot
  Limit joint_torque{300, 600};               // [N m] per joint
  Limit joint_velocity{3.14159265358979323846, 2 * 3.14159265358979323846};  // [rad/s] per joint
  double collision_hard = 100;                // P_c+: the rollout stops once the count exceeds it
  // At rest at the end (added to P_r; docs/objective.md): the root's speed and angular speed when
  // the rollout ends. Without them a motion that is still tipping over when the settle time runs out
  // passes the goal check.
  Limit rest_speed{0.02, 0.2};                // [m/s]
  Limit rest_angular_speed{0.05, 0.5};        // [rad/s]
  PenaltyAccumulation accumulation = PenaltyAccumulation::Worst;
  // P_t of a rollout stopped at t: the reference's time not run, t_end - t, or that time as a
  // fraction of t_end. The time favours the shortest t_m among rollouts that stop at the same phase
  // of their motion (t_end - phi t_m = (1 - phi) t_m + settle), i.e. the most violent motions, while
  // no rollout is feasible yet; the fraction does not.
  bool stop_penalty_fraction = false;
  double feasible_below = 1000;               // the reference's criterion on 1/S + P
};

struct SearchSpace {
  int control_postures = 3;                     // M; the first is the start, the last the goal
  Interpolation interpolation = Interpolation::Lagrange;
  std::vector<std::string> joint_patterns{"*"}; // joints whose inner control postures are genes
  bool symmetric = false;                       // genes for one side only, through the mirror map
  double duration_min = 1, duration_max = 5;    // t_m range [s]
  double settle_time = 1;                       // the goal posture is held at least this long after t_m [s]
  // ... and longer, up to settle_max_time, until the root has been at rest (below the objective's soft
  // rest limits) for rest_window seconds: the goal is judged on where the robot comes to rest.
  double settle_max_time = 3;                   // [s] after t_m
  double rest_window = 0.2;                     // [s]
  // Per joint-name pattern, a narrower gene range than the joint's limits [rad or m].
  struct Range {
    std::string pattern;
    double lower, upper;
    int line;
  };
  std::vector<Range> ranges;
};

struct SearchSettings {
  std::string algorithm = "paper-ea";
  unsigned long long seed = 1;
  int population = 0;            // 0: the algorithm's default
  int population_line = 0;       // of search.population in the file, for messages (0: not given)
  long budget_rollouts = 0;      // 0: unlimited
  double budget_seconds = 0;     // 0: unlimited
  int stagnation_generations = 30;  // stop when the best has not improved by `stagnation_tolerance`
  double stagnation_tolerance = 1e-6;  // relative
};

// Stage 2 (Ipopt on smoothed rollouts; docs/refine.md).
struct RefineSettings {
  // The best K distinct genes of stage 1 are refined. 1: the trust regions keep a gene near its basin,
  // so the rounds do more for the best one than for the runner-ups.
  int seeds = 1;
  // Contact smoothing length [m] of the smoothed rollouts. 0.1 mm: at 2 mm a feasible sit-down falls
  // flat in the smoothed simulator; at 0.1 mm its root ends within 3 mm of the exact one.
  double smoothing = 1e-4;
  // Each Ipopt solve moves each gene at most this far from the current gene (unit box); a step the
  // exact re-check rejects halves it, an accepted one doubles it up to trust_region_max. Starting at
  // 0.01: at 0.05 Ipopt's first sit-down step self-collides in the exact simulator; once steps are
  // accepted, a stage-1 gene's way down is wider (docs/refine.md).
  double trust_region = 0.01;
  double trust_region_max = 0.08;  // an accepted round grows the box to at most this (never shrinks it)
  // Short solves, each re-checked in the exact simulator, so that the box adapts about three times as
  // often as with 30 iterations (docs/refine.md compares the two on the same stage-1 genes).
  int rounds = 40;               // Ipopt solves per seed, at most
  int max_iterations = 10;       // per solve
  double sharpness = 50;         // beta of the smooth excess softplus(beta (r - 1)) / beta
  double fd_step = 1e-3;         // finite-difference step in the unit gene box
  bool central = true;
  double tolerance = 1e-4;
  double max_seconds = 0;        // per seed; 0: none
};

struct Problem {
  std::string path;        // the YAML file
  std::string robot_path;  // URDF or overlay
  Environment environment = Environment::flatGround();
  SimOptions sim;

  // Start: a posture placed on the ground (root pitched by start_pitch), settled under PD hold for
  // start_settle_time seconds before the motion begins.
  VecX start_joints;        // (nj)
  double start_pitch = 0;
  double start_settle_time = 0.5;
  VecX goal_joints;         // (nj)
  Pose goal_root;           // where the root must end up (world)

  SearchSpace space;
  ObjectiveParams objective;
  SearchSettings search;
  RefineSettings refine;
  RobustnessSettings robustness;  // the ensemble of perturbed worlds a gene is scored on
};

// Reads the robot-independent part; readProblem() resolves joint names against `model`.
// robotPathOf() only finds which robot a problem names, so that the caller can load it first.
std::string robotPathOf(const std::string& problem_path);
Problem readProblem(const std::string& path, const Model& model);

}  // namespace simplan

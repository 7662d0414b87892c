#pragma once
// How robust a planned motion is (simplan robustness; docs/robustness.md): the motion rolled out on N
// fresh worlds of the problem's ensemble, drawn from a seed the search never used, and replayed in
// MuJoCo, which is not one of the worlds: it stays the independent check that the ensemble did not
// merely fit simplan's own contact model.
//
// Each world, and MuJoCo, is judged as simplan replay judges an engine (replay.hpp): the motion runs
// to t_m + the longest settle; it fell when the root left the objective's hard limits around the
// straight path to the goal or dropped below half its height; it reached the goal when it did not
// fall and the root ended within the problem's soft limits of the goal. Beside that, each world's
// objective says whether the motion was also feasible there (no hard limit of the objective crossed:
// torques, speeds, foot wrenches, collisions).
#include <string>
#include <vector>

#include "simplan/replay.hpp"
#include "simplan/robust_objective.hpp"

namespace simplan {

struct RobustnessCheckOptions {
  int scenarios = 50;
  unsigned long long seed = 0;       // 0: freshSeed(run_seed)
  unsigned long long run_seed = 1;   // the planning run's search seed
  bool mujoco = true;
  int threads = 0;
};

// The seed of a check's fresh worlds for a run of `search_seed`: never the planning ensemble's.
unsigned long long freshSeed(unsigned long long search_seed);

struct WorldOutcome {
  Scenario scenario;
  RolloutTerms terms;     // the objective's rollout
  EngineReplay judged;    // the physical judgement
  bool reached = false;
  double fall_time = -1;  // [s], -1 unless it fell
};

struct RobustnessCheck {
  unsigned long long seed = 0;
  std::vector<std::string> quantities;  // names of the perturbed quantities, the worlds' value order
  double soft_position = 0.1, soft_rotation = 0.2;  // the goal's soft limits the worlds are judged by
  WorldOutcome nominal;
  std::vector<WorldOutcome> worlds;
  int reached = 0;
  double success_rate = 0;  // reached / worlds
  bool mujoco_run = false;
  EngineReplay mujoco;
  std::string mujoco_error;  // why MuJoCo could not replay, when it could not
};

// `nominal` is the problem's objective on its nominal robot; its robustness settings give the ranges.
RobustnessCheck checkRobustness(const MotionObjective& nominal, const VecX& gene, const RobustnessCheckOptions& options);

// robustness.csv (one row per world: index, reached, feasible, fall_time, goal_error (the larger of
// root distance and rotation as fractions of their soft limits: above 1 misses the goal),
// root_distance, root_rotation, objective, anchor, carry_start_anchors, then each quantity) and the
// JSON section.
std::string robustnessCsv(const RobustnessCheck& c);
std::string robustnessJson(const RobustnessCheck& c);

}  // namespace simplan

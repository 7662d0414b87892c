#pragma once
// Robust planning (docs/robustness.md): a motion is scored on an ensemble of K perturbed copies of
// the robot and its world, not on the nominal model alone, so that the search cannot profit from
// one simulator's accidents.
//
//   RobustnessSettings  the problem's `robustness:` section: which quantities vary, over which range
//                       and distribution, how the K scores combine, racing
//   Scenario            one perturbed world, drawn from the settings and a seed; scenario 0 is always
//                       the nominal model
//   drawScenarios       K scenarios, each quantity of each scenario from its own stream of the seed,
//                       so that adding a quantity or a scenario leaves the others' draws unchanged
//   scenarioModel       the Model of a scenario (the identification's applyParameters, then the
//                       contact vertices moved)
//   aggregate           the robust score of K per-scenario objectives (mean, CVaR, worst) and its
//                       lower bound when only some are known (racing)
//
// Model quantities use the identification's names and groups (contact.<group>.<kp|kd|kp_h|kd_h|mu>,
// mass_scale.<link group>, com_offset.<link group>.<axis>, kp_scale.<joint group>,
// kd_scale.<joint group>, joint_offset.<joint>), so that an identified model's standard deviations
// become ranges directly. The rollout's own quantities: start.pitch (added to the problem's start
// pitch), control.latency_steps (targets delayed by whole steps), contact.vertex_jitter (each contact
// vertex moved up to this far per axis), the contact law (reset or dragged anchors) and whether the
// start hold's friction anchors carry into the motion.
#include <string>
#include <vector>

#include "simplan/identify.hpp"
#include "simplan/simulator.hpp"

namespace simplan {

enum class Distribution { Uniform, LogUniform, Normal };
enum class Aggregate { Mean, Cvar, Worst };
const char* toString(Aggregate a);

// One perturbed scalar.
struct Perturbation {
  enum Target { Parameter, StartPitch, LatencySteps, VertexJitter };
  std::string name;       // as written, wildcards expanded ("joint_offset.l_knee_p")
  Target target = Parameter;
  int param = -1;         // Parameter: index into RobustnessSettings::params.params
  Distribution distribution = Distribution::Uniform;
  bool relative = false;  // the bounds (and mean, sigma) are factors of the nominal value
  double lower = 0, upper = 0;  // Uniform, LogUniform: the range; Normal: where it is truncated
  double mean = 0, sigma = 0;   // Normal
  int line = 0;
};

struct RobustnessSettings {
  // K worlds a gene is scored on, scenario 0 the nominal one; 1 plans on the nominal model alone.
  int scenarios = 1;
  Aggregate aggregate = Aggregate::Mean;
  double cvar_fraction = 0.25;     // CVaR: the mean of the worst ceil(fraction K) objectives
  // A gene is feasible when at least ceil(fraction K) of its scenarios are.
  double feasible_fraction = 1.0;
  // Racing (docs/robustness.md): the nominal scenario first for every gene of a generation, the
  // others only while a gene can still rank among the generation's best `racing_keep` fraction.
  bool racing = true;
  double racing_keep = 0;
  // A curriculum of worlds: the search scores genes in world 0 alone until a gene is feasible there,
  // then in 2, 4, 8 ... worlds, and in all K last, each step after a gene was feasible in the worlds
  // before it (SearchOptions::levels). Without it every gene meets all K worlds from the start.
  bool curriculum = true;
  // With the curriculum, the perturbations ramp up with the levels: below the top level, each world
  // but the nominal one is its own draw taken only the fraction level / top_level of the way from the
  // nominal model (scaleScenario), so that each climb asks a little more of the same worlds instead
  // of meeting new ones at full strength.
  bool curriculum_ramp = true;
  // With the curriculum: generations of the nominal world alone that must hold a feasible gene
  // before the first climb (SearchOptions::first_level_hold).
  int curriculum_hold = 1;
  // Planning asks every world to end within this fraction of the goal's soft limits (root position
  // and rotation), so that fresh worlds, which the plan never saw, still end within the limits
  // themselves: the objective has no gradient inside the soft limits, and a plan feasible on K worlds
  // otherwise ends at their edge.
  double goal_margin = 1.0;
  // Worlds no search sees, drawn from a seed of their own: planning chooses its answer among its
  // candidates (the levels' bests, stage 2's) by the worlds feasible there first, since a search
  // fits the K worlds it meets. Enough of them to tell a plan that holds in 70% of the worlds from
  // one that holds in 50% (12 did not: docs/robustness.md); 0: none.
  int held_out = 48;
  // 0: drawn from the search seed, so that every seed plans against its own ensemble.
  unsigned long long seed = 0;
  ParameterSet params;             // link and joint groups, and the model parameters that vary
  std::vector<Perturbation> perturbations;
  double drag_anchor_probability = 0;         // a scenario uses the dragged-anchor contact law
  double carry_start_anchors_probability = 0; // the start hold's anchors carry into the motion
  std::string from_identification;  // the identified.yaml the ranges came from, if any
  double sigmas = 2;
  int line = 0;                      // of the section, for messages
  bool enabled() const { return scenarios > 1; }
  int heldOutWorlds() const { return enabled() ? held_out : 0; }
  // Whether a drawn world can differ from the nominal one at all (what a robustness check needs).
  bool perturbsAnything() const {
    return !perturbations.empty() || drag_anchor_probability > 0 || carry_start_anchors_probability > 0;
  }
};

struct Scenario {
  int index = 0;
  VecX params;                  // values of RobustnessSettings::params (applyParameters order)
  double start_pitch = 0;       // added to the problem's [rad]
  int latency_steps = 0;
  double vertex_jitter = 0;     // [m]
  unsigned long long jitter_seed = 0;
  AnchorMode anchor = AnchorMode::Reset;
  bool carry_start_anchors = false;
  // Every drawn value by name (for reports), in the settings' order.
  std::vector<std::pair<std::string, double>> values;
};

// `count` scenarios from `seed`. With nominal_first, scenario 0 is the unperturbed model and problem
// (anchor law as the problem says, anchors reset at the motion's start); the rest are drawn.
std::vector<Scenario> drawScenarios(const RobustnessSettings& settings, AnchorMode nominal_anchor,
                                    int count, unsigned long long seed, bool nominal_first = true);

// `s` moved toward the nominal model: every drawn quantity to the fraction `scale` of its way from
// the nominal value (geometrically for log-uniform ones, so that x4 at 0.5 is x2; latency rounded to
// whole steps); the contact law and the start anchors stay as drawn. scale 1 returns `s`, scale 0
// the nominal quantities; a scale up to 4 goes as far beyond the drawn value (a stiffness, friction
// or scale kept above a tenth of its nominal value).
Scenario scaleScenario(const RobustnessSettings& settings, const Scenario& s, double scale);

// The scenario's robot: parameters applied, vertices jittered (their bounds grown to match).
Model scenarioModel(const Model& model, const RobustnessSettings& settings, const Scenario& s);

// The robust score of K objectives (values: all K).
double aggregate(const RobustnessSettings& settings, std::vector<double> values);
// A lower bound of that score when only `known` of K objectives are known and each other one is at
// least `floor` (every objective is at least w_t t_m): the score is monotone in each objective.
double aggregateLowerBound(const RobustnessSettings& settings, const std::vector<double>& known, int K, double floor);
// Feasible scenarios needed of K.
int feasibleNeeded(const RobustnessSettings& settings, int K);

}  // namespace simplan

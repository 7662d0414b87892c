#pragma once
// The search's objective (the reference's Eq. 3 to 6): a rollout of the simulator under a gene's
// joint-target trajectory, scored 1/S + P. Choices where the reference is silent: docs/objective.md.
//
// MotionObjective is immutable and shared read-only by every thread; a rollout needs only a SimData
// of its own (makeRolloutData()).
#include <memory>
#include <string>
#include <vector>

#include "simplan/problem.hpp"
#include "simplan/recording.hpp"
#include "simplan/simulator.hpp"
#include "simplan/trajectory.hpp"

namespace simplan {

// B(v, v-, v+) of Eq. 6 for one |value|: 0 up to the soft limit, ((v - v-) / (v+ - v-))^2 above.
inline double barrier(double v, const Limit& l) {
  if (v <= l.soft) return 0;
  const double r = (v - l.soft) / (l.hard - l.soft);
  return r * r;
}

// Genes: the inner control postures Q_1 .. Q_{M-2} over the problem's selected joints, then t_m,
// each scaled to [0, 1] over its range. With a symmetric problem one joint of each mirror pair
// carries the gene and the other follows with the mirror sign; joints that mirror onto themselves
// with sign -1 (yaw and roll on the plane of symmetry) have no gene and stay on the straight path.
struct GeneMap {
  std::vector<int> joint;        // (genes per posture) joint carrying the gene
  std::vector<int> mirror;       // (genes per posture) joint following it, or -1
  std::vector<double> mirror_sign;
  std::vector<double> lower, upper;  // (genes per posture) range of the gene joint
  int inner_postures = 1;        // M - 2
  double duration_min = 1, duration_max = 5;

  int perPosture() const { return static_cast<int>(joint.size()); }
  int dim() const { return inner_postures * perPosture() + 1; }
};

// Every term of one rollout (Eq. 3 and 4), for reports and tests.
// Why a rollout's simulation stopped being trustworthy. Such a rollout ends there and is scored as
// stopped (the search goes on); the search counts them by reason (Evaluation::diverged, the run's
// lines, result.json), so that a diverging model never passes silently.
enum class Divergence { None, NonFinite, ContactForce };
const char* divergenceName(Divergence d);  // "non-finite state", "contact force beyond any physical bound"

struct RolloutTerms {
  double objective = 0;    // 1/S + P
  double inv_score = 0;    // 1/S
  double penalty = 0;      // P
  double duration = 0;     // t_m
  double torque_term = 0, velocity_term = 0;  // w_e sqrt(sum ||tau||^2 / N dt), likewise for w
  double P_t = 0, P_r = 0, P_f = 0, P_e = 0, P_c = 0;  // unweighted
  double root_distance = 0, root_rotation = 0;  // at the end: largest per-axis error [m], [rad]
  double root_speed = 0, root_angular_speed = 0;  // at the end [m/s], [rad/s]
  double simulated_time = 0;  // reached
  double total_time = 0;      // t_m + the settle actually held (completed), or t_m + settle_time (stopped)
  bool at_rest = false;       // the root came to rest before settle_max_time ran out
  bool completed = false;  // ran to the end without crossing a hard limit
  bool feasible = false;   // completed and objective < feasible_below
  std::string stop_reason; // empty when completed
  Divergence diverged = Divergence::None;
  long steps = 0;
};

// Stage 2's functions of a gene (docs/refine.md): a rollout in the smoothed simulator that always
// runs to its end, the objective 1/S + W_f P_f + W_r P_r and smooth constraints g <= 0 standing for
// the penalty terms of weight 1e6. P_f is in the objective because the exact objective weighs it as
// part of the score (W_f = 1e3 against a feasibility bound of 1000), not as a barrier; P_r because,
// averaged over an ensemble, it is what ranks the worlds that miss the goal by how far they miss it
// (zero for a world that ends within the soft limits).
struct SmoothTerms {
  enum Constraint { JointExcess, FootExcess, RootPosition, RootRotation, CollisionDepth, kCount };
  static const char* name(int k);
  double objective = 0;     // inv_score + W_f P_f + W_r P_r
  double P_f = 0;           // as the exact objective takes it (Eq. 4 on the smoothed rollout)
  double P_r = 0;           // the goal barrier at the rollout's end, without the end-speed terms
  double inv_score = 0;
  VecX g = VecX::Zero(kCount);
};

// What makes one rollout of a problem differ from its nominal rollout without a change of model: the
// conditions of a robust scenario (robustness.hpp). The default is the nominal rollout.
struct RolloutConditions {
  // (nj, or empty for the model's own Joint::encoder_offset) encoder offsets, in all: a servo closes
  // its loop on q + offset, so the joint holds q_d - offset, in the start hold as in the motion.
  VecX joint_offset;
  int latency_steps = 0;             // the targets reach the servos this many steps late
  bool carry_start_anchors = false;  // the start hold's friction anchors carry into the motion
};

class MotionObjective {
 public:
  // Keeps references to `model` and `problem`; settles the start posture once.
  MotionObjective(const Model& model, const Problem& problem, RolloutConditions conditions = {});
  ~MotionObjective();

  const Model& model() const { return model_; }
  const Problem& problem() const { return problem_; }
  const Simulator& simulator() const { return *sim_; }
  const GeneMap& genes() const { return genes_; }
  const RolloutConditions& conditions() const { return conditions_; }
  int dim() const { return genes_.dim(); }

  // The settled start state every rollout begins from.
  const VecX& startQ() const { return q0_; }
  const VecX& startV() const { return v0_; }

  // Gene (dim, each in [0, 1]; clamped) -> joint-target trajectory.
  PostureTrajectory trajectory(const VecX& gene) const;
  // The gene whose inner postures lie on the straight path from start to goal, with duration t_m.
  VecX straightGene(double tm) const;

  std::unique_ptr<SimData> makeRolloutData() const;
  // For rollouts of one's own (replays): the start state of the exact simulator, with the conditions'
  // start anchors; and the servos' target at step k of traj: commanded = traj at the step's time
  // less the latency, servo = commanded less the encoder offsets.
  void beginRollout(SimData& d) const { startRollout(*sim_, d, true); }
  void servoTarget(const PostureTrajectory& traj, long k, double dt, VecX& commanded, VecX& servo) const;
  // Simulates the gene and scores it. `record`, when given, gets every step.
  RolloutTerms evaluate(const VecX& gene, SimData& d, Recording* record = nullptr) const;
  // Scores a trajectory directly (tests, replays).
  RolloutTerms evaluate(const PostureTrajectory& traj, SimData& d, Recording* record = nullptr) const;

  // The smoothed simulator (problem.refine.smoothing, dragged anchors) and its rollouts.
  const Simulator& smoothSimulator() const { return *smooth_sim_; }
  std::unique_ptr<SimData> makeSmoothRolloutData() const;
  SmoothTerms evaluateSmooth(const VecX& gene, SimData& d, Recording* record = nullptr) const;

 private:
  const Model& model_;
  const Problem& problem_;
  std::unique_ptr<Simulator> sim_, smooth_sim_;
  GeneMap genes_;
  RolloutConditions conditions_;
  VecX q0_, v0_;
  // The start hold's contact state at its end, for conditions_.carry_start_anchors.
  std::vector<Vec3> start_anchor_;
  std::vector<char> start_anchored_, start_body_touching_, start_cluster_touching_;
  void startRollout(const Simulator& sim, SimData& d, bool exact) const;
  Pose start_root_;
  std::vector<int> foot_body_;
};

// Builds the gene map of a problem (exposed for tests); throws Error (naming the problem file) when a
// symmetric problem has asymmetric start or goal postures, or a searched joint has no finite range.
GeneMap buildGeneMap(const Model& model, const Problem& problem);

// The root pose of q (floating base).
Pose rootPose(const VecX& q);

}  // namespace simplan

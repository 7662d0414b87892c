#pragma once
// Accuracy of the fixed-step simulator against its time step (the reference's Fig. 4): run one
// scenario at several dt and measure, at common instants, how far the joint angles and the root
// attitude drift from a reference run. The reference is either simplan itself at a tiny dt (the
// only option once there is contact) or SUNDIALS CVODE integrating the same continuous-time ODE to
// tight tolerances (contact-free scenarios only), which checks the tiny-dt run in turn.
//
// Metrics, over the samples t_k = k * sample_every (k = 1..n):
//   joint    e_k = RMS over joints of (q_j - q_ref,j)          [rad]
//   attitude a_k = angle of R_ref(t_k)^T R(t_k)                [rad]
//   rms_* = sqrt(mean_k e_k^2), max_* = max_k (a joint's own largest difference for max_joint).
#include <functional>
#include <string>
#include <vector>

#include "simplan/model.hpp"
#include "simplan/simulator.hpp"

namespace simplan::accuracy {

// Joint targets (nj) at time t.
using TargetFn = std::function<void(double t, VecX& q_desired)>;

struct Scenario {
  std::string name;
  const Model* model = nullptr;
  Environment env;
  VecX q0, v0;
  TargetFn target;
  double duration = 1.0;      // [s]
  double sample_every = 0.01; // [s]; every dt compared must divide it
};

// The robot (humanoid32, or any with `stand` and `kneel` postures) drops onto its knee pads: it
// starts in `stand`, its soles `drop` above flat ground, and its targets fold by a half cosine over
// `fold` seconds into `kneel` with the chest leaned back by `lean` (torso_p, when there is one),
// then hold. It lands on knee pads and toes about 0.3 s in, rocks, and is still by about 1.5 s.
// Why not a slow blend from standing on the ground: without a balance controller, the ankles
// stretching toward `kneel` with the feet still down push the robot over backwards, and it never
// reaches its knees. Folding in the air avoids that, and the lean moves the centre of mass from the
// front edge of the kneeling support (where the landing would tip it forward) toward its middle.
struct KneeDrop {
  double drop = 0.15;  // [m]
  double fold = 0.2;   // [s]
  double lean = -0.25; // [rad] added to torso_p
};
Scenario kneeContactScenario(const Model& model, double duration = 2.0, const KneeDrop& how = {});

// The topple of `bench sim` (the reference's Fig. 2): the robot in `stand` (or the zero posture),
// pitched forward by `tilt`, its lowest vertex on flat ground, its servos holding the posture while
// it falls onto whatever is in front of it.
Scenario toppleScenario(const Model& model, double duration = 3.0, double tilt = 0.3);

// The robot in free fall (no environment), tumbling slowly, its joints tracking smooth sinusoids
// around `stand` small enough that no servo reaches its effort limit: a smooth right-hand side.
Scenario smoothFlightScenario(const Model& model, double duration = 1.0);

// States at the samples.
struct Trajectory {
  std::vector<double> time;
  std::vector<VecX> q, v;  // quaternion normalised
  bool diverged = false;   // non-finite or absurd state: the samples stop there
  double wall = 0;         // [s] integration only
  long steps = 0;          // simplan steps, or CVODE internal steps
  long rhs_evals = 0;      // CVODE right-hand-side evaluations (Jacobian columns included)
  long clamped_steps = 0;  // simplan steps in which some servo hit its effort limit
};

// The fixed-step simulator at dt.
Trajectory simulate(const Scenario& scenario, double dt);

struct CvodeOptions {
  bool adams = false;  // Adams-Moulton instead of BDF (both with Newton on a dense Jacobian)
  double rtol = 1e-10, atol = 1e-10;
  long max_steps = 50'000'000;
};

// CVODE on qdot = (R v_lin, 0.5 quat (0, w), v_joints), vdot = aba(q, v, tau), with the continuous
// PD law tau = Kp (q_d(t) - q) - (Kd + damping) v, unclamped. Throws simplan::Error if the scenario
// has an environment (there is no contact model here) or CVODE fails.
Trajectory integrateCvode(const Scenario& scenario, const CvodeOptions& options = {});

struct Errors {
  double rms_joint = 0, rms_attitude = 0, max_joint = 0, max_attitude = 0;  // NaN when diverged
};
Errors compare(const Model& model, const Trajectory& reference, const Trajectory& run);

struct Row {
  double dt = 0;
  Errors errors;
  bool is_reference = false;  // this run is the reference itself
  bool diverged = false;
  double wall = 0;
  long steps = 0, clamped_steps = 0;
};

struct Table {
  std::string scenario;
  std::string reference;  // how the reference was obtained
  double reference_wall = 0;
  long reference_steps = 0, reference_rhs_evals = 0;
  std::vector<Row> rows;  // in the order of the dts given
};

// Every dt against simplan at reference_dt (which need not be among dts).
Table againstSimplan(const Scenario& scenario, const std::vector<double>& dts, double reference_dt = 1e-5);
// Every dt against CVODE.
Table againstCvode(const Scenario& scenario, const std::vector<double>& dts, const CvodeOptions& options = {});

// The reference's Fig. 4 time steps: 1e-5 ... 1e-2 s.
std::vector<double> figure4TimeSteps();

}  // namespace simplan::accuracy

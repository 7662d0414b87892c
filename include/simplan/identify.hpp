#pragma once
// Model identification from recorded experiments (formats: docs/formats.md, "Experiment log" and
// "Identification files").
//
//   ExperimentLog      one experiment: the commanded joint targets q_d (the input) and what the
//                      sensors measured (joint encoders, IMU attitude and rate, foot force/torque)
//   ParameterSet       which model quantities are fitted, with bounds and priors (ident.yaml), or
//                      their hidden values (true_params.yaml for `simplan record`)
//   applyParameters    a copy of a Model with a parameter vector applied
//   predictLog         a rollout from the log's initial state under its q_d: the predicted signals
//   recordExperiment   a synthetic experiment with hidden parameters, sensor noise and bias (run in
//                      simplan's simulator; recordExperimentInMujoco in MuJoCo)
//   identify           Ceres fit of the parameters to one or more logs, with standard deviations
//
// The measurement model. A joint encoder reads q + offset and the servo closes its loop on that
// reading, so the real joint settles at q_d - offset. The IMU sits on a frame of the root body: it
// reads the frame's attitude R_imu Exp(bias) and its angular velocity (frame axes) + bias. The foot
// sensors read the feet's contact wrenches (in the foot frames, as the simulator's Sensors) + bias.
// Noise is added to the readings only; it never enters the servo loop.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "simplan/model.hpp"
#include "simplan/simulator.hpp"

namespace simplan {

// Groups of measured channels, each with one weight in the fit.
enum class Signal { JointAngle, ImuAttitude, ImuGyro, FootForce, FootMoment };
constexpr int kSignalCount = 5;
// "q", "imu_attitude", "imu_gyro", "foot_force", "foot_moment"
const char* signalName(Signal s);

// Measured channels of a log, in this order: q_<joint> (nj, model order), imu_rx imu_ry imu_rz (IMU
// attitude as a rotation vector, world frame), imu_wx imu_wy imu_wz (angular velocity, IMU frame),
// lfoot_fx .. lfoot_mz, rfoot_fx .. rfoot_mz (as the trajectory CSV's foot columns).
struct Channels {
  static int count(const Model& m) { return m.nj() + 18; }
  static int attitude(const Model& m) { return m.nj(); }
  static int gyro(const Model& m) { return m.nj() + 3; }
  static int foot(const Model& m, int side) { return m.nj() + 6 + 6 * side; }
  static std::vector<std::string> names(const Model& m);  // CSV column names
  static Signal signalOf(const Model& m, int channel);
};

// The state at the log's first row. Joint values are as the encoders read them (offsets included);
// the root pose and velocities come from the robot's state estimator (or, for a synthetic log, are
// exact).
struct LogInitialState {
  VecX q;  // (nq)
  VecX v;  // (nv)
};

struct ExperimentLog {
  std::string csv_path, sidecar_path;
  std::string robot;              // robot spec as the sidecar gives it (resolved to a path or bundled name)
  double sample_period = 1e-3;    // [s] between rows; q_d is held over each period
  Environment environment = Environment::flatGround();
  std::string imu_frame;          // link carrying the IMU (on the root body); empty: no IMU columns
  std::vector<double> time;       // (rows)
  MatX qd;                        // (rows x nj) commanded targets, encoder frame
  MatX measured;                  // (rows x Channels::count) NaN where absent or masked
  std::vector<char> present;      // (Channels::count) the column is in the log
  long masked_cells = 0;          // NaN / empty measured cells masked (sidecar missing: mask)
  std::optional<LogInitialState> initial;
  int rows() const { return static_cast<int>(time.size()); }
};

// Reads NAME.csv and its sidecar NAME.yaml (either path may be given). Throws Error naming file, row
// and column for a missing column, a cell that is not a number, a NaN in time or q_d (or anywhere
// unless the sidecar says `missing: mask`), and a time that does not advance by sample_period.
ExperimentLog readLog(const std::string& path, const Model& model);
// Writes log.csv_path (the CSV) and log.sidecar_path atomically. `extra` is appended to the sidecar
// (a YAML map body, e.g. the provenance of a synthetic log).
void writeLog(const ExperimentLog& log, const Model& model, const std::string& extra = "");
// The robot a log's sidecar names (resolved like readLog), to load before reading the log.
std::string robotOfLog(const std::string& path);
// NAME.yaml for NAME.csv and the reverse.
std::string sidecarPathOf(const std::string& csv_or_yaml);
std::string csvPathOf(const std::string& csv_or_yaml);

enum class ParamKind { ContactKp, ContactKd, ContactKpH, ContactKdH, ContactMu, MassScale, ComOffset, KpScale,
                       KdScale, JointOffset, SensorBias };
// A contact value (stiffness, damping, friction): absolute, of a contact group.
inline bool isContactKind(ParamKind k) { return k <= ParamKind::ContactMu; }
// A factor on the model's own value (1 leaves the model as it is).
inline bool isScaleKind(ParamKind k) { return k == ParamKind::MassScale || k == ParamKind::KpScale || k == ParamKind::KdScale; }
// Positive by nature: a range or an extrapolation must not take it to 0 or below.
inline bool isPositiveKind(ParamKind k) { return isContactKind(k) || isScaleKind(k); }

struct ParameterDef {
  std::string name;  // as in the file, e.g. "contact.default.kp" (docs/formats.md lists the forms)
  ParamKind kind = ParamKind::MassScale;
  int index = -1;    // contact group, link group, joint group, joint, or channel (SensorBias)
  int axis = 0;      // ComOffset: x, y, z
  double lower = -1e300, upper = 1e300;
  double initial = 0;         // the robot's current value unless given
  double prior_mean = 0;      // defaults to initial
  double prior_sigma = 0;     // 0: no prior term
  int line = 0;
};

struct ParameterSet {
  std::string path;
  std::vector<std::string> link_group_names;
  std::vector<std::vector<int>> link_group_bodies;
  std::vector<std::string> joint_group_names;
  std::vector<std::vector<int>> joint_group_joints;
  std::vector<ParameterDef> params;
  int size() const { return static_cast<int>(params.size()); }
  int find(const std::string& name) const;  // -1 when absent
  VecX initial() const;
};

// A parameter's value in an unchanged model (contact values from the overlay, scales 1, offsets 0).
double currentValue(const Model& model, const ParameterSet& set, const ParameterDef& p);

// A copy of `model` with x (set.size()) applied: contact values, mass scales (mass and inertia) and
// CoM offsets (body frame) of every body of a link group, kp/kd scales of every joint of a joint
// group; derived quantities recomputed (Model::finalize). Offsets and biases are not model
// properties: see calibrationOf.
Model applyParameters(const Model& model, const ParameterSet& set, const double* x);

struct Calibration {
  VecX joint_offset;  // (nj) encoder reading minus true angle
  VecX bias;          // (Channels::count) added to readings (attitude: the rotation Exp(bias) after R_imu)
};
Calibration calibrationOf(const Model& model, const ParameterSet& set, const double* x);

// The measured channels the sensors of `model` would read at the state (q, v) at the start of a
// step whose Sensors are s. out: Channels::count entries.
void predictChannels(const Model& model, int imu_frame, const Calibration& c, const VecX& q, const VecX& v,
                     const Sensors& s, double* out);

// The rollout of a log: from its initial state (or, without one, from the first row's encoder and
// IMU readings, root on the ground, at rest), under its q_d (held over each sample period, shifted by
// the joint offsets), with `sim` (whose model carries the parameters). Returns (rows x channels) of
// predicted readings; false (and out untouched) when the rollout diverges.
bool predictLog(const Simulator& sim, const ExperimentLog& log, const Calibration& c, MatX& out);

// The fit's residual of one channel at one row, unweighted, in the signal's unit (NaN when either
// side is NaN). Attitude channels are the components of Log(R_pred^T R_meas).
void channelResiduals(const Model& model, const MatX& pred, const MatX& meas, int row, double* out);

// How far the IMU attitude of `readings` (rows x channels, as a log's) at `row` has turned from its
// attitude at row 0 [rad]; NaN where either is absent.
double attitudeChange(const Model& model, const MatX& readings, int row);

// Sensor noise for `simplan record` (noise.yaml).
struct NoiseModel {
  unsigned long long seed = 1;
  double q = 0;               // [rad] encoder noise std
  double imu_attitude = 0;    // [rad] per axis
  double imu_gyro = 0;        // [rad/s]
  double force_absolute = 0, force_relative = 0;    // std = absolute + relative |value| [N]
  double moment_absolute = 0, moment_relative = 0;  // [N m]
};
NoiseModel readNoise(const std::string& path);

// Hidden values for `simplan record` (true_params.yaml: groups and `parameters: {name: value}`), or
// the fit's parameters (ident.yaml's groups and `parameters: {name: {lower, upper, ...}}`).
ParameterSet readTrueParameters(const std::string& path, const Model& model, VecX& values);

struct IdentifyOptions {
  // The simulator the fit's rollouts use. The log should have been recorded with the same dt; a
  // contact_smoothing > 0 (with AnchorMode::Drag) makes rollouts smooth in the parameters.
  SimOptions sim;
  // Smoothing lengths fitted in turn, each fit starting from the last one's result (continuation
  // from a smooth law to a sharp one); the fit whose cost is lowest, the law that explains the logs
  // best, is the result. With two or more, the kept smoothing is fitted once more from the other end
  // of the schedule, and the better of its two fits is kept. Empty: sim.contact_smoothing alone.
  std::vector<double> smoothing_schedule;
  // The servo law is a model of the robot's too: the simulator's PD is implicit in the new velocity
  // (SimOptions::implicit_pd), which adds dt Kp to the damping, where a robot's servo or another
  // engine closes its loop on the measured state. With compare_pd_laws (and a schedule), the kept fit
  // is fitted once more under the other law (sim.implicit_pd negated) from its result; the better of
  // the two is kept, and each value's change between them is the servo law's part of the std.
  bool compare_pd_laws = false;
  // Residual weights per Signal: residual = weight (predicted - measured); 1/sigma of the reading.
  std::array<double, kSignalCount> weights{573.0, 57.3, 57.3, 0.05, 1.0};
  int residual_every = 1;       // rows used: every N-th
  // Central-difference step of each parameter as a fraction of its range (upper - lower).
  double fd_step = 1e-3;
  std::string loss = "none";    // none | huber | cauchy | soft_l1 (on each row block of one signal)
  double loss_scale = 1.0;      // of the weighted residual
  int max_iterations = 50;
  // Rollouts through contact are rough at small scales: Ceres may take steps that raise the cost for
  // a while (non-monotonic), and a fit that stops on a collapsed trust region is restarted from
  // where it stopped, up to `restarts` times, while each restart still lowers the cost.
  bool nonmonotonic_steps = true;
  int restarts = 3;
  double function_tolerance = 1e-12, gradient_tolerance = 1e-14, parameter_tolerance = 1e-10;
  bool covariance = true;       // standard deviations through ceres::Covariance
  // A parameter whose Cramer-Rao standard deviation, at the initial values, with the readings'
  // sigmas and under the exact contact law, exceeds this fraction of its bounds' range is held at
  // its initial value, with the reason in the summary: the logs do not determine it (friction when
  // nothing slides), and a fit of it would wander over the flat cost's ripples and drag the others
  // along. The worst is held first and the rest judged again, so of parameters that trade against
  // each other only as many are held as must be. 0: fit every parameter. (simplan experiment calls a
  // tenth of the bounds determined too.)
  double determined_std = 0.1;
  int threads = 0;              // rollouts in parallel; 0: all hardware threads. Results do not depend on it.
  bool progress = false;        // Ceres' per-iteration lines on stdout
  std::string validate() const; // "" when valid
};

// ident.yaml: parameters, signal weights, solver and simulation settings.
struct IdentifyConfig {
  ParameterSet params;
  IdentifyOptions options;
};
IdentifyConfig readIdentifyConfig(const std::string& path, const Model& model);

struct ParameterEstimate {
  std::string name;
  double initial = 0, value = 0;
  // The standard deviation: the noise's, the contact law's, the exact law's, the start's and the servo
  // law's parts in quadrature; -1
  // when the noise's part could not be computed.
  double std = -1;
  // Gauss-Newton's, scaled by the residuals' reduced chi-square and correlation time.
  double std_noise = -1;
  // How far the value moves when the fit assumes the next smoothing of its schedule instead of the
  // kept one (the largest change to a neighbour): the fit's own model error, which no amount of
  // data averages out. 0 without a schedule (not measured: IdentifySummary::law_measured).
  double std_law = 0;
  // How far the value would move toward the exact contact law (reset or dragged anchors, the larger):
  // a Gauss-Newton step from the fit on the exact law's residuals. 0 when the kept law is the exact
  // one or it was not measured (IdentifySummary::exact_measured).
  double std_exact = 0;
  // How far apart the kept smoothing's two fits from two starts ended (with a schedule; else 0): a
  // cost through contact has many shallow minima.
  double std_start = 0;
  // How far the value moves when the fit assumes the other servo law (IdentifyOptions::
  // compare_pd_laws); 0 when not measured.
  double std_pd = 0;
  double lower = 0, upper = 0;
  bool at_bound = false;
  // Why the fit held it at its initial value (IdentifyOptions::determined_std), "" when it was
  // fitted. A held parameter's std is its Cramer-Rao std at the initial values: how uncertain it
  // stays at the very least.
  std::string held;
};

struct IdentifySummary {
  std::vector<ParameterEstimate> estimates;
  VecX x;                                    // fitted values
  // Root-mean-square of unweighted residuals per Signal (signal units) over every log, -1 where no
  // channel of that signal was measured.
  std::array<double, kSignalCount> rms_before{-1, -1, -1, -1, -1}, rms_after{-1, -1, -1, -1, -1};
  long residuals = 0;                        // scalar residuals (priors excluded)
  long rollouts = 0;
  double initial_cost = -1, final_cost = -1;
  int iterations = -1;
  double wall_seconds = -1;
  bool usable = false;                       // Ceres' IsSolutionUsable
  std::string termination;                   // Ceres' termination type and message
  std::string ceres_brief, ceres_full;
  std::string covariance_message;            // why standard deviations are missing, or ""
  // What the standard deviations account for beyond Gauss-Newton: the residuals' reduced chi-square
  // (their scatter against the readings' sigmas), and their correlation time tau in samples, by
  // which the variance is multiplied (tau samples in a row carry about one sample's information).
  // -1 and 1 when not computed.
  double reduced_chi2 = -1, correlation_time = 1;
  // With a smoothing schedule: the smoothing of the fit kept, and one line per fit of the schedule.
  double smoothing = -1;
  std::vector<std::string> stages;
  bool law_measured = false;                 // std_law was measured (a schedule of two or more)
  bool pd_measured = false;                  // std_pd was measured (IdentifyOptions::compare_pd_laws)
  // std_exact was measured: whenever the kept law is smoothed and covariances are on. exact_note
  // gives the exact law's cost at the fitted values, or why it was not measured.
  bool exact_measured = false;
  std::string exact_note;
  // The signed steps themselves (parameter units, 0 for held parameters), with reset and with dragged
  // anchors; empty when not measured.
  VecX exact_step_reset, exact_step_drag;
  bool implicit_pd = true;                   // the servo law of the fit kept
  std::string pd_note;                       // which servo law was kept and why, or why it was not compared
  std::string brief() const;
  std::string report() const;
};

IdentifySummary identify(const Model& model, const std::vector<ExperimentLog>& logs, const ParameterSet& params,
                         const IdentifyOptions& options);

// The integrated correlation time of residual series (one channel of one log each, in time order),
// pooled, by batch means: each series of n samples cut into blocks of L = floor(sqrt(n)), and
// tau = sum over blocks of L^2 mean^2 / sum of r^2. About 1 for white noise, about the length of a
// drift for the slow error that a model leaves (a bias counts as fully correlated); at most L, at
// least 1; 1 when there is nothing to measure.
double correlationTime(const std::vector<VecX>& series);

// Whether standard deviations can be trusted, from fits whose truth is known: repeated experiments
// (other noise seeds) and other hidden values. Each error in standard deviations, z = (fitted -
// truth) / std, pooled per parameter over the fits; a parameter is covered when every |z| is within
// `limit`. An overconfident std (too small for the errors it claims to bound) fails; a conservative
// one passes with an RMS z well below 1.
struct StdCheck {
  struct Row {
    std::string name;
    int fits = 0;            // fits with a known truth and a computed std
    int without_std = 0;     // fits whose std could not be computed (count as not covered)
    double rms_z = 0, max_abs_z = 0;
    bool covered = false;
  };
  std::vector<Row> rows;
  double limit = 3;
  bool passed = false;       // every parameter with a fit covered
  std::string report() const;
};
// fits[f][i] is parameter i of fit f, with truth[f][i] (NaN where unknown: that pair is skipped).
StdCheck checkStandardDeviations(const std::vector<std::string>& names, const std::vector<VecX>& truth,
                                 const std::vector<VecX>& value, const std::vector<VecX>& stdev, double limit = 3.0);

// identified.yaml (docs/formats.md). `truth`, when given, adds each parameter's error.
void writeIdentified(const std::string& path, const IdentifySummary& s, const std::vector<std::string>& logs,
                     const std::vector<std::optional<double>>* truth = nullptr);

// An overlay for the model with x applied: the source overlay with contact values, gains, link
// inertials (overlay `inertial`) and encoder offsets (the joints' `encoder_offset`) replaced. Sensor
// biases are not written (they belong to a log's sensors, not to the robot). With `fitted`, the
// overlay's `fitted:` map names every value it carries (Model::fitted_parameters), so that a
// robustness section's from_identification centres its ranges on it; without, it is a robot of its
// own (simplan apply-params: a hidden "real" robot).
void writeFittedOverlay(const std::string& path, const Model& model, const ParameterSet& set, const VecX& x,
                        bool fitted = true);

// A synthetic experiment: `targets` (rows x nj, commanded, encoder frame) at `sample_period` on
// the robot with the hidden values applied, started from start_joints placed on the ground (root
// pitched by start_pitch) and held for settle_time (with the true model). The returned log has its
// initial state and noisy readings; its paths are left empty.
struct RecordSpec {
  VecX start_joints;  // (nj) commanded
  double start_pitch = 0;
  double settle_time = 0.5;
  MatX targets;       // (rows x nj)
  double sample_period = 1e-3;
  Environment environment = Environment::flatGround();
  SimOptions sim;
  std::string imu_frame;  // empty: the root link
};
ExperimentLog recordExperiment(const Model& model, const ParameterSet& set, const VecX& x_true,
                               const NoiseModel& noise, const RecordSpec& spec);

// The pieces of a recorder, shared with one on another engine (mujoco_record.hpp):
// throws Error when x_true or the targets do not fit the model;
void checkRecordInputs(const Model& model, const ParameterSet& set, const VecX& x_true, const RecordSpec& spec);
// a log of the spec's targets that starts at the true state (q, v), read through the encoders of
// `cal`, every reading NaN, naming the robot by its absolute path;
ExperimentLog unmeasuredLog(const Model& model, const RecordSpec& spec, const Calibration& cal, const VecX& q,
                            const VecX& v);
// the frame of the log's IMU (throws Error naming the sidecar when the robot has no such link);
int imuFrameOf(const Model& model, const ExperimentLog& log);
// the simulation steps in one of the log's sample periods (throws Error unless a whole number).
long stepsPerSample(const ExperimentLog& log, double dt);
// the noise-free readings `clean` (rows x Channels::count) with the sensor noise added, into the log.
void addReadings(const Model& model, const MatX& clean, const NoiseModel& noise, ExperimentLog& log);

}  // namespace simplan

#include "simulator/accuracy.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>

#include "simplan/dynamics.hpp"
#include "simplan/error.hpp"

namespace simplan::accuracy {

namespace {

// No joint or root of a humanoid moves at 1000 rad/s or m/s: a state that does has blown up, and
// stopping there saves simulating the rest of a meaningless run.
constexpr double kAbsurdSpeed = 1e3;

VecX posture(const Model& m, const std::string& name) {
  auto it = m.postures.find(name);
  if (it == m.postures.end())
    throw Error(m.overlay_path, 0, "postures", "robot " + m.name + " has no posture named '" + name + "'");
  return it->second;
}

VecX withJoints(const Model& m, const VecX& joints) {
  VecX q = m.neutral();
  for (int j = 0; j < m.nj(); ++j) q[m.joints[j].q_index] = joints[j];
  return q;
}

long samplesOf(const Scenario& s) {
  if (!(s.sample_every > 0) || !(s.duration >= s.sample_every))
    throw Error("", 0, "scenario " + s.name, "needs duration >= sample_every > 0");
  return std::lround(s.duration / s.sample_every);
}

double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void record(Trajectory& out, double t, const VecX& q, const VecX& v) {
  out.time.push_back(t);
  out.q.push_back(q);
  out.v.push_back(v);
}

}  // namespace

Scenario kneeContactScenario(const Model& model, double duration, const KneeDrop& how) {
  const VecX stand = posture(model, "stand");
  VecX kneel = posture(model, "kneel");
  if (!model.floating_base) throw Error("", 0, "knee contact", "needs a floating-base robot");
  if (const int torso = model.jointIndex("torso_p"); torso >= 0) kneel[torso] += how.lean;
  Scenario s;
  s.name = "knee contact";
  s.model = &model;
  s.env = Environment::flatGround();
  s.q0 = configurationOnGround(model, stand, 0.0, how.drop);
  s.v0 = VecX::Zero(model.nv);
  // Half cosine: zero target velocity at both ends, so the only impulses are the contacts'.
  const double fold = how.fold;
  s.target = [stand, kneel, fold](double t, VecX& qd) {
    const double a = t >= fold ? 1.0 : 0.5 * (1 - std::cos(std::numbers::pi * t / fold));
    qd = stand + a * (kneel - stand);
  };
  s.duration = duration;
  return s;
}

Scenario toppleScenario(const Model& m, double duration, double tilt) {
  Scenario sc;
  sc.name = "topple";
  sc.model = &m;
  sc.env = Environment::flatGround();
  const auto it = m.postures.find("stand");
  const VecX posture = it != m.postures.end() ? it->second : VecX(VecX::Zero(m.nj()));
  sc.q0 = configurationOnGround(m, posture, tilt);
  sc.v0 = VecX::Zero(m.nv);
  sc.target = [posture](double, VecX& q) { q = posture; };
  sc.duration = duration;
  return sc;
}

Scenario smoothFlightScenario(const Model& model, double duration) {
  const VecX stand = model.postures.count("stand") ? posture(model, "stand") : VecX::Zero(model.nj());
  Scenario s;
  s.name = "smooth flight";
  s.model = &model;
  s.q0 = withJoints(model, stand);
  s.v0 = VecX::Zero(model.nv);
  if (model.floating_base) {
    s.q0[2] = 1.0;
    // A slow tumble, so that the root attitude integration (and the gyroscopic terms) is exercised
    // besides what the joints' reaction alone would do.
    s.v0.segment<3>(3) = Vec3(0.3, -0.2, 0.4);
  }
  // Each joint swings 0.2 rad away from `stand` and back, toward the middle of its range (so no
  // limit is crossed), at its own frequency between 0.8 and 1.2 Hz so that the motion is asymmetric
  // and turns the root. 0.2 rad at about 1 Hz keeps every servo torque well below its effort limit:
  // the right-hand side stays smooth, as CVODE needs.
  VecX amplitude(model.nj()), omega(model.nj());
  for (int j = 0; j < model.nj(); ++j) {
    const Joint& jt = model.joints[j];
    const double lo = std::isfinite(jt.lower) ? jt.lower : -10.0, hi = std::isfinite(jt.upper) ? jt.upper : 10.0;
    const double up = hi - stand[j], down = stand[j] - lo;
    const double a = std::min(0.2, 0.5 * std::max(up, down));
    amplitude[j] = up >= down ? a : -a;
    omega[j] = 2 * std::numbers::pi * (0.8 + 0.05 * (j % 9));
  }
  s.target = [stand, amplitude, omega](double t, VecX& qd) {
    qd = stand + (0.5 * amplitude.array() * (1 - (omega.array() * t).cos())).matrix();
  };
  s.duration = duration;
  return s;
}

Trajectory simulate(const Scenario& sc, double dt) {
  const Model& m = *sc.model;
  const long nsamples = samplesOf(sc);
  const long per_sample = std::lround(sc.sample_every / dt);
  if (per_sample < 1 || std::abs(per_sample * dt - sc.sample_every) > 1e-9 * sc.sample_every)
    throw Error("", 0, "dt", "must divide the sample interval " + std::to_string(sc.sample_every) + " s");
  SimOptions opt;
  opt.dt = dt;
  opt.self_collision_every = 0;  // sensors only; no bearing on the motion
  const Simulator sim(m, sc.env, opt);
  SimData d(sim);
  reset(sim, d, sc.q0, sc.v0);
  VecX target = VecX::Zero(m.nj());

  Trajectory out;
  out.time.reserve(nsamples);
  out.q.reserve(nsamples);
  out.v.reserve(nsamples);
  long k = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (long s = 1; s <= nsamples && !out.diverged; ++s) {
    for (long i = 0; i < per_sample; ++i, ++k) {
      // From the step count, not d.time: a sum of 1e5 steps of 1e-5 is off by far more than 1e-16.
      sc.target(k * dt, target);
      step(sim, d, target);
      out.clamped_steps += d.sensors.clamped > 0;
      if (!d.v.allFinite() || !d.q.allFinite() || d.v.cwiseAbs().maxCoeff() > kAbsurdSpeed) {
        out.diverged = true;
        ++k;
        break;
      }
    }
    if (!out.diverged) record(out, s * sc.sample_every, d.q, d.v);
  }
  out.wall = seconds(t0);
  out.steps = k;
  return out;
}

namespace {

struct OdeData {
  const Model& m;
  const Scenario& sc;
  Data dyn;
  VecX q, v, tau, target;
  explicit OdeData(const Scenario& s)
      : m(*s.model), sc(s), dyn(m), q(m.nq), v(m.nv), tau(VecX::Zero(m.nv)), target(VecX::Zero(m.nj())) {}
};

int rhs(realtype t, N_Vector y, N_Vector ydot, void* user) {
  OdeData& o = *static_cast<OdeData*>(user);
  const Model& m = o.m;
  const double* Y = N_VGetArrayPointer(y);
  double* D = N_VGetArrayPointer(ydot);
  o.q = Eigen::Map<const VecX>(Y, m.nq);
  o.v = Eigen::Map<const VecX>(Y + m.nq, m.nv);
  if (m.floating_base) {
    // CVODE's quaternion drifts off the unit sphere by its tolerance: the dynamics see it
    // normalised, while its derivative uses it as is (which keeps the norm constant exactly).
    const Eigen::Quaterniond raw(Y[6], Y[3], Y[4], Y[5]);
    const Eigen::Quaterniond unit = raw.normalized();
    o.q.segment<4>(3) = unit.coeffs();
    Eigen::Map<Vec3> pdot(D);
    pdot = unit.toRotationMatrix() * o.v.head<3>();
    const Vec3 w = o.v.segment<3>(3);
    const Eigen::Quaterniond dq = raw * Eigen::Quaterniond(0, w.x(), w.y(), w.z());
    Eigen::Map<Eigen::Vector4d> quat_dot(D + 3);
    quat_dot = 0.5 * dq.coeffs();
  }
  o.sc.target(t, o.target);
  for (int j = 0; j < m.nj(); ++j) {
    const Joint& jt = m.joints[j];
    double target = o.target[j];
    if (jt.mimic_of >= 0) target = jt.mimic_multiplier * o.target[jt.mimic_of] + jt.mimic_offset;
    const double qj = o.q[jt.q_index], vj = o.v[jt.v_index];
    D[jt.q_index] = vj;
    o.tau[jt.v_index] = jt.kp * (target - qj) - (jt.kd + jt.damping) * vj;
  }
  const VecX& qdd = aba(m, o.dyn, o.q, o.v, o.tau);
  Eigen::Map<VecX> vdot(D + m.nq, m.nv);
  vdot = qdd;
  return qdd.allFinite() ? 0 : 1;  // > 0: recoverable, CVODE retries with a smaller step
}

// Owns the SUNDIALS objects of one integration.
struct Cvode {
  SUNContext ctx = nullptr;
  N_Vector y = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver ls = nullptr;
  void* mem = nullptr;
  Cvode() = default;
  Cvode(const Cvode&) = delete;
  Cvode& operator=(const Cvode&) = delete;
  ~Cvode() {
    if (mem) CVodeFree(&mem);
    if (ls) SUNLinSolFree(ls);
    if (A) SUNMatDestroy(A);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }
};

void check(int flag, const char* what, double t = 0) {
  if (flag >= 0) return;
  char* name = CVodeGetReturnFlagName(flag);
  const std::string msg = std::string(what) + " failed with " + (name ? name : "?") + " at t = " + std::to_string(t);
  std::free(name);
  throw Error("", 0, "CVODE", msg);
}

}  // namespace

Trajectory integrateCvode(const Scenario& sc, const CvodeOptions& options) {
  if (!sc.env.planes.empty() || !sc.env.boxes.empty())
    throw Error("", 0, "scenario " + sc.name, "the CVODE reference has no contact model: the environment must be empty");
  const Model& m = *sc.model;
  const long nsamples = samplesOf(sc);
  OdeData ode(sc);
  const sunindextype n = m.nq + m.nv;

  Cvode cv;
  if (SUNContext_Create(nullptr, &cv.ctx) != 0) throw Error("", 0, "CVODE", "SUNContext_Create failed");
  cv.y = N_VNew_Serial(n, cv.ctx);
  double* Y = N_VGetArrayPointer(cv.y);
  Eigen::Map<VecX>(Y, m.nq) = sc.q0;
  Eigen::Map<VecX>(Y + m.nq, m.nv) = sc.v0;
  cv.mem = CVodeCreate(options.adams ? CV_ADAMS : CV_BDF, cv.ctx);
  if (!cv.mem) throw Error("", 0, "CVODE", "CVodeCreate failed");
  check(CVodeInit(cv.mem, rhs, 0.0, cv.y), "CVodeInit");
  check(CVodeSStolerances(cv.mem, options.rtol, options.atol), "CVodeSStolerances");
  check(CVodeSetUserData(cv.mem, &ode), "CVodeSetUserData");
  check(CVodeSetMaxNumSteps(cv.mem, options.max_steps), "CVodeSetMaxNumSteps");
  // Dense Newton with a difference-quotient Jacobian for Adams too: the servos of the light joints
  // (wrists: 100 rad/s, damped at 500 /s) make the ODE stiff enough to stall fixed-point iteration.
  cv.A = SUNDenseMatrix(n, n, cv.ctx);
  cv.ls = SUNLinSol_Dense(cv.y, cv.A, cv.ctx);
  check(CVodeSetLinearSolver(cv.mem, cv.ls, cv.A), "CVodeSetLinearSolver");

  Trajectory out;
  VecX q(m.nq), v(m.nv);
  const auto t0 = std::chrono::steady_clock::now();
  for (long s = 1; s <= nsamples; ++s) {
    const double tout = s * sc.sample_every;
    realtype t = 0;
    check(CVode(cv.mem, tout, cv.y, &t, CV_NORMAL), "CVode", t);
    q = Eigen::Map<const VecX>(Y, m.nq);
    v = Eigen::Map<const VecX>(Y + m.nq, m.nv);
    if (m.floating_base) q.segment<4>(3).normalize();
    record(out, tout, q, v);
  }
  out.wall = seconds(t0);
  long steps = 0, fe = 0, fe_ls = 0;
  CVodeGetNumSteps(cv.mem, &steps);
  CVodeGetNumRhsEvals(cv.mem, &fe);
  CVodeGetNumLinRhsEvals(cv.mem, &fe_ls);
  out.steps = steps;
  out.rhs_evals = fe + fe_ls;
  return out;
}

Errors compare(const Model& m, const Trajectory& ref, const Trajectory& run) {
  Errors e;
  if (run.diverged || run.time.size() != ref.time.size()) {
    e.rms_joint = e.rms_attitude = e.max_joint = e.max_attitude = std::numeric_limits<double>::quiet_NaN();
    return e;
  }
  double sj = 0, sa = 0;
  for (size_t k = 0; k < ref.time.size(); ++k) {
    if (std::abs(run.time[k] - ref.time[k]) > 1e-9)
      throw Error("", 0, "compare", "trajectories sampled at different instants");
    const VecX dq = run.q[k].tail(m.nj()) - ref.q[k].tail(m.nj());
    sj += m.nj() ? dq.squaredNorm() / m.nj() : 0.0;
    e.max_joint = std::max(e.max_joint, m.nj() ? dq.cwiseAbs().maxCoeff() : 0.0);
    if (m.floating_base) {
      const Eigen::Quaterniond a(run.q[k][6], run.q[k][3], run.q[k][4], run.q[k][5]);
      const Eigen::Quaterniond b(ref.q[k][6], ref.q[k][3], ref.q[k][4], ref.q[k][5]);
      const Eigen::Quaterniond r = b.conjugate() * a;
      // atan2 keeps full precision at the 1e-9 rad differences the smallest steps give.
      const double angle = 2 * std::atan2(r.vec().norm(), std::abs(r.w()));
      sa += angle * angle;
      e.max_attitude = std::max(e.max_attitude, angle);
    }
  }
  const double n = std::max<size_t>(ref.time.size(), 1);
  e.rms_joint = std::sqrt(sj / n);
  e.rms_attitude = std::sqrt(sa / n);
  return e;
}

namespace {

Row rowOf(const Model& m, const Trajectory& ref, const Trajectory& run, double dt) {
  Row r;
  r.dt = dt;
  r.errors = compare(m, ref, run);
  r.diverged = run.diverged;
  r.wall = run.wall;
  r.steps = run.steps;
  r.clamped_steps = run.clamped_steps;
  return r;
}

}  // namespace

Table againstSimplan(const Scenario& sc, const std::vector<double>& dts, double reference_dt) {
  const Model& m = *sc.model;
  const Trajectory ref = simulate(sc, reference_dt);
  if (ref.diverged) throw Error("", 0, "scenario " + sc.name, "the reference run diverged");
  Table t;
  t.scenario = sc.name;
  char buf[64];
  std::snprintf(buf, sizeof buf, "simplan at dt = %g s", reference_dt);
  t.reference = buf;
  t.reference_wall = ref.wall;
  t.reference_steps = ref.steps;
  for (double dt : dts) {
    if (std::abs(dt - reference_dt) <= 1e-12 * reference_dt) {
      Row r = rowOf(m, ref, ref, dt);
      r.is_reference = true;
      t.rows.push_back(r);
    } else {
      t.rows.push_back(rowOf(m, ref, simulate(sc, dt), dt));
    }
  }
  return t;
}

Table againstCvode(const Scenario& sc, const std::vector<double>& dts, const CvodeOptions& options) {
  const Model& m = *sc.model;
  const Trajectory ref = integrateCvode(sc, options);
  Table t;
  t.scenario = sc.name;
  char buf[96];
  std::snprintf(buf, sizeof buf, "CVODE %s, rtol %g, atol %g", options.adams ? "Adams" : "BDF", options.rtol,
                options.atol);
  t.reference = buf;
  t.reference_wall = ref.wall;
  t.reference_steps = ref.steps;
  t.reference_rhs_evals = ref.rhs_evals;
  for (double dt : dts) t.rows.push_back(rowOf(m, ref, simulate(sc, dt), dt));
  return t;
}

std::vector<double> figure4TimeSteps() { return {1e-5, 2e-5, 5e-5, 1e-4, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2}; }

}  // namespace simplan::accuracy

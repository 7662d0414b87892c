// Identification with Ceres: weighted residuals of every measured signal over one or more logs,
// Jacobians by central differences of whole rollouts, bounds and an optional robust loss in Ceres,
// standard deviations from ceres::Covariance.
//
// Why a custom CostFunction over a shared rollout cache, not ceres::NumericDiffCostFunction: a
// rollout yields every residual of its log at once, and Ceres evaluates residual blocks one after
// another (num_threads = 1 here, so that results never depend on the thread count). One block per
// log would put the 2P perturbed rollouts of a Jacobian in sequence and would make a robust loss act
// on a whole experiment. So each block is one signal at one row (the unit a robust loss should
// down-weight: one bad sensor sample), and every block reads a cache that, on the first request at
// a new parameter vector, runs all logs x (1 + 2P) rollouts in one parallel batch on the thread
// pool. The differences themselves are central, with steps a fraction of each parameter's range,
// shortened at a bound so that no rollout leaves the box.
#include <ceres/ceres.h>
#include <glog/logging.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>
#include <sstream>

#include "simplan/error.hpp"
#include "simplan/identify.hpp"
#include "simplan/recording.hpp"
#include "simplan/thread_pool.hpp"

namespace simplan {

std::string IdentifyOptions::validate() const {
  if (const std::string why = sim.validate(); !why.empty()) return "simulation: " + why;
  for (double w : weights)
    if (!(w >= 0) || !std::isfinite(w)) return "signal weights must be finite and >= 0";
  if (residual_every < 1) return "solver.residual_every must be >= 1";
  if (!(fd_step > 0 && fd_step < 0.5)) return "solver.fd_step must be in (0, 0.5)";
  if (loss != "none" && loss != "huber" && loss != "cauchy" && loss != "soft_l1")
    return "solver.loss must be none, huber, cauchy or soft_l1";
  if (!(loss_scale > 0)) return "solver.loss_scale must be positive";
  if (max_iterations < 0) return "solver.max_iterations must be >= 0";
  if (restarts < 0) return "solver.restarts must be >= 0";
  if (!(determined_std >= 0) || !std::isfinite(determined_std)) return "solver.determined_std must be >= 0";
  if (!(function_tolerance >= 0) || !(gradient_tolerance >= 0) || !(parameter_tolerance >= 0))
    return "solver tolerances must be >= 0";
  return "";
}

namespace {

// One signal of one row of one log: residual entries [offset, offset + size) of that log's vector.
struct Block {
  int log = 0, offset = 0, size = 0;
};

// Where each scalar residual of a log comes from.
struct Layout {
  std::vector<int> row, channel;  // (entries)
  VecX weight;                    // (entries), 0 where the reading is masked
};

class RolloutCache {
 public:
  RolloutCache(const Model& model, const std::vector<ExperimentLog>& logs, const ParameterSet& set,
               const IdentifyOptions& o, const std::vector<Layout>& layout, ThreadPool& pool)
      : model_(model), logs_(logs), set_(set), o_(o), layout_(layout), pool_(pool) {}

  // Residuals (and Jacobians with respect to u) at x = lower + u (upper - lower); false when a
  // rollout diverged.
  bool ensure(const double* u, bool jacobian) {
    const int P = set_.size();
    VecX xv(P);
    for (int i = 0; i < P; ++i) xv[i] = set_.params[i].lower + u[i] * (set_.params[i].upper - set_.params[i].lower);
    std::lock_guard<std::mutex> lock(mutex_);
    const bool same = have_ && xv == x_;
    if (same && (!jacobian || have_jac_)) return ok_;
    if (same && !ok_) return false;
    std::vector<VecX> xs;
    if (!same) xs.push_back(xv);
    std::vector<double> lo(P), hi(P);
    if (jacobian)
      for (int i = 0; i < P; ++i) {
        const ParameterDef& p = set_.params[i];
        const double h = o_.fd_step * (p.upper - p.lower);
        lo[i] = std::max(p.lower, xv[i] - h);
        hi[i] = std::min(p.upper, xv[i] + h);
        VecX a = xv, b = xv;
        a[i] = lo[i];
        b[i] = hi[i];
        xs.push_back(a);
        xs.push_back(b);
      }
    const int E = static_cast<int>(logs_.size()), K = static_cast<int>(xs.size());
    std::vector<VecX> res(K * E);
    std::vector<char> ok(K * E, 0);
    pool_.parallelFor(K * E, [&](int item, int) {
      const int k = item / E, e = item % E;
      ok[item] = residuals(xs[k].data(), e, res[item]);
    });
    rollouts_ += K * E;
    int base = 0;
    if (!same) {
      x_ = xv;
      have_ = true;
      have_jac_ = false;
      ok_ = true;
      r_.assign(E, VecX());
      for (int e = 0; e < E; ++e) {
        ok_ = ok_ && ok[e];
        r_[e] = res[e];
      }
      base = 1;
    }
    if (jacobian && ok_) {
      J_.assign(E, MatX());
      for (int e = 0; e < E; ++e) {
        J_[e].resize(r_[e].size(), P);
        for (int i = 0; i < P; ++i) {
          const int a = (base + 2 * i) * E + e, b = (base + 2 * i + 1) * E + e;
          if (!ok[a] || !ok[b]) {
            ok_ = false;
            break;
          }
          J_[e].col(i) = (res[b] - res[a]) * ((set_.params[i].upper - set_.params[i].lower) / (hi[i] - lo[i]));
        }
      }
      have_jac_ = ok_;
    }
    return ok_;
  }

  const VecX& r(int e) const { return r_[e]; }
  const MatX& J(int e) const { return J_[e]; }
  long rollouts() const { return rollouts_; }

  // Weighted residuals of log e at parameters x (masked entries 0).
  bool residuals(const double* x, int e, VecX& out) const {
    const Model m = applyParameters(model_, set_, x);
    const Calibration cal = calibrationOf(model_, set_, x);
    const Simulator sim(m, logs_[e].environment, o_.sim);
    MatX pred;
    if (!predictLog(sim, logs_[e], cal, pred)) return false;
    const Layout& L = layout_[e];
    out.resize(L.weight.size());
    VecX rowres(Channels::count(m));
    int last = -1;
    for (Eigen::Index k = 0; k < L.weight.size(); ++k) {
      if (L.row[k] != last) {
        channelResiduals(m, pred, logs_[e].measured, L.row[k], rowres.data());
        last = L.row[k];
      }
      out[k] = L.weight[k] == 0 ? 0.0 : L.weight[k] * rowres[L.channel[k]];
    }
    return out.allFinite();
  }

 private:
  const Model& model_;
  const std::vector<ExperimentLog>& logs_;
  const ParameterSet& set_;
  const IdentifyOptions& o_;
  const std::vector<Layout>& layout_;
  ThreadPool& pool_;
  std::mutex mutex_;
  VecX x_;
  bool have_ = false, have_jac_ = false, ok_ = false;
  std::vector<VecX> r_;
  std::vector<MatX> J_;
  long rollouts_ = 0;
};

// Residual layout: for every used row, each signal's measured channels; returns the count of
// residuals with a non-zero weight.
long buildLayout(const Model& model, const std::vector<ExperimentLog>& logs, const IdentifyOptions& o,
                 std::vector<Layout>& layout, std::vector<Block>& blocks) {
  layout.assign(logs.size(), Layout());
  blocks.clear();
  const int nc = Channels::count(model);
  long count = 0;
  for (size_t e = 0; e < logs.size(); ++e) {
    const ExperimentLog& log = logs[e];
    if (log.qd.cols() != model.nj()) throw Error(log.csv_path, 0, "", "the log was read for another robot");
    Layout& L = layout[e];
    std::vector<double> w;
    for (int r = 0; r < log.rows(); r += o.residual_every) {
      // Blocks: joints, attitude, gyro, then force and moment of each foot.
      int c = 0;
      while (c < nc) {
        const Signal s = Channels::signalOf(model, c);
        int end = c + 1;
        const bool foot = s == Signal::FootForce || s == Signal::FootMoment;
        while (end < nc && Channels::signalOf(model, end) == s && !(foot && (end - Channels::foot(model, 0)) % 3 == 0)) ++end;
        Block b{static_cast<int>(e), static_cast<int>(w.size()), 0};
        bool any = false;
        const double weight = o.weights[static_cast<int>(s)];
        for (int k = c; k < end; ++k) {
          if (!log.present[k] || weight == 0) continue;
          const bool masked = std::isnan(log.measured(r, k));
          L.row.push_back(r);
          L.channel.push_back(k);
          w.push_back(masked ? 0.0 : weight);
          any = any || !masked;
          ++b.size;
        }
        if (b.size > 0 && any) blocks.push_back(b);
        else if (b.size > 0) {  // wholly masked: drop its entries again
          L.row.resize(L.row.size() - b.size);
          L.channel.resize(L.channel.size() - b.size);
          w.resize(w.size() - b.size);
        }
        c = end;
      }
    }
    L.weight = Eigen::Map<const VecX>(w.data(), static_cast<Eigen::Index>(w.size()));
    for (double v : w) count += v != 0;
  }
  return count;
}

class BlockCost : public ceres::CostFunction {
 public:
  BlockCost(RolloutCache& cache, Block b, int P) : cache_(cache), b_(b), P_(P) {
    set_num_residuals(b.size);
    mutable_parameter_block_sizes()->push_back(P);
  }
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const bool jac = jacobians && jacobians[0];
    if (!cache_.ensure(x[0], jac)) return false;
    const VecX& r = cache_.r(b_.log);
    for (int k = 0; k < b_.size; ++k) residuals[k] = r[b_.offset + k];
    if (jac) {
      const MatX& J = cache_.J(b_.log);
      for (int k = 0; k < b_.size; ++k)
        for (int i = 0; i < P_; ++i) jacobians[0][k * P_ + i] = J(b_.offset + k, i);
    }
    return true;
  }

 private:
  RolloutCache& cache_;
  Block b_;
  int P_;
};

// Gaussian priors: (x_i - mean_i) / sigma_i for the parameters that have one (of u, like BlockCost).
class PriorCost : public ceres::CostFunction {
 public:
  PriorCost(const ParameterSet& set, std::vector<int> which) : set_(set), which_(std::move(which)) {
    set_num_residuals(static_cast<int>(which_.size()));
    mutable_parameter_block_sizes()->push_back(set.size());
  }
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const int P = set_.size();
    for (size_t k = 0; k < which_.size(); ++k) {
      const ParameterDef& p = set_.params[which_[k]];
      const double span = p.upper - p.lower;
      residuals[k] = (p.lower + x[0][which_[k]] * span - p.prior_mean) / p.prior_sigma;
      if (jacobians && jacobians[0])
        for (int i = 0; i < P; ++i) jacobians[0][k * P + i] = i == which_[k] ? span / p.prior_sigma : 0.0;
    }
    return true;
  }

 private:
  const ParameterSet& set_;
  std::vector<int> which_;
};

// Unweighted RMS per signal of the cached residuals.
std::array<double, kSignalCount> signalRms(const Model& m, const RolloutCache& cache, const std::vector<Layout>& layout) {
  std::array<double, kSignalCount> sum{}, out;
  std::array<long, kSignalCount> n{};
  for (size_t e = 0; e < layout.size(); ++e) {
    const VecX& r = cache.r(static_cast<int>(e));
    for (Eigen::Index k = 0; k < r.size(); ++k) {
      if (layout[e].weight[k] == 0) continue;
      const int s = static_cast<int>(Channels::signalOf(m, layout[e].channel[k]));
      const double u = r[k] / layout[e].weight[k];
      sum[s] += u * u;
      ++n[s];
    }
  }
  for (int s = 0; s < kSignalCount; ++s) out[s] = n[s] ? std::sqrt(sum[s] / n[s]) : -1.0;
  return out;
}

const char* kUnits[] = {"rad", "rad", "rad/s", "N", "N m"};

// The weighted residuals at the cache's point, one series per log and channel in row order.
std::vector<VecX> residualSeries(const RolloutCache& cache, const std::vector<Layout>& layout, int nc) {
  std::vector<VecX> out;
  for (size_t e = 0; e < layout.size(); ++e) {
    const VecX& r = cache.r(static_cast<int>(e));
    std::vector<std::vector<double>> by_channel(nc);
    for (Eigen::Index k = 0; k < r.size(); ++k)
      if (layout[e].weight[k] != 0) by_channel[layout[e].channel[k]].push_back(r[k]);
    for (const auto& v : by_channel)
      if (v.size() > 1) out.push_back(Eigen::Map<const VecX>(v.data(), static_cast<Eigen::Index>(v.size())));
  }
  return out;
}

}  // namespace

double correlationTime(const std::vector<VecX>& series) {
  double num = 0, den = 0, cap = 1;
  for (const VecX& r : series) {
    const Eigen::Index L = static_cast<Eigen::Index>(std::sqrt(static_cast<double>(r.size())));
    if (L < 2) continue;
    for (Eigen::Index b = 0; b + L <= r.size(); b += L) {
      const double sum = r.segment(b, L).sum();  // L mean
      num += sum * sum;                          // L^2 mean^2
      den += r.segment(b, L).squaredNorm();
    }
    cap = std::max(cap, static_cast<double>(L));
  }
  return den > 0 ? std::clamp(num / den, 1.0, cap) : 1.0;
}

namespace {

// The parameters a fit keeps at their initial values, each with why and its Cramer-Rao std (in
// u, a fraction of its bounds' range).
struct Held {
  std::vector<int> index;
  std::vector<std::string> why;
  std::vector<double> sd;
};

// One fit. With `screen` it first decides what to hold (IdentifyOptions::determined_std) and writes
// it to `held`; else it holds what `held` says.
IdentifySummary identifyOnce(const Model& model, const std::vector<ExperimentLog>& logs, const ParameterSet& set,
                             const IdentifyOptions& o, Held& held, bool screen);

// The exact contact law's part of the std of fit `s` (made with the options `kept`), in place.
void measureExactLaw(const Model& model, const std::vector<ExperimentLog>& logs, const ParameterSet& set,
                     const IdentifyOptions& kept, IdentifySummary& s);

}  // namespace

namespace {

// A parameter's std: its measured parts in quadrature (the noise's, the contact law's, the exact
// law's, the start's and the servo law's); left as it is where the noise's part could not be computed.
void combineStd(ParameterEstimate& e) {
  if (e.std_noise >= 0)
    e.std = std::sqrt(e.std_noise * e.std_noise + e.std_law * e.std_law + e.std_exact * e.std_exact +
                      e.std_start * e.std_start + e.std_pd * e.std_pd);
}

// The schedule of smoothings (IdentifyOptions::smoothing_schedule), holding `held`; its first fit
// screens when `screen` is set.
IdentifySummary identifySchedule(const Model& model, const std::vector<ExperimentLog>& logs, const ParameterSet& set,
                                 const IdentifyOptions& o, Held& held, bool screen) {
  IdentifySummary best;
  long rollouts = 0;
  double seconds = 0;
  int iterations = 0;
  std::vector<std::string> stages;
  std::array<double, kSignalCount> rms_before{};
  double initial_cost = -1;
  std::vector<VecX> ends;  // each smoothing's fit
  size_t kept = 0;
  // One fit at smoothing eps from x0, counted and described.
  auto fitAt = [&](double eps, const VecX& x0, const char* from, bool implicit_pd) {
    ParameterSet start = set;
    for (int i = 0; i < start.size(); ++i) start.params[i].initial = x0[i];  // the priors keep their own means
    IdentifyOptions stage = o;
    stage.sim.contact_smoothing = eps;
    stage.sim.implicit_pd = implicit_pd;
    stage.smoothing_schedule.clear();
    // The first fit decides what the logs determine; the others keep that.
    IdentifySummary s = identifyOnce(model, logs, start, stage, held, screen && stages.empty());
    rollouts += s.rollouts, seconds += s.wall_seconds, iterations += s.iterations;
    char buf[260];
    std::snprintf(buf, sizeof buf, "smoothing %.3g mm%s from %s: cost %.6g -> %.6g in %d iterations", 1e3 * eps,
                  !o.compare_pd_laws ? "" : implicit_pd ? ", implicit PD," : ", explicit PD,", from, s.initial_cost,
                  s.final_cost, s.iterations);
    stages.push_back(buf);
    return s;
  };
  const bool pd = o.sim.implicit_pd;
  for (size_t k = 0; k < o.smoothing_schedule.size(); ++k) {
    // Each fit starts where the last one ended: continuation from a smooth law to a sharp one.
    IdentifySummary s = fitAt(o.smoothing_schedule[k], k == 0 ? set.initial() : ends.back(),
                              k == 0 ? "the robot's values" : "the last fit", pd);
    if (k == 0) rms_before = s.rms_before, initial_cost = s.initial_cost;
    ends.push_back(s.x);
    if (k == 0 || s.final_cost < best.final_cost) {
      best = std::move(s);
      best.smoothing = o.smoothing_schedule[k];
      kept = k;
    }
  }
  if (ends.size() >= 2) {
    // A cost through contact is rough, with many shallow minima, and where a fit stops depends on
    // where it starts: the kept smoothing is fitted once more, from the other end of the schedule
    // (the robot's values when the kept fit came last, else the last fit's result). The better of
    // the two is kept; their difference is the start's part of the std.
    const bool last = kept + 1 == ends.size();
    IdentifySummary again = fitAt(best.smoothing, last ? set.initial() : ends.back(),
                                  last ? "the robot's values" : "the last fit", pd);
    const VecX first = best.x, second = again.x;
    if (again.final_cost < best.final_cost) {
      const double eps = best.smoothing;
      best = std::move(again);
      best.smoothing = eps;
      ends[kept] = best.x;
    }
    // The fit's contact law is a model of the robot's, and the data cannot say which smoothing is
    // right beyond which explains them best: the values' change to the neighbouring smoothings is an
    // error of the fit's model that no amount of data averages out (for a bias linear in the
    // smoothing, 1.5 times the kept fit's own on a 0.5 -> 0.2 mm schedule).
    best.law_measured = true;
    for (int i = 0; i < set.size(); ++i) {
      double d = 0;
      for (const size_t n : {kept - 1, kept + 1})
        if (n < ends.size()) d = std::max(d, std::abs(ends[n][i] - ends[kept][i]));
      ParameterEstimate& e = best.estimates[i];
      e.std_law = d;
      e.std_start = std::abs(second[i] - first[i]);
      combineStd(e);
    }
  }
  if (o.compare_pd_laws) {
    // The servo law is a model of the robot's as the contact law is: the kept fit once more under the
    // other PD law, from its result. The law that explains the logs better is kept; each value's
    // change between the two is the servo law's part of the std. (On MuJoCo's logs, whose servo
    // closes its loop on the measured state, the implicit law's extra dt Kp of damping read as 1.3 to
    // 1.8% more leg gain, at 5 to 26 of the std without this part.)
    try {
      IdentifySummary alt = fitAt(best.smoothing, best.x, "the kept fit", !pd);
      const bool better = alt.final_cost < best.final_cost;
      char buf[200];
      std::snprintf(buf, sizeof buf, "kept the %s PD, whose servo law explains the logs best (cost %.6g against %.6g)",
                    (better ? !pd : pd) ? "implicit" : "explicit", std::min(alt.final_cost, best.final_cost),
                    std::max(alt.final_cost, best.final_cost));
      const VecX before = best.x, other = alt.x;
      if (better) {
        for (int i = 0; i < set.size(); ++i)
          alt.estimates[i].std_law = best.estimates[i].std_law, alt.estimates[i].std_start = best.estimates[i].std_start;
        alt.smoothing = best.smoothing;
        alt.law_measured = best.law_measured;
        best = std::move(alt);
      }
      best.pd_measured = true;
      best.pd_note = buf;
      for (int i = 0; i < set.size(); ++i) {
        ParameterEstimate& e = best.estimates[i];
        e.std_pd = std::abs(other[i] - before[i]);
        combineStd(e);
      }
    } catch (const Error& err) {
      best.pd_note = std::string("the other PD law's fit failed (") + err.what() + "): the servo law's part is not measured";
    }
  }
  // Report against the robot's own values and the whole schedule's work.
  for (int i = 0; i < set.size(); ++i) best.estimates[i].initial = set.params[i].initial;
  best.rms_before = rms_before;
  best.initial_cost = initial_cost;
  best.rollouts = rollouts, best.wall_seconds = seconds, best.iterations = iterations;
  best.stages = std::move(stages);
  return best;
}

}  // namespace

IdentifySummary identify(const Model& model, const std::vector<ExperimentLog>& logs, const ParameterSet& set,
                         const IdentifyOptions& o) {
  Held held;
  IdentifySummary s = o.smoothing_schedule.empty() ? identifyOnce(model, logs, set, o, held, true)
                                                   : identifySchedule(model, logs, set, o, held, true);
  IdentifyOptions kept = o;
  kept.sim.contact_smoothing = o.smoothing_schedule.empty() ? o.sim.contact_smoothing : s.smoothing;
  kept.sim.implicit_pd = s.implicit_pd;
  if (kept.sim.contact_smoothing > 0 && o.covariance) measureExactLaw(model, logs, set, kept, s);
  return s;
}

namespace {

// The parameters the logs do not determine, worst first: each one whose Cramer-Rao std (u = a
// fraction of its bounds' range) exceeds `limit` among those not yet held, judged again after each.
// F is J^T J over every log with the priors' terms: the information at the readings' sigmas, an
// optimistic one (no correlation in time, no model error), so that only what no fit could determine
// is held.
Held undetermined(const MatX& F, double limit) {
  const int P = static_cast<int>(F.rows());
  Held held;
  std::vector<int> free(P);
  for (int i = 0; i < P; ++i) free[i] = i;
  while (!free.empty()) {
    const int n = static_cast<int>(free.size());
    MatX Ff(n, n);
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) Ff(a, b) = F(free[a], free[b]);
    // An eigenvalue below 1e-12 of the largest is a direction the logs do not see at all.
    const Eigen::SelfAdjointEigenSolver<MatX> eig(Ff);
    const VecX lam = eig.eigenvalues();
    const double floor = std::max(1e-12 * lam.maxCoeff(), 1e-300);
    VecX var = VecX::Zero(n);
    for (int k = 0; k < n; ++k) var += eig.eigenvectors().col(k).cwiseAbs2() / std::max(lam[k], floor);
    int worst = 0;
    for (int a = 1; a < n; ++a)
      if (var[a] > var[worst]) worst = a;
    const double sd = std::sqrt(var[worst]);
    if (!(sd > limit)) break;
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "the logs do not determine it: its Cramer-Rao std at the initial values is %.3g of its bounds' "
                  "range (more than %.3g)",
                  sd, limit);
    held.index.push_back(free[worst]);
    held.why.push_back(buf);
    held.sd.push_back(sd);
    free.erase(free.begin() + worst);
  }
  return held;
}

IdentifySummary identifyOnce(const Model& model, const std::vector<ExperimentLog>& logs, const ParameterSet& set,
                             const IdentifyOptions& o, Held& held, bool screen) {
  if (const std::string why = o.validate(); !why.empty()) throw Error("", 0, "identify options", why);
  if (logs.empty()) throw Error("", 0, "logs", "no log to fit");
  if (set.size() == 0) throw Error(set.path, 0, "parameters", "no parameter to fit");
  // Ceres logs through glog, which must be initialised once per process.
  static std::once_flag glog_once;
  std::call_once(glog_once, [] {
    if (google::IsGoogleLoggingInitialized()) return;
    google::InitGoogleLogging("simplan");
    // What Ceres would log (a rank-deficient covariance, say) reaches the caller through the summary.
    FLAGS_minloglevel = google::GLOG_FATAL;
  });
  const auto t0 = std::chrono::steady_clock::now();
  const int P = set.size();

  std::vector<Layout> layout;
  std::vector<Block> blocks;
  const long count = buildLayout(model, logs, o, layout, blocks);
  const int nc = Channels::count(model);
  if (blocks.empty()) throw Error("", 0, "logs", "no measured signal with a non-zero weight to fit");

  ThreadPool pool(o.threads);
  RolloutCache cache(model, logs, set, o, layout, pool);
  std::unique_ptr<ceres::LossFunction> loss;
  if (o.loss == "huber") loss = std::make_unique<ceres::HuberLoss>(o.loss_scale);
  else if (o.loss == "cauchy") loss = std::make_unique<ceres::CauchyLoss>(o.loss_scale);
  else if (o.loss == "soft_l1") loss = std::make_unique<ceres::SoftLOneLoss>(o.loss_scale);

  IdentifySummary s;
  s.residuals = count;
  s.implicit_pd = o.sim.implicit_pd;
  // Ceres works on u in [0, 1]^P, x = lower + u (upper - lower): parameters whose units differ by
  // eight orders of magnitude (contact stiffness, joint offsets) would otherwise make J'J look
  // singular to ceres::Covariance.
  VecX span(P), lower(P);
  for (int i = 0; i < P; ++i) lower[i] = set.params[i].lower, span[i] = set.params[i].upper - set.params[i].lower;
  VecX u = ((set.initial() - lower).array() / span.array()).matrix();
  if (!cache.ensure(u.data(), false))
    throw Error(set.path, 0, "parameters", "the rollout at the initial values diverged");
  s.rms_before = signalRms(model, cache, layout);
  long extra_rollouts = 0;
  if (screen) {
    held = Held{};
    if (o.determined_std > 0) {
      // Whether the robot's motion depends on a parameter is a question for the exact contact law: a
      // smoothed friction cap acts on vertices that stick, and so lends friction an information that
      // the logs of a squat, where nothing slides, do not have. One Jacobian's rollouts.
      IdentifyOptions exact = o;
      exact.sim.contact_smoothing = 0;
      RolloutCache screening(model, logs, set, exact, layout, pool);
      if (!screening.ensure(u.data(), true))
        throw Error(set.path, 0, "parameters", "a rollout next to the initial values diverged under the exact contact law");
      extra_rollouts = screening.rollouts();
      MatX F = MatX::Zero(P, P);
      for (size_t e = 0; e < logs.size(); ++e)
        F.noalias() += screening.J(static_cast<int>(e)).transpose() * screening.J(static_cast<int>(e));
      for (int i = 0; i < P; ++i)
        if (set.params[i].prior_sigma > 0) F(i, i) += std::pow(span[i] / set.params[i].prior_sigma, 2);
      held = undetermined(F, o.determined_std);
      if (static_cast<int>(held.index.size()) == P)
        throw Error(set.path, 0, "parameters", "the logs determine none of the parameters (" +
                                                   set.params[held.index[0]].name + ": " + held.why[0] +
                                                   "); the experiment must move them");
    }
  }
  std::vector<int> held_sorted = held.index;
  std::sort(held_sorted.begin(), held_sorted.end());

  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  for (const Block& b : blocks) problem.AddResidualBlock(new BlockCost(cache, b, P), loss.get(), u.data());
  std::vector<int> with_prior;
  for (int i = 0; i < P; ++i)
    if (set.params[i].prior_sigma > 0) with_prior.push_back(i);
  if (!with_prior.empty()) problem.AddResidualBlock(new PriorCost(set, with_prior), nullptr, u.data());
  for (int i = 0; i < P; ++i) {
    problem.SetParameterLowerBound(u.data(), i, 0.0);
    problem.SetParameterUpperBound(u.data(), i, 1.0);
  }
  if (!held_sorted.empty()) problem.SetManifold(u.data(), new ceres::SubsetManifold(P, held_sorted));

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = o.max_iterations;
  so.function_tolerance = o.function_tolerance;
  so.gradient_tolerance = o.gradient_tolerance;
  so.parameter_tolerance = o.parameter_tolerance;
  so.num_threads = 1;
  so.minimizer_progress_to_stdout = o.progress;
  so.logging_type = o.progress ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  so.use_nonmonotonic_steps = o.nonmonotonic_steps;
  ceres::Solver::Summary cs;
  ceres::Solve(so, &problem, &cs);
  s.initial_cost = cs.initial_cost;
  s.ceres_brief = cs.BriefReport();
  s.ceres_full = cs.FullReport();
  // A restart begins with a fresh trust region where the last run's had collapsed; the iteration
  // budget is shared.
  int iterations = static_cast<int>(cs.iterations.size()) - 1;
  std::string restarts_note;
  for (int k = 0; k < o.restarts && cs.termination_type == ceres::CONVERGENCE && iterations < o.max_iterations; ++k) {
    ceres::Solver::Options ro = so;
    ro.max_num_iterations = o.max_iterations - iterations;
    ceres::Solver::Summary rs;
    ceres::Solve(ro, &problem, &rs);
    iterations += static_cast<int>(rs.iterations.size()) - 1;
    const bool better = rs.final_cost < cs.final_cost * (1 - o.function_tolerance);
    cs = rs;
    const std::string line = "restart " + std::to_string(k + 1) + ": " + rs.BriefReport();
    restarts_note += "; " + line;
    s.ceres_full += "\n" + line + "\n";
    if (!better) break;
  }

  VecX x = lower + (u.array() * span.array()).matrix();
  for (int i : held_sorted) x[i] = set.params[i].initial;  // exactly, not through u's rounding
  s.x = x;
  s.final_cost = cs.final_cost;
  s.iterations = iterations;
  s.usable = cs.IsSolutionUsable();
  s.termination = std::string(ceres::TerminationTypeToString(cs.termination_type)) + ": " + cs.message + restarts_note;
  if (!cache.ensure(u.data(), false)) throw Error("", 0, "identify", "the rollout at the fitted values diverged");
  s.rms_after = signalRms(model, cache, layout);

  VecX stdev = VecX::Constant(P, -1.0);
  if (o.covariance) {
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.num_threads = 1;
    ceres::Covariance cov(co);
    std::vector<std::pair<const double*, const double*>> pairs{{u.data(), u.data()}};
    if (cov.Compute(pairs, &problem)) {
      // In the tangent space of the held parameters' SubsetManifold (the free ones in order), lifted
      // by hand: Ceres 2.1's lift to the ambient space frees memory it does not own here.
      std::vector<int> free;
      for (int i = 0; i < P; ++i)
        if (!std::binary_search(held_sorted.begin(), held_sorted.end(), i)) free.push_back(i);
      const int n = static_cast<int>(free.size());
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> Ct(n, n);
      cov.GetCovarianceBlockInTangentSpace(u.data(), u.data(), Ct.data());
      MatX C = MatX::Zero(P, P);
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) C(free[a], free[b]) = Ct(a, b);
      // The weights are 1/sigma of each reading as the user guessed it; the residual's own scatter
      // (reduced chi-square) corrects that guess.
      const long m = count + static_cast<long>(with_prior.size());
      const long fitted = P - static_cast<long>(held.index.size());
      const double s2 = m > fitted ? 2.0 * cs.final_cost / (m - fitted) : 1.0;
      // Gauss-Newton takes every residual for an independent sample. Model error leaves residuals
      // that drift slowly, so that thousands of rows carry the information of far fewer: their
      // correlation time multiplies the variance.
      s.reduced_chi2 = s2;
      s.correlation_time = correlationTime(residualSeries(cache, layout, nc));
      for (int i = 0; i < P; ++i) stdev[i] = span[i] * std::sqrt(std::max(0.0, C(i, i) * s2 * s.correlation_time));
    } else {
      // Name the parameters the logs do not move at all (zero Jacobian columns), the usual cause.
      std::string unmoved;
      if (cache.ensure(u.data(), true)) {
        VecX norm2 = VecX::Zero(P);
        for (size_t e = 0; e < logs.size(); ++e) norm2 += cache.J(static_cast<int>(e)).colwise().squaredNorm().transpose();
        for (int i = 0; i < P; ++i)
          if (!(norm2[i] > 1e-24 * norm2.maxCoeff())) unmoved += (unmoved.empty() ? "" : ", ") + set.params[i].name;
      }
      s.covariance_message = "ceres::Covariance failed: the Jacobian is rank-deficient; " +
                             (unmoved.empty() ? std::string("some combination of parameters is not determined by the logs")
                                              : "the logs do not depend on " + unmoved);
    }
  }
  for (int i = 0; i < P; ++i) {
    const ParameterDef& p = set.params[i];
    const double span = p.upper - p.lower;
    ParameterEstimate e;
    e.name = p.name;
    e.initial = p.initial, e.value = x[i];
    e.std = e.std_noise = stdev[i];
    e.lower = p.lower, e.upper = p.upper;
    e.at_bound = x[i] <= p.lower + 1e-9 * span || x[i] >= p.upper - 1e-9 * span;
    s.estimates.push_back(e);
  }
  for (size_t k = 0; k < held.index.size(); ++k) {
    ParameterEstimate& e = s.estimates[held.index[k]];
    e.held = held.why[k];
    e.std = e.std_noise = held.sd[k] * (e.upper - e.lower);
    e.at_bound = false;
  }
  s.rollouts = cache.rollouts() + extra_rollouts;
  s.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

// A smoothed contact law is a model of the robot's exact one, and the smoothing schedule sees only
// how the values move between smoothings, not how far the remaining smoothing still is from the
// exact law. So the exact law's residuals at the fit are asked directly: a Gauss-Newton step with the
// kept law's Jacobian (and the priors' curvature) toward what the exact residuals would fit,
// delta = -H^-1 J^T (r_exact - r_kept), once with reset and once with dragged anchors (which one
// the robot's contact resembles, the fit cannot know). The larger of the two steps, per value and
// kept within the bounds, is the exact law's part of the std. On exact-law logs of the sit-down it
// predicts the kept fit's remaining error in sign and size for the knee offset, the trunk mass and
// the leg gains (docs/identification.md). One Jacobian and four rollouts per log.
constexpr int kExactSteps = 4;

void measureExactLaw(const Model& model, const std::vector<ExperimentLog>& logs, const ParameterSet& set,
                     const IdentifyOptions& kept, IdentifySummary& s) {
  const int P = set.size();
  std::vector<Layout> layout;
  std::vector<Block> blocks;
  buildLayout(model, logs, kept, layout, blocks);
  ThreadPool pool(kept.threads);
  VecX u(P), span(P);
  std::vector<int> free;
  for (int i = 0; i < P; ++i) {
    span[i] = set.params[i].upper - set.params[i].lower;
    u[i] = (s.x[i] - set.params[i].lower) / span[i];
    if (s.estimates[i].held.empty()) free.push_back(i);
  }
  const int n = static_cast<int>(free.size());
  RolloutCache cache(model, logs, set, kept, layout, pool);
  if (n == 0 || !cache.ensure(u.data(), true)) {
    s.exact_note = "not measured: a rollout next to the fitted values diverged under the kept law";
    return;
  }
  long rollouts = cache.rollouts();
  MatX H = MatX::Zero(n, n);
  for (size_t e = 0; e < logs.size(); ++e) {
    const MatX& J = cache.J(static_cast<int>(e));
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) H(a, b) += J.col(free[a]).dot(J.col(free[b]));
  }
  // The priors' curvature in the unit box (0 without a prior): in H, and in the steps' gradient.
  VecX prior_h = VecX::Zero(n);
  for (int a = 0; a < n; ++a)
    if (set.params[free[a]].prior_sigma > 0) prior_h[a] = std::pow(span[free[a]] / set.params[free[a]].prior_sigma, 2);
  H.diagonal() += prior_h;
  const Eigen::LDLT<MatX> solve(H);
  // The data's cost plus the priors', the objective the steps' gradient belongs to.
  const auto fullCost = [&](const RolloutCache& c, const VecX& at_u) {
    double sum = 0;
    for (size_t e = 0; e < logs.size(); ++e) sum += 0.5 * c.r(static_cast<int>(e)).squaredNorm();
    for (int a = 0; a < n; ++a) {
      const ParameterDef& p = set.params[free[a]];
      if (p.prior_sigma > 0)
        sum += 0.5 * std::pow((p.lower + at_u[free[a]] * span[free[a]] - p.prior_mean) / p.prior_sigma, 2);
    }
    return sum;
  };
  VecX largest = VecX::Zero(P);
  std::string costs;
  for (const AnchorMode anchor : {AnchorMode::Reset, AnchorMode::Drag}) {
    IdentifyOptions exact = kept;
    exact.sim.contact_smoothing = 0;
    exact.sim.anchor = anchor;
    RolloutCache ex(model, logs, set, exact, layout, pool);
    const bool ok = ex.ensure(u.data(), false);
    rollouts += ex.rollouts();
    const char* name = anchor == AnchorMode::Reset ? "reset" : "dragged";
    if (!ok) {
      s.exact_note = std::string("not measured: the rollout at the fitted values diverged under the exact law with ") +
                     name + " anchors";
      s.exact_step_reset.resize(0), s.exact_step_drag.resize(0);
      s.rollouts += rollouts;
      return;
    }
    // Chord iterations from the fit: the exact law's residuals at each new point, the kept law's
    // Jacobian throughout (the exact law's own is rough at any finite-difference step). Each step
    // must lower the exact law's cost, or half of it must; at most kExactSteps, since the part is a
    // size, not a new fit.
    const double cost = fullCost(ex, u);
    double at = cost;
    VecX uk = u;
    std::vector<VecX> rk;  // the exact law's residuals at uk
    for (size_t e = 0; e < logs.size(); ++e) rk.push_back(ex.r(static_cast<int>(e)));
    for (int it = 0; it < kExactSteps; ++it) {
      VecX g = VecX::Zero(n);
      for (size_t e = 0; e < logs.size(); ++e) {
        const MatX& J = cache.J(static_cast<int>(e));
        const VecX dr = rk[e] - cache.r(static_cast<int>(e));
        for (int a = 0; a < n; ++a) g[a] += J.col(free[a]).dot(dr);
      }
      // The priors pull back by what the steps so far moved (their gradient is linear in u).
      for (int a = 0; a < n; ++a) g[a] += prior_h[a] * (uk[free[a]] - u[free[a]]);
      const VecX step = -solve.solve(g);
      bool moved = false;
      for (const double fraction : {1.0, 0.5}) {
        VecX trial = uk;
        for (int a = 0; a < n; ++a) trial[free[a]] = std::clamp(uk[free[a]] + fraction * step[a], 0.0, 1.0);
        RolloutCache next(model, logs, set, exact, layout, pool);
        const bool fine = next.ensure(trial.data(), false);
        rollouts += next.rollouts();
        if (fine && fullCost(next, trial) < at) {
          at = fullCost(next, trial);
          uk = trial;
          for (size_t e = 0; e < logs.size(); ++e) rk[e] = next.r(static_cast<int>(e));
          moved = true;
          break;
        }
      }
      if (!moved) break;
    }
    VecX& signed_step = anchor == AnchorMode::Reset ? s.exact_step_reset : s.exact_step_drag;
    signed_step = VecX::Zero(P);
    for (int a = 0; a < n; ++a) {
      const int i = free[a];
      signed_step[i] = (uk[i] - u[i]) * span[i];
      largest[i] = std::max(largest[i], std::abs(signed_step[i]));
    }
    char buf[120];
    std::snprintf(buf, sizeof buf, "%s%.6g -> %.6g with %s anchors", costs.empty() ? "" : ", ", cost, at, name);
    costs += buf;
  }
  const double kept_cost = fullCost(cache, u);
  char buf[120];
  std::snprintf(buf, sizeof buf, " (the kept law's %.6g)", kept_cost);
  s.exact_note = "its cost, priors included, at the fitted values and after the chord steps: " + costs + buf;
  s.exact_measured = true;
  s.rollouts += rollouts;
  for (int i = 0; i < P; ++i) {
    s.estimates[i].std_exact = largest[i];
    combineStd(s.estimates[i]);
  }
}

}  // namespace

std::string IdentifySummary::brief() const {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%d iterations, cost %.6g -> %.6g, %ld rollouts in %.1f s, %s", iterations,
                initial_cost, final_cost, rollouts, wall_seconds, termination.c_str());
  return buf;
}

std::string IdentifySummary::report() const {
  std::ostringstream o;
  char buf[256];
  // The measured parts of the std, in the order combineStd() adds them.
  std::string parts;
  if (reduced_chi2 >= 0 && (law_measured || exact_measured || pd_measured)) {
    parts = "noise";
    if (law_measured) parts += ", law";
    if (exact_measured) parts += ", exact law";
    if (law_measured) parts += ", start";
    if (pd_measured) parts += ", servo law";
  }
  o << "parameter                         initial          fitted             std" << (parts.empty() ? "" : "   (" + parts + ")")
    << "\n";
  for (const auto& e : estimates) {
    std::snprintf(buf, sizeof buf, "%-30s %12.6g  %14.8g  %14.4g", e.name.c_str(), e.initial, e.value, e.std);
    o << buf;
    if (!parts.empty()) {
      std::snprintf(buf, sizeof buf, "   (%.3g", e.std_noise);
      std::string line = buf;
      const auto add = [&](bool on, double v) {
        if (!on) return;
        std::snprintf(buf, sizeof buf, ", %.3g", v);
        line += buf;
      };
      add(law_measured, e.std_law);
      add(exact_measured, e.std_exact);
      add(law_measured, e.std_start);
      add(pd_measured, e.std_pd);
      o << line << ")";
    }
    o << (e.at_bound ? "  (at a bound)" : "") << (e.held.empty() ? "" : "  (held)") << "\n";
  }
  for (const auto& e : estimates)
    if (!e.held.empty()) {
      std::snprintf(buf, sizeof buf, "held: %s at its initial value %.6g, not fitted: ", e.name.c_str(), e.value);
      o << buf << e.held << "; its std is that Cramer-Rao std, a lower bound\n";
    }
  if (!covariance_message.empty()) o << covariance_message << "\n";
  for (const std::string& line : stages) o << "continuation: " << line << "\n";
  if (!stages.empty()) {
    std::snprintf(buf, sizeof buf, "continuation: kept the fit with smoothing %.3g mm, whose law explains the logs best\n",
                  1e3 * smoothing);
    o << buf;
  }
  if (!pd_note.empty()) o << "servo law: " << pd_note << "\n";
  if (reduced_chi2 >= 0) {
    std::snprintf(buf, sizeof buf,
                  "std: residuals %.3g times the readings' sigmas (reduced chi-square %.3g), correlated over %.3g "
                  "samples (the variance times that)\n",
                  std::sqrt(reduced_chi2), reduced_chi2, correlation_time);
    o << buf;
    if (reduced_chi2 > 4)
      o << "std: the sensor noise explains less than half of the residuals; model error dominates them, and "
           "the std assume it is random: take them as a lower bound\n";
    if (law_measured)
      o << "std: the law's part is each value's change to the neighbouring smoothing of the schedule (the "
           "error of the fit's own contact law), the start's the distance between the kept smoothing's fits "
           "from two starts\n";
    else
      o << "std: one contact law; how much the values depend on it is not measured (a schedule of "
           "smoothings in simulation.contact_smoothing measures it): take the std as a lower bound\n";
    if (exact_measured)
      o << "std: the exact law's part is how far chord steps from the fit on the exact contact law's residuals "
           "move each value (the larger of reset and dragged anchors)\n";
    if (!exact_note.empty()) o << "exact law: " << exact_note << "\n";
    if (pd_measured)
      o << "std: the servo law's part is each value's change between the fits under the implicit and the "
           "explicit PD\n";
    if (termination.rfind("CONVERGENCE", 0) != 0)
      o << "std: Ceres stopped before it converged; the fitted values can be farther from the best fit than "
           "the std say\n";
  }
  o << "residual RMS (unweighted)         before           after\n";
  for (int k = 0; k < kSignalCount; ++k) {
    if (rms_before[k] < 0) continue;
    std::snprintf(buf, sizeof buf, "%-18s %-10s %12.6g  %14.6g\n", signalName(static_cast<Signal>(k)), kUnits[k],
                  rms_before[k], rms_after[k]);
    o << buf;
  }
  o << "Ceres: " << ceres_brief << "\n" << brief() << "\n";
  return o.str();
}

void writeIdentified(const std::string& path, const IdentifySummary& s, const std::vector<std::string>& logs,
                     const std::vector<std::optional<double>>* truth) {
  YAML::Emitter y;
  y.SetDoublePrecision(12);
  y << YAML::BeginMap;
  y << YAML::Key << "logs" << YAML::Value << YAML::Flow << logs;
  y << YAML::Key << "parameters" << YAML::Value << YAML::BeginMap;
  for (size_t i = 0; i < s.estimates.size(); ++i) {
    const ParameterEstimate& e = s.estimates[i];
    y << YAML::Key << e.name << YAML::Value << YAML::Flow << YAML::BeginMap;
    y << YAML::Key << "value" << YAML::Value << e.value;
    y << YAML::Key << "std" << YAML::Value << e.std;
    y << YAML::Key << "std_noise" << YAML::Value << e.std_noise;
    if (s.law_measured) {
      y << YAML::Key << "std_law" << YAML::Value << e.std_law;
      y << YAML::Key << "std_start" << YAML::Value << e.std_start;
    }
    if (s.exact_measured) {
      y << YAML::Key << "std_exact" << YAML::Value << e.std_exact;
      y << YAML::Key << "exact_step_reset" << YAML::Value << s.exact_step_reset[static_cast<Eigen::Index>(i)];
      y << YAML::Key << "exact_step_dragged" << YAML::Value << s.exact_step_drag[static_cast<Eigen::Index>(i)];
    }
    if (s.pd_measured) y << YAML::Key << "std_pd" << YAML::Value << e.std_pd;
    y << YAML::Key << "initial" << YAML::Value << e.initial;
    y << YAML::Key << "lower" << YAML::Value << e.lower;
    y << YAML::Key << "upper" << YAML::Value << e.upper;
    y << YAML::Key << "at_bound" << YAML::Value << e.at_bound;
    if (!e.held.empty()) y << YAML::Key << "held" << YAML::Value << e.held;
    if (truth && (*truth)[i]) {
      const double t = *(*truth)[i];
      y << YAML::Key << "truth" << YAML::Value << t;
      y << YAML::Key << "error" << YAML::Value << e.value - t;
      if (t != 0) y << YAML::Key << "relative_error" << YAML::Value << (e.value - t) / std::abs(t);
    }
    y << YAML::EndMap;
  }
  y << YAML::EndMap;
  y << YAML::Key << "residual_rms" << YAML::Value << YAML::BeginMap;
  for (int k = 0; k < kSignalCount; ++k) {
    if (s.rms_before[k] < 0) continue;
    y << YAML::Key << signalName(static_cast<Signal>(k)) << YAML::Value << YAML::Flow << YAML::BeginMap
      << YAML::Key << "before" << YAML::Value << s.rms_before[k] << YAML::Key << "after" << YAML::Value
      << s.rms_after[k] << YAML::Key << "unit" << YAML::Value << kUnits[k] << YAML::EndMap;
  }
  y << YAML::EndMap;
  y << YAML::Key << "residuals" << YAML::Value << s.residuals;
  y << YAML::Key << "covariance" << YAML::Value << (s.covariance_message.empty() ? "ok" : s.covariance_message);
  if (!s.stages.empty()) {
    y << YAML::Key << "continuation" << YAML::Value << YAML::BeginMap;
    y << YAML::Key << "kept_smoothing" << YAML::Value << s.smoothing;
    y << YAML::Key << "fits" << YAML::Value << s.stages;
    y << YAML::EndMap;
  }
  if (s.reduced_chi2 >= 0) {
    y << YAML::Key << "std_accounts_for" << YAML::Value << YAML::Flow << YAML::BeginMap;
    y << YAML::Key << "reduced_chi2" << YAML::Value << s.reduced_chi2;
    y << YAML::Key << "correlation_time" << YAML::Value << s.correlation_time;
    y << YAML::Key << "contact_law" << YAML::Value << (s.law_measured ? "measured" : "not measured");
    y << YAML::Key << "exact_law" << YAML::Value << (s.exact_measured ? "measured" : "not measured");
    y << YAML::Key << "servo_law" << YAML::Value << (s.pd_measured ? "measured" : "not measured");
    y << YAML::EndMap;
  }
  if (!s.pd_note.empty()) {
    y << YAML::Key << "servo_law" << YAML::Value << YAML::Flow << YAML::BeginMap;
    y << YAML::Key << "kept" << YAML::Value << (s.implicit_pd ? "implicit" : "explicit");
    y << YAML::Key << "note" << YAML::Value << s.pd_note;
    y << YAML::EndMap;
  }
  y << YAML::Key << "ceres" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "termination" << YAML::Value << s.termination;
  y << YAML::Key << "usable" << YAML::Value << s.usable;
  y << YAML::Key << "iterations" << YAML::Value << s.iterations;
  y << YAML::Key << "initial_cost" << YAML::Value << s.initial_cost;
  y << YAML::Key << "final_cost" << YAML::Value << s.final_cost;
  y << YAML::Key << "rollouts" << YAML::Value << s.rollouts;
  y << YAML::Key << "wall_seconds" << YAML::Value << s.wall_seconds;
  y << YAML::Key << "brief" << YAML::Value << s.ceres_brief;
  y << YAML::Key << "full_report" << YAML::Value << YAML::Literal << s.ceres_full;
  y << YAML::EndMap;
  y << YAML::EndMap;
  writeFileAtomically(path, std::string("# Fitted by simplan identify (docs/formats.md, \"identified.yaml\")\n") +
                                y.c_str() + "\n");
}

}  // namespace simplan

// minimizeNlp(): Ipopt through its TNLP interface, with finite-difference derivatives.
#include "simplan/nlp.hpp"

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include <chrono>
#include <cmath>
#include <limits>

#include "simplan/error.hpp"

namespace simplan {

std::string NlpOptions::validate() const {
  if (max_iterations < 0) return "max_iterations must not be negative";
  if (!(fd_step > 0 && fd_step < 0.5)) return "fd_step must be in (0, 0.5)";
  if (!(tolerance > 0)) return "tolerance must be positive";
  if (max_seconds < 0) return "max_seconds must not be negative";
  return "";
}

MatX finiteDifferenceJacobian(const NlpBatchFunction& f, const VecX& x, int m, double h, bool central,
                              long* evaluations) {
  const int n = static_cast<int>(x.size());
  // Central: the stencil [x - h, x + h] per variable, moved inside the box keeping its width.
  // Forward: x itself and x + h (x - h at an upper bound).
  std::vector<VecX> pts;
  std::vector<double> lo(n), hi(n);
  if (!central) pts.push_back(x);
  for (int i = 0; i < n; ++i) {
    VecX p = x;
    if (central) {
      double a = x[i] - h, b = x[i] + h;
      if (b > 1) a -= b - 1, b = 1;
      if (a < 0) b -= a, a = 0;
      lo[i] = a, hi[i] = b;
      p[i] = b;
      pts.push_back(p);
      p[i] = a;
      pts.push_back(p);
    } else {
      const double step = x[i] + h <= 1 ? h : -h;
      p[i] = x[i] + step;
      lo[i] = std::min(x[i], p[i]), hi[i] = std::max(x[i], p[i]);
      pts.push_back(p);
    }
  }
  std::vector<VecX> out;
  f(pts, out);
  if (evaluations) *evaluations += static_cast<long>(pts.size());
  MatX J(m + 1, n);
  for (int i = 0; i < n; ++i) {
    if (central) J.col(i) = (out[2 * i] - out[2 * i + 1]) / (hi[i] - lo[i]);
    else J.col(i) = (out[1 + i] - out[0]) / (pts[1 + i][i] - x[i]);
  }
  return J;
}

namespace {

using Ipopt::Index;
using Ipopt::Number;

class FiniteDifferenceTnlp final : public Ipopt::TNLP {
 public:
  FiniteDifferenceTnlp(int n, int m, const NlpBatchFunction& f, const VecX& x0, const NlpOptions& o,
                       NlpSummary& s, const std::vector<char>& equality)
      : n_(n), m_(m), f_(f), x0_(x0), o_(o), s_(s), equality_(equality), start_(std::chrono::steady_clock::now()) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h, IndexStyleEnum& style) override {
    n = n_;
    m = m_;
    nnz_jac = n_ * m_;
    nnz_h = 0;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index, Number* xl, Number* xu, Index, Number* gl, Number* gu) override {
    for (int i = 0; i < n_; ++i) xl[i] = 0, xu[i] = 1;
    for (int j = 0; j < m_; ++j) gl[j] = !equality_.empty() && equality_[j] ? 0 : -1e19, gu[j] = 0;
    return true;
  }
  bool get_starting_point(Index, bool, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    for (int i = 0; i < n_; ++i) x[i] = std::clamp(x0_[i], 0.0, 1.0);
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& f) override {
    if (!values(x)) return false;
    f = fg_[0];
    return true;
  }
  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    if (!values(x)) return false;
    for (int j = 0; j < m_; ++j) g[j] = fg_[1 + j];
    return true;
  }
  bool eval_grad_f(Index, const Number* x, bool, Number* grad) override {
    if (!jacobian(x)) return false;
    for (int i = 0; i < n_; ++i) grad[i] = J_(0, i);
    return true;
  }
  bool eval_jac_g(Index, const Number* x, bool, Index, Index, Index* row, Index* col, Number* values) override {
    if (!values) {
      for (int j = 0, k = 0; j < m_; ++j)
        for (int i = 0; i < n_; ++i, ++k) row[k] = j, col[k] = i;
      return true;
    }
    if (!jacobian(x)) return false;
    for (int j = 0, k = 0; j < m_; ++j)
      for (int i = 0; i < n_; ++i, ++k) values[k] = J_(1 + j, i);
    return true;
  }
  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number, Number, Number, Number, Number, Number,
                             Number, Number, Index, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    s_.iterations = iter;
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    return !(o_.max_seconds > 0 && t > o_.max_seconds);
  }
  void finalize_solution(Ipopt::SolverReturn, Index, const Number* x, const Number*, const Number*, Index,
                         const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    final_x_ = Eigen::Map<const VecX>(x, n_);
  }

  VecX final_x_;
  VecX best_feasible_x_;
  double best_feasible_f_ = std::numeric_limits<double>::infinity();

 private:
  bool same(const Number* x, const VecX& at) const {
    if (at.size() != n_) return false;
    for (int i = 0; i < n_; ++i)
      if (x[i] != at[i]) return false;
    return true;
  }
  bool values(const Number* x) {
    if (same(x, fg_at_)) return fg_.allFinite();
    fg_at_ = Eigen::Map<const VecX>(x, n_);
    std::vector<VecX> out;
    f_({fg_at_}, out);
    ++s_.evaluations;
    fg_ = out.at(0);
    if (fg_.size() != m_ + 1) throw std::logic_error("NLP batch function returned the wrong number of values");
    if (fg_.allFinite() && feasible(fg_) && fg_[0] < best_feasible_f_)
      best_feasible_f_ = fg_[0], best_feasible_x_ = fg_at_;
    return fg_.allFinite();
  }
  bool feasible(const VecX& fg) const {
    for (int j = 0; j < m_; ++j) {
      const bool eq = !equality_.empty() && equality_[j];
      if (eq ? std::abs(fg[1 + j]) > 1e-6 : fg[1 + j] > 1e-8) return false;
    }
    return true;
  }
  bool jacobian(const Number* x) {
    if (same(x, J_at_)) return J_.allFinite();
    J_at_ = Eigen::Map<const VecX>(x, n_);
    J_ = finiteDifferenceJacobian(f_, J_at_, m_, o_.fd_step, o_.central, &s_.evaluations);
    return J_.allFinite();
  }

  int n_, m_;
  const NlpBatchFunction& f_;
  VecX x0_;
  const NlpOptions& o_;
  NlpSummary& s_;
  std::vector<char> equality_;
  std::chrono::steady_clock::time_point start_;
  VecX fg_at_, fg_, J_at_;
  MatX J_;
};

const char* statusName(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    default: return "Internal_Error";
  }
}

}  // namespace

NlpSummary minimizeNlp(int n, int m, const NlpBatchFunction& f, const VecX& x0, const NlpOptions& o,
                       const std::vector<char>& equality) {
  if (!equality.empty() && static_cast<int>(equality.size()) != m) throw Error("", 0, "refine", "equality flags: wrong count");
  if (const std::string why = o.validate(); !why.empty()) throw Error("", 0, "refine", why);
  if (x0.size() != n) throw Error("", 0, "refine", "starting point has the wrong size");
  NlpSummary s;
  const auto t0 = std::chrono::steady_clock::now();
  {
    std::vector<VecX> out;
    f({x0}, out);
    ++s.evaluations;
    s.f_start = out.at(0)[0];
    s.g_start = out.at(0).tail(m);
  }
  Ipopt::SmartPtr<FiniteDifferenceTnlp> nlp = new FiniteDifferenceTnlp(n, m, f, x0, o, s, equality);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", o.print_level);
  app->Options()->SetStringValue("sb", "yes");  // no banner
  app->Options()->SetStringValue("hessian_approximation", "limited-memory");
  app->Options()->SetIntegerValue("max_iter", o.max_iterations);
  app->Options()->SetNumericValue("tol", o.tolerance);
  if (app->Initialize() != Ipopt::Solve_Succeeded) throw Error("", 0, "refine", "Ipopt failed to initialize");
  const Ipopt::ApplicationReturnStatus r = app->OptimizeTNLP(nlp);
  s.status = statusName(r);
  s.success = r == Ipopt::Solve_Succeeded || r == Ipopt::Solved_To_Acceptable_Level;
  s.x = nlp->final_x_.size() == n ? nlp->final_x_ : x0;
  if (!s.success && nlp->best_feasible_x_.size() == n) s.x = nlp->best_feasible_x_;
  std::vector<VecX> out;
  f({s.x}, out);
  ++s.evaluations;
  s.f_final = out.at(0)[0];
  s.g_final = out.at(0).tail(m);
  s.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

}  // namespace simplan

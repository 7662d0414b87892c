#pragma once
// Stage 2's solver: Ipopt on a box-bounded NLP whose functions are only known by evaluation,
//   minimize f(x)  subject to  g_i(x) <= 0,  x in [0, 1]^n,
// with gradients and Jacobians from finite differences. All the points of one difference stencil
// (1 + 2n for central differences) go to the caller's batch function at once, so that the caller
// can evaluate them in parallel; Ipopt's Hessian is its limited-memory (L-BFGS) approximation.
// Options in, Summary out, as everywhere in simplan.
#include <functional>
#include <string>
#include <vector>

#include "simplan/spatial.hpp"

namespace simplan {

// Evaluates every x into out[k] = [f, g_1 .. g_m] (out resized by the callee).
using NlpBatchFunction = std::function<void(const std::vector<VecX>& x, std::vector<VecX>& out)>;

struct NlpOptions {
  int max_iterations = 50;
  double max_seconds = 0;      // 0: no limit (Ipopt's max_cpu_time is per process; this is wall time)
  double tolerance = 1e-6;     // Ipopt's tol
  double fd_step = 1e-4;       // finite-difference step, in the unit box
  bool central = true;         // central differences (2n points), else forward (n points)
  int print_level = 0;         // Ipopt's print_level (0: silent)
  std::string validate() const;
};

struct NlpSummary {
  std::string status;          // Ipopt's return status, e.g. "Solve_Succeeded", "Infeasible_Problem_Detected"
  bool success = false;        // Ipopt reported a (locally) optimal or acceptable point
  int iterations = 0;
  long evaluations = 0;        // points evaluated, difference stencils included
  VecX x;                      // the final point (the best feasible point seen when Ipopt failed)
  double f_start = 0, f_final = 0;
  VecX g_start, g_final;
  double wall_seconds = 0;
};

// Finite-difference gradient / Jacobian of the m+1 functions at x (columns: variables), a stencil
// shifted inside [0, 1] at the bounds. Exposed for tests.
MatX finiteDifferenceJacobian(const NlpBatchFunction& f, const VecX& x, int m, double step, bool central,
                              long* evaluations = nullptr);

// `equality` (empty, or m flags) marks constraints that must hold as g_i(x) = 0.
NlpSummary minimizeNlp(int n, int m, const NlpBatchFunction& f, const VecX& x0, const NlpOptions& options,
                       const std::vector<char>& equality = {});

}  // namespace simplan

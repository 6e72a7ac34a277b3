// proxima/solver/sqp.hpp: a primal-dual interior-point SQP for the sparse NLP of nlp.hpp
//
//   min f(w)  s.t.  c(w) = 0,  g(w) - s = 0,  s >= 0,  w_L <= w <= w_U,
//
// solved through the barrier problems  min f - mu sum log(bound slacks)  for mu -> 0 (monotone
// Fiacco-McCormick update), with exact Lagrangian Hessians. Each iteration takes one Newton step on the
// primal-dual barrier KKT conditions; with Sigma_x = Z_L/(w - w_L) + Z_U/(w_U - w) and
// Sigma_s = Z_s/(s - s_L), the slacks and the inequality multipliers are eliminated and the step solves
//
//   [ W + Sigma_x + J_g^T Sigma_s J_g + delta_w I    J_c^T       ] [dw  ]     [ r_w ]
//   [ J_c                                            -delta_c I  ] [dy_c] = - [ c   ]
//
// (kkt.hpp), then ds = J_g dw + (g - s), dy_g = Sigma_s ds + r_s and the bound-multiplier steps follow.
// delta_w is raised until the inertia is (n, m_eq) (the reduced Hessian is then positive definite:
// this convexifies a non-convex cost such as -log p); delta_c > 0 only when K is singular.
// Steps keep a fraction tau = max(0.99, 1 - mu) of the distance to the bounds; a filter line search on
// (theta, phi_mu), theta = ||c||_1 + ||g - s||_1, with second-order corrections globalises the method,
// and a feasibility restoration (damped Newton on ||c||^2 + ||g - s||^2 with a proximal term and its
// own barrier) takes over when the line search fails; when restoration converges to a stationary
// point of the infeasibility the problem is reported infeasible.
//
// The algorithm follows the structure of Waechter & Biegler, "On the implementation of an
// interior-point filter line-search algorithm for large-scale nonlinear programming", Math. Prog. 106
// (2006); the constants named in SqpOptions are the ones given there. The code is this project's.
//
// Memory: every buffer is sized in the constructor (workspace once, KKT symbolic analysis once); an
// iteration allocates nothing. Numerical trouble ends the solve with a SolveStatus, never an exception.
//
// Where the parts are: the options (sqp_options.hpp) and the result (sqp_result.hpp); the state
// (iterate.hpp, in the workspace of sqp_workspace.hpp); the scaled NLP (scaling.hpp); the barrier
// terms (interior_point.hpp); the starting point (initial_point.hpp); the Newton step with its inertia
// correction (newton_step.hpp, on kkt.hpp); the filter line search (filter.hpp,
// filter_line_search.hpp); the restoration (restoration.hpp); the termination test (optimality.hpp);
// the log (sqp_log.hpp). SqpSolver below runs them.
#pragma once

#include "proxima/core/fwd.hpp"
#include "proxima/core/status.hpp"
#include "proxima/solver/kkt.hpp"
#include "proxima/solver/nlp.hpp"
#include "proxima/solver/sqp_options.hpp"
#include "proxima/solver/sqp_result.hpp"
#include "proxima/solver/sqp_workspace.hpp"

namespace proxima {
namespace solver {

class SqpSolver {
 public:
  /// Queries dims, patterns, bounds and stages of `nlp` (which must outlive the solver), checks them
  /// (DimensionError/ValueError), builds and analyses the KKT matrix and sizes every buffer.
  explicit SqpSolver(Nlp& nlp, const SqpOptions& options = SqpOptions());

  const KktSystem& kkt() const { return *ws_.kkt; }
  KktSystem& kkt() { return *ws_.kkt; }
  const SqpOptions& options() const { return opt_; }
  SolveStatus status() const { return status_; }
  bool finished() const { return finished_; }
  int iteration() const { return ws_.iteration; }
  /// The barrier parameter mu of the current iterate.
  double barrier_parameter() const { return ws_.mu; }
  /// Statistics of the current solve so far (no copy of the iterate, unlike result()).
  const SqpStatistics& statistics() const { return ws_.stats; }

  /// Solves from Nlp::initial_point().
  SqpResult solve();
  /// Solves from the primal point w0 (multipliers initialised by least squares).
  SqpResult solve(const VecCRef& w0);
  /// Solves from a primal-dual point.
  SqpResult solve(const WarmStart& ws);

  /// Initialises the iterate at w0 (and the multipliers of ws, if given); evaluates everything at the
  /// starting point and tests it for convergence. Returns false if the solve is already finished.
  bool start(const VecCRef& w0, const WarmStart* ws);

  /// One iteration: barrier update, KKT step with inertia correction, filter line search (or
  /// restoration), update and evaluation of the derivatives. Returns false when the solve is finished
  /// (status() then says why). Allocates nothing.
  bool iterate();

  /// The current iterate in the user's units.
  SqpResult result() const;

 private:
  /// options, once checked (ValueError otherwise)
  static const SqpOptions& checked(const SqpOptions& options);

  /// The monotone barrier update: mu decreases while E_mu <= kappa_eps mu (or after a tiny step);
  /// then tau, phi_mu and the filter are reset.
  void update_barrier();
  /// The termination test at the iterate; true (and finish()) when the solve stops.
  bool check_termination();
  /// Ends the solve with status s; returns false.
  bool finish(SolveStatus s);

  SqpOptions opt_;
  detail::SqpWorkspace ws_;
  bool finished_ = false;
  SolveStatus status_ = SolveStatus::InvalidProblem;
};

}  // namespace solver
}  // namespace proxima

#include "proxima/solver/sqp.hxx"  // member function bodies

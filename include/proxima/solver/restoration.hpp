// proxima/solver/restoration.hpp: the feasibility restoration of the SQP, which takes over when the
// filter line search fails:
//
//   min psi(x, s) = 1/2 |c(x)|^2 + 1/2 |g(x) - s|^2 + zeta/2 |D (x - x_R)|^2 - mu_R sum log(bound slacks)
//
// by damped Newton steps on the same KKT pattern: [M, J_c^T; J_c, -I] [dx; q] = [-grad; -c] with
// M = H(0, c, g - s) + zeta D^2 + Sigma_x^R + J_g^T diag(sigma / (1 + sigma)) J_g + delta_w I
// (H the Lagrangian Hessian with the residuals as multipliers: Newton rather than Gauss-Newton, the
// residuals being large at infeasible points; the slack step eliminated, sigma = mu_R / (s - s_L)^2
// the primal barrier curvature of s; delta_w raised until the inertia is (n, m_eq)); q = c + J_c dx is
// the linearised residual. x_R is the entry point, D = min(1, 1/|x_R|), zeta = sqrt(mu_R). The
// barrier mu_R starts at min(mu, 0.01 |c|_inf^2) and shrinks by 0.2 whenever the steps become small.
// It returns to the main algorithm when theta <= kappa_resto theta_R and the filter accepts the point,
// or when the point is feasible; multipliers are then reset (bound multipliers centred, y by least
// squares) and the filter restarted if it rejects the point. With mu_R <= 1e-9 and no more progress
// the point is a stationary point of the infeasibility (Infeasible) if the infeasibility's gradient,
// projected on the active bounds, is below 1e-4 |c|_inf; otherwise x_R moves to the iterate.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "proxima/core/fwd.hpp"
#include "proxima/core/status.hpp"
#include "proxima/solver/column_runs.hpp"
#include "proxima/solver/initial_point.hpp"
#include "proxima/solver/interior_point.hpp"
#include "proxima/solver/newton_step.hpp"
#include "proxima/solver/sqp_log.hpp"
#include "proxima/solver/sqp_options.hpp"
#include "proxima/solver/sqp_workspace.hpp"

namespace proxima {
namespace solver {
namespace detail {

/// psi at (x, s) with the values c, g there.
inline double restoration_objective(const SqpWorkspace& ws, const Vec& x, const Vec& s, const Vec& c,
                                    const Vec& g, double zeta, double mu_r) {
  using std::log;
  const Bounds& b = ws.bounds;
  const RestorationState& r = ws.restoration;
  double v = 0.5 * c.squaredNorm() + 0.5 * (g - s).squaredNorm();
  for (Index i = 0; i < ws.n; ++i) v += 0.5 * zeta * std::pow(r.weight(i) * (x(i) - r.reference(i)), 2);
  for (int i : b.lower_index) v -= mu_r * log(x(i) - b.lower(i));
  for (int i : b.upper_index) v -= mu_r * log(b.upper(i) - x(i));
  for (Index j = 0; j < ws.m_ineq; ++j) v -= mu_r * log(s(j) - b.slack_lower);
  return v;
}

/// The proximal term's centre x_R at the iterate, and its weights D.
inline void set_restoration_reference(SqpWorkspace& ws) {
  RestorationState& r = ws.restoration;
  r.reference = ws.iterate.x;
  for (Index i = 0; i < ws.n; ++i)
    r.weight(i) = std::min(1.0, 1.0 / std::max(std::fabs(r.reference(i)), 1e-300));
}

/// The convexified Newton step (dx, ds) of psi into ws.step; res is the KKT solve's relative residual.
/// False (and the status the solve ends with in failure) when no step could be computed.
inline bool restoration_step(const SqpOptions& opt, SqpWorkspace& ws, double zeta, double mu_r, double& res,
                             SolveStatus& failure) {
  const PrimalDual& it = ws.iterate;
  const Bounds& b = ws.bounds;
  const RestorationState& r = ws.restoration;
  KktVectors& k = ws.kkt_vectors;
  const Vec &c = ws.values.c, &g = ws.values.g;
  for (Index i = 0; i < ws.n; ++i) k.primal_diag(i) = zeta * r.weight(i) * r.weight(i);
  for (int i : b.lower_index) k.primal_diag(i) += mu_r / std::pow(it.x(i) - b.lower(i), 2);
  for (int i : b.upper_index) k.primal_diag(i) += mu_r / std::pow(b.upper(i) - it.x(i), 2);
  for (Index j = 0; j < ws.m_ineq; ++j) {
    const double sig = mu_r / std::pow(it.s(j) - b.slack_lower, 2);
    k.ineq_weight(j) = sig / (1 + sig);
    const double bj = mu_r / (it.s(j) - b.slack_lower);
    ws.ineq_rhs(j) = (sig * (g(j) - it.s(j)) - bj) / (1 + sig);
  }
  k.dual_diag.setConstant(-1.0);
  // second-order part of 1/2 |c|^2 + 1/2 |g - s|^2: the Lagrangian Hessian with sigma = 0 and the
  // residuals as multipliers
  ws.ineq_residual = g - it.s;
  if (!ws.problem.hessian(it.x, 0.0, c, ws.ineq_residual, ws.derivatives.hessian, ws.stats)) {
    failure = SolveStatus::NonFiniteValue;
    return false;
  }
  const double t = ws.clock.now();  // linear algebra from here (the Hessian is in time_evaluations)
  assemble_kkt(ws, ws.derivatives.hessian.data(), 1.0, k.ineq_weight.data(), k.primal_diag.data());
  // gradient of psi (without the J_c^T c term, carried by the q unknowns)
  for (Index i = 0; i < ws.n; ++i)
    ws.scratch_x(i) = zeta * r.weight(i) * r.weight(i) * (it.x(i) - r.reference(i));
  for (int i : b.lower_index) ws.scratch_x(i) -= mu_r / (it.x(i) - b.lower(i));
  for (int i : b.upper_index) ws.scratch_x(i) += mu_r / (b.upper(i) - it.x(i));
  add_transpose_product(ws.problem.jac_ineq_runs(), ws.derivatives.jac_ineq, ws.ineq_rhs, ws.scratch_x);
  k.rhs.head(ws.n) = -ws.scratch_x;
  k.rhs.tail(ws.m_eq) = -c;
  // convexify (inertia (n, m_eq) <=> the model's Hessian is positive definite)
  res = kInf;
  for (double dw = 0;;) {
    if (factorize_kkt(ws, dw, 0.0) && ws.kkt->inertia_is_correct()) {
      res = solve_kkt(ws);
      if (res <= opt.kkt_singular_residual) break;
    }
    dw = dw == 0 ? std::max(opt.delta_w_first, 1e-2 * ws.restoration.delta_w) : opt.kappa_w_plus * dw;
    ++ws.stats.inertia_corrections;
    if (dw > opt.delta_w_max) break;
    ws.restoration.delta_w = dw;
  }
  ws.inertia.delta_w = ws.restoration.delta_w;
  ws.stats.time_linear_algebra += (ws.clock.now() - t);
  if (!(res <= opt.kkt_singular_residual) || !all_finite(k.solution)) {
    failure = SolveStatus::NumericalFailure;
    return false;
  }
  Vec &dx = ws.step.x, &ds = ws.step.s;
  dx = k.solution.head(ws.n);
  product(ws.problem.jac_ineq_runs(), ws.derivatives.jac_ineq, dx, ds);
  for (Index j = 0; j < ws.m_ineq; ++j) {
    const double sig = mu_r / std::pow(it.s(j) - b.slack_lower, 2);
    const double bj = mu_r / (it.s(j) - b.slack_lower);
    ds(j) = (g(j) - it.s(j) + ds(j) + bj) / (1 + sig);
  }
  return true;
}

/// The directional derivative of psi along ws.step (dx, ds).
inline double restoration_slope(SqpWorkspace& ws, double zeta, double mu_r) {
  const PrimalDual& it = ws.iterate;
  const Bounds& b = ws.bounds;
  const RestorationState& r = ws.restoration;
  const Vec &dx = ws.step.x, &ds = ws.step.s;
  ws.scratch_x.setZero();
  add_transpose_product(ws.problem.jac_eq_runs(), ws.derivatives.jac_eq, ws.values.c, ws.scratch_x);
  ws.ineq_residual = ws.values.g - it.s;
  add_transpose_product(ws.problem.jac_ineq_runs(), ws.derivatives.jac_ineq, ws.ineq_residual, ws.scratch_x);
  double slope = ws.scratch_x.dot(dx) - ws.ineq_residual.dot(ds);
  for (Index i = 0; i < ws.n; ++i)
    slope += zeta * r.weight(i) * r.weight(i) * (it.x(i) - r.reference(i)) * dx(i);
  for (int i : b.lower_index) slope -= mu_r / (it.x(i) - b.lower(i)) * dx(i);
  for (int i : b.upper_index) slope += mu_r / (b.upper(i) - it.x(i)) * dx(i);
  for (Index j = 0; j < ws.m_ineq; ++j) slope -= mu_r / (it.s(j) - b.slack_lower) * ds(j);
  return slope;
}

/// Armijo backtracking on psi from alpha_max along ws.step (at most 60 halvings), the trial points in
/// ws.trial; returns the last alpha tried.
inline double restoration_backtracking(SqpWorkspace& ws, double psi, double slope, double zeta, double mu_r,
                                       double alpha_max, bool& accepted, bool& any_evaluated) {
  TrialPoint& t = ws.trial;
  double alpha = alpha_max;
  accepted = any_evaluated = false;
  ws.line_search.trials = 0;
  for (int k = 0; k < 60; ++k) {
    ++ws.line_search.trials;
    t.x = ws.iterate.x + alpha * ws.step.x;
    t.s = ws.iterate.s + alpha * ws.step.s;
    if (ws.problem.values(t.x, t.values, ws.stats)) {
      any_evaluated = true;
      const double psi_t = restoration_objective(ws, t.x, t.s, t.values.c, t.values.g, zeta, mu_r);
      if (std::isfinite(psi_t) && psi_t <= psi + 1e-4 * alpha * std::min(slope, 0.0)) {
        accepted = true;
        break;
      }
    }
    alpha *= 0.5;
  }
  return alpha;
}

/// max-norm of the gradient of 1/2 |c|^2 + 1/2 |g - s|^2 in (x, s), projected on the bounds that are
/// (numerically) active: zero at a stationary point of the infeasibility.
inline double infeasibility_gradient(SqpWorkspace& ws) {
  const PrimalDual& it = ws.iterate;
  const Bounds& b = ws.bounds;
  Vec& grad = ws.scratch_x;
  grad.setZero();
  add_transpose_product(ws.problem.jac_eq_runs(), ws.derivatives.jac_eq, ws.values.c, grad);
  ws.ineq_residual = ws.values.g - it.s;
  add_transpose_product(ws.problem.jac_ineq_runs(), ws.derivatives.jac_ineq, ws.ineq_residual, grad);
  for (int i : b.lower_index)
    if (it.x(i) - b.lower(i) <= 1e-6 * std::max(1.0, std::fabs(b.lower(i))) && grad(i) > 0) grad(i) = 0;
  for (int i : b.upper_index)
    if (b.upper(i) - it.x(i) <= 1e-6 * std::max(1.0, std::fabs(b.upper(i))) && grad(i) < 0) grad(i) = 0;
  double gmax = grad.lpNorm<Eigen::Infinity>();
  for (Index j = 0; j < ws.m_ineq; ++j) {
    const double gs = -ws.ineq_residual(j);  // d/ds of 1/2 (g - s)^2
    if (!(it.s(j) - b.slack_lower <= 1e-6 && gs > 0)) gmax = std::max(gmax, std::fabs(gs));
  }
  return gmax;
}

/// Back to the main algorithm (every exit of restoration() that returns to it comes here): multipliers
/// reset, the Hessian evaluated, and the filter restarted if it rejects the point.
inline SolveStatus leave_restoration(const SqpOptions& opt, SqpWorkspace& ws) {
  PrimalDual& it = ws.iterate;
  centre_bound_multipliers(ws.bounds, ws.mu, it);
  least_squares_multipliers(opt, ws);
  if (!ws.problem.hessian(it.x, ws.problem.objective_scale(), it.y_eq, it.y_ineq, ws.derivatives.hessian,
                          ws.stats))
    return SolveStatus::NonFiniteValue;
  ws.theta = constraint_violation(ws.values.c, ws.values.g, it.s);
  ws.phi = barrier_objective(ws.bounds, ws.values.f, it.x, it.s, ws.mu, opt.kappa_d);
  // a point the filter rejects (feasible, but its phi too high) would stall the next line search:
  // start the filter afresh, whichever exit of restoration() led here
  if (!ws.line_search.filter.acceptable(ws.theta, ws.phi)) ws.line_search.filter.clear();
  return SolveStatus::Converged;
}

/// The restoration phase from the iterate: Converged when the main algorithm can go on, else the
/// status the solve ends with.
inline SolveStatus restoration(const SqpOptions& opt, SqpWorkspace& ws) {
  PrimalDual& it = ws.iterate;
  OptimalityErrors& e = ws.errors;
  ws.restoration.delta_w = 0;
  ws.line_search.filter.add(ws.theta, ws.phi);  // the current point may not be returned to
  const double theta_r = ws.theta;
  set_restoration_reference(ws);
  // barrier of the restoration problem: small against the curvature of 1/2 |c|^2 near the iterate
  double mu_r = std::max(opt.mu_min, std::min(ws.mu, 1e-2 * e.primal * e.primal));
  int stalled = 0;
  for (int iter = 0; iter < opt.max_restoration_iterations; ++iter) {
    const double zeta = std::sqrt(mu_r);
    if (iter > 0 && !ws.problem.derivatives(it.x, ws.derivatives, ws.stats))
      return SolveStatus::NonFiniteValue;
    const double psi = restoration_objective(ws, it.x, it.s, ws.values.c, ws.values.g, zeta, mu_r);
    double res = 0;
    SolveStatus failure = SolveStatus::NumericalFailure;
    if (!restoration_step(opt, ws, zeta, mu_r, res, failure)) return failure;
    const double slope = restoration_slope(ws, zeta, mu_r);
    const double amax =
        max_primal_step(ws.bounds, it.x, it.s, ws.step.x, ws.step.s, std::max(opt.tau_min, 1 - mu_r));
    if (opt.print_level >= 3)
      std::fprintf(opt.log ? opt.log : stdout,
                   "  restoration: psi %.6e slope %.3e mu_r %.2e zeta %.2e amax %.3e res %.1e\n", psi, slope,
                   mu_r, zeta, amax, res);
    ws.step_norm =
        std::max(ws.step.x.lpNorm<Eigen::Infinity>(), ws.m_ineq ? ws.step.s.lpNorm<Eigen::Infinity>() : 0.0);
    bool accepted = false, any_evaluated = false;
    double alpha = restoration_backtracking(ws, psi, slope, zeta, mu_r, amax, accepted, any_evaluated);
    const double rel_step = alpha * ws.step_norm / (1 + it.x.lpNorm<Eigen::Infinity>());
    if (!any_evaluated) return SolveStatus::NonFiniteValue;
    if (!accepted) {
      alpha = 0;
      ++stalled;
    } else {
      it.x.swap(ws.trial.x);
      it.s.swap(ws.trial.s);
      ws.values.swap(ws.trial.values);
    }
    ws.alpha_primal = alpha;
    ws.alpha_dual = 0;
    ++ws.iteration;
    ++ws.stats.restoration_iterations;
    ws.stats.iterations = ws.iteration;
    ws.theta = constraint_violation(ws.values.c, ws.values.g, it.s);
    e.primal = primal_infeasibility(ws.values.c, ws.values.g, it.s);
    if (opt.print_level >= 1) {
      e.primal_user = ws.problem.primal_infeasibility_user(ws.values.c, ws.values.g, it.s);
      print_iteration(opt, ws, 'r');
    }
    // --- back to the main algorithm? ---
    const double phi_now = barrier_objective(ws.bounds, ws.values.f, it.x, it.s, ws.mu, opt.kappa_d);
    if (accepted && ws.theta <= opt.kappa_resto * theta_r &&
        ws.line_search.filter.acceptable(ws.theta, phi_now)) {
      if (!ws.problem.derivatives(it.x, ws.derivatives, ws.stats)) return SolveStatus::NonFiniteValue;
      return leave_restoration(opt, ws);
    }
    e.primal_user = ws.problem.primal_infeasibility_user(ws.values.c, ws.values.g, it.s);
    if (accepted && e.primal_user <= opt.tol_primal && e.primal <= opt.tol_primal) {
      // feasible (possibly not acceptable to the filter: leave_restoration() then restarts it)
      if (!ws.problem.derivatives(it.x, ws.derivatives, ws.stats)) return SolveStatus::NonFiniteValue;
      return leave_restoration(opt, ws);
    }
    // barrier of the restoration problem: decrease when its subproblem is nearly solved
    if (rel_step < 1e-3 || !accepted) mu_r = std::max(1e-2 * opt.mu_min, 0.2 * mu_r);
    // stationary point of the infeasibility?
    if ((rel_step < 1e-10 || stalled >= 3) && mu_r <= 1e-9) {
      if (!ws.problem.derivatives(it.x, ws.derivatives, ws.stats)) return SolveStatus::NonFiniteValue;
      e.primal_user = ws.problem.primal_infeasibility_user(ws.values.c, ws.values.g, it.s);
      if (e.primal_user <= opt.tol_primal) return leave_restoration(opt, ws);
      if (infeasibility_gradient(ws) <= 1e-4 * e.primal) return SolveStatus::Infeasible;
      // not stationary: the proximal term holds the iterate back; re-centre it and go on
      set_restoration_reference(ws);
      stalled = 0;
    }
    if (ws.iteration >= opt.max_iterations) return SolveStatus::IterationLimit;
    if (seconds_since(ws.start_time) > opt.max_wall_time) return SolveStatus::TimeLimit;
  }
  return SolveStatus::NumericalFailure;  // restoration ran out of iterations without deciding
}

}  // namespace detail
}  // namespace solver
}  // namespace proxima

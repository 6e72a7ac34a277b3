// proxima/solver/filter_line_search.hpp: the backtracking filter line search of the SQP, with
// second-order corrections (Waechter & Biegler 2006, section 2.3; the filter in filter.hpp).
//
// From the iterate (theta, phi_mu), along the Newton step d with slope m = grad phi_mu^T d < 0, a trial
// point at alpha (from the fraction-to-the-boundary step down, halving) is accepted when the filter
// accepts it and either
//
//   f-type:  theta <= theta_min, alpha (-m)^s_phi > delta theta^s_theta (switching) and
//            phi(alpha) <= phi + eta_phi alpha m  (Armijo), or
//   h-type:  theta(alpha) <= (1 - gamma_theta) theta  or  phi(alpha) <= phi - gamma_phi theta;
//
// an h-type step adds ((1 - gamma_theta) theta, phi - gamma_phi theta) to the filter. When the first
// trial is rejected and increases theta, up to max_soc second-order corrections solve with the same
// factorisation for the accumulated residuals c_soc <- alpha_soc c_soc + c(x_trial). Backtracking
// stops below alpha_min = gamma_alpha min(gamma_theta, gamma_phi theta / -m, delta theta^s_theta /
// (-m)^s_phi) (the last two terms only for a descent direction, the third only when theta <=
// theta_min), and never below eps / max_i |d_i| / (1 + |x_i|), where a trial point no longer differs
// from the iterate. Tiny steps (|d_i| < 10 eps (1 + |x_i|) at a feasible point) are taken whole.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "proxima/core/fwd.hpp"
#include "proxima/solver/filter.hpp"
#include "proxima/solver/interior_point.hpp"
#include "proxima/solver/newton_step.hpp"
#include "proxima/solver/sqp_options.hpp"
#include "proxima/solver/sqp_workspace.hpp"

namespace proxima {
namespace solver {
namespace detail {

enum class LineSearchOutcome { Accepted, AcceptedSoc, Failed };

/// The filter's envelope theta_max and the switching threshold theta_min, from the iterate's theta
/// (at the start and at each barrier update).
inline void set_filter_margins(const SqpOptions& opt, SqpWorkspace& ws) {
  ws.line_search.filter.set_theta_max(opt.theta_max_fact * std::max(1.0, ws.theta));
  ws.line_search.theta_min = opt.theta_min_fact * std::max(1.0, ws.theta);
}

/// The trial point x + alpha dx, s + alpha ds into ws.trial, with its theta and phi_mu; false if the
/// callbacks failed or a value is not finite.
inline bool evaluate_trial(const SqpOptions& opt, SqpWorkspace& ws, const Vec& dx, const Vec& ds,
                           double alpha) {
  TrialPoint& t = ws.trial;
  t.x = ws.iterate.x + alpha * dx;
  t.s = ws.iterate.s + alpha * ds;
  if (!ws.problem.values(t.x, t.values, ws.stats)) return false;
  t.theta = constraint_violation(t.values.c, t.values.g, t.s);
  t.phi = barrier_objective(ws.bounds, t.values.f, t.x, t.s, ws.mu, opt.kappa_d);
  return std::isfinite(t.phi) && std::isfinite(t.theta);
}

/// The acceptance tests of the filter method for the trial point at alpha; sets line_search.f_type.
inline bool acceptable_step(const SqpOptions& opt, SqpWorkspace& ws, double alpha, double slope) {
  LineSearchState& ls = ws.line_search;
  const double theta_t = ws.trial.theta, phi_t = ws.trial.phi;
  if (!ls.filter.acceptable(theta_t, phi_t)) return false;
  const bool switching =
      slope < 0 && alpha * std::pow(-slope, opt.s_phi) > opt.delta_switch * std::pow(ws.theta, opt.s_theta);
  if (ws.theta <= ls.theta_min && switching) {
    ls.f_type = true;
    return phi_t <= ws.phi + opt.eta_phi * alpha * slope;
  }
  ls.f_type = false;
  return theta_t <= (1 - opt.gamma_theta) * ws.theta || phi_t <= ws.phi - opt.gamma_phi * ws.theta;
}

/// Up to max_soc second-order corrections of the rejected first trial at alpha (with the current
/// factorisation); true when one is accepted (ws.trial then holds it).
inline bool second_order_correction(const SqpOptions& opt, SqpWorkspace& ws, double alpha, double slope) {
  SecondOrderCorrection& soc = ws.soc;
  const TrialPoint& t = ws.trial;
  // accumulated constraint residuals c_soc = alpha c(x) + c(x_t)
  soc.residual_eq = alpha * ws.values.c + t.values.c;
  soc.residual_ineq = alpha * (ws.values.g - ws.iterate.s) + (t.values.g - t.s);
  double theta_old = constraint_violation(t.values.c, t.values.g, t.s);
  for (int p = 0; p < opt.max_soc; ++p) {
    const double t0 = ws.clock.now();
    const double res =
        solve_with_residuals(ws, soc.residual_eq, soc.residual_ineq, soc.dx, soc.dy_eq, soc.ds, soc.dy_ineq);
    ws.stats.time_linear_algebra += (ws.clock.now() - t0);
    if (!(res <= opt.kkt_singular_residual)) return false;
    const double a_soc = max_primal_step(ws.bounds, ws.iterate.x, ws.iterate.s, soc.dx, soc.ds, ws.tau);
    ++ws.line_search.trials;
    if (!evaluate_trial(opt, ws, soc.dx, soc.ds, a_soc)) return false;
    ++ws.stats.soc_steps;
    if (acceptable_step(opt, ws, alpha, slope)) {
      ws.alpha_primal = a_soc;
      ws.line_search.accepted_f_type = ws.line_search.f_type;
      return true;
    }
    if (t.theta > opt.kappa_soc * theta_old) return false;
    theta_old = t.theta;
    soc.residual_eq = a_soc * soc.residual_eq + t.values.c;
    soc.residual_ineq = a_soc * soc.residual_ineq + (t.values.g - t.s);
  }
  return false;
}

/// The line search along ws.step from the iterate (alpha_max set): on acceptance ws.trial holds the
/// point and ws.alpha_primal its step.
inline LineSearchOutcome line_search(const SqpOptions& opt, SqpWorkspace& ws) {
  constexpr double eps = std::numeric_limits<double>::epsilon();
  LineSearchState& ls = ws.line_search;
  const PrimalDual& it = ws.iterate;
  const Vec &dx = ws.step.x, &ds = ws.step.s;
  const double slope =
      barrier_slope(ws.bounds, ws.derivatives.gradient, it.x, it.s, dx, ds, ws.mu, opt.kappa_d);
  // relative step size max |d_i| / (1 + |x_i|) over x and s
  double rel = 0;
  for (Index i = 0; i < ws.n; ++i) rel = std::max(rel, std::fabs(dx(i)) / (1 + std::fabs(it.x(i))));
  for (Index j = 0; j < ws.m_ineq; ++j) rel = std::max(rel, std::fabs(ds(j)) / (1 + std::fabs(it.s(j))));
  // tiny step: accept the full step
  if (rel < 10 * eps && ws.errors.primal <= opt.tol_primal && evaluate_trial(opt, ws, dx, ds, ws.alpha_max)) {
    ws.alpha_primal = ws.alpha_max;
    ls.tiny_step = true;
    ls.accepted_f_type = true;
    ls.trials = 1;
    return LineSearchOutcome::Accepted;
  }
  double alpha_min = opt.gamma_theta;
  if (slope < 0) {
    alpha_min = std::min(opt.gamma_theta, opt.gamma_phi * ws.theta / -slope);
    if (ws.theta <= ls.theta_min)
      alpha_min = std::min(alpha_min,
                           opt.delta_switch * std::pow(ws.theta, opt.s_theta) / std::pow(-slope, opt.s_phi));
  }
  alpha_min *= opt.gamma_alpha;
  // Below eps / rel a trial point no longer differs from the iterate (alpha |d_i| < eps (1 + |x_i|)):
  // backtracking further cannot help. This floor matters where theta = 0 exactly (alpha_min is then 0:
  // an objective that rounding keeps from decreasing would be halved down to alpha = 0).
  alpha_min = std::max(alpha_min, eps / rel);
  double alpha = ws.alpha_max;
  ls.trials = 0;
  bool first = true;
  ls.eval_failures_only = true;
  while (alpha >= alpha_min || first) {
    ++ls.trials;
    const bool ok = evaluate_trial(opt, ws, dx, ds, alpha);
    if (ok) ls.eval_failures_only = false;
    if (ok && acceptable_step(opt, ws, alpha, slope)) {
      ws.alpha_primal = alpha;
      ls.accepted_f_type = ls.f_type;
      return LineSearchOutcome::Accepted;
    }
    if (ok && first && opt.max_soc > 0 && ws.trial.theta >= ws.theta) {
      if (second_order_correction(opt, ws, alpha, slope)) return LineSearchOutcome::AcceptedSoc;
    }
    first = false;
    alpha *= 0.5;
    if (alpha < alpha_min) break;
  }
  return LineSearchOutcome::Failed;
}

/// Moves to the accepted trial point (its values swapped in), steps the multipliers (y by
/// alpha_primal, z by alpha_dual, then safeguarded) and grows the filter after an h-type step.
inline void accept_trial(const SqpOptions& opt, SqpWorkspace& ws) {
  PrimalDual& it = ws.iterate;
  const PrimalDual& d = ws.step;
  if (!ws.line_search.accepted_f_type)  // not an Armijo (f-type) step: the filter grows
    ws.line_search.filter.add((1 - opt.gamma_theta) * ws.theta, ws.phi - opt.gamma_phi * ws.theta);
  const double a = ws.alpha_primal;
  it.x.swap(ws.trial.x);
  it.s.swap(ws.trial.s);
  ws.values.swap(ws.trial.values);
  it.y_eq += a * d.y_eq;
  it.y_ineq += a * d.y_ineq;
  it.z_lower += ws.alpha_dual * d.z_lower;
  it.z_upper += ws.alpha_dual * d.z_upper;
  it.z_slack += ws.alpha_dual * d.z_slack;
  safeguard_bound_multipliers(ws.bounds, ws.mu, opt.kappa_sigma, it);
  ws.theta = ws.trial.theta;
  ws.phi = ws.trial.phi;  // phi_mu at the accepted trial point, computed by evaluate_trial with the same mu
}

}  // namespace detail
}  // namespace solver
}  // namespace proxima

// proxima/solver/optimality.hpp: the optimality errors of the iterate and the termination test of the
// SQP (docs/solver.md#termination-and-status).
//
//   dual            max(|grad f + J_c^T y_c + J_g^T y_g - z_L + z_U|_inf, |y_g + z_s|_inf) / s_d
//   primal          max(|c|_inf, |g - s|_inf), in the user's units and in the scaled problem
//   complementarity max((x - x_L) z_L, (x_U - x) z_U, (s - s_L) z_s) / s_c
//
// with IPOPT's multiplier scalings s_d = max(s_max, (|y|_1 + |z|_1) / (m + n_z)) / s_max and
// s_c = max(s_max, |z|_1 / n_z) / s_max. E_mu, the error of the barrier problem, replaces the
// complementarity by max |slack * multiplier - mu| / s_c; the barrier parameter decreases when
// E_mu <= kappa_eps mu.
#pragma once

#include <algorithm>
#include <cmath>

#include "proxima/core/status.hpp"
#include "proxima/solver/column_runs.hpp"
#include "proxima/solver/interior_point.hpp"
#include "proxima/solver/sqp_options.hpp"
#include "proxima/solver/sqp_workspace.hpp"

namespace proxima {
namespace solver {
namespace detail {

/// ws.errors and ws.grad_lagrangian at the iterate (values and derivatives evaluated there).
inline void compute_errors(const SqpOptions& opt, SqpWorkspace& ws) {
  OptimalityErrors& e = ws.errors;
  const PrimalDual& it = ws.iterate;
  const Bounds& b = ws.bounds;
  // dual residual of the scaled problem
  ws.grad_lagrangian =
      ws.derivatives.gradient;  // grad f + J_c^T y_c + J_g^T y_g, reused by assemble_newton()
  add_transpose_product(ws.problem.jac_eq_runs(), ws.derivatives.jac_eq, it.y_eq, ws.grad_lagrangian);
  add_transpose_product(ws.problem.jac_ineq_runs(), ws.derivatives.jac_ineq, it.y_ineq, ws.grad_lagrangian);
  e.stationarity_x = ws.grad_lagrangian - it.z_lower + it.z_upper;
  e.stationarity_s = -it.y_ineq - it.z_slack;
  e.dual = std::max(e.stationarity_x.lpNorm<Eigen::Infinity>(),
                    ws.m_ineq ? e.stationarity_s.lpNorm<Eigen::Infinity>() : 0.0);
  e.primal = primal_infeasibility(ws.values.c, ws.values.g, it.s);
  e.primal_user = ws.problem.primal_infeasibility_user(ws.values.c, ws.values.g, it.s);
  double sum_mult = it.y_eq.lpNorm<1>() + it.y_ineq.lpNorm<1>();
  double sum_z = it.z_slack.lpNorm<1>();
  for (int i : b.lower_index) sum_z += std::fabs(it.z_lower(i));
  for (int i : b.upper_index) sum_z += std::fabs(it.z_upper(i));
  const double nz = double(b.lower_index.size() + b.upper_index.size()) + double(ws.m_ineq);
  const double nm = double(ws.m_eq + ws.m_ineq);
  e.s_d = (nm + nz) > 0 ? std::max(opt.s_max, (sum_mult + sum_z) / (nm + nz)) / opt.s_max : 1.0;
  e.s_c = nz > 0 ? std::max(opt.s_max, sum_z / nz) / opt.s_max : 1.0;
  e.complementarity = complementarity_error(b, it, 0.0);
  e.dual_scaled = e.dual / e.s_d;
  e.complementarity_scaled = e.complementarity / e.s_c;
}

/// E_mu of the barrier problem (dual residual with the damping term).
inline double barrier_error(const SqpWorkspace& ws) {
  const OptimalityErrors& e = ws.errors;
  return std::max({e.dual / e.s_d, e.primal, complementarity_error(ws.bounds, ws.iterate, ws.mu) / e.s_c});
}

/// The acceptable tolerances hold at the iterate.
inline bool acceptable(const SqpOptions& opt, const OptimalityErrors& e) {
  return e.primal_user <= opt.acceptable_primal && e.dual_scaled <= opt.acceptable_dual &&
         e.complementarity_scaled <= opt.acceptable_compl;
}

/// The termination test at the iterate: true, with the status, when the solve stops there
/// (converged, acceptable, or a limit); counts the consecutive acceptable iterates.
inline bool termination_test(const SqpOptions& opt, SqpWorkspace& ws, SolveStatus& status) {
  const OptimalityErrors& e = ws.errors;
  const bool converged = e.primal_user <= opt.tol_primal && e.primal <= opt.tol_primal &&
                         e.dual_scaled <= opt.tol_dual && e.complementarity_scaled <= opt.tol_compl;
  if (converged) {
    status = SolveStatus::Converged;
    return true;
  }
  ws.acceptable_count = acceptable(opt, e) ? ws.acceptable_count + 1 : 0;
  if (opt.acceptable_iterations > 0 && ws.acceptable_count >= opt.acceptable_iterations) {
    status = SolveStatus::Acceptable;
    return true;
  }
  if (ws.iteration >= opt.max_iterations) {
    status = SolveStatus::IterationLimit;
    return true;
  }
  if (seconds_since(ws.start_time) > opt.max_wall_time) {
    status = SolveStatus::TimeLimit;
    return true;
  }
  return false;
}

}  // namespace detail
}  // namespace solver
}  // namespace proxima

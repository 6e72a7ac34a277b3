// proxima/solver/initial_point.hpp: the SQP's starting point (after x is pushed into the bounds,
// interior_point.hpp): slacks pushed inside s >= s_L, and multipliers, either those of a warm start
// (converted to the scaled problem) or bound multipliers bound_mult_init with least-squares constraint
// multipliers
//
//   min 1/2 |grad f - z_L + z_U + J_c^T y_c + J_g^T y_g|^2 + 1/2 |y_g + z_s|^2,
//
// solved as the augmented system [I + J_g^T J_g, J_c^T; J_c, 0] [r; -y_c] = [a - J_g^T z_s; 0] on the
// KKT pattern (a = grad f - z_L + z_U, r the stationarity residual, y_g = -z_s - J_g r). They are
// set to zero when the system is singular or the estimate exceeds constr_mult_init_max.
#pragma once

#include <algorithm>
#include <cmath>

#include "proxima/core/fwd.hpp"
#include "proxima/solver/column_runs.hpp"
#include "proxima/solver/newton_step.hpp"
#include "proxima/solver/sqp_options.hpp"
#include "proxima/solver/sqp_workspace.hpp"

namespace proxima {
namespace solver {
namespace detail {

/// The least-squares (y_eq, y_ineq) of the iterate for its bound multipliers (header comment).
inline void least_squares_multipliers(const SqpOptions& opt, SqpWorkspace& ws) {
  if (ws.m_eq + ws.m_ineq == 0) return;
  PrimalDual& it = ws.iterate;
  KktVectors& k = ws.kkt_vectors;
  const Index n = ws.n, m_eq = ws.m_eq;
  ws.scratch_x = ws.derivatives.gradient - it.z_lower + it.z_upper;
  ws.ineq_rhs = -it.z_slack;
  add_transpose_product(ws.problem.jac_ineq_runs(), ws.derivatives.jac_ineq, ws.ineq_rhs,
                        ws.scratch_x);  // a + J_g^T b
  k.rhs.head(n) = ws.scratch_x;
  k.rhs.tail(m_eq).setZero();
  k.dual_diag.setZero();
  const double t = ws.clock.now();
  assemble_kkt(ws, nullptr, 0.0, k.ones_ineq.data(), k.ones_x.data());
  const bool ok = factorize_kkt(ws, 0.0, 0.0);
  double res = kInf;
  if (ok && ws.kkt->inertia_is_correct()) res = solve_kkt(ws);
  ws.stats.time_linear_algebra += (ws.clock.now() - t);
  if (res <= opt.kkt_singular_residual && all_finite(k.solution)) {
    it.y_eq = -k.solution.tail(m_eq);
    ws.scratch_x = k.solution.head(n);
    product(ws.problem.jac_ineq_runs(), ws.derivatives.jac_ineq, ws.scratch_x, it.y_ineq);
    it.y_ineq = -it.z_slack - it.y_ineq;
    const double ymax = std::max(m_eq ? it.y_eq.lpNorm<Eigen::Infinity>() : 0.0,
                                 ws.m_ineq ? it.y_ineq.lpNorm<Eigen::Infinity>() : 0.0);
    if (ymax <= opt.constr_mult_init_max) return;
  }
  it.y_eq.setZero();
  it.y_ineq.setZero();
}

/// s = max(g, s_L + push max(1, |s_L|)) at the iterate.
inline void initial_slacks(SqpWorkspace& ws, double push) {
  const double s_lower = ws.bounds.slack_lower;
  for (Index j = 0; j < ws.m_ineq; ++j) {
    const double p = push * std::max(1.0, std::fabs(s_lower));
    ws.iterate.s(j) = std::max(ws.values.g(j), s_lower + p);
  }
}

/// The multipliers at the start: those of warm (user units and convention) if given, else
/// bound_mult_init and least squares.
inline void initial_multipliers(const SqpOptions& opt, SqpWorkspace& ws, const WarmStart* warm) {
  PrimalDual& it = ws.iterate;
  const Bounds& b = ws.bounds;
  const double sigma = ws.problem.objective_scale();
  it.z_lower.setZero();
  it.z_upper.setZero();
  if (warm) {
    for (int i : b.lower_index) it.z_lower(i) = std::max(sigma * warm->z_lower(i), opt.warm_start_mult_push);
    for (int i : b.upper_index) it.z_upper(i) = std::max(sigma * warm->z_upper(i), opt.warm_start_mult_push);
    for (Index j = 0; j < ws.m_ineq; ++j) {
      it.y_ineq(j) = sigma * warm->y_ineq(j) / ws.problem.row_scale_ineq()(j);
      it.z_slack(j) = std::max(-it.y_ineq(j), opt.warm_start_mult_push);
    }
    for (Index r = 0; r < ws.m_eq; ++r) it.y_eq(r) = sigma * warm->y_eq(r) / ws.problem.row_scale_eq()(r);
  } else {
    for (int i : b.lower_index) it.z_lower(i) = opt.bound_mult_init;
    for (int i : b.upper_index) it.z_upper(i) = opt.bound_mult_init;
    it.z_slack.setConstant(opt.bound_mult_init);
    least_squares_multipliers(opt, ws);
  }
}

}  // namespace detail
}  // namespace solver
}  // namespace proxima

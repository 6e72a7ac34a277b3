// proxima/solver/newton_step.hpp: the SQP's Newton step on the primal-dual barrier KKT conditions,
// with the inertia correction.
//
// With Sigma_x and Sigma_s (interior_point.hpp) the slacks and the inequality multipliers are
// eliminated and the step solves (kkt.hpp)
//
//   [ W + Sigma_x + J_g^T Sigma_s J_g + delta_w I    J_c^T       ] [dx  ]     [ r_x + J_g^T (Sigma_s r_g +
//   r_s) ] [ J_c                                            -delta_c I  ] [dy_c] = - [ r_c ]
//
// for constraint residuals (r_c, r_g) = (c, g - s); then ds = J_g dx + r_g, dy_g = Sigma_s ds + r_s and
// the bound-multiplier steps follow. Inertia correction: the matrix must have n positive and m_eq
// negative pivots (the reduced Hessian is then positive definite: this convexifies a non-convex cost
// such as -log p). delta_w = 0 first (or kappa_w_minus delta_w_last after two perturbed steps in a
// row); on a wrong inertia delta_w_first (or kappa_w_minus delta_w_last), then times kappa_w_plus_first
// (first time) or kappa_w_plus; a singular matrix, or an inaccurate solve, tries delta_c = delta_c_bar
// mu^kappa_c once. Beyond delta_w_max the step fails.
#pragma once

#include <algorithm>
#include <cmath>

#include "proxima/core/fwd.hpp"
#include "proxima/solver/column_runs.hpp"
#include "proxima/solver/interior_point.hpp"
#include "proxima/solver/sqp_options.hpp"
#include "proxima/solver/sqp_workspace.hpp"

namespace proxima {
namespace solver {
namespace detail {

/// KktSystem::assemble with the iterate's J_c, J_g and kkt_vectors.dual_diag, timed into time_assembly.
inline void assemble_kkt(SqpWorkspace& ws, const double* hess_values, double hess_scale,
                         const double* ineq_weight, const double* primal_diag) {
  const double t = ws.clock.now();
  ws.kkt->assemble(hess_values, hess_scale, ws.derivatives.jac_eq.data(), ws.derivatives.jac_ineq.data(),
                   ineq_weight, primal_diag, ws.kkt_vectors.dual_diag.data());
  ws.stats.time_assembly += ws.clock.now() - t;
}

/// KktSystem::factorize, timed and counted.
inline bool factorize_kkt(SqpWorkspace& ws, double delta_w, double delta_c) {
  const double t = ws.clock.now();
  const bool ok = ws.kkt->factorize(delta_w, delta_c);
  ws.stats.time_factorization += (ws.clock.now() - t);
  ++ws.stats.factorizations;
  if (ws.kkt->used_full_factorization()) ++ws.stats.full_factorizations;
  return ok;
}

/// KktSystem::solve(rhs, solution) of kkt_vectors, timed into time_solve; its relative residual.
inline double solve_kkt(SqpWorkspace& ws) {
  const double t = ws.clock.now();
  const double res = ws.kkt->solve(ws.kkt_vectors.rhs, ws.kkt_vectors.solution);
  ws.stats.time_solve += ws.clock.now() - t;
  return res;
}

/// The Newton matrix at the iterate (Sigma_x, Sigma_s, the Hessian) and the barrier residuals r_x^mu,
/// r_s^mu from grad_lagrangian (computed by compute_errors at this iterate).
inline void assemble_newton(const SqpOptions& opt, SqpWorkspace& ws) {
  KktVectors& k = ws.kkt_vectors;
  barrier_diagonals(ws.bounds, ws.iterate, k.primal_diag, k.ineq_weight);
  k.dual_diag.setZero();
  assemble_kkt(ws, ws.derivatives.hessian.data(), 1.0, k.ineq_weight.data(), k.primal_diag.data());
  barrier_residuals(ws.bounds, ws.iterate, ws.grad_lagrangian, ws.mu, opt.kappa_d, k.residual_x,
                    k.residual_s);
}

/// The step for the constraint residuals (r_c, r_g) with the current factorisation: (dx, dy_c) from
/// the KKT solve, then ds and dy_g. Returns the solve's relative residual.
inline double solve_with_residuals(SqpWorkspace& ws, const Vec& r_c, const Vec& r_g, Vec& dx, Vec& dy_c,
                                   Vec& ds, Vec& dy_g) {
  KktVectors& k = ws.kkt_vectors;
  const Index n = ws.n, m_eq = ws.m_eq;
  // rhs = -(r_x + J_g^T (Sigma_s r_g + r_s), r_c)
  for (Index j = 0; j < ws.m_ineq; ++j) ws.ineq_rhs(j) = k.ineq_weight(j) * r_g(j) + k.residual_s(j);
  ws.scratch_x = k.residual_x;
  add_transpose_product(ws.problem.jac_ineq_runs(), ws.derivatives.jac_ineq, ws.ineq_rhs, ws.scratch_x);
  k.rhs.head(n) = -ws.scratch_x;
  k.rhs.tail(m_eq) = -r_c;
  const double res = solve_kkt(ws);
  ws.stats.refinement_steps += ws.kkt->last_refinement_steps();
  dx = k.solution.head(n);
  dy_c = k.solution.tail(m_eq);
  product(ws.problem.jac_ineq_runs(), ws.derivatives.jac_ineq, dx, ds);
  ds += r_g;
  for (Index j = 0; j < ws.m_ineq; ++j) dy_g(j) = k.ineq_weight(j) * ds(j) + k.residual_s(j);
  return res;
}

/// Inertia-corrected factorisation of the assembled Newton matrix and the step (ws.step, with the
/// bound-multiplier steps); false if no acceptable factorisation was found below delta_w_max.
inline bool factorize_and_solve_step(const SqpOptions& opt, SqpWorkspace& ws) {
  InertiaCorrection& ic = ws.inertia;
  PrimalDual& d = ws.step;
  ws.ineq_residual = ws.values.g - ws.iterate.s;
  double dw = 0, dc = 0;
  if (ic.perturbed_in_a_row >= 2 && ic.delta_w_last > 0)
    dw = std::max(opt.delta_w_min, opt.kappa_w_minus * ic.delta_w_last);
  int attempts = 0;
  bool dc_tried = false;  // delta_c is tried once (even if delta_c_bar mu^kappa_c underflows to 0)
  while (true) {
    const bool fac = factorize_kkt(ws, dw, dc);
    if (attempts++ > 0) ++ws.stats.inertia_corrections;
    const Inertia in = ws.kkt->inertia();
    // an eliminated control block that is not positive definite (without the fallback to the full
    // factorisation): the inertia of K is not established and delta_w is raised, as for a wrong
    // inertia (kkt.hpp)
    const bool block_indefinite = ws.kkt->eliminated_block_indefinite();
    const bool singular = !block_indefinite && (!fac || in.zero > 0);
    bool inertia_ok = !singular && !block_indefinite && in.positive == ws.n && in.negative == ws.m_eq;
    bool accurate = false;
    if (inertia_ok) {
      const double res = solve_with_residuals(ws, ws.values.c, ws.ineq_residual, d.x, d.y_eq, d.s, d.y_ineq);
      accurate = res <= opt.kkt_singular_residual;
      if (accurate) break;
    }
    if ((singular || (inertia_ok && !accurate)) && !dc_tried && ws.m_eq > 0) {
      dc_tried = true;
      dc = opt.delta_c_bar * std::pow(ws.mu, opt.kappa_c);
      continue;
    }
    if (dw == 0) {
      dw = ic.delta_w_last == 0 ? opt.delta_w_first
                                : std::max(opt.delta_w_min, opt.kappa_w_minus * ic.delta_w_last);
    } else {
      dw *= ic.delta_w_last == 0 ? opt.kappa_w_plus_first : opt.kappa_w_plus;
    }
    if (dw > opt.delta_w_max) return false;
  }
  if (dw > 0) {
    ic.delta_w_last = dw;
    ++ic.perturbed_in_a_row;
  } else {
    ic.perturbed_in_a_row = 0;
  }
  ic.delta_w = dw;
  bound_multiplier_steps(ws.bounds, ws.iterate, ws.mu, d);
  return true;
}

}  // namespace detail
}  // namespace solver
}  // namespace proxima

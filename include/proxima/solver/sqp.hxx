// proxima/solver/sqp.hxx: the bodies of SqpSolver's member functions, which run the parts of the
// algorithm (sqp.hpp says where each is). Included at the end of sqp.hpp; not to be included alone.
#pragma once

#include <algorithm>
#include <cmath>

#include "proxima/core/exception.hpp"
#include "proxima/solver/filter_line_search.hpp"
#include "proxima/solver/initial_point.hpp"
#include "proxima/solver/interior_point.hpp"
#include "proxima/solver/newton_step.hpp"
#include "proxima/solver/optimality.hpp"
#include "proxima/solver/restoration.hpp"
#include "proxima/solver/sqp.hpp"
#include "proxima/solver/sqp_log.hpp"

namespace proxima {
namespace solver {

inline const SqpOptions& SqpSolver::checked(const SqpOptions& options) {
  detail::check_options(options);
  return options;
}

inline SqpSolver::SqpSolver(Nlp& nlp, const SqpOptions& options) : opt_(checked(options)), ws_(nlp, opt_) {
  if (opt_.print_level >= 2) detail::print_setup(opt_, ws_);
}

// ---------------------------------------------------------------------------------------------------
// public interface
// ---------------------------------------------------------------------------------------------------
inline SqpResult SqpSolver::solve() {
  Vec w0(ws_.n);
  ws_.problem.nlp().initial_point(w0);
  return solve(w0);
}

inline SqpResult SqpSolver::solve(const VecCRef& w0) {
  start(w0, nullptr);
  while (iterate()) {
  }
  return result();
}

inline SqpResult SqpSolver::solve(const WarmStart& ws) {
  start(ws.w, &ws);
  while (iterate()) {
  }
  return result();
}

inline bool SqpSolver::start(const VecCRef& w0, const WarmStart* warm) {
  const Index n = ws_.n, m_eq = ws_.m_eq, m_ineq = ws_.m_ineq;
  PROXIMA_CHECK(w0.size() == n, DimensionError,
                "SqpSolver::start: w0 has size " << w0.size() << ", expected n = " << n);
  if (warm) {
    PROXIMA_CHECK(warm->y_eq.size() == m_eq && warm->y_ineq.size() == m_ineq && warm->z_lower.size() == n &&
                      warm->z_upper.size() == n,
                  DimensionError,
                  "SqpSolver::start: warm start multipliers have sizes y_eq "
                      << warm->y_eq.size() << ", y_ineq " << warm->y_ineq.size() << ", z_lower "
                      << warm->z_lower.size() << ", z_upper " << warm->z_upper.size() << "; expected " << m_eq
                      << ", " << m_ineq << ", " << n << ", " << n);
    PROXIMA_CHECK(warm->mu > 0, ValueError,
                  "SqpSolver::start: warm start mu = " << warm->mu << ", expected > 0");
  }
  detail::SqpWorkspace& ws = ws_;
  ws.stats = SqpStatistics();
  ws.start_time = detail::SteadyClock::now();
  ws.stat_start_time = ws.clock.now();
  ws.iteration = 0;
  finished_ = false;
  status_ = SolveStatus::InvalidProblem;
  ws.acceptable_count = 0;
  ws.inertia.delta_w_last = 0;
  ws.inertia.perturbed_in_a_row = 0;
  ws.line_search.tiny_step = false;
  ws.line_search.filter.clear();
  ws.problem.forget_point();  // the problem may have changed since the last solve: signal the start

  detail::PrimalDual& it = ws.iterate;
  it.x = w0;
  if (!detail::all_finite(it.x)) return finish(SolveStatus::NonFiniteValue);
  const double push = warm ? opt_.warm_start_bound_push : opt_.bound_push;
  const double frac = warm ? opt_.warm_start_bound_push : opt_.bound_frac;

  // Gradient-based scaling from the unscaled derivatives at the user's start, as IPOPT computes it
  // (not at the point pushed into the bounds, which can change the gradients' magnitudes many times
  // over: HS109); at the pushed point when the derivatives cannot be evaluated at the user's.
  ws.problem.reset_scaling();
  auto evaluate = [&] {
    return ws.problem.values(it.x, ws.values, ws.stats) &&
           ws.problem.derivatives(it.x, ws.derivatives, ws.stats);
  };
  Vec& pushed = ws.scratch_x;
  pushed = it.x;
  detail::push_into_bounds(ws.bounds, push, frac, pushed);
  bool scaled = false;
  if (opt_.gradient_scaling && pushed != it.x) {
    // (values first: an Nlp may compute its derivatives from what its value callbacks stored, nlp.hpp)
    if (ws.problem.values(it.x, ws.values, ws.stats) &&
        ws.problem.derivatives(it.x, ws.derivatives, ws.stats)) {
      ws.problem.compute_scaling(ws.derivatives, opt_.scaling_max_gradient, opt_.scaling_min_value);
      scaled = true;
    }
  }
  // the primal point pushed into the (relaxed) bounds
  it.x = pushed;
  if (!evaluate()) return finish(SolveStatus::NonFiniteValue);
  if (opt_.gradient_scaling && !scaled) {
    ws.problem.compute_scaling(ws.derivatives, opt_.scaling_max_gradient, opt_.scaling_min_value);
    if (!evaluate()) return finish(SolveStatus::NonFiniteValue);
  }
  detail::initial_slacks(ws, push);
  ws.mu = warm ? warm->mu : opt_.mu_init;
  detail::initial_multipliers(opt_, ws, warm);
  if (!ws.problem.hessian(it.x, ws.problem.objective_scale(), it.y_eq, it.y_ineq, ws.derivatives.hessian,
                          ws.stats))
    return finish(SolveStatus::NonFiniteValue);
  ws.theta = detail::constraint_violation(ws.values.c, ws.values.g, it.s);
  ws.phi = detail::barrier_objective(ws.bounds, ws.values.f, it.x, it.s, ws.mu, opt_.kappa_d);
  detail::set_filter_margins(opt_, ws);
  ws.tau = std::max(opt_.tau_min, 1 - ws.mu);
  detail::compute_errors(opt_, ws);
  ws.alpha_primal = ws.alpha_dual = 0;
  ws.step_norm = 0;
  ws.line_search.trials = 0;
  if (opt_.print_level >= 1) detail::print_iteration(opt_, ws, ' ');
  return !check_termination();
}

inline bool SqpSolver::iterate() {
  if (finished_) return false;
  detail::SqpWorkspace& ws = ws_;
  update_barrier();
  // --- Newton step -------------------------------------------------------------------------------
  const double t_la = ws.clock.now();
  detail::assemble_newton(opt_, ws);
  const bool ok = detail::factorize_and_solve_step(opt_, ws);
  ws.stats.time_linear_algebra += (ws.clock.now() - t_la);
  if (!ok) return finish(SolveStatus::NumericalFailure);
  const detail::PrimalDual& d = ws.step;
  if (!detail::all_finite(d.x) || !detail::all_finite(d.s) || !detail::all_finite(d.y_eq))
    return finish(SolveStatus::NumericalFailure);

  // --- fraction to the boundary and line search ----------------------------------------------------
  ws.alpha_max = detail::max_primal_step(ws.bounds, ws.iterate.x, ws.iterate.s, d.x, d.s, ws.tau);
  ws.alpha_dual = detail::max_dual_step(ws.bounds, ws.iterate, d, ws.tau);
  ws.step_norm = std::max(d.x.lpNorm<Eigen::Infinity>(), d.s.size() ? d.s.lpNorm<Eigen::Infinity>() : 0.0);
  char tag = ' ';
  const detail::LineSearchOutcome ls = detail::line_search(opt_, ws);
  if (ls == detail::LineSearchOutcome::Failed && ws.line_search.eval_failures_only) {
    return finish(SolveStatus::NonFiniteValue);  // every trial point failed to evaluate
  } else if (ls == detail::LineSearchOutcome::Failed) {
    // no progress possible at a point that meets the acceptable tolerances: stop there (restoration
    // could only move away from it)
    if (detail::acceptable(opt_, ws.errors)) return finish(SolveStatus::Acceptable);
    tag = 'r';
    const SolveStatus rs = detail::restoration(opt_, ws);
    if (rs != SolveStatus::Converged) return finish(rs);
  } else {
    detail::accept_trial(opt_, ws);
    detail::PrimalDual& it = ws.iterate;
    if (!ws.problem.derivatives(it.x, ws.derivatives, ws.stats) ||
        !ws.problem.hessian(it.x, ws.problem.objective_scale(), it.y_eq, it.y_ineq, ws.derivatives.hessian,
                            ws.stats))
      return finish(SolveStatus::NonFiniteValue);
  }
  ++ws.iteration;
  ws.stats.iterations = ws.iteration;
  detail::compute_errors(opt_, ws);
  if (opt_.print_level >= 1) detail::print_iteration(opt_, ws, tag);
  return !check_termination();
}

inline SqpResult SqpSolver::result() const {
  const detail::PrimalDual& it = ws_.iterate;
  const detail::ScaledNlp& p = ws_.problem;
  const double sigma = p.objective_scale();
  SqpResult r;
  r.status = status_;
  // once finished, the point returned (finish: projected onto the user's bounds); before, the iterate
  r.w = finished_ ? ws_.result_x : it.x;
  r.y_eq.resize(ws_.m_eq);
  r.y_ineq.resize(ws_.m_ineq);
  r.z_lower = Vec::Zero(ws_.n);
  r.z_upper = Vec::Zero(ws_.n);
  for (Index i = 0; i < ws_.m_eq; ++i) r.y_eq(i) = p.row_scale_eq()(i) * it.y_eq(i) / sigma;
  for (Index j = 0; j < ws_.m_ineq; ++j) r.y_ineq(j) = p.row_scale_ineq()(j) * it.y_ineq(j) / sigma;
  for (int i : ws_.bounds.lower_index) r.z_lower(i) = it.z_lower(i) / sigma;
  for (int i : ws_.bounds.upper_index) r.z_upper(i) = it.z_upper(i) / sigma;
  r.objective = finished_ ? ws_.result_objective : ws_.values.f / sigma;
  r.primal_infeasibility = ws_.errors.primal_user;
  r.dual_infeasibility = ws_.errors.dual_scaled;
  r.complementarity = ws_.errors.complementarity_scaled;
  r.stats = ws_.stats;
  r.stats.final_mu = ws_.mu;
  r.stats.final_delta_w = ws_.inertia.delta_w_last;
  return r;
}

// ---------------------------------------------------------------------------------------------------
// barrier update and termination
// ---------------------------------------------------------------------------------------------------
inline void SqpSolver::update_barrier() {
  detail::SqpWorkspace& ws = ws_;
  bool& tiny_step = ws.line_search.tiny_step;
  bool changed = false;
  while (ws.mu > opt_.mu_min && (detail::barrier_error(ws) <= opt_.kappa_eps * ws.mu || tiny_step)) {
    const double floor =
        std::max(opt_.mu_min, std::min(opt_.tol_compl, opt_.tol_dual) / (opt_.kappa_eps + 1));
    const double mu_new = std::max(floor, std::min(opt_.kappa_mu * ws.mu, std::pow(ws.mu, opt_.theta_mu)));
    if (mu_new >= ws.mu) break;
    ws.mu = mu_new;
    changed = true;
    tiny_step = false;
  }
  tiny_step = false;
  if (changed) {
    ws.tau = std::max(opt_.tau_min, 1 - ws.mu);
    ws.line_search.filter.clear();
    ws.phi =
        detail::barrier_objective(ws.bounds, ws.values.f, ws.iterate.x, ws.iterate.s, ws.mu, opt_.kappa_d);
    detail::set_filter_margins(opt_, ws);
  }
}

inline bool SqpSolver::check_termination() {
  SolveStatus s = SolveStatus::InvalidProblem;
  if (!detail::termination_test(opt_, ws_, s)) return false;
  finish(s);
  return true;
}

inline bool SqpSolver::finish(SolveStatus s) {
  status_ = s;
  finished_ = true;
  // The iterate moves within the relaxed bounds: return it projected onto the user's, with the
  // objective evaluated there (as IPOPT does); where the projection moves nothing, f is the iterate's.
  detail::SqpWorkspace& ws = ws_;
  const detail::PrimalDual& it = ws.iterate;
  ws.result_x = it.x.cwiseMax(ws.bounds.lower_user).cwiseMin(ws.bounds.upper_user);
  ws.result_objective = ws.values.f / ws.problem.objective_scale();
  if (detail::all_finite(it.x) && ws.result_x != it.x) {
    double f = 0;
    if (ws.problem.user_objective(ws.result_x, f) && std::isfinite(f)) {
      ++ws.stats.objective_evaluations;
      ws.result_objective = f;
    } else {  // the objective cannot be evaluated on the bounds: the iterate is returned as it is
      ws.result_x = it.x;
    }
  }
  ws_.stats.time_total = ws_.clock.now() - ws_.stat_start_time;
  ws_.stats.iterations = ws_.iteration;
  if (opt_.print_level >= 1) detail::print_finish(opt_, ws_, s);
  return false;
}

}  // namespace solver
}  // namespace proxima

// proxima/solver/sqp.hxx: the bodies of SqpSolver's member functions (the algorithm and its math are
// described in sqp.hpp and docs/solver.md). Included at the end of sqp.hpp; not to be included alone.
#pragma once

#include "proxima/solver/sqp.hpp"

namespace proxima {
namespace solver {

inline SqpSolver::SqpSolver(Nlp& nlp, const SqpOptions& options) : nlp_(nlp), opt_(options) {
  check_options();
  const NlpDims d = nlp.dims();
  PROXIMA_CHECK(d.n > 0 && d.m_eq >= 0 && d.m_ineq >= 0, DimensionError,
                "SqpSolver: dims n = " << d.n << ", m_eq = " << d.m_eq << ", m_ineq = " << d.m_ineq
                                       << "; expected n > 0 and m_eq, m_ineq >= 0");
  n_ = d.n;
  me_ = d.m_eq;
  mi_ = d.m_ineq;
  NlpPatterns pat = read_patterns(nlp, d, "SqpSolver");
  hess_p_ = std::move(pat.hessian);
  jc_p_ = std::move(pat.jacobian_eq);
  jg_p_ = std::move(pat.jacobian_ineq);
  jc_runs_ = ColumnRuns(jc_p_);
  jg_runs_ = ColumnRuns(jg_p_);
  const std::vector<Index> stages = nlp.variable_stages();
  PROXIMA_CHECK(stages.empty() || Index(stages.size()) == n_, DimensionError,
                "SqpSolver: Nlp::variable_stages has " << stages.size() << " entries, expected 0 or n = " << n_);
  // bounds
  xl_user_.resize(n_);
  xu_user_.resize(n_);
  nlp.bounds(xl_user_, xu_user_);
  for (Index i = 0; i < n_; ++i) {
    PROXIMA_CHECK(!std::isnan(xl_user_(i)) && !std::isnan(xu_user_(i)) && xl_user_(i) <= xu_user_(i), ValueError,
                  "SqpSolver: bounds of variable " << i << " are [" << xl_user_(i) << ", " << xu_user_(i)
                                                   << "]; expected lower <= upper");
    PROXIMA_CHECK(xl_user_(i) < kInf && xu_user_(i) > -kInf, ValueError,
                  "SqpSolver: bounds of variable " << i << " are [" << xl_user_(i) << ", " << xu_user_(i) << "]");
  }
  xl_ = xl_user_;
  xu_ = xu_user_;
  for (Index i = 0; i < n_; ++i) {
    if (xl_(i) > -kInf) {
      xl_(i) -= opt_.bound_relax * std::max(1.0, std::fabs(xl_(i)));
      lower_.push_back(int(i));
    }
    if (xu_(i) < kInf) {
      xu_(i) += opt_.bound_relax * std::max(1.0, std::fabs(xu_(i)));
      upper_.push_back(int(i));
    }
  }
  sl_ = -opt_.bound_relax;
  const std::vector<VariableBlock> blocks = nlp.control_blocks();
  kkt_.reset(new KktSystem(hess_p_, jc_p_, jg_p_, stages, blocks, opt_.kkt));
  allocate();
  if (opt_.print_level >= 2) print_setup();
}

// ---------------------------------------------------------------------------------------------------
// public interface
// ---------------------------------------------------------------------------------------------------
inline SqpResult SqpSolver::solve() {
  Vec w0(n_);
  nlp_.initial_point(w0);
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

inline bool SqpSolver::start(const VecCRef& w0, const WarmStart* ws) {
  PROXIMA_CHECK(w0.size() == n_, DimensionError,
                "SqpSolver::start: w0 has size " << w0.size() << ", expected n = " << n_);
  if (ws) {
    PROXIMA_CHECK(ws->y_eq.size() == me_ && ws->y_ineq.size() == mi_ && ws->z_lower.size() == n_ &&
                      ws->z_upper.size() == n_,
                  DimensionError,
                  "SqpSolver::start: warm start multipliers have sizes y_eq " << ws->y_eq.size() << ", y_ineq "
                      << ws->y_ineq.size() << ", z_lower " << ws->z_lower.size() << ", z_upper "
                      << ws->z_upper.size() << "; expected " << me_ << ", " << mi_ << ", " << n_ << ", " << n_);
    PROXIMA_CHECK(ws->mu > 0, ValueError, "SqpSolver::start: warm start mu = " << ws->mu << ", expected > 0");
  }
  stats_ = SqpStatistics();
  t_start_ = Clock::now();
  t_stat_start_ = stat_clock();
  iter_ = 0;
  finished_ = false;
  status_ = SolveStatus::InvalidProblem;
  acceptable_count_ = 0;
  delta_w_last_ = 0;
  perturbed_count_ = 0;
  tiny_step_ = false;
  filter_.clear();

  // primal point pushed into the (relaxed) bounds
  x_ = w0;
  if (!all_finite(x_)) return finish(SolveStatus::NonFiniteValue);
  const double push = ws ? opt_.warm_start_bound_push : opt_.bound_push;
  const double frac = ws ? opt_.warm_start_bound_push : opt_.bound_frac;
  push_into_bounds(push, frac);

  // scaling from the unscaled derivatives at the start
  obj_scale_ = 1;
  row_scale_c_.setOnes();
  row_scale_g_.setOnes();
  rows_c_scaled_ = rows_g_scaled_ = false;
  if (!eval_fcg(x_, f_, c_, g_) || !eval_derivatives(x_)) return finish(SolveStatus::NonFiniteValue);
  if (opt_.gradient_scaling) {
    compute_scaling();
    if (!eval_fcg(x_, f_, c_, g_) || !eval_derivatives(x_)) return finish(SolveStatus::NonFiniteValue);
  }
  // slacks pushed inside s >= s_L
  for (Index j = 0; j < mi_; ++j) {
    const double p = push * std::max(1.0, std::fabs(sl_));
    s_(j) = std::max(g_(j), sl_ + p);
  }
  mu_ = ws ? ws->mu : opt_.mu_init;
  // bound multipliers
  zl_.setZero();
  zu_.setZero();
  if (ws) {
    for (int i : lower_) zl_(i) = std::max(obj_scale_ * ws->z_lower(i), opt_.warm_start_mult_push);
    for (int i : upper_) zu_(i) = std::max(obj_scale_ * ws->z_upper(i), opt_.warm_start_mult_push);
    for (Index j = 0; j < mi_; ++j) {
      yg_(j) = obj_scale_ * ws->y_ineq(j) / row_scale_g_(j);
      v_(j) = std::max(-yg_(j), opt_.warm_start_mult_push);
    }
    for (Index r = 0; r < me_; ++r) yc_(r) = obj_scale_ * ws->y_eq(r) / row_scale_c_(r);
  } else {
    for (int i : lower_) zl_(i) = opt_.bound_mult_init;
    for (int i : upper_) zu_(i) = opt_.bound_mult_init;
    v_.setConstant(opt_.bound_mult_init);
    least_squares_multipliers();
  }
  if (!eval_hessian(x_)) return finish(SolveStatus::NonFiniteValue);
  theta_ = theta_of(c_, g_, s_);
  phi_ = phi_of(f_, x_, s_);
  theta_max_ = opt_.theta_max_fact * std::max(1.0, theta_);
  theta_min_ = opt_.theta_min_fact * std::max(1.0, theta_);
  tau_ = std::max(opt_.tau_min, 1 - mu_);
  compute_errors();
  alpha_pr_ = alpha_du_ = 0;
  step_norm_ = 0;
  ls_count_ = 0;
  if (opt_.print_level >= 1) print_iteration(' ');
  return !check_termination();
}

inline bool SqpSolver::iterate() {
  if (finished_) return false;
  // --- barrier update (monotone) ---------------------------------------------------------------
  {
    bool changed = false;
    while (mu_ > opt_.mu_min && (barrier_error() <= opt_.kappa_eps * mu_ || tiny_step_)) {
      const double floor = std::max(opt_.mu_min, std::min(opt_.tol_compl, opt_.tol_dual) / (opt_.kappa_eps + 1));
      const double mu_new = std::max(floor, std::min(opt_.kappa_mu * mu_, std::pow(mu_, opt_.theta_mu)));
      if (mu_new >= mu_) break;
      mu_ = mu_new;
      changed = true;
      tiny_step_ = false;
    }
    tiny_step_ = false;
    if (changed) {
      tau_ = std::max(opt_.tau_min, 1 - mu_);
      filter_.clear();
      phi_ = phi_of(f_, x_, s_);
      theta_max_ = opt_.theta_max_fact * std::max(1.0, theta_);
      theta_min_ = opt_.theta_min_fact * std::max(1.0, theta_);
    }
  }
  // --- Newton step -------------------------------------------------------------------------------
  const double t_la = stat_clock();
  assemble_newton();
  const bool ok = factorize_and_solve_step();
  stats_.time_linear_algebra += (stat_clock() - t_la);
  if (!ok) return finish(SolveStatus::NumericalFailure);
  if (!all_finite(dx_) || !all_finite(ds_) || !all_finite(dyc_)) return finish(SolveStatus::NumericalFailure);

  // --- fraction to the boundary and line search ----------------------------------------------------
  alpha_max_ = max_primal_step(dx_, ds_, tau_);
  alpha_du_ = max_dual_step(tau_);
  step_norm_ = std::max(dx_.lpNorm<Eigen::Infinity>(), ds_.size() ? ds_.lpNorm<Eigen::Infinity>() : 0.0);
  char tag = ' ';
  const LineSearchOutcome ls = line_search();
  if (ls == LineSearchOutcome::Failed && eval_failures_only_) {
    return finish(SolveStatus::NonFiniteValue);  // every trial point failed to evaluate
  } else if (ls == LineSearchOutcome::Failed) {
    // no progress possible at a point that meets the acceptable tolerances: stop there (restoration
    // could only move away from it)
    if (primal_user_ <= opt_.acceptable_primal && dual_scaled_ <= opt_.acceptable_dual &&
        compl_scaled_ <= opt_.acceptable_compl)
      return finish(SolveStatus::Acceptable);
    tag = 'r';
    const SolveStatus rs = restoration();
    if (rs != SolveStatus::Converged) return finish(rs);
  } else {
    accept_trial();
    if (!eval_derivatives(x_) || !eval_hessian(x_)) return finish(SolveStatus::NonFiniteValue);
  }
  ++iter_;
  stats_.iterations = iter_;
  compute_errors();
  if (opt_.print_level >= 1) print_iteration(tag);
  return !check_termination();
}

inline SqpResult SqpSolver::result() const {
  SqpResult r;
  r.status = status_;
  r.w = x_;
  r.y_eq.resize(me_);
  r.y_ineq.resize(mi_);
  r.z_lower = Vec::Zero(n_);
  r.z_upper = Vec::Zero(n_);
  for (Index i = 0; i < me_; ++i) r.y_eq(i) = row_scale_c_(i) * yc_(i) / obj_scale_;
  for (Index j = 0; j < mi_; ++j) r.y_ineq(j) = row_scale_g_(j) * yg_(j) / obj_scale_;
  for (int i : lower_) r.z_lower(i) = zl_(i) / obj_scale_;
  for (int i : upper_) r.z_upper(i) = zu_(i) / obj_scale_;
  r.objective = f_ / obj_scale_;
  r.primal_infeasibility = primal_user_;
  r.dual_infeasibility = dual_scaled_;
  r.complementarity = compl_scaled_;
  r.stats = stats_;
  r.stats.final_mu = mu_;
  r.stats.final_delta_w = delta_w_last_;
  return r;
}

inline double SqpSolver::seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

inline void SqpSolver::assemble_kkt(const double* hess_values, double hess_scale, const double* ineq_weight,
                                    const double* primal_diag) {
  const double t = stat_clock();
  kkt_->assemble(hess_values, hess_scale, jc_vals_.data(), jg_vals_.data(), ineq_weight, primal_diag, dual_diag_.data());
  stats_.time_assembly += stat_clock() - t;
}

inline double SqpSolver::solve_kkt() {
  const double t = stat_clock();
  const double res = kkt_->solve(rhs_, sol_);
  stats_.time_solve += stat_clock() - t;
  return res;
}

inline bool SqpSolver::all_finite(const Vec& v) {
  // x * 0 is 0 for finite x and NaN for inf and NaN; Eigen vectorises the sum (allFinite() does not)
  return (v.array() * 0.0).sum() == 0.0;
}

inline double SqpSolver::stat_clock() const {
  if (opt_.cpu_time_statistics) {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
  }
  return std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
}

inline void SqpSolver::check_options() const {
  // Every threshold a loop depends on is validated here: a zero step factor, a growth factor <= 1 or a
  // NaN would make the inertia correction, the barrier update or the line search cycle without end.
  using std::isfinite;
  auto positive = [](const char* name, double v) {
    PROXIMA_CHECK(isfinite(v) && v > 0, ValueError, "SqpOptions::" << name << " = " << v << ", expected finite and > 0");
  };
  auto nonnegative = [](const char* name, double v) {
    PROXIMA_CHECK(isfinite(v) && v >= 0, ValueError, "SqpOptions::" << name << " = " << v << ", expected finite and >= 0");
  };
  auto open_unit = [](const char* name, double v) {  // (0, 1)
    PROXIMA_CHECK(v > 0 && v < 1, ValueError, "SqpOptions::" << name << " = " << v << ", expected in (0, 1)");
  };
  auto above_one = [](const char* name, double v) {
    PROXIMA_CHECK(isfinite(v) && v > 1, ValueError, "SqpOptions::" << name << " = " << v << ", expected finite and > 1");
  };
  // termination
  PROXIMA_CHECK(opt_.max_iterations >= 0, ValueError, "SqpOptions::max_iterations = " << opt_.max_iterations);
  PROXIMA_CHECK(opt_.max_wall_time >= 0, ValueError,
                "SqpOptions::max_wall_time = " << opt_.max_wall_time << ", expected >= 0 (+inf: no limit)");
  PROXIMA_CHECK(opt_.tol_primal > 0 && opt_.tol_dual > 0 && opt_.tol_compl > 0, ValueError,
                "SqpOptions: tolerances must be > 0 (tol_primal = " << opt_.tol_primal << ", tol_dual = "
                                                                     << opt_.tol_dual << ", tol_compl = "
                                                                     << opt_.tol_compl << ")");
  PROXIMA_CHECK(opt_.acceptable_primal >= 0 && opt_.acceptable_dual >= 0 && opt_.acceptable_compl >= 0, ValueError,
                "SqpOptions: acceptable tolerances must be >= 0 (acceptable_primal = "
                    << opt_.acceptable_primal << ", acceptable_dual = " << opt_.acceptable_dual
                    << ", acceptable_compl = " << opt_.acceptable_compl << ")");
  PROXIMA_CHECK(opt_.acceptable_iterations >= 0, ValueError,
                "SqpOptions::acceptable_iterations = " << opt_.acceptable_iterations << ", expected >= 0");
  positive("s_max", opt_.s_max);
  // barrier
  positive("mu_init", opt_.mu_init);
  positive("mu_min", opt_.mu_min);
  PROXIMA_CHECK(opt_.kappa_mu > 0 && opt_.kappa_mu < 1, ValueError,
                "SqpOptions::kappa_mu = " << opt_.kappa_mu << ", expected in (0, 1)");
  PROXIMA_CHECK(opt_.theta_mu > 1 && opt_.theta_mu < 2, ValueError,
                "SqpOptions::theta_mu = " << opt_.theta_mu << ", expected in (1, 2)");
  positive("kappa_eps", opt_.kappa_eps);
  PROXIMA_CHECK(opt_.tau_min > 0 && opt_.tau_min < 1, ValueError,
                "SqpOptions::tau_min = " << opt_.tau_min << ", expected in (0, 1)");
  PROXIMA_CHECK(isfinite(opt_.kappa_sigma) && opt_.kappa_sigma >= 1, ValueError,
                "SqpOptions::kappa_sigma = " << opt_.kappa_sigma << ", expected finite and >= 1");
  nonnegative("kappa_d", opt_.kappa_d);
  // initial point
  PROXIMA_CHECK(isfinite(opt_.bound_push) && opt_.bound_push > 0 && opt_.bound_frac > 0 && opt_.bound_frac <= 0.5,
                ValueError,
                "SqpOptions: bound_push = " << opt_.bound_push << ", bound_frac = " << opt_.bound_frac
                                            << "; expected finite > 0 and bound_frac in (0, 0.5]");
  PROXIMA_CHECK(isfinite(opt_.bound_relax) && opt_.bound_relax >= 0, ValueError,
                "SqpOptions::bound_relax = " << opt_.bound_relax);
  positive("bound_mult_init", opt_.bound_mult_init);
  PROXIMA_CHECK(opt_.constr_mult_init_max >= 0, ValueError,
                "SqpOptions::constr_mult_init_max = " << opt_.constr_mult_init_max << ", expected >= 0");
  PROXIMA_CHECK(opt_.warm_start_bound_push > 0 && opt_.warm_start_bound_push <= 0.5, ValueError,
                "SqpOptions::warm_start_bound_push = " << opt_.warm_start_bound_push << ", expected in (0, 0.5]");
  positive("warm_start_mult_push", opt_.warm_start_mult_push);
  // scaling
  positive("scaling_max_gradient", opt_.scaling_max_gradient);
  positive("scaling_min_value", opt_.scaling_min_value);
  // filter line search
  open_unit("gamma_theta", opt_.gamma_theta);
  open_unit("gamma_phi", opt_.gamma_phi);
  positive("delta_switch", opt_.delta_switch);
  above_one("s_theta", opt_.s_theta);
  above_one("s_phi", opt_.s_phi);
  PROXIMA_CHECK(opt_.eta_phi > 0 && opt_.eta_phi < 0.5, ValueError,
                "SqpOptions::eta_phi = " << opt_.eta_phi << ", expected in (0, 0.5)");
  PROXIMA_CHECK(opt_.gamma_alpha > 0 && opt_.gamma_alpha <= 1, ValueError,
                "SqpOptions::gamma_alpha = " << opt_.gamma_alpha << ", expected in (0, 1]");
  positive("theta_max_fact", opt_.theta_max_fact);
  positive("theta_min_fact", opt_.theta_min_fact);
  PROXIMA_CHECK(opt_.max_soc >= 0, ValueError, "SqpOptions::max_soc = " << opt_.max_soc);
  positive("kappa_soc", opt_.kappa_soc);
  // restoration
  PROXIMA_CHECK(opt_.max_restoration_iterations >= 0, ValueError,
                "SqpOptions::max_restoration_iterations = " << opt_.max_restoration_iterations << ", expected >= 0");
  open_unit("kappa_resto", opt_.kappa_resto);
  // inertia correction
  positive("delta_w_first", opt_.delta_w_first);
  positive("delta_w_min", opt_.delta_w_min);
  PROXIMA_CHECK(isfinite(opt_.delta_w_max) && opt_.delta_w_max >= opt_.delta_w_first, ValueError,
                "SqpOptions::delta_w_max = " << opt_.delta_w_max << ", expected finite and >= delta_w_first = "
                                             << opt_.delta_w_first);
  open_unit("kappa_w_minus", opt_.kappa_w_minus);
  above_one("kappa_w_plus", opt_.kappa_w_plus);
  above_one("kappa_w_plus_first", opt_.kappa_w_plus_first);
  positive("delta_c_bar", opt_.delta_c_bar);
  nonnegative("kappa_c", opt_.kappa_c);
  positive("kkt_singular_residual", opt_.kkt_singular_residual);
}

inline void SqpSolver::allocate() {
  auto z = [](Vec& v, Index k) { v.setZero(k); };
  z(x_, n_); z(s_, mi_); z(yc_, me_); z(yg_, mi_); z(zl_, n_); z(zu_, n_); z(v_, mi_);
  z(dx_, n_); z(ds_, mi_); z(dyc_, me_); z(dyg_, mi_); z(dzl_, n_); z(dzu_, n_); z(dv_, mi_);
  z(xt_, n_); z(st_, mi_); z(ct_, me_); z(gt_, mi_);
  z(dx_soc_, n_); z(ds_soc_, mi_); z(c_soc_, me_); z(r_soc_, mi_); z(soc_dyc_dummy_, me_);
  z(c_, me_); z(g_, mi_); z(grad_, n_);
  z(jc_vals_, jc_p_.nnz()); z(jg_vals_, jg_p_.nnz()); z(h_vals_, hess_p_.nnz());
  z(row_scale_c_, me_); z(row_scale_g_, mi_);
  z(y_user_c_, me_); z(y_user_g_, mi_);
  z(rhs_, n_ + me_); z(sol_, n_ + me_);
  z(primal_diag_, n_); z(dual_diag_, me_); z(ineq_w_, mi_); z(ones_, n_);
  z(tmp_n_, n_); z(tmp_mi_, mi_); z(tmp_mi2_, mi_);
  z(rx_, n_); z(rs_, mi_); z(grad_lag_, n_);
  z(x_ref_, n_); z(dr_, n_);
  ones_.setOnes();
  // a filter holds at most one entry per iteration since the last barrier update; its storage is
  // capped (filter_add() replaces the oldest entry of a full filter)
  filter_capacity_ = std::min(kMaxFilterEntries, std::size_t(opt_.max_iterations) +
                                                     std::size_t(opt_.max_restoration_iterations) + 16);
  filter_.reserve(filter_capacity_);
  single_lower_.assign(std::size_t(n_), 0);
  single_upper_.assign(std::size_t(n_), 0);
  for (Index i = 0; i < n_; ++i) {
    const bool hl = xl_(i) > -kInf, hu = xu_(i) < kInf;
    single_lower_[std::size_t(i)] = hl && !hu;
    single_upper_[std::size_t(i)] = hu && !hl;
  }
}

// ---------------------------------------------------------------------------------------------------
// evaluations of the scaled problem (false on failure or non-finite values) and scaling
// ---------------------------------------------------------------------------------------------------
inline bool SqpSolver::eval_fcg(const Vec& x, double& f, Vec& c, Vec& g) {
  const double t = stat_clock();
  bool ok = nlp_.objective(x, f);
  ++stats_.objective_evaluations;
  if (ok && me_ > 0) ok = nlp_.constraints_eq(x, c);
  if (ok && mi_ > 0) ok = nlp_.constraints_ineq(x, g);
  ++stats_.constraint_evaluations;
  stats_.time_evaluations += (stat_clock() - t);
  if (!ok || !std::isfinite(f) || !all_finite(c) || !all_finite(g)) return false;
  f *= obj_scale_;
  c.array() *= row_scale_c_.array();
  g.array() *= row_scale_g_.array();
  return true;
}

inline bool SqpSolver::eval_derivatives(const Vec& x) {
  const double t = stat_clock();
  bool ok = nlp_.gradient(x, grad_);
  if (ok && me_ > 0) ok = nlp_.jacobian_eq(x, jc_vals_);
  if (ok && mi_ > 0) ok = nlp_.jacobian_ineq(x, jg_vals_);
  ++stats_.derivative_evaluations;
  stats_.time_evaluations += (stat_clock() - t);
  if (!ok || !all_finite(grad_) || !all_finite(jc_vals_) || !all_finite(jg_vals_)) return false;
  grad_ *= obj_scale_;
  if (rows_c_scaled_)  // (most problems need no row scaling: skip the gathers)
    for (Index k = 0; k < jc_p_.nnz(); ++k) jc_vals_(k) *= row_scale_c_(jc_p_.rows[std::size_t(k)]);
  if (rows_g_scaled_)
    for (Index k = 0; k < jg_p_.nnz(); ++k) jg_vals_(k) *= row_scale_g_(jg_p_.rows[std::size_t(k)]);
  return true;
}

inline bool SqpSolver::eval_hessian(const Vec& x) {
  y_user_c_ = row_scale_c_.cwiseProduct(yc_);
  y_user_g_ = row_scale_g_.cwiseProduct(yg_);
  const double t = stat_clock();
  const bool ok = nlp_.hessian(x, obj_scale_, y_user_c_, y_user_g_, h_vals_);
  ++stats_.hessian_evaluations;
  stats_.time_evaluations += (stat_clock() - t);
  return ok && all_finite(h_vals_);
}

inline void SqpSolver::compute_scaling() {
  using std::fabs;
  const double gmax = grad_.lpNorm<Eigen::Infinity>();
  if (gmax > opt_.scaling_max_gradient)
    obj_scale_ = std::max(opt_.scaling_min_value, opt_.scaling_max_gradient / gmax);
  tmp_n_.setZero();
  Vec& rowmax_c = c_soc_;  // scratch of size m_eq
  rowmax_c.setZero();
  for (Index k = 0; k < jc_p_.nnz(); ++k) {
    const Index r = jc_p_.rows[std::size_t(k)];
    rowmax_c(r) = std::max(rowmax_c(r), fabs(jc_vals_(k)));
  }
  for (Index r = 0; r < me_; ++r)
    if (rowmax_c(r) > opt_.scaling_max_gradient)
      row_scale_c_(r) = std::max(opt_.scaling_min_value, opt_.scaling_max_gradient / rowmax_c(r));
  Vec& rowmax_g = tmp_mi_;
  rowmax_g.setZero();
  for (Index k = 0; k < jg_p_.nnz(); ++k) {
    const Index r = jg_p_.rows[std::size_t(k)];
    rowmax_g(r) = std::max(rowmax_g(r), fabs(jg_vals_(k)));
  }
  for (Index r = 0; r < mi_; ++r)
    if (rowmax_g(r) > opt_.scaling_max_gradient)
      row_scale_g_(r) = std::max(opt_.scaling_min_value, opt_.scaling_max_gradient / rowmax_g(r));
  rows_c_scaled_ = (row_scale_c_.array() != 1.0).any();
  rows_g_scaled_ = (row_scale_g_.array() != 1.0).any();
}

inline SqpSolver::ColumnRuns::ColumnRuns(const SparsityPattern& p) {
  const Index nnz = p.nnz();
  constexpr Index kMax = std::numeric_limits<int>::max();
  PROXIMA_CHECK(nnz < kMax && p.nrows < kMax && p.ncols < kMax, DimensionError,
                "SqpSolver: a Jacobian of " << p.nrows << " x " << p.ncols << " with " << nnz
                                            << " entries exceeds 32-bit indices");
  row.resize(std::size_t(nnz));
  for (Index k = 0; k < nnz; ++k) {
    row[std::size_t(k)] = int(p.rows[std::size_t(k)]);
    if (k == 0 || p.cols[std::size_t(k)] != p.cols[std::size_t(k - 1)]) {
      run_col.push_back(int(p.cols[std::size_t(k)]));
      run_end.push_back(int(k));
    }
    run_end.back() = int(k + 1);
  }
}

inline void SqpSolver::jt_add(const ColumnRuns& p, const Vec& vals, const Vec& y, Vec& out) {
  // a run's entries (dense blocks are laid out column by column) are summed in a register: no chain of
  // read-modify-writes of out(c)
  const int* row = p.row.data();
  const double* v = vals.data();
  const double* yp = y.data();
  int k = 0;
  for (std::size_t r = 0; r < p.run_col.size(); ++r) {
    const int end = p.run_end[r];
    double acc = 0;
    for (; k < end; ++k) acc += v[k] * yp[row[k]];
    out(p.run_col[r]) += acc;
  }
}

inline void SqpSolver::j_times(const ColumnRuns& p, const Vec& vals, const Vec& x, Vec& out) {
  out.setZero();
  const int* row = p.row.data();
  const double* v = vals.data();
  double* o = out.data();
  int k = 0;
  for (std::size_t r = 0; r < p.run_col.size(); ++r) {
    const int end = p.run_end[r];
    const double xc = x(p.run_col[r]);
    for (; k < end; ++k) o[row[k]] += v[k] * xc;
  }
}

// ---------------------------------------------------------------------------------------------------
// initial point and least-squares multipliers
// ---------------------------------------------------------------------------------------------------
inline void SqpSolver::push_into_bounds(double k1, double k2) {
  for (Index i = 0; i < n_; ++i) {
    const double l = xl_(i), u = xu_(i);
    if (l > -kInf && u < kInf) {
      const double pl = std::min(k1 * std::max(1.0, std::fabs(l)), k2 * (u - l));
      const double pu = std::min(k1 * std::max(1.0, std::fabs(u)), k2 * (u - l));
      x_(i) = std::min(std::max(x_(i), l + pl), u - pu);
    } else if (l > -kInf) {
      x_(i) = std::max(x_(i), l + k1 * std::max(1.0, std::fabs(l)));
    } else if (u < kInf) {
      x_(i) = std::min(x_(i), u - k1 * std::max(1.0, std::fabs(u)));
    }
  }
}

inline void SqpSolver::least_squares_multipliers() {
  if (me_ + mi_ == 0) return;
  tmp_n_ = grad_ - zl_ + zu_;
  tmp_mi2_ = -v_;
  jt_add(jg_runs_, jg_vals_, tmp_mi2_, tmp_n_);  // a + J_g^T b, b = -v
  rhs_.head(n_) = tmp_n_;
  rhs_.tail(me_).setZero();
  dual_diag_.setZero();
  tmp_mi_.setOnes();
  const double t = stat_clock();
  assemble_kkt(nullptr, 0.0, tmp_mi_.data(), ones_.data());
  const double tf = stat_clock();
  bool ok = kkt_->factorize(0.0, 0.0);
  stats_.time_factorization += (stat_clock() - tf);
  ++stats_.factorizations;
  if (kkt_->used_full_factorization()) ++stats_.full_factorizations;
  double res = kInf;
  if (ok && kkt_->inertia_is_correct()) res = solve_kkt();
  stats_.time_linear_algebra += (stat_clock() - t);
  if (res <= opt_.kkt_singular_residual && all_finite(sol_)) {
    yc_ = -sol_.tail(me_);
    tmp_n_ = sol_.head(n_);
    j_times(jg_runs_, jg_vals_, tmp_n_, yg_);
    yg_ = -v_ - yg_;
    const double ymax = std::max(me_ ? yc_.lpNorm<Eigen::Infinity>() : 0.0, mi_ ? yg_.lpNorm<Eigen::Infinity>() : 0.0);
    if (ymax <= opt_.constr_mult_init_max) return;
  }
  yc_.setZero();
  yg_.setZero();
}

// ---------------------------------------------------------------------------------------------------
// merit quantities: theta, phi_mu and its slope
// ---------------------------------------------------------------------------------------------------
inline double SqpSolver::theta_of(const Vec& c, const Vec& g, const Vec& s) const {
  return c.lpNorm<1>() + (g - s).lpNorm<1>();
}

inline double SqpSolver::phi_of(double f, const Vec& x, const Vec& s) const {
  using std::log;
  double phi = f;
  for (int i : lower_) {
    phi -= mu_ * log(x(i) - xl_(i));
    if (single_lower_[std::size_t(i)]) phi += opt_.kappa_d * mu_ * (x(i) - xl_(i));
  }
  for (int i : upper_) {
    phi -= mu_ * log(xu_(i) - x(i));
    if (single_upper_[std::size_t(i)]) phi += opt_.kappa_d * mu_ * (xu_(i) - x(i));
  }
  for (Index j = 0; j < mi_; ++j) phi -= mu_ * log(s(j) - sl_);
  return phi;
}

inline double SqpSolver::phi_slope(const Vec& dx, const Vec& ds) const {
  double d = grad_.dot(dx);
  for (int i : lower_) {
    d -= mu_ / (x_(i) - xl_(i)) * dx(i);
    if (single_lower_[std::size_t(i)]) d += opt_.kappa_d * mu_ * dx(i);
  }
  for (int i : upper_) {
    d += mu_ / (xu_(i) - x_(i)) * dx(i);
    if (single_upper_[std::size_t(i)]) d -= opt_.kappa_d * mu_ * dx(i);
  }
  for (Index j = 0; j < mi_; ++j) d -= mu_ / (s_(j) - sl_) * ds(j);
  return d;
}

// ---------------------------------------------------------------------------------------------------
// optimality errors and termination
// ---------------------------------------------------------------------------------------------------
inline void SqpSolver::compute_errors() {
  // dual residual of the scaled problem
  grad_lag_ = grad_;  // grad f + J_c^T y_c + J_g^T y_g, reused by assemble_newton()
  jt_add(jc_runs_, jc_vals_, yc_, grad_lag_);
  jt_add(jg_runs_, jg_vals_, yg_, grad_lag_);
  rx_ = grad_lag_ - zl_ + zu_;
  rs_ = -yg_ - v_;
  dual_ = std::max(rx_.lpNorm<Eigen::Infinity>(), mi_ ? rs_.lpNorm<Eigen::Infinity>() : 0.0);
  primal_ = std::max(me_ ? c_.lpNorm<Eigen::Infinity>() : 0.0, mi_ ? (g_ - s_).lpNorm<Eigen::Infinity>() : 0.0);
  compute_primal_user();
  double sum_mult = yc_.lpNorm<1>() + yg_.lpNorm<1>();
  double sum_z = v_.lpNorm<1>();
  for (int i : lower_) sum_z += std::fabs(zl_(i));
  for (int i : upper_) sum_z += std::fabs(zu_(i));
  const double nz = double(lower_.size() + upper_.size()) + double(mi_);
  const double nm = double(me_ + mi_);
  s_d_ = (nm + nz) > 0 ? std::max(opt_.s_max, (sum_mult + sum_z) / (nm + nz)) / opt_.s_max : 1.0;
  s_c_ = nz > 0 ? std::max(opt_.s_max, sum_z / nz) / opt_.s_max : 1.0;
  compl0_ = complementarity(0.0);
  dual_scaled_ = dual_ / s_d_;
  compl_scaled_ = compl0_ / s_c_;
}

inline double SqpSolver::complementarity(double mu) const {
  double e = 0;
  for (int i : lower_) e = std::max(e, std::fabs((x_(i) - xl_(i)) * zl_(i) - mu));
  for (int i : upper_) e = std::max(e, std::fabs((xu_(i) - x_(i)) * zu_(i) - mu));
  for (Index j = 0; j < mi_; ++j) e = std::max(e, std::fabs((s_(j) - sl_) * v_(j) - mu));
  return e;
}

inline double SqpSolver::barrier_error() const {
  return std::max({dual_ / s_d_, primal_, complementarity(mu_) / s_c_});
}

inline bool SqpSolver::check_termination() {
  const bool conv = primal_user_ <= opt_.tol_primal && primal_ <= opt_.tol_primal &&
                    dual_scaled_ <= opt_.tol_dual && compl_scaled_ <= opt_.tol_compl;
  if (conv) return finish(SolveStatus::Converged), true;
  const bool acc = primal_user_ <= opt_.acceptable_primal && dual_scaled_ <= opt_.acceptable_dual &&
                   compl_scaled_ <= opt_.acceptable_compl;
  acceptable_count_ = acc ? acceptable_count_ + 1 : 0;
  if (opt_.acceptable_iterations > 0 && acceptable_count_ >= opt_.acceptable_iterations)
    return finish(SolveStatus::Acceptable), true;
  if (iter_ >= opt_.max_iterations) return finish(SolveStatus::IterationLimit), true;
  if (seconds_since(t_start_) > opt_.max_wall_time) return finish(SolveStatus::TimeLimit), true;
  return false;
}

inline bool SqpSolver::finish(SolveStatus s) {
  status_ = s;
  finished_ = true;
  stats_.time_total = stat_clock() - t_stat_start_;
  stats_.iterations = iter_;
  if (opt_.print_level >= 1) {
    std::FILE* out = opt_.log ? opt_.log : stdout;
    std::fprintf(out, "\nSqpSolver: %s after %d iterations (%d in restoration), f = %.10e, %.3f ms "
                      "(%.3f ms in evaluations, %.3f ms in linear algebra)\n",
                 to_string(s), iter_, stats_.restoration_iterations, f_ / obj_scale_, 1e3 * stats_.time_total,
                 1e3 * stats_.time_evaluations, 1e3 * stats_.time_linear_algebra);
  }
  return false;
}

// ---------------------------------------------------------------------------------------------------
// Newton step: assembly, inertia-corrected factorisation, fraction to the boundary
// ---------------------------------------------------------------------------------------------------
inline void SqpSolver::assemble_newton() {
  primal_diag_.setZero();
  for (int i : lower_) primal_diag_(i) += zl_(i) / (x_(i) - xl_(i));
  for (int i : upper_) primal_diag_(i) += zu_(i) / (xu_(i) - x_(i));
  for (Index j = 0; j < mi_; ++j) ineq_w_(j) = v_(j) / (s_(j) - sl_);
  dual_diag_.setZero();
  assemble_kkt(h_vals_.data(), 1.0, ineq_w_.data(), primal_diag_.data());
  // barrier gradient residuals r_x^mu, r_s^mu
  rx_ = grad_lag_;  // computed by compute_errors() at this iterate
  for (int i : lower_) {
    rx_(i) -= mu_ / (x_(i) - xl_(i));
    if (single_lower_[std::size_t(i)]) rx_(i) += opt_.kappa_d * mu_;
  }
  for (int i : upper_) {
    rx_(i) += mu_ / (xu_(i) - x_(i));
    if (single_upper_[std::size_t(i)]) rx_(i) -= opt_.kappa_d * mu_;
  }
  for (Index j = 0; j < mi_; ++j) rs_(j) = -yg_(j) - mu_ / (s_(j) - sl_);
}

inline double SqpSolver::solve_with_residuals(const Vec& ceq, const Vec& cin, Vec& dx, Vec& dyc, Vec& ds, Vec& dyg) {
  // rhs1 = -r_x - J_g^T (Sigma_s cin + r_s)
  for (Index j = 0; j < mi_; ++j) tmp_mi2_(j) = ineq_w_(j) * cin(j) + rs_(j);
  tmp_n_ = rx_;
  jt_add(jg_runs_, jg_vals_, tmp_mi2_, tmp_n_);
  rhs_.head(n_) = -tmp_n_;
  rhs_.tail(me_) = -ceq;
  const double res = solve_kkt();
  stats_.refinement_steps += kkt_->last_refinement_steps();
  dx = sol_.head(n_);
  dyc = sol_.tail(me_);
  j_times(jg_runs_, jg_vals_, dx, ds);
  ds += cin;
  for (Index j = 0; j < mi_; ++j) dyg(j) = ineq_w_(j) * ds(j) + rs_(j);
  return res;
}

inline bool SqpSolver::factorize_and_solve_step() {
  tmp_mi_ = g_ - s_;
  double dw = 0, dc = 0;
  if (perturbed_count_ >= 2 && delta_w_last_ > 0) dw = std::max(opt_.delta_w_min, opt_.kappa_w_minus * delta_w_last_);
  int attempts = 0;
  bool dc_tried = false;  // delta_c is tried once (even if delta_c_bar mu^kappa_c underflows to 0)
  while (true) {
    const double tf = stat_clock();
    const bool fac = kkt_->factorize(dw, dc);
    stats_.time_factorization += (stat_clock() - tf);
    ++stats_.factorizations;
    if (kkt_->used_full_factorization()) ++stats_.full_factorizations;
    if (attempts++ > 0) ++stats_.inertia_corrections;
    const Inertia in = kkt_->inertia();
    // an eliminated control block that is not positive definite (without the fallback to the full
    // factorisation): the inertia of K is not established and delta_w is raised, as for a wrong
    // inertia (kkt.hpp)
    const bool block_indefinite = kkt_->eliminated_block_indefinite();
    const bool singular = !block_indefinite && (!fac || in.zero > 0);
    bool inertia_ok = !singular && !block_indefinite && in.positive == n_ && in.negative == me_;
    bool accurate = false;
    if (inertia_ok) {
      const double res = solve_with_residuals(c_, tmp_mi_, dx_, dyc_, ds_, dyg_);
      accurate = res <= opt_.kkt_singular_residual;
      if (accurate) break;
    }
    if ((singular || (inertia_ok && !accurate)) && !dc_tried && me_ > 0) {
      dc_tried = true;
      dc = opt_.delta_c_bar * std::pow(mu_, opt_.kappa_c);
      continue;
    }
    if (dw == 0) {
      dw = delta_w_last_ == 0 ? opt_.delta_w_first : std::max(opt_.delta_w_min, opt_.kappa_w_minus * delta_w_last_);
    } else {
      dw *= delta_w_last_ == 0 ? opt_.kappa_w_plus_first : opt_.kappa_w_plus;
    }
    if (dw > opt_.delta_w_max) return false;
  }
  if (dw > 0) {
    delta_w_last_ = dw;
    ++perturbed_count_;
  } else {
    perturbed_count_ = 0;
  }
  delta_w_cur_ = dw;
  // bound multiplier steps
  for (int i : lower_) {
    const double sl = x_(i) - xl_(i);
    dzl_(i) = mu_ / sl - zl_(i) - zl_(i) / sl * dx_(i);
  }
  for (int i : upper_) {
    const double su = xu_(i) - x_(i);
    dzu_(i) = mu_ / su - zu_(i) + zu_(i) / su * dx_(i);
  }
  for (Index j = 0; j < mi_; ++j) {
    const double ss = s_(j) - sl_;
    dv_(j) = mu_ / ss - v_(j) - v_(j) / ss * ds_(j);
  }
  return true;
}

inline double SqpSolver::max_primal_step(const Vec& dx, const Vec& ds, double tau) const {
  double a = 1;
  for (int i : lower_)
    if (dx(i) < 0) a = std::min(a, -tau * (x_(i) - xl_(i)) / dx(i));
  for (int i : upper_)
    if (dx(i) > 0) a = std::min(a, tau * (xu_(i) - x_(i)) / dx(i));
  for (Index j = 0; j < mi_; ++j)
    if (ds(j) < 0) a = std::min(a, -tau * (s_(j) - sl_) / ds(j));
  return a;
}

inline double SqpSolver::max_dual_step(double tau) const {
  double a = 1;
  for (int i : lower_)
    if (dzl_(i) < 0) a = std::min(a, -tau * zl_(i) / dzl_(i));
  for (int i : upper_)
    if (dzu_(i) < 0) a = std::min(a, -tau * zu_(i) / dzu_(i));
  for (Index j = 0; j < mi_; ++j)
    if (dv_(j) < 0) a = std::min(a, -tau * v_(j) / dv_(j));
  return a;
}

// ---------------------------------------------------------------------------------------------------
// filter line search with second-order corrections
// ---------------------------------------------------------------------------------------------------
inline bool SqpSolver::filter_acceptable(double theta, double phi) const {
  if (!(theta <= theta_max_)) return false;
  for (const auto& e : filter_)
    if (theta >= e.first && phi >= e.second) return false;
  return true;
}

inline void SqpSolver::filter_add(double theta, double phi) {
  // drop entries dominated by the new one
  std::size_t k = 0;
  for (std::size_t i = 0; i < filter_.size(); ++i)
    if (!(filter_[i].first >= theta && filter_[i].second >= phi)) filter_[k++] = filter_[i];
  filter_.resize(k);
  // full (filter_capacity_ mutually non-dominated entries): the oldest entry, added first and so
  // usually the one of largest theta, makes room; the storage reserved in allocate() is never exceeded
  if (filter_.size() >= filter_capacity_) filter_.erase(filter_.begin());  // (filter_capacity_ >= 16)
  filter_.emplace_back(theta, phi);
}

inline bool SqpSolver::eval_trial(const Vec& dx, const Vec& ds, double alpha, double& ft, double& theta_t, double& phi_t) {
  xt_ = x_ + alpha * dx;
  st_ = s_ + alpha * ds;
  if (!eval_fcg(xt_, ft, ct_, gt_)) return false;
  theta_t = theta_of(ct_, gt_, st_);
  phi_t = phi_of(ft, xt_, st_);
  return std::isfinite(phi_t) && std::isfinite(theta_t);
}

inline bool SqpSolver::acceptable_step(double alpha, double slope, double theta_t, double phi_t) {
  if (!filter_acceptable(theta_t, phi_t)) return false;
  const bool switching = slope < 0 && alpha * std::pow(-slope, opt_.s_phi) > opt_.delta_switch * std::pow(theta_, opt_.s_theta);
  if (theta_ <= theta_min_ && switching) {
    f_type_ = true;
    return phi_t <= phi_ + opt_.eta_phi * alpha * slope;
  }
  f_type_ = false;
  return theta_t <= (1 - opt_.gamma_theta) * theta_ || phi_t <= phi_ - opt_.gamma_phi * theta_;
}

inline SqpSolver::LineSearchOutcome SqpSolver::line_search() {
  const double slope = phi_slope(dx_, ds_);
  // relative step size max |d_i| / (1 + |x_i|) over x and s
  double rel = 0;
  for (Index i = 0; i < n_; ++i) rel = std::max(rel, std::fabs(dx_(i)) / (1 + std::fabs(x_(i))));
  for (Index j = 0; j < mi_; ++j) rel = std::max(rel, std::fabs(ds_(j)) / (1 + std::fabs(s_(j))));
  // tiny step: accept the full step
  {
    if (rel < 10 * std::numeric_limits<double>::epsilon() && primal_ <= opt_.tol_primal) {
      double ft, tt, pt;
      if (eval_trial(dx_, ds_, alpha_max_, ft, tt, pt)) {
        ft_ = ft; theta_t_ = tt; phi_t_ = pt;
        alpha_pr_ = alpha_max_;
        tiny_step_ = true;
        accepted_f_type_ = true;
        ls_count_ = 1;
        return LineSearchOutcome::Accepted;
      }
    }
  }
  double alpha_min = opt_.gamma_theta;
  if (slope < 0) {
    alpha_min = std::min(opt_.gamma_theta, opt_.gamma_phi * theta_ / -slope);
    if (theta_ <= theta_min_)
      alpha_min = std::min(alpha_min, opt_.delta_switch * std::pow(theta_, opt_.s_theta) / std::pow(-slope, opt_.s_phi));
  }
  alpha_min *= opt_.gamma_alpha;
  // Below eps / rel a trial point no longer differs from the iterate (alpha |d_i| < eps (1 + |x_i|)):
  // backtracking further cannot help. This floor matters where theta = 0 exactly (alpha_min is then 0:
  // an objective that rounding keeps from decreasing would be halved down to alpha = 0).
  alpha_min = std::max(alpha_min, std::numeric_limits<double>::epsilon() / rel);
  double alpha = alpha_max_;
  ls_count_ = 0;
  bool first = true;
  eval_failures_only_ = true;
  while (alpha >= alpha_min || first) {
    ++ls_count_;
    double ft, tt, pt;
    const bool ok = eval_trial(dx_, ds_, alpha, ft, tt, pt);
    if (ok) eval_failures_only_ = false;
    if (ok && acceptable_step(alpha, slope, tt, pt)) {
      ft_ = ft; theta_t_ = tt; phi_t_ = pt;
      alpha_pr_ = alpha;
      accepted_f_type_ = f_type_;
      return LineSearchOutcome::Accepted;
    }
    if (ok && first && opt_.max_soc > 0 && tt >= theta_) {
      if (second_order_correction(alpha, slope)) return LineSearchOutcome::AcceptedSoc;
    }
    first = false;
    alpha *= 0.5;
    if (alpha < alpha_min) break;
  }
  return LineSearchOutcome::Failed;
}

inline bool SqpSolver::second_order_correction(double alpha, double slope) {
  // accumulated constraint residuals c_soc = alpha c(x) + c(x_t)
  c_soc_ = alpha * c_ + ct_;
  r_soc_ = alpha * (g_ - s_) + (gt_ - st_);
  double theta_old = theta_of(ct_, gt_, st_);
  for (int p = 0; p < opt_.max_soc; ++p) {
    const double t = stat_clock();
    const double res = solve_with_residuals(c_soc_, r_soc_, dx_soc_, tmp_c_dummy(), ds_soc_, tmp_mi_);
    stats_.time_linear_algebra += (stat_clock() - t);
    if (!(res <= opt_.kkt_singular_residual)) return false;
    const double a_soc = max_primal_step(dx_soc_, ds_soc_, tau_);
    double ft, tt, pt;
    ++ls_count_;
    if (!eval_trial(dx_soc_, ds_soc_, a_soc, ft, tt, pt)) return false;
    ++stats_.soc_steps;
    if (acceptable_step(alpha, slope, tt, pt)) {
      ft_ = ft; theta_t_ = tt; phi_t_ = pt;
      alpha_pr_ = a_soc;
      accepted_f_type_ = f_type_;
      return true;
    }
    if (tt > opt_.kappa_soc * theta_old) return false;
    theta_old = tt;
    c_soc_ = a_soc * c_soc_ + ct_;
    r_soc_ = a_soc * r_soc_ + (gt_ - st_);
  }
  return false;
}

inline void SqpSolver::accept_trial() {
  if (!accepted_f_type_)  // not an Armijo (f-type) step: the filter grows
    filter_add((1 - opt_.gamma_theta) * theta_, phi_ - opt_.gamma_phi * theta_);
  const double a = alpha_pr_;
  x_.swap(xt_);
  s_.swap(st_);
  c_.swap(ct_);
  g_.swap(gt_);
  f_ = ft_;
  yc_ += a * dyc_;
  yg_ += a * dyg_;
  zl_ += alpha_du_ * dzl_;
  zu_ += alpha_du_ * dzu_;
  v_ += alpha_du_ * dv_;
  safeguard_bound_multipliers();
  theta_ = theta_t_;
  phi_ = phi_t_;  // phi_mu at the accepted trial point, computed by eval_trial with the same mu
}

inline void SqpSolver::safeguard_bound_multipliers() {
  const double k = opt_.kappa_sigma;
  for (int i : lower_) {
    const double sl = x_(i) - xl_(i);
    zl_(i) = std::max(std::min(zl_(i), k * mu_ / sl), mu_ / (k * sl));
  }
  for (int i : upper_) {
    const double su = xu_(i) - x_(i);
    zu_(i) = std::max(std::min(zu_(i), k * mu_ / su), mu_ / (k * su));
  }
  for (Index j = 0; j < mi_; ++j) {
    const double ss = s_(j) - sl_;
    v_(j) = std::max(std::min(v_(j), k * mu_ / ss), mu_ / (k * ss));
  }
}

// ---------------------------------------------------------------------------------------------------
// feasibility restoration (see the comment in sqp.hpp)
// ---------------------------------------------------------------------------------------------------
inline double SqpSolver::psi_of(const Vec& x, const Vec& s, const Vec& c, const Vec& g, double zeta, double mu_r) const {
  using std::log;
  double v = 0.5 * c.squaredNorm() + 0.5 * (g - s).squaredNorm();
  for (Index i = 0; i < n_; ++i) v += 0.5 * zeta * std::pow(dr_(i) * (x(i) - x_ref_(i)), 2);
  for (int i : lower_) v -= mu_r * log(x(i) - xl_(i));
  for (int i : upper_) v -= mu_r * log(xu_(i) - x(i));
  for (Index j = 0; j < mi_; ++j) v -= mu_r * log(s(j) - sl_);
  return v;
}

inline SolveStatus SqpSolver::restoration() {
  delta_w_resto_ = 0;
  filter_add(theta_, phi_);  // the current point may not be returned to
  const double theta_r = theta_;
  x_ref_ = x_;
  for (Index i = 0; i < n_; ++i) dr_(i) = std::min(1.0, 1.0 / std::max(std::fabs(x_ref_(i)), 1e-300));
  // barrier of the restoration problem: small against the curvature of 1/2 |c|^2 near the iterate
  double mu_r = std::max(opt_.mu_min, std::min(mu_, 1e-2 * primal_ * primal_));
  double psi = 0;
  int stalled = 0;
  for (int it = 0; it < opt_.max_restoration_iterations; ++it) {
    const double zeta = std::sqrt(mu_r);
    if (it > 0 && !eval_derivatives(x_)) return SolveStatus::NonFiniteValue;
    psi = psi_of(x_, s_, c_, g_, zeta, mu_r);
    // --- Gauss-Newton system ---
    for (Index i = 0; i < n_; ++i) primal_diag_(i) = zeta * dr_(i) * dr_(i);
    for (int i : lower_) primal_diag_(i) += mu_r / std::pow(x_(i) - xl_(i), 2);
    for (int i : upper_) primal_diag_(i) += mu_r / std::pow(xu_(i) - x_(i), 2);
    for (Index j = 0; j < mi_; ++j) {
      const double sig = mu_r / std::pow(s_(j) - sl_, 2);
      ineq_w_(j) = sig / (1 + sig);
      const double b = mu_r / (s_(j) - sl_);
      tmp_mi2_(j) = (sig * (g_(j) - s_(j)) - b) / (1 + sig);
    }
    dual_diag_.setConstant(-1.0);
    // second-order part of 1/2 |c|^2 + 1/2 |g - s|^2: the Lagrangian Hessian with sigma = 0 and the
    // residuals as multipliers (Newton rather than Gauss-Newton: large residuals at infeasible points)
    {
      const double te = stat_clock();
      y_user_c_ = row_scale_c_.cwiseProduct(c_);
      tmp_mi_ = g_ - s_;
      y_user_g_ = row_scale_g_.cwiseProduct(tmp_mi_);
      const bool hok = nlp_.hessian(x_, 0.0, y_user_c_, y_user_g_, h_vals_);
      ++stats_.hessian_evaluations;
      stats_.time_evaluations += (stat_clock() - te);
      if (!hok || !all_finite(h_vals_)) return SolveStatus::NonFiniteValue;
    }
    const double t = stat_clock();  // linear algebra from here (the Hessian is in time_evaluations)
    assemble_kkt(h_vals_.data(), 1.0, ineq_w_.data(), primal_diag_.data());
    // gradient of psi (without the J_c^T c term, carried by the q unknowns)
    for (Index i = 0; i < n_; ++i) tmp_n_(i) = zeta * dr_(i) * dr_(i) * (x_(i) - x_ref_(i));
    for (int i : lower_) tmp_n_(i) -= mu_r / (x_(i) - xl_(i));
    for (int i : upper_) tmp_n_(i) += mu_r / (xu_(i) - x_(i));
    jt_add(jg_runs_, jg_vals_, tmp_mi2_, tmp_n_);
    rhs_.head(n_) = -tmp_n_;
    rhs_.tail(me_) = -c_;
    // convexify (inertia (n, m_eq) <=> the model's Hessian is positive definite)
    double res = kInf;
    for (double dw = 0;;) {
      const double tf = stat_clock();
      const bool fac = kkt_->factorize(dw, 0.0);
      stats_.time_factorization += (stat_clock() - tf);
      ++stats_.factorizations;
      if (kkt_->used_full_factorization()) ++stats_.full_factorizations;
      if (fac && kkt_->inertia_is_correct()) {
        res = solve_kkt();
        if (res <= opt_.kkt_singular_residual) break;
      }
      dw = dw == 0 ? std::max(opt_.delta_w_first, 1e-2 * delta_w_resto_) : opt_.kappa_w_plus * dw;
      ++stats_.inertia_corrections;
      if (dw > opt_.delta_w_max) break;
      delta_w_resto_ = dw;
    }
    delta_w_cur_ = delta_w_resto_;
    stats_.time_linear_algebra += (stat_clock() - t);
    if (!(res <= opt_.kkt_singular_residual) || !all_finite(sol_)) return SolveStatus::NumericalFailure;
    dx_ = sol_.head(n_);
    j_times(jg_runs_, jg_vals_, dx_, ds_);
    for (Index j = 0; j < mi_; ++j) {
      const double sig = mu_r / std::pow(s_(j) - sl_, 2);
      const double b = mu_r / (s_(j) - sl_);
      ds_(j) = (g_(j) - s_(j) + ds_(j) + b) / (1 + sig);
    }
    // slope of psi along (dx, ds)
    tmp_n_.setZero();
    jt_add(jc_runs_, jc_vals_, c_, tmp_n_);
    tmp_mi_ = g_ - s_;
    jt_add(jg_runs_, jg_vals_, tmp_mi_, tmp_n_);
    double slope = tmp_n_.dot(dx_) - tmp_mi_.dot(ds_);
    for (Index i = 0; i < n_; ++i) slope += zeta * dr_(i) * dr_(i) * (x_(i) - x_ref_(i)) * dx_(i);
    for (int i : lower_) slope -= mu_r / (x_(i) - xl_(i)) * dx_(i);
    for (int i : upper_) slope += mu_r / (xu_(i) - x_(i)) * dx_(i);
    for (Index j = 0; j < mi_; ++j) slope -= mu_r / (s_(j) - sl_) * ds_(j);
    const double amax = max_primal_step(dx_, ds_, std::max(opt_.tau_min, 1 - mu_r));
    if (opt_.print_level >= 3)
      std::fprintf(opt_.log ? opt_.log : stdout, "  restoration: psi %.6e slope %.3e mu_r %.2e zeta %.2e amax %.3e res %.1e\n",
                   psi, slope, mu_r, zeta, amax, res);
    step_norm_ = std::max(dx_.lpNorm<Eigen::Infinity>(), mi_ ? ds_.lpNorm<Eigen::Infinity>() : 0.0);
    // --- backtracking on psi ---
    double alpha = amax;
    bool accepted = false;
    ls_count_ = 0;
    double ft = 0;
    bool any_evaluated = false;
    for (int k = 0; k < 60; ++k) {
      ++ls_count_;
      xt_ = x_ + alpha * dx_;
      st_ = s_ + alpha * ds_;
      if (eval_fcg(xt_, ft, ct_, gt_)) {
        any_evaluated = true;
        const double psi_t = psi_of(xt_, st_, ct_, gt_, zeta, mu_r);
        if (std::isfinite(psi_t) && psi_t <= psi + 1e-4 * alpha * std::min(slope, 0.0)) {
          accepted = true;
          break;
        }
      }
      alpha *= 0.5;
    }
    const double rel_step = alpha * step_norm_ / (1 + x_.lpNorm<Eigen::Infinity>());
    if (!any_evaluated) return SolveStatus::NonFiniteValue;
    if (!accepted) {
      alpha = 0;
      ++stalled;
    } else {
      x_.swap(xt_);
      s_.swap(st_);
      c_.swap(ct_);
      g_.swap(gt_);
      f_ = ft;
    }
    alpha_pr_ = alpha;
    alpha_du_ = 0;
    ++iter_;
    ++stats_.restoration_iterations;
    stats_.iterations = iter_;
    theta_ = theta_of(c_, g_, s_);
    primal_ = std::max(me_ ? c_.lpNorm<Eigen::Infinity>() : 0.0, mi_ ? (g_ - s_).lpNorm<Eigen::Infinity>() : 0.0);
    if (opt_.print_level >= 1) {
      compute_primal_user();
      print_iteration('r');
    }
    // --- back to the main algorithm? ---
    const double phi_now = phi_of(f_, x_, s_);
    if (accepted && theta_ <= opt_.kappa_resto * theta_r && filter_acceptable(theta_, phi_now)) {
      if (!eval_derivatives(x_)) return SolveStatus::NonFiniteValue;
      return leave_restoration();
    }
    compute_primal_user();
    if (accepted && primal_user_ <= opt_.tol_primal && primal_ <= opt_.tol_primal) {
      // feasible (possibly not acceptable to the filter: leave_restoration() then restarts it)
      if (!eval_derivatives(x_)) return SolveStatus::NonFiniteValue;
      return leave_restoration();
    }
    // barrier of the restoration problem: decrease when its subproblem is nearly solved
    if (rel_step < 1e-3 || !accepted) mu_r = std::max(1e-2 * opt_.mu_min, 0.2 * mu_r);
    // stationary point of the infeasibility?
    if ((rel_step < 1e-10 || stalled >= 3) && mu_r <= 1e-9) {
      if (!eval_derivatives(x_)) return SolveStatus::NonFiniteValue;
      compute_primal_user();
      if (primal_user_ <= opt_.tol_primal) return leave_restoration();
      if (infeasibility_gradient() <= 1e-4 * primal_) return SolveStatus::Infeasible;
      // not stationary: the proximal term holds the iterate back; re-centre it and go on
      x_ref_ = x_;
      for (Index i = 0; i < n_; ++i) dr_(i) = std::min(1.0, 1.0 / std::max(std::fabs(x_ref_(i)), 1e-300));
      stalled = 0;
    }
    if (iter_ >= opt_.max_iterations) return SolveStatus::IterationLimit;
    if (seconds_since(t_start_) > opt_.max_wall_time) return SolveStatus::TimeLimit;
  }
  return SolveStatus::NumericalFailure;  // restoration ran out of iterations without deciding
}

inline double SqpSolver::infeasibility_gradient() {
  tmp_n_.setZero();
  jt_add(jc_runs_, jc_vals_, c_, tmp_n_);
  tmp_mi_ = g_ - s_;
  jt_add(jg_runs_, jg_vals_, tmp_mi_, tmp_n_);
  for (int i : lower_)
    if (x_(i) - xl_(i) <= 1e-6 * std::max(1.0, std::fabs(xl_(i))) && tmp_n_(i) > 0) tmp_n_(i) = 0;
  for (int i : upper_)
    if (xu_(i) - x_(i) <= 1e-6 * std::max(1.0, std::fabs(xu_(i))) && tmp_n_(i) < 0) tmp_n_(i) = 0;
  double gmax = tmp_n_.lpNorm<Eigen::Infinity>();
  for (Index j = 0; j < mi_; ++j) {
    const double gs = -tmp_mi_(j);  // d/ds of 1/2 (g - s)^2
    if (!(s_(j) - sl_ <= 1e-6 && gs > 0)) gmax = std::max(gmax, std::fabs(gs));
  }
  return gmax;
}

inline void SqpSolver::compute_primal_user() {
  primal_user_ = 0;
  for (Index r = 0; r < me_; ++r) primal_user_ = std::max(primal_user_, std::fabs(c_(r)) / row_scale_c_(r));
  for (Index j = 0; j < mi_; ++j) primal_user_ = std::max(primal_user_, std::fabs(g_(j) - s_(j)) / row_scale_g_(j));
}

inline SolveStatus SqpSolver::leave_restoration() {
  for (int i : lower_) zl_(i) = std::min(mu_ / (x_(i) - xl_(i)), 1e3);
  for (int i : upper_) zu_(i) = std::min(mu_ / (xu_(i) - x_(i)), 1e3);
  for (Index j = 0; j < mi_; ++j) v_(j) = std::min(mu_ / (s_(j) - sl_), 1e3);
  least_squares_multipliers();
  if (!eval_hessian(x_)) return SolveStatus::NonFiniteValue;
  theta_ = theta_of(c_, g_, s_);
  phi_ = phi_of(f_, x_, s_);
  // a point the filter rejects (feasible, but its phi too high) would stall the next line search:
  // start the filter afresh, whichever exit of restoration() led here
  if (!filter_acceptable(theta_, phi_)) filter_.clear();
  return SolveStatus::Converged;
}

// ---------------------------------------------------------------------------------------------------
// output
// ---------------------------------------------------------------------------------------------------
inline void SqpSolver::print_setup() const {
  std::FILE* out = opt_.log ? opt_.log : stdout;
  const KktInfo& k = kkt_->info();
  std::fprintf(out, "SqpSolver: n = %ld, m_eq = %ld, m_ineq = %ld; KKT %ld x %ld, nnz %ld, ordering %s "
                    "(predicted flops: natural %.3g, amd %.3g, metis %.3g), nnz(L) %.0f\n",
               long(n_), long(me_), long(mi_), long(k.dim), long(k.dim), long(k.nnz), to_string(k.chosen),
               k.natural.available ? k.natural.flops : -1.0, k.amd.available ? k.amd.flops : -1.0,
               k.metis.available ? k.metis.flops : -1.0, k.lnz);
  if (k.eliminated_blocks > 0)
    std::fprintf(out, "SqpSolver: %ld control blocks (%ld variables) eliminated by dense Cholesky (%.3g flops, at "
                      "most %ld neighbours each), %ld coupled blocks kept; CHOLMOD factorises %ld x %ld, nnz %ld\n",
                 long(k.eliminated_blocks), long(k.eliminated_variables), k.dense_flops, long(k.max_neighbours),
                 long(k.coupled_blocks), long(k.reduced_dim), long(k.reduced_dim), long(k.reduced_nnz));
}

inline void SqpSolver::print_iteration(char tag) {
  std::FILE* out = opt_.log ? opt_.log : stdout;
  if (lines_printed_ % 10 == 0)
    std::fprintf(out, "iter    objective    inf_pr   inf_du lg(mu)  ||d||  lg(rg) alpha_du alpha_pr  ls   time[ms]\n");
  ++lines_printed_;
  char rg[8];
  if (delta_w_cur_ > 0)
    std::snprintf(rg, sizeof(rg), "%5.1f", std::log10(delta_w_cur_));
  else
    std::snprintf(rg, sizeof(rg), "    -");
  std::fprintf(out, "%4d%c %13.7e %8.2e %8.2e %5.1f %8.2e %s %8.2e %8.2e %3d %10.3f\n", iter_, tag,
               f_ / obj_scale_, primal_user_, dual_scaled_, std::log10(mu_), step_norm_, rg, alpha_du_,
               alpha_pr_, ls_count_, 1e3 * seconds_since(t_start_));
}

}  // namespace solver
}  // namespace proxima

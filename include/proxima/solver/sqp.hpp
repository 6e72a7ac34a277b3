// proxima/solver/sqp.hpp: a primal-dual interior-point SQP for the sparse NLP of nlp.hpp
//
//   min f(w)  s.t.  c(w) = 0,  g(w) - s = 0,  s >= 0,  w_L <= w <= w_U,
//
// solved through the barrier problems  min f - mu sum log(bound slacks)  for mu -> 0 (monotone
// Fiacco-McCormick update), with exact Lagrangian Hessians. Each iteration takes one Newton step on the
// primal-dual barrier KKT conditions; with Sigma_x = Z_L/(w - w_L) + Z_U/(w_U - w) and
// Sigma_s = V/(s - s_L), the slacks and the inequality multipliers are eliminated and the step solves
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
#pragma once

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "proxima/core/exception.hpp"
#include "proxima/core/fwd.hpp"
#include "proxima/core/status.hpp"
#include "proxima/solver/kkt.hpp"
#include "proxima/solver/nlp.hpp"

namespace proxima {
namespace solver {

struct SqpOptions {
  // --- termination (residuals of the scaled problem, see docs/solver.md) ---
  int max_iterations = 3000;
  double max_wall_time = std::numeric_limits<double>::infinity();  ///< seconds
  double tol_primal = 1e-8;  ///< max(|c|_inf, |g - s|_inf), in the user's units and scaled
  double tol_dual = 1e-6;    ///< |grad L|_inf / s_d
  double tol_compl = 1e-8;   ///< max complementarity / s_c
  double acceptable_primal = 1e-6;
  double acceptable_dual = 1e-4;
  double acceptable_compl = 1e-6;
  int acceptable_iterations = 15;  ///< consecutive acceptable iterates before stopping (0: never)
  double s_max = 100;              ///< multiplier scaling threshold of the dual and complementarity residuals

  // --- barrier ---
  double mu_init = 0.1;
  double mu_min = 1e-11;
  double kappa_mu = 0.2;
  double theta_mu = 1.5;
  double kappa_eps = 10;
  double tau_min = 0.99;
  double kappa_sigma = 1e10;  ///< bound multipliers kept within [mu/(k s), k mu/s]
  double kappa_d = 1e-5;      ///< damping of variables bounded on one side only

  // --- initial point ---
  double bound_push = 1e-2;
  double bound_frac = 1e-2;
  double bound_relax = 1e-8;  ///< bounds are relaxed by this factor times max(1, |bound|)
  double bound_mult_init = 1;
  double constr_mult_init_max = 1e3;  ///< least-squares multipliers larger than this are set to zero
  double warm_start_bound_push = 1e-9;
  double warm_start_mult_push = 1e-9;

  // --- scaling (gradient-based, computed once at the starting point) ---
  bool gradient_scaling = true;
  double scaling_max_gradient = 100;
  double scaling_min_value = 1e-8;

  // --- filter line search ---
  double gamma_theta = 1e-5;
  double gamma_phi = 1e-8;
  double delta_switch = 1;
  double s_theta = 1.1;
  double s_phi = 2.3;
  double eta_phi = 1e-8;
  double gamma_alpha = 0.05;
  double theta_max_fact = 1e4;
  double theta_min_fact = 1e-4;
  int max_soc = 4;
  double kappa_soc = 0.99;

  // --- restoration ---
  int max_restoration_iterations = 300;
  double kappa_resto = 0.9;

  // --- inertia correction ---
  double delta_w_first = 1e-4;
  double delta_w_min = 1e-20;
  double delta_w_max = 1e40;
  double kappa_w_minus = 1.0 / 3.0;
  double kappa_w_plus = 8;
  double kappa_w_plus_first = 100;
  double delta_c_bar = 1e-8;
  double kappa_c = 0.25;
  double kkt_singular_residual = 1e-5;  ///< relative solve residual above which K counts as singular

  KktOptions kkt;

  /// Time the statistics (SqpStatistics::time_*) in this thread's CPU time instead of wall time (the
  /// time limit max_wall_time is always wall time).
  bool cpu_time_statistics = false;

  // --- output ---
  int print_level = 0;        ///< 0: silent; 1: one line per iteration; 2: also the set-up
  std::FILE* log = nullptr;   ///< where the log goes (stdout if null)
};

/// A primal-dual starting point (multipliers in the convention of Nlp::hessian and of SqpResult).
struct WarmStart {
  Vec w, y_eq, y_ineq, z_lower, z_upper;
  double mu = 1e-6;  ///< initial barrier parameter
};

struct SqpStatistics {
  int iterations = 0;
  int restoration_iterations = 0;
  int objective_evaluations = 0;
  int constraint_evaluations = 0;
  int derivative_evaluations = 0;  ///< gradient + Jacobians
  int hessian_evaluations = 0;
  int factorizations = 0;
  int inertia_corrections = 0;  ///< factorisations beyond the first of an iteration
  /// factorisations of all of K because an eliminated control block was not positive definite
  /// (KktOptions::full_factorization_fallback)
  int full_factorizations = 0;
  int soc_steps = 0;
  int refinement_steps = 0;  ///< iterative-refinement steps of the Newton-step solves
  // seconds: wall time, or this thread's CPU time with SqpOptions::cpu_time_statistics
  double time_total = 0;           ///< seconds
  double time_evaluations = 0;     ///< seconds in the NLP callbacks
  double time_linear_algebra = 0;  ///< seconds in KKT assembly, factorisation and solves
  double time_factorization = 0;   ///< seconds in the numeric factorisation alone
  double time_assembly = 0;        ///< seconds in the KKT assembly (part of time_linear_algebra)
  double time_solve = 0;           ///< seconds in the KKT solves with refinement (part of time_linear_algebra)
  double final_mu = 0;
  double final_delta_w = 0;
};

struct SqpResult {
  SolveStatus status = SolveStatus::InvalidProblem;
  Vec w, y_eq, y_ineq, z_lower, z_upper;  ///< y: multipliers of L = f + y_eq^T c + y_ineq^T g (y_ineq <= 0)
  double objective = 0;
  double primal_infeasibility = 0;  ///< max(|c|_inf, |g - s|_inf), user units
  double dual_infeasibility = 0;    ///< scaled, as in the termination test
  double complementarity = 0;       ///< scaled, as in the termination test
  SqpStatistics stats;
};

class SqpSolver {
 public:
  /// Queries dims, patterns, bounds and stages of `nlp` (which must outlive the solver), checks them
  /// (DimensionError/ValueError), builds and analyses the KKT matrix and sizes every buffer.
  explicit SqpSolver(Nlp& nlp, const SqpOptions& options = SqpOptions());

  const KktSystem& kkt() const { return *kkt_; }
  KktSystem& kkt() { return *kkt_; }
  const SqpOptions& options() const { return opt_; }
  SolveStatus status() const { return status_; }
  bool finished() const { return finished_; }
  int iteration() const { return iter_; }
  /// Statistics of the current solve so far (no copy of the iterate, unlike result()).
  const SqpStatistics& statistics() const { return stats_; }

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
  using Clock = std::chrono::steady_clock;
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  /// Cap of the filter's storage (reserved once; see filter_add()).
  static constexpr std::size_t kMaxFilterEntries = 10000;
  enum class LineSearchOutcome { Accepted, AcceptedSoc, Failed };

  static double seconds_since(Clock::time_point t);
  /// True when every entry of v is finite.
  static bool all_finite(const Vec& v);
  /// Seconds on the clock of the statistics: wall (steady) or this thread's CPU time.
  double stat_clock() const;
  /// kkt_->assemble with J_c, J_g and dual_diag_, and kkt_->solve(rhs_, sol_), timed into
  /// time_assembly and time_solve.
  void assemble_kkt(const double* hess_values, double hess_scale, const double* ineq_weight, const double* primal_diag);
  double solve_kkt();

  void check_options() const;

  void allocate();

  // ---------------------------------------------------------------------------------------------------
  // evaluations (scaled problem); false on failure or non-finite values
  // ---------------------------------------------------------------------------------------------------
  bool eval_fcg(const Vec& x, double& f, Vec& c, Vec& g);

  bool eval_derivatives(const Vec& x);

  bool eval_hessian(const Vec& x);

  void compute_scaling();

  // ---------------------------------------------------------------------------------------------------
  // sparse products with the triplet Jacobians
  // ---------------------------------------------------------------------------------------------------
  /// A Jacobian pattern as runs of consecutive entries in one column, with 32-bit rows: what jt_add
  /// and j_times read in every iteration (about a quarter of the bytes of the pattern's two Index vectors).
  struct ColumnRuns {
    std::vector<int> row;      ///< row of each entry, in the pattern's entry order
    std::vector<int> run_col;  ///< column of each run
    std::vector<int> run_end;  ///< one past the last entry of each run
    explicit ColumnRuns(const SparsityPattern& p = SparsityPattern());
  };
  /// out += J^T y, entries summed run by run in entry order.
  static void jt_add(const ColumnRuns& p, const Vec& vals, const Vec& y, Vec& out);
  /// out = J x, accumulated in entry order.
  static void j_times(const ColumnRuns& p, const Vec& vals, const Vec& x, Vec& out);

  // ---------------------------------------------------------------------------------------------------
  // initial point helpers
  // ---------------------------------------------------------------------------------------------------
  void push_into_bounds(double k1, double k2);

  /// Least-squares multipliers (y_c, y_g) for fixed bound multipliers:
  ///   min 1/2 |grad f - z_L + z_U + J_c^T y_c + J_g^T y_g|^2 + 1/2 |y_g + v|^2,
  /// as the augmented system [I + J_g^T J_g, J_c^T; J_c, 0] [w; -y_c] = [a - J_g^T v; 0] with
  /// a = grad f - z_L + z_U, w the stationarity residual and y_g = -v - J_g w. Set to zero when the
  /// system is singular or the estimate exceeds constr_mult_init_max.
  void least_squares_multipliers();

  // ---------------------------------------------------------------------------------------------------
  // merit quantities
  // ---------------------------------------------------------------------------------------------------
  double theta_of(const Vec& c, const Vec& g, const Vec& s) const;

  double phi_of(double f, const Vec& x, const Vec& s) const;

  /// Directional derivative of phi_mu along (dx, ds).
  double phi_slope(const Vec& dx, const Vec& ds) const;

  // ---------------------------------------------------------------------------------------------------
  // optimality errors
  // ---------------------------------------------------------------------------------------------------
  void compute_errors();

  double complementarity(double mu) const;

  /// E_mu of the barrier problem (dual residual with the damping term).
  double barrier_error() const;

  bool check_termination();

  bool finish(SolveStatus s);

  // ---------------------------------------------------------------------------------------------------
  // Newton step
  // ---------------------------------------------------------------------------------------------------
  void assemble_newton();

  /// rhs for given constraint residuals (c part, g - s part); solves with the current factorisation and
  /// recovers ds (and dy_g). Returns the solve's relative residual.
  double solve_with_residuals(const Vec& ceq, const Vec& cin, Vec& dx, Vec& dyc, Vec& ds, Vec& dyg);

  /// Inertia-corrected factorisation and the step; false if no acceptable factorisation was found.
  bool factorize_and_solve_step();

  double max_primal_step(const Vec& dx, const Vec& ds, double tau) const;

  double max_dual_step(double tau) const;

  // ---------------------------------------------------------------------------------------------------
  // filter line search
  // ---------------------------------------------------------------------------------------------------
  bool filter_acceptable(double theta, double phi) const;

  /// Adds (theta, phi), dropping the entries it dominates; a full filter (filter_capacity_ entries)
  /// drops its oldest entry first. No allocation.
  void filter_add(double theta, double phi);

  /// Trial point x + alpha dx, s + alpha ds: evaluates and returns false if the callbacks failed.
  bool eval_trial(const Vec& dx, const Vec& ds, double alpha, double& ft, double& theta_t, double& phi_t);

  /// The acceptance tests of the filter method; sets f_type_.
  bool acceptable_step(double alpha, double slope, double theta_t, double phi_t);

  LineSearchOutcome line_search();

  bool second_order_correction(double alpha, double slope);

  Vec& tmp_c_dummy() { return soc_dyc_dummy_; }

  /// Moves to the accepted trial point (xt_, st_ and their values) and steps the multipliers.
  void accept_trial();

  void safeguard_bound_multipliers();

  // ---------------------------------------------------------------------------------------------------
  // feasibility restoration
  //
  //   min psi(x, s) = 1/2 |c(x)|^2 + 1/2 |g(x) - s|^2 + zeta/2 |D (x - x_R)|^2 - mu_R sum log(bound slacks)
  //
  // by damped Newton steps on the same KKT pattern: [M, J_c^T; J_c, -I] [dx; q] = [-grad; -c] with
  // M = H(0, c, g - s) + zeta D^2 + Sigma_x^R + J_g^T diag(sigma / (1 + sigma)) J_g + delta_w I
  // (H the Lagrangian Hessian with the residuals as multipliers, the slack step eliminated, sigma the
  // primal barrier curvature of s, delta_w raised until the inertia is (n, m_eq)); q = c + J_c dx is the
  // linearised residual. The barrier mu_R starts at min(mu, 0.01 |c|_inf^2) and shrinks by 0.2 whenever
  // the steps become small; with mu_R <= 1e-9 and no more progress, the point is a stationary point of
  // the infeasibility: Infeasible if |c|_inf > tol_primal.
  // ---------------------------------------------------------------------------------------------------
  double psi_of(const Vec& x, const Vec& s, const Vec& c, const Vec& g, double zeta, double mu_r) const;

  SolveStatus restoration();

  /// max-norm of the gradient of 1/2 |c|^2 + 1/2 |g - s|^2 in (x, s), projected on the bounds that are
  /// (numerically) active: zero at a stationary point of the infeasibility.
  double infeasibility_gradient();

  void compute_primal_user();

  /// Resets the multipliers after restoration (bound multipliers centred, y_c by least squares) and
  /// restarts the filter if it rejects the point returned (every exit of restoration() comes here).
  SolveStatus leave_restoration();

  // ---------------------------------------------------------------------------------------------------
  // output
  // ---------------------------------------------------------------------------------------------------
  void print_setup() const;

  void print_iteration(char tag);

  Nlp& nlp_;
  SqpOptions opt_;
  Index n_ = 0, me_ = 0, mi_ = 0;
  SparsityPattern hess_p_, jc_p_, jg_p_;
  ColumnRuns jc_runs_, jg_runs_;
  Vec xl_user_, xu_user_, xl_, xu_;
  double sl_ = 0;
  std::vector<int> lower_, upper_;
  std::vector<char> single_lower_, single_upper_;
  std::unique_ptr<KktSystem> kkt_;

  // iterate and step
  Vec x_, s_, yc_, yg_, zl_, zu_, v_;
  Vec dx_, ds_, dyc_, dyg_, dzl_, dzu_, dv_;
  Vec xt_, st_, ct_, gt_;
  Vec dx_soc_, ds_soc_, c_soc_, r_soc_, soc_dyc_dummy_;
  // values at the iterate
  double f_ = 0;
  Vec c_, g_, grad_, jc_vals_, jg_vals_, h_vals_;
  // scaling
  double obj_scale_ = 1;
  bool rows_c_scaled_ = false, rows_g_scaled_ = false;  ///< some row scale differs from 1
  Vec row_scale_c_, row_scale_g_, y_user_c_, y_user_g_;
  // KKT buffers
  Vec rhs_, sol_, primal_diag_, dual_diag_, ineq_w_, ones_, tmp_n_, tmp_mi_, tmp_mi2_, rx_, rs_, grad_lag_;
  Vec x_ref_, dr_;
  // algorithm state
  double mu_ = 0.1, tau_ = 0.99;
  double theta_ = 0, phi_ = 0, theta_max_ = 0, theta_min_ = 0;
  double ft_ = 0, theta_t_ = 0, phi_t_ = 0;
  double alpha_max_ = 0, alpha_pr_ = 0, alpha_du_ = 0, step_norm_ = 0;
  double delta_w_last_ = 0, delta_w_cur_ = 0, delta_w_resto_ = 0;
  int perturbed_count_ = 0;
  bool f_type_ = false, accepted_f_type_ = false, eval_failures_only_ = false, tiny_step_ = false;
  int ls_count_ = 0;
  std::vector<std::pair<double, double>> filter_;
  std::size_t filter_capacity_ = 0;  ///< entries reserved for filter_ (at most kMaxFilterEntries)
  // errors
  double dual_ = 0, primal_ = 0, primal_user_ = 0, compl0_ = 0, s_d_ = 1, s_c_ = 1;
  double dual_scaled_ = 0, compl_scaled_ = 0;
  int acceptable_count_ = 0;
  // bookkeeping
  int iter_ = 0;
  bool finished_ = false;
  SolveStatus status_ = SolveStatus::InvalidProblem;
  SqpStatistics stats_;
  Clock::time_point t_start_;
  double t_stat_start_ = 0;
  long lines_printed_ = 0;
};

}  // namespace solver
}  // namespace proxima

#include "proxima/solver/sqp.hxx"  // member function bodies

// proxima/solver/sqp_options.hpp: the options of the SQP (sqp.hpp), a primal-dual starting point, and
// the validation of the options.
//
// The constants are those of Waechter & Biegler, Math. Prog. 106 (2006), under the names used there
// where they have one: the barrier update mu <- max(mu_floor, min(kappa_mu mu, mu^theta_mu)) when
// E_mu <= kappa_eps mu; the fraction to the boundary tau = max(tau_min, 1 - mu); the filter's margins
// gamma_theta, gamma_phi, its switching condition (delta_switch, s_theta, s_phi), the Armijo constant
// eta_phi; the inertia correction delta_w in [delta_w_min, delta_w_max] grown by kappa_w_plus(_first),
// shrunk by kappa_w_minus, and delta_c = delta_c_bar mu^kappa_c. docs/solver.md gives the defaults.
#pragma once

#include <cmath>
#include <cstdio>
#include <limits>

#include "proxima/core/exception.hpp"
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
  /// Looser tolerances: met at acceptable_iterations consecutive iterates (0: never), the solve stops.
  double acceptable_primal = 1e-6, acceptable_dual = 1e-4, acceptable_compl = 1e-6;
  int acceptable_iterations = 15;
  double s_max = 100;  ///< multiplier scaling threshold of the dual and complementarity residuals

  // --- barrier: mu <- max(mu_floor, min(kappa_mu mu, mu^theta_mu)) while E_mu <= kappa_eps mu ---
  double mu_init = 0.1, mu_min = 1e-11;
  double kappa_mu = 0.2, theta_mu = 1.5, kappa_eps = 10;
  double tau_min = 0.99;      ///< fraction to the boundary tau = max(tau_min, 1 - mu)
  double kappa_sigma = 1e10;  ///< bound multipliers kept within [mu/(k s), k mu/s]
  double kappa_d = 1e-5;      ///< damping of variables bounded on one side only

  // --- initial point ---
  double bound_push = 1e-2, bound_frac = 1e-2;  ///< x_0's distance from its bounds (absolute, relative)
  double bound_relax = 1e-8;                    ///< bounds are relaxed by this factor times max(1, |bound|)
  double bound_mult_init = 1;
  double constr_mult_init_max = 1e3;  ///< least-squares multipliers larger than this are set to zero
  double warm_start_bound_push = 1e-9, warm_start_mult_push = 1e-9;

  // --- scaling (gradient-based, computed once at the starting point) ---
  bool gradient_scaling = true;
  double scaling_max_gradient = 100, scaling_min_value = 1e-8;

  // --- filter line search ---
  double gamma_theta = 1e-5, gamma_phi = 1e-8;          ///< the filter's margins
  double delta_switch = 1, s_theta = 1.1, s_phi = 2.3;  ///< switching: alpha (-m)^s_phi > delta theta^s_theta
  double eta_phi = 1e-8;                                ///< Armijo constant
  double gamma_alpha = 0.05;                            ///< safety factor of the smallest step alpha_min
  double theta_max_fact = 1e4, theta_min_fact = 1e-4;   ///< theta_max, theta_min over max(1, theta_0)
  int max_soc = 4;                                      ///< second-order corrections per line search
  double kappa_soc = 0.99;  ///< a correction must reduce theta by this factor for the next one

  // --- restoration ---
  int max_restoration_iterations = 300;
  double kappa_resto = 0.9;  ///< restoration ends once theta <= kappa_resto theta_R (filter permitting)

  // --- inertia correction ---
  double delta_w_first = 1e-4, delta_w_min = 1e-20, delta_w_max = 1e40;
  double kappa_w_minus = 1.0 / 3.0, kappa_w_plus = 8, kappa_w_plus_first = 100;
  double delta_c_bar = 1e-8, kappa_c = 0.25;  ///< delta_c = delta_c_bar mu^kappa_c
  double kkt_singular_residual = 1e-5;        ///< relative solve residual above which K counts as singular

  KktOptions kkt;

  /// Time the statistics (SqpStatistics::time_*) in this thread's CPU time instead of wall time (the
  /// time limit max_wall_time is always wall time).
  bool cpu_time_statistics = false;

  // --- output ---
  int print_level = 0;       ///< 0: silent; 1: one line per iteration; 2: also the set-up
  std::FILE* log = nullptr;  ///< where the log goes (stdout if null)
};

/// A primal-dual starting point (multipliers in the convention of Nlp::hessian and of SqpResult).
struct WarmStart {
  Vec w, y_eq, y_ineq, z_lower, z_upper;
  double mu = 1e-6;  ///< initial barrier parameter
};

namespace detail {

inline void check_positive(const char* name, double v) {
  PROXIMA_CHECK(std::isfinite(v) && v > 0, ValueError,
                "SqpOptions::" << name << " = " << v << ", expected finite and > 0");
}
inline void check_nonnegative(const char* name, double v) {
  PROXIMA_CHECK(std::isfinite(v) && v >= 0, ValueError,
                "SqpOptions::" << name << " = " << v << ", expected finite and >= 0");
}
inline void check_open_unit(const char* name, double v) {  // (0, 1)
  PROXIMA_CHECK(v > 0 && v < 1, ValueError, "SqpOptions::" << name << " = " << v << ", expected in (0, 1)");
}
inline void check_above_one(const char* name, double v) {
  PROXIMA_CHECK(std::isfinite(v) && v > 1, ValueError,
                "SqpOptions::" << name << " = " << v << ", expected finite and > 1");
}

inline void check_termination_options(const SqpOptions& opt) {
  PROXIMA_CHECK(opt.max_iterations >= 0, ValueError, "SqpOptions::max_iterations = " << opt.max_iterations);
  PROXIMA_CHECK(opt.max_wall_time >= 0, ValueError,
                "SqpOptions::max_wall_time = " << opt.max_wall_time << ", expected >= 0 (+inf: no limit)");
  PROXIMA_CHECK(
      opt.tol_primal > 0 && opt.tol_dual > 0 && opt.tol_compl > 0, ValueError,
      "SqpOptions: tolerances must be > 0 (tol_primal = " << opt.tol_primal << ", tol_dual = " << opt.tol_dual
                                                          << ", tol_compl = " << opt.tol_compl << ")");
  PROXIMA_CHECK(opt.acceptable_primal >= 0 && opt.acceptable_dual >= 0 && opt.acceptable_compl >= 0,
                ValueError,
                "SqpOptions: acceptable tolerances must be >= 0 (acceptable_primal = "
                    << opt.acceptable_primal << ", acceptable_dual = " << opt.acceptable_dual
                    << ", acceptable_compl = " << opt.acceptable_compl << ")");
  PROXIMA_CHECK(opt.acceptable_iterations >= 0, ValueError,
                "SqpOptions::acceptable_iterations = " << opt.acceptable_iterations << ", expected >= 0");
  check_positive("s_max", opt.s_max);
}

inline void check_barrier_options(const SqpOptions& opt) {
  check_positive("mu_init", opt.mu_init);
  check_positive("mu_min", opt.mu_min);
  PROXIMA_CHECK(opt.kappa_mu > 0 && opt.kappa_mu < 1, ValueError,
                "SqpOptions::kappa_mu = " << opt.kappa_mu << ", expected in (0, 1)");
  PROXIMA_CHECK(opt.theta_mu > 1 && opt.theta_mu < 2, ValueError,
                "SqpOptions::theta_mu = " << opt.theta_mu << ", expected in (1, 2)");
  check_positive("kappa_eps", opt.kappa_eps);
  PROXIMA_CHECK(opt.tau_min > 0 && opt.tau_min < 1, ValueError,
                "SqpOptions::tau_min = " << opt.tau_min << ", expected in (0, 1)");
  PROXIMA_CHECK(std::isfinite(opt.kappa_sigma) && opt.kappa_sigma >= 1, ValueError,
                "SqpOptions::kappa_sigma = " << opt.kappa_sigma << ", expected finite and >= 1");
  check_nonnegative("kappa_d", opt.kappa_d);
}

inline void check_initial_point_options(const SqpOptions& opt) {
  PROXIMA_CHECK(
      std::isfinite(opt.bound_push) && opt.bound_push > 0 && opt.bound_frac > 0 && opt.bound_frac <= 0.5,
      ValueError,
      "SqpOptions: bound_push = " << opt.bound_push << ", bound_frac = " << opt.bound_frac
                                  << "; expected finite > 0 and bound_frac in (0, 0.5]");
  PROXIMA_CHECK(std::isfinite(opt.bound_relax) && opt.bound_relax >= 0, ValueError,
                "SqpOptions::bound_relax = " << opt.bound_relax);
  check_positive("bound_mult_init", opt.bound_mult_init);
  PROXIMA_CHECK(opt.constr_mult_init_max >= 0, ValueError,
                "SqpOptions::constr_mult_init_max = " << opt.constr_mult_init_max << ", expected >= 0");
  PROXIMA_CHECK(
      opt.warm_start_bound_push > 0 && opt.warm_start_bound_push <= 0.5, ValueError,
      "SqpOptions::warm_start_bound_push = " << opt.warm_start_bound_push << ", expected in (0, 0.5]");
  check_positive("warm_start_mult_push", opt.warm_start_mult_push);
  // scaling
  check_positive("scaling_max_gradient", opt.scaling_max_gradient);
  check_positive("scaling_min_value", opt.scaling_min_value);
}

inline void check_globalization_options(const SqpOptions& opt) {
  // filter line search
  check_open_unit("gamma_theta", opt.gamma_theta);
  check_open_unit("gamma_phi", opt.gamma_phi);
  check_positive("delta_switch", opt.delta_switch);
  check_above_one("s_theta", opt.s_theta);
  check_above_one("s_phi", opt.s_phi);
  PROXIMA_CHECK(opt.eta_phi > 0 && opt.eta_phi < 0.5, ValueError,
                "SqpOptions::eta_phi = " << opt.eta_phi << ", expected in (0, 0.5)");
  PROXIMA_CHECK(opt.gamma_alpha > 0 && opt.gamma_alpha <= 1, ValueError,
                "SqpOptions::gamma_alpha = " << opt.gamma_alpha << ", expected in (0, 1]");
  check_positive("theta_max_fact", opt.theta_max_fact);
  check_positive("theta_min_fact", opt.theta_min_fact);
  PROXIMA_CHECK(opt.max_soc >= 0, ValueError, "SqpOptions::max_soc = " << opt.max_soc);
  check_positive("kappa_soc", opt.kappa_soc);
  // restoration
  PROXIMA_CHECK(
      opt.max_restoration_iterations >= 0, ValueError,
      "SqpOptions::max_restoration_iterations = " << opt.max_restoration_iterations << ", expected >= 0");
  check_open_unit("kappa_resto", opt.kappa_resto);
}

inline void check_inertia_correction_options(const SqpOptions& opt) {
  check_positive("delta_w_first", opt.delta_w_first);
  check_positive("delta_w_min", opt.delta_w_min);
  PROXIMA_CHECK(std::isfinite(opt.delta_w_max) && opt.delta_w_max >= opt.delta_w_first, ValueError,
                "SqpOptions::delta_w_max = " << opt.delta_w_max << ", expected finite and >= delta_w_first = "
                                             << opt.delta_w_first);
  check_open_unit("kappa_w_minus", opt.kappa_w_minus);
  check_above_one("kappa_w_plus", opt.kappa_w_plus);
  check_above_one("kappa_w_plus_first", opt.kappa_w_plus_first);
  check_positive("delta_c_bar", opt.delta_c_bar);
  check_nonnegative("kappa_c", opt.kappa_c);
  check_positive("kkt_singular_residual", opt.kkt_singular_residual);
}

/// Checks every option (ValueError naming the option and its value). Every threshold a loop depends on
/// is validated: a zero step factor, a growth factor <= 1 or a NaN would make the inertia correction,
/// the barrier update or the line search cycle without end.
inline void check_options(const SqpOptions& opt) {
  check_termination_options(opt);
  check_barrier_options(opt);
  check_initial_point_options(opt);
  check_globalization_options(opt);
  check_inertia_correction_options(opt);
}

}  // namespace detail
}  // namespace solver
}  // namespace proxima

// proxima/solver/interior_point.hpp: the barrier terms of the primal-dual interior point (iterate.hpp).
//
// The barrier problem of the SQP is  min phi_mu(x, s)  s.t.  c(x) = 0,  g(x) - s = 0,  with
//
//   phi_mu = f - mu sum_{i in L} log(x_i - x_Li) - mu sum_{i in U} log(x_Ui - x_i) - mu sum_j log(s_j - s_L)
//            + kappa_d mu sum_{i in L only} (x_i - x_Li) + kappa_d mu sum_{i in U only} (x_Ui - x_i)
//
// (the linear terms damp variables bounded on one side only). Its primal-dual Newton step eliminates
// the bound multipliers through the diagonals
//
//   Sigma_x = Z_L / (X - X_L) + Z_U / (X_U - X),   Sigma_s = Z_s / (S - S_L),
//   dz_L = mu / (x - x_L) - z_L - Sigma_L dx,  dz_U = mu / (x_U - x) - z_U + Sigma_U dx,
//   dz_s = mu / (s - s_L) - z_s - Sigma_s ds.
//
// Steps keep a fraction tau of the distance to the bounds (max_primal_step, max_dual_step); after a
// step the bound multipliers are kept within [mu / (kappa_sigma slack), kappa_sigma mu / slack].
#pragma once

#include <algorithm>
#include <cmath>

#include "proxima/core/fwd.hpp"
#include "proxima/solver/iterate.hpp"

namespace proxima {
namespace solver {
namespace detail {

/// x pushed into the bounds: at least k1 max(1, |bound|), and at most k2 (x_U - x_L) from them when
/// both bounds are finite.
inline void push_into_bounds(const Bounds& b, double k1, double k2, Vec& x) {
  const Index n = x.size();
  for (Index i = 0; i < n; ++i) {
    const double l = b.lower(i), u = b.upper(i);
    if (l > -kInf && u < kInf) {
      const double pl = std::min(k1 * std::max(1.0, std::fabs(l)), k2 * (u - l));
      const double pu = std::min(k1 * std::max(1.0, std::fabs(u)), k2 * (u - l));
      x(i) = std::min(std::max(x(i), l + pl), u - pu);
    } else if (l > -kInf) {
      x(i) = std::max(x(i), l + k1 * std::max(1.0, std::fabs(l)));
    } else if (u < kInf) {
      x(i) = std::min(x(i), u - k1 * std::max(1.0, std::fabs(u)));
    }
  }
}

/// phi_mu(x, s) for the objective value f.
inline double barrier_objective(const Bounds& b, double f, const Vec& x, const Vec& s, double mu,
                                double kappa_d) {
  using std::log;
  double phi = f;
  for (int i : b.lower_index) {
    phi -= mu * log(x(i) - b.lower(i));
    if (b.lower_only[std::size_t(i)]) phi += kappa_d * mu * (x(i) - b.lower(i));
  }
  for (int i : b.upper_index) {
    phi -= mu * log(b.upper(i) - x(i));
    if (b.upper_only[std::size_t(i)]) phi += kappa_d * mu * (b.upper(i) - x(i));
  }
  for (Index j = 0; j < s.size(); ++j) phi -= mu * log(s(j) - b.slack_lower);
  return phi;
}

/// The directional derivative of phi_mu at (x, s) along (dx, ds); grad the gradient of f.
inline double barrier_slope(const Bounds& b, const Vec& grad, const Vec& x, const Vec& s, const Vec& dx,
                            const Vec& ds, double mu, double kappa_d) {
  double d = grad.dot(dx);
  for (int i : b.lower_index) {
    d -= mu / (x(i) - b.lower(i)) * dx(i);
    if (b.lower_only[std::size_t(i)]) d += kappa_d * mu * dx(i);
  }
  for (int i : b.upper_index) {
    d += mu / (b.upper(i) - x(i)) * dx(i);
    if (b.upper_only[std::size_t(i)]) d -= kappa_d * mu * dx(i);
  }
  for (Index j = 0; j < s.size(); ++j) d -= mu / (s(j) - b.slack_lower) * ds(j);
  return d;
}

/// max |slack * multiplier - mu| over the bounds and the slacks.
inline double complementarity_error(const Bounds& b, const PrimalDual& p, double mu) {
  double e = 0;
  for (int i : b.lower_index) e = std::max(e, std::fabs((p.x(i) - b.lower(i)) * p.z_lower(i) - mu));
  for (int i : b.upper_index) e = std::max(e, std::fabs((b.upper(i) - p.x(i)) * p.z_upper(i) - mu));
  for (Index j = 0; j < p.s.size(); ++j)
    e = std::max(e, std::fabs((p.s(j) - b.slack_lower) * p.z_slack(j) - mu));
  return e;
}

/// Sigma_x (sigma_x, n) and Sigma_s (sigma_s, m_ineq) at p.
inline void barrier_diagonals(const Bounds& b, const PrimalDual& p, Vec& sigma_x, Vec& sigma_s) {
  sigma_x.setZero();
  for (int i : b.lower_index) sigma_x(i) += p.z_lower(i) / (p.x(i) - b.lower(i));
  for (int i : b.upper_index) sigma_x(i) += p.z_upper(i) / (b.upper(i) - p.x(i));
  for (Index j = 0; j < p.s.size(); ++j) sigma_s(j) = p.z_slack(j) / (p.s(j) - b.slack_lower);
}

/// The dual residuals of the barrier problem with the bound multipliers eliminated: r_x = grad_lag -
/// mu / (x - x_L) + mu / (x_U - x) (with the damping terms), r_s = -y_ineq - mu / (s - s_L); grad_lag
/// = grad f + J_c^T y_eq + J_g^T y_ineq.
inline void barrier_residuals(const Bounds& b, const PrimalDual& p, const Vec& grad_lag, double mu,
                              double kappa_d, Vec& r_x, Vec& r_s) {
  r_x = grad_lag;
  for (int i : b.lower_index) {
    r_x(i) -= mu / (p.x(i) - b.lower(i));
    if (b.lower_only[std::size_t(i)]) r_x(i) += kappa_d * mu;
  }
  for (int i : b.upper_index) {
    r_x(i) += mu / (b.upper(i) - p.x(i));
    if (b.upper_only[std::size_t(i)]) r_x(i) -= kappa_d * mu;
  }
  for (Index j = 0; j < p.s.size(); ++j) r_s(j) = -p.y_ineq(j) - mu / (p.s(j) - b.slack_lower);
}

/// The bound-multiplier part (dz_L, dz_U, dz_s) of the step d at p, from d.x and d.s.
inline void bound_multiplier_steps(const Bounds& b, const PrimalDual& p, double mu, PrimalDual& d) {
  for (int i : b.lower_index) {
    const double sl = p.x(i) - b.lower(i);
    d.z_lower(i) = mu / sl - p.z_lower(i) - p.z_lower(i) / sl * d.x(i);
  }
  for (int i : b.upper_index) {
    const double su = b.upper(i) - p.x(i);
    d.z_upper(i) = mu / su - p.z_upper(i) + p.z_upper(i) / su * d.x(i);
  }
  for (Index j = 0; j < p.s.size(); ++j) {
    const double ss = p.s(j) - b.slack_lower;
    d.z_slack(j) = mu / ss - p.z_slack(j) - p.z_slack(j) / ss * d.s(j);
  }
}

/// The largest alpha <= 1 keeping x + alpha dx and s + alpha ds at least a fraction 1 - tau of their
/// distance from the bounds.
inline double max_primal_step(const Bounds& b, const Vec& x, const Vec& s, const Vec& dx, const Vec& ds,
                              double tau) {
  double a = 1;
  for (int i : b.lower_index)
    if (dx(i) < 0) a = std::min(a, -tau * (x(i) - b.lower(i)) / dx(i));
  for (int i : b.upper_index)
    if (dx(i) > 0) a = std::min(a, tau * (b.upper(i) - x(i)) / dx(i));
  for (Index j = 0; j < s.size(); ++j)
    if (ds(j) < 0) a = std::min(a, -tau * (s(j) - b.slack_lower) / ds(j));
  return a;
}

/// The same for the bound multipliers of p along the step d.
inline double max_dual_step(const Bounds& b, const PrimalDual& p, const PrimalDual& d, double tau) {
  double a = 1;
  for (int i : b.lower_index)
    if (d.z_lower(i) < 0) a = std::min(a, -tau * p.z_lower(i) / d.z_lower(i));
  for (int i : b.upper_index)
    if (d.z_upper(i) < 0) a = std::min(a, -tau * p.z_upper(i) / d.z_upper(i));
  for (Index j = 0; j < p.s.size(); ++j)
    if (d.z_slack(j) < 0) a = std::min(a, -tau * p.z_slack(j) / d.z_slack(j));
  return a;
}

/// z kept within [mu / (kappa_sigma slack), kappa_sigma mu / slack] for every bound multiplier of p.
inline void safeguard_bound_multipliers(const Bounds& b, double mu, double kappa_sigma, PrimalDual& p) {
  const double k = kappa_sigma;
  for (int i : b.lower_index) {
    const double sl = p.x(i) - b.lower(i);
    p.z_lower(i) = std::max(std::min(p.z_lower(i), k * mu / sl), mu / (k * sl));
  }
  for (int i : b.upper_index) {
    const double su = b.upper(i) - p.x(i);
    p.z_upper(i) = std::max(std::min(p.z_upper(i), k * mu / su), mu / (k * su));
  }
  for (Index j = 0; j < p.s.size(); ++j) {
    const double ss = p.s(j) - b.slack_lower;
    p.z_slack(j) = std::max(std::min(p.z_slack(j), k * mu / ss), mu / (k * ss));
  }
}

/// Bound multipliers centred at mu / slack, at most 1e3 (after restoration).
inline void centre_bound_multipliers(const Bounds& b, double mu, PrimalDual& p) {
  for (int i : b.lower_index) p.z_lower(i) = std::min(mu / (p.x(i) - b.lower(i)), 1e3);
  for (int i : b.upper_index) p.z_upper(i) = std::min(mu / (b.upper(i) - p.x(i)), 1e3);
  for (Index j = 0; j < p.s.size(); ++j) p.z_slack(j) = std::min(mu / (p.s(j) - b.slack_lower), 1e3);
}

}  // namespace detail
}  // namespace solver
}  // namespace proxima

// proxima/solver/iterate.hpp: the primal-dual state of the SQP (sqp.hpp) on the slack formulation
//
//   min f(x)  s.t.  c(x) = 0,  g(x) - s = 0,  s >= s_L,  x_L <= x <= x_U,
//
// with the multipliers of L = f + y_eq^T c + y_ineq^T (g - s) - z_L^T (x - x_L) - z_U^T (x_U - x)
// - z_s^T (s - s_L): a point (x, s, y_eq, y_ineq, z_L, z_U, z_s) and a step between two points have
// the same fields (PrimalDual). Bounds and slack bound are relaxed once (Bounds); where a bound is
// infinite its multiplier stays zero. The values f, c, g and the derivatives are those of the scaled
// problem (scaling.hpp); theta = |c|_1 + |g - s|_1 is the constraint violation of the filter.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <utility>
#include <vector>

#include "proxima/core/fwd.hpp"
#include "proxima/solver/nlp.hpp"

namespace proxima {
namespace solver {
namespace detail {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// True when every entry of v is finite.
inline bool all_finite(const Vec& v) {
  // x * 0 is 0 for finite x and NaN for inf and NaN; Eigen vectorises the sum (allFinite() does not)
  return (v.array() * 0.0).sum() == 0.0;
}

/// Each of the vectors set to `size` zeros.
inline void set_zero(Index size, std::initializer_list<Vec*> vectors) {
  for (Vec* v : vectors) v->setZero(size);
}

/// The bounds of the barrier problem.
struct Bounds {
  Vec lower, upper;            ///< x_L, x_U relaxed by bound_relax max(1, |bound|) (+-inf where absent)
  Vec lower_user, upper_user;  ///< the user's bounds, unrelaxed (the result is returned within them)
  double slack_lower = 0;      ///< s_L = -bound_relax (the slacks' bound 0, relaxed)
  std::vector<int> lower_index, upper_index;  ///< the variables with a finite lower (upper) bound
  std::vector<char> lower_only, upper_only;   ///< bounded below (above) only: damped by kappa_d

  Bounds() = default;
  /// From the user's bounds (lower <= upper, no NaN: checked by the caller).
  Bounds(const Vec& lower_user, const Vec& upper_user, double bound_relax)
      : lower(lower_user),
        upper(upper_user),
        lower_user(lower_user),
        upper_user(upper_user),
        slack_lower(-bound_relax) {
    const Index n = lower.size();
    for (Index i = 0; i < n; ++i) {
      if (lower(i) > -kInf) {
        lower(i) -= bound_relax * std::max(1.0, std::fabs(lower(i)));
        lower_index.push_back(int(i));
      }
      if (upper(i) < kInf) {
        upper(i) += bound_relax * std::max(1.0, std::fabs(upper(i)));
        upper_index.push_back(int(i));
      }
    }
    lower_only.assign(std::size_t(n), 0);
    upper_only.assign(std::size_t(n), 0);
    for (Index i = 0; i < n; ++i) {
      const bool hl = lower(i) > -kInf, hu = upper(i) < kInf;
      lower_only[std::size_t(i)] = hl && !hu;
      upper_only[std::size_t(i)] = hu && !hl;
    }
  }
};

/// A primal-dual point, or a step (dx, ds, dy_eq, dy_ineq, dz_L, dz_U, dz_s) between two.
struct PrimalDual {
  Vec x;                 ///< the variables w
  Vec s;                 ///< slacks of g(x) - s = 0
  Vec y_eq;              ///< multipliers of c(x) = 0
  Vec y_ineq;            ///< multipliers of g(x) - s = 0 (<= 0 at a solution)
  Vec z_lower, z_upper;  ///< multipliers of x >= x_L and x <= x_U
  Vec z_slack;           ///< multipliers of s >= s_L

  void set_zero(Index n, Index m_eq, Index m_ineq) {
    detail::set_zero(n, {&x, &z_lower, &z_upper});
    detail::set_zero(m_eq, {&y_eq});
    detail::set_zero(m_ineq, {&s, &y_ineq, &z_slack});
  }
};

/// f, c and g at a point.
struct PointValues {
  double f = 0;
  Vec c, g;

  void set_zero(Index m_eq, Index m_ineq) {
    c.setZero(m_eq);
    g.setZero(m_ineq);
  }
  void swap(PointValues& o) {
    std::swap(f, o.f);
    c.swap(o.c);
    g.swap(o.g);
  }
};

/// First and second derivatives at the iterate: values on the patterns of the NLP.
struct Derivatives {
  Vec gradient;  ///< grad f (n)
  Vec jac_eq;    ///< J_c on its pattern
  Vec jac_ineq;  ///< J_g on its pattern
  Vec hessian;   ///< the Lagrangian Hessian on its pattern (lower triangle)
};

/// A trial point x + alpha dx, s + alpha ds with its values, theta and barrier objective phi_mu.
struct TrialPoint {
  Vec x, s;
  PointValues values;
  double theta = 0, phi = 0;
};

/// theta = |c|_1 + |g - s|_1.
inline double constraint_violation(const Vec& c, const Vec& g, const Vec& s) {
  return c.lpNorm<1>() + (g - s).lpNorm<1>();
}

/// max(|c|_inf, |g - s|_inf) (0 for empty c or g).
inline double primal_infeasibility(const Vec& c, const Vec& g, const Vec& s) {
  return std::max(c.size() ? c.lpNorm<Eigen::Infinity>() : 0.0,
                  g.size() ? (g - s).lpNorm<Eigen::Infinity>() : 0.0);
}

}  // namespace detail
}  // namespace solver
}  // namespace proxima

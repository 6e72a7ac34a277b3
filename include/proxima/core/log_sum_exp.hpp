// proxima/core/log_sum_exp.hpp: the stable log-sum-exp and the softmax weights it implies.
//
//   log sum_k exp(a_k) = a_max + log sum_k exp(a_k - a_max)
//
// finite whenever one a_k is finite, however negative the others (a point 1 km away from a Gaussian
// mixture gives a_k ~ -1e7: the naive sum underflows to log(0) = -inf).
#pragma once

#include <cmath>
#include <limits>

#include "proxima/core/fwd.hpp"

namespace proxima {

/// log(sum_k exp(a_k)); -inf for an empty vector or when every a_k is -inf.
template <class D>
typename D::Scalar log_sum_exp(const Eigen::MatrixBase<D>& a) {
  using S = typename D::Scalar;
  using std::exp;
  using std::log;
  if (a.size() == 0) return -std::numeric_limits<S>::infinity();
  const S amax = a.maxCoeff();
  if (!(amax > -std::numeric_limits<S>::infinity())) return amax;  // all -inf, or NaN
  S sum(0);
  for (Index k = 0; k < a.size(); ++k) sum += exp(a(k) - amax);
  return amax + log(sum);
}

/// Replaces a by the softmax weights r_k = exp(a_k - lse(a)) (summing to 1) and returns lse(a).
template <class D>
typename D::Scalar softmax_in_place(Eigen::MatrixBase<D>& a) {
  using S = typename D::Scalar;
  using std::exp;
  using std::log;
  if (a.size() == 0) return -std::numeric_limits<S>::infinity();
  const S amax = a.maxCoeff();
  if (!(amax > -std::numeric_limits<S>::infinity())) return amax;
  S sum(0);
  for (Index k = 0; k < a.size(); ++k) {
    a(k) = exp(a(k) - amax);
    sum += a(k);
  }
  a /= sum;
  return amax + log(sum);
}

}  // namespace proxima

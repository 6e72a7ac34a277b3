// proxima/core/numdiff.hpp: central finite differences, for tests and for users checking their own
// derivatives.
//
// The default step for central differences is h_i = cbrt(eps) * max(1, |x_i|), which balances the
// O(h^2) truncation error against the O(eps / h) rounding error; the expected relative accuracy of a
// derivative is then about eps^(2/3) ~ 4e-11 for double.
#pragma once

#include <cmath>
#include <limits>

#include "proxima/core/fwd.hpp"

namespace proxima {
namespace numdiff {

template <class S>
S default_step(S xi) {
  using std::abs;
  using std::cbrt;
  using std::max;
  return cbrt(std::numeric_limits<S>::epsilon()) * max(S(1), abs(xi));
}

/// Gradient of a scalar function f: R^n -> R at x. f takes `const VecX<S>&` and returns S.
template <class S, class F>
VecX<S> gradient(F&& f, const VecX<S>& x, S step = S(0)) {
  VecX<S> g(x.size());
  VecX<S> xp = x;
  for (Index i = 0; i < x.size(); ++i) {
    const S h = step > S(0) ? step : default_step(x(i));
    xp(i) = x(i) + h;
    const S fp = f(xp);
    xp(i) = x(i) - h;
    const S fm = f(xp);
    xp(i) = x(i);
    g(i) = (fp - fm) / (S(2) * h);
  }
  return g;
}

/// Jacobian (m x n) of a vector function f: R^n -> R^m at x. f takes `const VecX<S>&` and returns a
/// vector expression convertible to VecX<S>.
template <class S, class F>
MatX<S> jacobian(F&& f, const VecX<S>& x, S step = S(0)) {
  VecX<S> xp = x;
  const VecX<S> f0 = f(x);
  MatX<S> J(f0.size(), x.size());
  for (Index i = 0; i < x.size(); ++i) {
    const S h = step > S(0) ? step : default_step(x(i));
    xp(i) = x(i) + h;
    const VecX<S> fp = f(xp);
    xp(i) = x(i) - h;
    const VecX<S> fm = f(xp);
    xp(i) = x(i);
    J.col(i) = (fp - fm) / (S(2) * h);
  }
  return J;
}

/// Hessian of a scalar function, as the central-difference Jacobian of its analytic gradient `grad`
/// (more accurate than second differences of f). Symmetrised.
template <class S, class G>
MatX<S> hessian_from_gradient(G&& grad, const VecX<S>& x, S step = S(0)) {
  MatX<S> H = jacobian<S>(grad, x, step);
  return S(0.5) * (H + H.transpose());
}

/// Hessian of a scalar function by second central differences of f (step ~ eps^(1/4)).
template <class S, class F>
MatX<S> hessian(F&& f, const VecX<S>& x) {
  using std::abs;
  using std::max;
  using std::pow;
  const Index n = x.size();
  MatX<S> H(n, n);
  VecX<S> xp = x;
  const S base = pow(std::numeric_limits<S>::epsilon(), S(0.25));
  for (Index i = 0; i < n; ++i) {
    for (Index j = i; j < n; ++j) {
      const S hi = base * max(S(1), abs(x(i)));
      const S hj = base * max(S(1), abs(x(j)));
      auto eval = [&](S si, S sj) {
        xp = x;
        xp(i) += si * hi;
        xp(j) += sj * hj;
        return f(xp);
      };
      const S v = (eval(1, 1) - eval(1, -1) - eval(-1, 1) + eval(-1, -1)) / (S(4) * hi * hj);
      H(i, j) = v;
      H(j, i) = v;
    }
  }
  return H;
}

/// max_ij |A_ij - B_ij| / max(1, max_ij |B_ij|): the relative error used by the derivative tests.
template <class DA, class DB>
typename DA::Scalar relative_error(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B) {
  using S = typename DA::Scalar;
  using std::max;
  const S scale = max(S(1), B.cwiseAbs().maxCoeff());
  return (A - B).cwiseAbs().maxCoeff() / scale;
}

}  // namespace numdiff
}  // namespace proxima

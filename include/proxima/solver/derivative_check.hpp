// proxima/solver/derivative_check.hpp: compares the derivatives an Nlp returns with central finite
// differences (core/numdiff.hpp) of the functions it returns:
//
//   grad f          vs  D f(w)
//   J_c, J_g        vs  D c(w), D g(w)                     (values scattered from the patterns)
//   H(sigma, y)     vs  D [sigma grad f + J_c^T y_eq + J_g^T y_ineq](w), symmetrised
//
// Each error is numdiff::relative_error (max abs difference over max(1, max |reference|)); with the
// default steps a correct implementation gives ~1e-8 or better. Meant for tests and for users writing
// their own NLPs (the OCP transcription); it allocates. The three patterns are checked as the solver
// checks them (SparsityPattern::check: DimensionError/ValueError naming the pattern and the entry), and
// a callback that returns false, at w or at a finite-difference point, throws ValueError naming it.
#pragma once

#include <Eigen/Core>

#include "proxima/core/exception.hpp"
#include "proxima/core/numdiff.hpp"
#include "proxima/solver/column_runs.hpp"
#include "proxima/solver/nlp.hpp"

namespace proxima {
namespace solver {

/// The relative errors of grad f, J_c, J_g and H.
struct DerivativeErrors {
  double gradient = 0, jacobian_eq = 0, jacobian_ineq = 0, hessian = 0;
  double max() const {
    double m = gradient;
    if (jacobian_eq > m) m = jacobian_eq;
    if (jacobian_ineq > m) m = jacobian_ineq;
    if (hessian > m) m = hessian;
    return m;
  }
};

/// Dense matrix from a triplet pattern and its values (duplicates summed); `symmetric_lower` mirrors.
inline Eigen::MatrixXd dense_from_pattern(const SparsityPattern& p, const Vec& values, bool symmetric_lower) {
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(p.nrows, p.ncols);
  for (Index k = 0; k < p.nnz(); ++k) {
    const Index r = p.rows[std::size_t(k)], c = p.cols[std::size_t(k)];
    M(r, c) += values(k);
    if (symmetric_lower && r != c) M(c, r) += values(k);
  }
  return M;
}

/// Checks every derivative of `nlp` at w, with the Hessian at (sigma, y_eq, y_ineq).
inline DerivativeErrors check_derivatives(Nlp& nlp, const Vec& w, double sigma, const Vec& y_eq,
                                          const Vec& y_ineq) {
  const NlpDims d = nlp.dims();
  PROXIMA_CHECK(w.size() == d.n && y_eq.size() == d.m_eq && y_ineq.size() == d.m_ineq, DimensionError,
                "check_derivatives: sizes w " << w.size() << ", y_eq " << y_eq.size() << ", y_ineq "
                                              << y_ineq.size() << "; expected " << d.n << ", " << d.m_eq
                                              << ", " << d.m_ineq);
  const NlpPatterns pat = read_patterns(nlp, d, "check_derivatives");
  const SparsityPattern &hp = pat.hessian, &jcp = pat.jacobian_eq, &jgp = pat.jacobian_ineq;
  auto ok = [](bool r, const char* callback) {
    PROXIMA_CHECK(r, ValueError, "check_derivatives: Nlp::" << callback << " returned false");
  };
  auto f = [&](const Vec& x) {
    double v = 0;
    nlp.new_point(x);  // every evaluation here may be at another point: signal each
    ok(nlp.objective(x, v), "objective");
    return v;
  };
  // a callback filling a vector of `size` entries, as a function of x
  auto vector_of = [&](bool (Nlp::*callback)(const VecCRef&, VecRef), Index size, const char* name) {
    return [&nlp, &ok, callback, size, name](const Vec& x) {
      Vec v(size);
      nlp.new_point(x);
      ok((nlp.*callback)(x, v), name);
      return v;
    };
  };
  const auto grad = vector_of(&Nlp::gradient, d.n, "gradient");
  const auto c = vector_of(&Nlp::constraints_eq, d.m_eq, "constraints_eq");
  const auto g = vector_of(&Nlp::constraints_ineq, d.m_ineq, "constraints_ineq");
  const auto jc_values = vector_of(&Nlp::jacobian_eq, jcp.nnz(), "jacobian_eq");
  const auto jg_values = vector_of(&Nlp::jacobian_ineq, jgp.nnz(), "jacobian_ineq");
  auto jc = [&](const Vec& x) { return dense_from_pattern(jcp, jc_values(x), false); };
  auto jg = [&](const Vec& x) { return dense_from_pattern(jgp, jg_values(x), false); };
  // J^T y with the solver's own product (a dense J per finite-difference step would cost O(m n) each,
  // minutes on the OCP's NLPs)
  const detail::ColumnRuns jc_runs(jcp), jg_runs(jgp);
  auto grad_lagrangian = [&](const Vec& x) {
    Vec gl = sigma * grad(x);
    if (d.m_eq) detail::add_transpose_product(jc_runs, jc_values(x), y_eq, gl);
    if (d.m_ineq) detail::add_transpose_product(jg_runs, jg_values(x), y_ineq, gl);
    return gl;
  };
  DerivativeErrors e;
  e.gradient = numdiff::relative_error(grad(w), numdiff::gradient<double>(f, w));
  if (d.m_eq) e.jacobian_eq = numdiff::relative_error(jc(w), numdiff::jacobian<double>(c, w));
  if (d.m_ineq) e.jacobian_ineq = numdiff::relative_error(jg(w), numdiff::jacobian<double>(g, w));
  Vec hv(hp.nnz());
  nlp.new_point(w);
  ok(nlp.hessian(w, sigma, y_eq, y_ineq, hv), "hessian");
  e.hessian = numdiff::relative_error(dense_from_pattern(hp, hv, true),
                                      numdiff::hessian_from_gradient<double>(grad_lagrangian, w));
  return e;
}

}  // namespace solver
}  // namespace proxima

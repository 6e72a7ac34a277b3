// proxima/solver/scaling.hpp: the user's NLP (nlp.hpp) as the SQP sees it, scaled once at the start
// of a solve (gradient-based, as IPOPT):
//
//   f_s = sigma_f f,  c_s = D_c c,  g_s = D_g g,
//   sigma_f = max(s_min, g_max / |grad f(w_0)|_inf)  if |grad f(w_0)|_inf > g_max,  else 1,
//   (D_c)_r = max(s_min, g_max / |row r of J_c(w_0)|_inf)  likewise (D_g the same with J_g),
//
// g_max = scaling_max_gradient, s_min = scaling_min_value. The variables are not scaled. Multipliers of
// the scaled problem are y_s = sigma_f y / D (the callbacks get the user's, y = D y_s / sigma_f up to
// the factor sigma passed to Nlp::hessian). Every evaluation is counted and timed in SqpStatistics and
// fails (false) on a callback's false or a non-finite value.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <utility>

#include "proxima/core/fwd.hpp"
#include "proxima/solver/column_runs.hpp"
#include "proxima/solver/iterate.hpp"
#include "proxima/solver/nlp.hpp"
#include "proxima/solver/sqp_result.hpp"

namespace proxima {
namespace solver {
namespace detail {

class ScaledNlp {
 public:
  /// nlp must outlive this; the patterns are those read from it (read_patterns).
  ScaledNlp(Nlp& nlp, const NlpDims& d, NlpPatterns patterns, StatisticsClock clock)
      : nlp_(nlp),
        m_eq_(d.m_eq),
        m_ineq_(d.m_ineq),
        hessian_pattern_(std::move(patterns.hessian)),
        jac_eq_pattern_(std::move(patterns.jacobian_eq)),
        jac_ineq_pattern_(std::move(patterns.jacobian_ineq)),
        jac_eq_runs_(jac_eq_pattern_),
        jac_ineq_runs_(jac_ineq_pattern_),
        clock_(clock) {
    row_scale_eq_.setZero(m_eq_);
    row_scale_ineq_.setZero(m_ineq_);
    y_user_eq_.setZero(m_eq_);
    y_user_ineq_.setZero(m_ineq_);
    row_max_eq_.setZero(m_eq_);
    row_max_ineq_.setZero(m_ineq_);
    point_.setZero(d.n);
  }

  Nlp& nlp() { return nlp_; }
  const SparsityPattern& hessian_pattern() const { return hessian_pattern_; }
  const SparsityPattern& jac_eq_pattern() const { return jac_eq_pattern_; }
  const SparsityPattern& jac_ineq_pattern() const { return jac_ineq_pattern_; }
  const ColumnRuns& jac_eq_runs() const { return jac_eq_runs_; }
  const ColumnRuns& jac_ineq_runs() const { return jac_ineq_runs_; }

  double objective_scale() const { return objective_scale_; }
  const Vec& row_scale_eq() const { return row_scale_eq_; }
  const Vec& row_scale_ineq() const { return row_scale_ineq_; }

  /// No scaling (before the derivatives at the start are known).
  void reset_scaling() {
    objective_scale_ = 1;
    row_scale_eq_.setOnes();
    row_scale_ineq_.setOnes();
    rows_eq_scaled_ = rows_ineq_scaled_ = false;
  }

  /// The scale factors from the unscaled derivatives d at the start (see the header comment).
  void compute_scaling(const Derivatives& d, double max_gradient, double min_value) {
    using std::fabs;
    const double gmax = d.gradient.lpNorm<Eigen::Infinity>();
    if (gmax > max_gradient) objective_scale_ = std::max(min_value, max_gradient / gmax);
    row_maxima(jac_eq_pattern_, d.jac_eq, max_gradient, min_value, row_max_eq_, row_scale_eq_);
    row_maxima(jac_ineq_pattern_, d.jac_ineq, max_gradient, min_value, row_max_ineq_, row_scale_ineq_);
    rows_eq_scaled_ = (row_scale_eq_.array() != 1.0).any();
    rows_ineq_scaled_ = (row_scale_ineq_.array() != 1.0).any();
  }

  /// Nlp::new_point(x) unless the previous evaluation was at x (bit for bit; one pass over n doubles).
  void at(const Vec& x) {
    if (has_point_ && x.size() == point_.size() && std::equal(x.data(), x.data() + x.size(), point_.data()))
      return;
    point_ = x;  // sized at set-up: copied in place
    has_point_ = true;
    nlp_.new_point(x);
  }
  /// Forgets the last point: the next evaluation signals a new one (a solve's start).
  void forget_point() { has_point_ = false; }

  /// f at x in the user's units (the objective of the returned point), not counted.
  bool user_objective(const Vec& x, double& f) {
    at(x);
    return nlp_.objective(x, f);
  }

  /// f, c and g at x, scaled.
  bool values(const Vec& x, double& f, Vec& c, Vec& g, SqpStatistics& stats) {
    const double t = clock_.now();
    at(x);
    bool ok = nlp_.objective(x, f);
    ++stats.objective_evaluations;
    if (ok && m_eq_ > 0) ok = nlp_.constraints_eq(x, c);
    if (ok && m_ineq_ > 0) ok = nlp_.constraints_ineq(x, g);
    ++stats.constraint_evaluations;
    stats.time_evaluations += (clock_.now() - t);
    if (!ok || !std::isfinite(f) || !all_finite(c) || !all_finite(g)) return false;
    f *= objective_scale_;
    c.array() *= row_scale_eq_.array();
    g.array() *= row_scale_ineq_.array();
    return true;
  }
  bool values(const Vec& x, PointValues& v, SqpStatistics& stats) { return values(x, v.f, v.c, v.g, stats); }

  /// grad f, J_c and J_g at x (d.hessian untouched), scaled.
  bool derivatives(const Vec& x, Derivatives& d, SqpStatistics& stats) {
    const double t = clock_.now();
    at(x);
    bool ok = nlp_.gradient(x, d.gradient);
    if (ok && m_eq_ > 0) ok = nlp_.jacobian_eq(x, d.jac_eq);
    if (ok && m_ineq_ > 0) ok = nlp_.jacobian_ineq(x, d.jac_ineq);
    ++stats.derivative_evaluations;
    stats.time_evaluations += (clock_.now() - t);
    if (!ok || !all_finite(d.gradient) || !all_finite(d.jac_eq) || !all_finite(d.jac_ineq)) return false;
    d.gradient *= objective_scale_;
    if (rows_eq_scaled_)  // (most problems need no row scaling: skip the gathers)
      for (Index k = 0; k < jac_eq_pattern_.nnz(); ++k)
        d.jac_eq(k) *= row_scale_eq_(jac_eq_pattern_.rows[std::size_t(k)]);
    if (rows_ineq_scaled_)
      for (Index k = 0; k < jac_ineq_pattern_.nnz(); ++k)
        d.jac_ineq(k) *= row_scale_ineq_(jac_ineq_pattern_.rows[std::size_t(k)]);
    return true;
  }

  /// The Hessian of sigma f + y_eq^T c + y_ineq^T g at x into h, for multipliers y of the scaled
  /// problem (passed to the callback in the user's units, sigma as given).
  bool hessian(const Vec& x, double sigma, const Vec& y_eq, const Vec& y_ineq, Vec& h, SqpStatistics& stats) {
    y_user_eq_ = row_scale_eq_.cwiseProduct(y_eq);
    y_user_ineq_ = row_scale_ineq_.cwiseProduct(y_ineq);
    const double t = clock_.now();
    at(x);
    const bool ok = nlp_.hessian(x, sigma, y_user_eq_, y_user_ineq_, h);
    ++stats.hessian_evaluations;
    stats.time_evaluations += (clock_.now() - t);
    return ok && all_finite(h);
  }

  /// max(|c|_inf, |g - s|_inf) in the user's units, from the scaled c and g.
  double primal_infeasibility_user(const Vec& c, const Vec& g, const Vec& s) const {
    double e = 0;
    for (Index r = 0; r < m_eq_; ++r) e = std::max(e, std::fabs(c(r)) / row_scale_eq_(r));
    for (Index j = 0; j < m_ineq_; ++j) e = std::max(e, std::fabs(g(j) - s(j)) / row_scale_ineq_(j));
    return e;
  }

 private:
  /// The rows' largest |J_ij| (into row_max) and their scale factors.
  static void row_maxima(const SparsityPattern& p, const Vec& vals, double max_gradient, double min_value,
                         Vec& row_max, Vec& row_scale) {
    row_max.setZero();
    for (Index k = 0; k < p.nnz(); ++k) {
      const Index r = p.rows[std::size_t(k)];
      row_max(r) = std::max(row_max(r), std::fabs(vals(k)));
    }
    for (Index r = 0; r < row_max.size(); ++r)
      if (row_max(r) > max_gradient) row_scale(r) = std::max(min_value, max_gradient / row_max(r));
  }

  Nlp& nlp_;
  Index m_eq_, m_ineq_;
  SparsityPattern hessian_pattern_, jac_eq_pattern_, jac_ineq_pattern_;
  ColumnRuns jac_eq_runs_, jac_ineq_runs_;
  StatisticsClock clock_;
  double objective_scale_ = 1;                              ///< sigma_f
  Vec row_scale_eq_, row_scale_ineq_;                       ///< D_c, D_g
  bool rows_eq_scaled_ = false, rows_ineq_scaled_ = false;  ///< some row scale differs from 1
  Vec y_user_eq_, y_user_ineq_;                             ///< the multipliers passed to Nlp::hessian
  Vec row_max_eq_, row_max_ineq_;                           ///< compute_scaling's row maxima
  Vec point_;                                               ///< the point of the last evaluation
  bool has_point_ = false;
};

}  // namespace detail
}  // namespace solver
}  // namespace proxima

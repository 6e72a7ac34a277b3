// proxima/density/gmm_evaluation.hpp: the log-density of a Gaussian mixture (density/gmm_model.hpp),
// and its analytic gradient and Hessian.
//
// clang-format off
//   l_k(x)   = c_k - 1/2 (x - mu_k)^T P_k (x - mu_k)      (c_k = log w_k - D/2 log(2 pi) - 1/2 log|Sigma_k|)
//   log p(x) = lse_k l_k(x)                 (stable log-sum-exp: max + log sum exp(l_k - max))
//   r_k(x)   = exp(l_k - log p)             (responsibilities, sum to 1, always finite)
//   a_k(x)   = -P_k (x - mu_k)              (gradient of l_k)
//   g(x)     = d log p / dx   = sum_k r_k a_k
//   H(x)     = d2 log p / dx2 = sum_k r_k (a_k - g)(a_k - g)^T - sum_k r_k P_k
// clang-format on
//
// H is written in the centred form sum_k r_k (a_k - g)(a_k - g)^T rather than the equivalent
// sum_k r_k a_k a_k^T - g g^T: far from the mixture (|x - mu| ~ 1 km, |a_k| ~ 1e7) the two terms of the
// second form are ~1e14 each and cancel, while the centred form only subtracts vectors.
// The cost used by the OCP is -log p, whose derivatives are -g and -H (neg_log_pdf_*); -H is not convex
// in general, and neg_log_pdf_gauss_newton gives the positive definite part sum_k r_k P_k.
//
// GmmData<S, D> holds every buffer an evaluation writes, sized once by its constructor: evaluation
// allocates nothing. One point is evaluated against the model's chunks of 8 components (one vectorised
// exponential per chunk). The log-sum-exp is evaluated unshifted when the sum of exponentials is safely
// representable, shifted otherwise (far points; see gmm_evaluate), and the exponents are clamped at -600
// (no subnormal arithmetic; exp_clamp).
// Templated on the scalar S (double, float, Eigen::AutoDiffScalar; `using std::exp;` for ADL).
#pragma once

#include <cmath>
#include <vector>

#include "proxima/core/config.hpp"
#include "proxima/core/exception.hpp"
#include "proxima/core/fwd.hpp"
#include "proxima/density/fast_exp.hpp"
#include "proxima/density/gmm_model.hpp"

namespace proxima {

/// Buffers of one evaluation thread: per chunk, a_k = -P_k (x - mu_k) and e_k (the unnormalised
/// responsibilities, r_k = e_k * inv_sum); and the last log p, gradient and Hessian.
template <class S, int D>
struct GmmData {
  using Vec = Eigen::Matrix<S, D, 1>;
  using Mat = Eigen::Matrix<S, D, D>;
  struct ChunkData {
    Eigen::Array<S, D, kGmmChunk, Eigen::RowMajor> a;
    Eigen::Array<S, 1, kGmmChunk> e;
  };
  std::vector<ChunkData> chunks;
  Index num_components = 0;
  S inv_sum = S(0);  ///< 1 / sum_k e_k
  S log_p = S(0);
  Vec dlogp_dx = Vec::Zero();
  Mat d2logp_dx2 = Mat::Zero();

  explicit GmmData(const GmmModel<S, D>& model)
      : chunks(model.chunks().size()), num_components(model.num_components()) {
    for (auto& c : chunks) {
      c.a.setZero();
      c.e.setZero();
    }
  }

  /// Responsibility r_k of component k at the last evaluated point.
  S responsibility(Index k) const {
    return chunks[std::size_t(k / kGmmChunk)].e(int(k % kGmmChunk)) * inv_sum;
  }
};

namespace detail {

[[noreturn]] inline void throw_gmm_data_mismatch(const char* where, Index data_k, Index model_k) {
  PROXIMA_THROW(DimensionError,
                where << ": GmmData built for " << data_k << " components, the model has " << model_k);
}

/// The check of every evaluation: inline, with the message built out of line (keeps the hot path small).
template <class S, int D>
PROXIMA_ALWAYS_INLINE void check_gmm_data(const GmmModel<S, D>& model, const GmmData<S, D>& data,
                                          const char* where) {
  if (data.num_components != model.num_components() || data.chunks.size() != model.chunks().size())
    throw_gmm_data_mismatch(where, data.num_components, model.num_components());
}

/// e = mask * exp(max(l, exp_clamp)) over a chunk, by Eigen's vectorised exp. (The polynomial exp of
/// fast_exp.hpp has the higher throughput, which the KDE and EM loops need, but a longer latency: this
/// kernel evaluates one chunk per point and waits for it, and measured slower with it.)
template <class S>
PROXIMA_ALWAYS_INLINE void chunk_exp(const Eigen::Array<S, 1, kGmmChunk>& l,
                                     const Eigen::Array<S, 1, kGmmChunk>& mask,
                                     Eigen::Array<S, 1, kGmmChunk>& e) {
  e = l.max(S(exp_clamp<S>())).exp() * mask;
}

/// a_k and l_k for the components of one chunk, computed in local arrays (registers for D = 3) and
/// written once.
template <class S, int D, class Dx>
PROXIMA_ALWAYS_INLINE void gmm_chunk_terms(const GmmChunk<S, D>& ch, const Eigen::MatrixBase<Dx>& x,
                                           Eigen::Array<S, D, kGmmChunk, Eigen::RowMajor>& a_out,
                                           Eigen::Array<S, 1, kGmmChunk>& l_out) {
  using Lanes = Eigen::Array<S, 1, kGmmChunk>;
  Lanes diff[D], a[D];
  for (int i = 0; i < D; ++i) diff[i] = S(x(i)) - ch.mean.row(i);
  for (int i = 0; i < D; ++i) {
    a[i] = -ch.precision.row(sym_index(D, i, 0)) * diff[0];
    for (int j = 1; j < D; ++j) a[i] -= ch.precision.row(sym_index(D, i, j)) * diff[j];
  }
  Lanes l = ch.log_coefficient;
  for (int i = 0; i < D; ++i) l += S(0.5) * diff[i] * a[i];
  for (int i = 0; i < D; ++i) a_out.row(i) = a[i];
  l_out = l;
}

/// Evaluates log p and, for Order >= 1, the gradient; for Order >= 2, the Hessian. Fills data.
///
/// Fast path: e_k = exp(l_k) directly, so that no maximum has to be found before the exponentials and
/// the sums sum_k e_k, sum_k e_k a_k run in parallel; accepted when the sum is finite and above
/// unshifted_floor (the usual case near the mixture). Otherwise (far points, where every exp(l_k)
/// underflows, or huge densities) the shifted log-sum-exp, e_k = exp(l_k - max_j l_j).
template <int Order, class S, int D, class Dx>
S gmm_evaluate(const GmmModel<S, D>& model, GmmData<S, D>& data, const Eigen::MatrixBase<Dx>& x) {
  using std::exp;
  using std::log;
  static_assert(Dx::SizeAtCompileTime == D || Dx::SizeAtCompileTime == Eigen::Dynamic,
                "x has the mixture's dimension");
  const auto& chunks = model.chunks();
  const std::size_t nc = chunks.size();
  if (nc == 0) {
    data.log_p = -Eigen::NumTraits<S>::infinity();
    data.dlogp_dx.setZero();
    data.d2logp_dx2.setZero();
    return data.log_p;
  }
  S sum(0);
  Eigen::Matrix<S, D, 1> ga = Eigen::Matrix<S, D, 1>::Zero();
  Eigen::Array<S, 1, kGmmChunk> l;
  for (std::size_t b = 0; b < nc; ++b) {
    auto& cd = data.chunks[b];
    gmm_chunk_terms(chunks[b], x, cd.a, l);
    chunk_exp(l, chunks[b].mask, cd.e);
    sum += cd.e.sum();
    if constexpr (Order >= 1)
      for (int i = 0; i < D; ++i) ga(i) += (cd.e * cd.a.row(i)).sum();
  }
  S log_sum;
  const double sv = scalar_value(sum);
  if (sv >= unshifted_floor<S>() && sv <= 1e300) {
    log_sum = log(sum);
  } else {
    // Shifted log-sum-exp: recompute the terms (rare path).
    S lmax = -Eigen::NumTraits<S>::infinity();
    for (std::size_t b = 0; b < nc; ++b) {
      gmm_chunk_terms(chunks[b], x, data.chunks[b].a, l);
      for (int s = 0; s < kGmmChunk; ++s)
        if (chunks[b].mask(s) > S(0) && l(s) > lmax) lmax = l(s);
    }
    sum = S(0);
    ga.setZero();
    for (std::size_t b = 0; b < nc; ++b) {
      auto& cd = data.chunks[b];
      gmm_chunk_terms(chunks[b], x, cd.a, l);
      l -= lmax;
      chunk_exp(l, chunks[b].mask, cd.e);
      sum += cd.e.sum();
      if constexpr (Order >= 1)
        for (int i = 0; i < D; ++i) ga(i) += (cd.e * cd.a.row(i)).sum();
    }
    log_sum = lmax + log(sum);
  }
  const S inv = S(1) / sum;
  data.inv_sum = inv;
  data.log_p = log_sum;
  if constexpr (Order >= 1) data.dlogp_dx = ga * inv;
  if constexpr (Order >= 2) {
    // H = (1/sum) sum_k e_k [(a_k - g)(a_k - g)^T - P_k]: the packed upper triangle accumulated lane by
    // lane over the chunks, one horizontal reduction per entry at the end.
    constexpr int T = D * (D + 1) / 2;
    const auto& g = data.dlogp_dx;
    Eigen::Array<S, 1, kGmmChunk> acc[T], c[D], ec[D];
    for (int t = 0; t < T; ++t) acc[t].setZero();
    for (std::size_t b = 0; b < nc; ++b) {
      const auto& cd = data.chunks[b];
      const auto& P = chunks[b].precision;
      for (int i = 0; i < D; ++i) {
        c[i] = cd.a.row(i) - g(i);
        ec[i] = cd.e * c[i];
      }
      for (int i = 0; i < D; ++i)
        for (int j = i; j < D; ++j) {
          const int t = sym_index(D, i, j);
          acc[t] += ec[i] * c[j] - cd.e * P.row(t);
        }
    }
    for (int i = 0; i < D; ++i)
      for (int j = i; j < D; ++j) {
        const S hij = acc[sym_index(D, i, j)].sum() * inv;
        data.d2logp_dx2(i, j) = hij;
        data.d2logp_dx2(j, i) = hij;
      }
  }
  return log_sum;
}

template <class Dx>
void check_point_size(const Eigen::MatrixBase<Dx>& x, int D, const char* where) {
  PROXIMA_CHECK(x.size() == D, DimensionError, where << ": x has size " << x.size() << ", expected " << D);
}

/// gmm_evaluate<Order> after the checks of a single-point evaluation; `where` names the caller.
template <int Order, class S, int D, class Dx>
PROXIMA_ALWAYS_INLINE S checked_evaluate(const GmmModel<S, D>& model, GmmData<S, D>& data,
                                         const Eigen::MatrixBase<Dx>& x, const char* where) {
  check_point_size(x, D, where);
  check_gmm_data(model, data, where);
  return gmm_evaluate<Order>(model, data, x);
}

}  // namespace detail

/// log p(x). Also leaves the responsibilities in data (data.responsibility(k)). Allocates nothing.
template <class S, int D, class Dx>
S log_pdf(const GmmModel<S, D>& model, GmmData<S, D>& data, const Eigen::MatrixBase<Dx>& x) {
  return detail::checked_evaluate<0>(model, data, x, "log_pdf");
}

/// log p(x) and dlogp_dx = d log p / dx (also in data.dlogp_dx).
template <class S, int D, class Dx>
S log_pdf_gradient(const GmmModel<S, D>& model, GmmData<S, D>& data, const Eigen::MatrixBase<Dx>& x,
                   Eigen::Ref<typename GmmModel<S, D>::Vec> dlogp_dx) {
  const S lp = detail::checked_evaluate<1>(model, data, x, "log_pdf_gradient");
  dlogp_dx = data.dlogp_dx;
  return lp;
}

/// log p(x), its gradient and its Hessian d2logp_dx2 (also in data.dlogp_dx, data.d2logp_dx2).
template <class S, int D, class Dx>
S log_pdf_hessian(const GmmModel<S, D>& model, GmmData<S, D>& data, const Eigen::MatrixBase<Dx>& x,
                  Eigen::Ref<typename GmmModel<S, D>::Vec> dlogp_dx,
                  Eigen::Ref<typename GmmModel<S, D>::Mat> d2logp_dx2) {
  const S lp = detail::checked_evaluate<2>(model, data, x, "log_pdf_hessian");
  dlogp_dx = data.dlogp_dx;
  d2logp_dx2 = data.d2logp_dx2;
  return lp;
}

/// The OCP cost -log p(x) and its gradient dcost_dx = -d log p / dx.
template <class S, int D, class Dx>
S neg_log_pdf_gradient(const GmmModel<S, D>& model, GmmData<S, D>& data, const Eigen::MatrixBase<Dx>& x,
                       Eigen::Ref<typename GmmModel<S, D>::Vec> dcost_dx) {
  const S lp = detail::checked_evaluate<1>(model, data, x, "neg_log_pdf_gradient");
  dcost_dx = -data.dlogp_dx;
  return -lp;
}

/// -log p(x), its gradient and its exact Hessian d2cost_dx2 = -d2 log p / dx2 (indefinite in general).
template <class S, int D, class Dx>
S neg_log_pdf_hessian(const GmmModel<S, D>& model, GmmData<S, D>& data, const Eigen::MatrixBase<Dx>& x,
                      Eigen::Ref<typename GmmModel<S, D>::Vec> dcost_dx,
                      Eigen::Ref<typename GmmModel<S, D>::Mat> d2cost_dx2) {
  const S lp = detail::checked_evaluate<2>(model, data, x, "neg_log_pdf_hessian");
  dcost_dx = -data.dlogp_dx;
  d2cost_dx2 = -data.d2logp_dx2;
  return -lp;
}

/// -log p(x), its gradient, and the positive definite part of its Hessian, sum_k r_k P_k (the exact
/// Hessian minus the responsibility-weighted covariance of the a_k; equal to it when one component
/// dominates). A convex model of the cost for solvers that need one.
template <class S, int D, class Dx>
S neg_log_pdf_gauss_newton(const GmmModel<S, D>& model, GmmData<S, D>& data, const Eigen::MatrixBase<Dx>& x,
                           Eigen::Ref<typename GmmModel<S, D>::Vec> dcost_dx,
                           Eigen::Ref<typename GmmModel<S, D>::Mat> hess_psd) {
  const S lp = detail::checked_evaluate<1>(model, data, x, "neg_log_pdf_gauss_newton");
  dcost_dx = -data.dlogp_dx;
  const std::size_t nc = model.chunks().size();
  for (int i = 0; i < D; ++i)
    for (int j = i; j < D; ++j) {
      S hij(0);
      for (std::size_t b = 0; b < nc; ++b)
        hij += (data.chunks[b].e * model.chunks()[b].precision.row(detail::sym_index(D, i, j))).sum();
      hess_psd(i, j) = hij * data.inv_sum;
      hess_psd(j, i) = hij * data.inv_sum;
    }
  return -lp;
}

/// log p at each column of X (D x M) into out (size M). Allocates nothing.
template <class S, int D, class DX>
void log_pdf(const GmmModel<S, D>& model, GmmData<S, D>& data, const Eigen::MatrixBase<DX>& X,
             Eigen::Ref<typename GmmModel<S, D>::VecN> out) {
  PROXIMA_CHECK(X.rows() == D, DimensionError, "log_pdf: X has " << X.rows() << " rows, expected " << D);
  PROXIMA_CHECK(out.size() == X.cols(), DimensionError,
                "log_pdf: out has size " << out.size() << ", expected X.cols() = " << X.cols());
  detail::check_gmm_data(model, data, "log_pdf");
  for (Index m = 0; m < X.cols(); ++m) out(m) = detail::gmm_evaluate<0>(model, data, X.col(m));
}

using GmmData3d = GmmData<double, 3>;

}  // namespace proxima

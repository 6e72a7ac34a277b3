// proxima/density/gmm.hpp: a full-covariance Gaussian mixture in dimension D, its log-density, and the
// analytic gradient and Hessian of the log-density.
//
//   p(x)      = sum_k w_k N(x; mu_k, Sigma_k),        N(x; mu, Sigma) = exp(-m/2) / sqrt((2 pi)^D |Sigma|)
//   l_k(x)    = log w_k - D/2 log(2 pi) - 1/2 log|Sigma_k| - 1/2 (x - mu_k)^T P_k (x - mu_k),  P_k =
//   Sigma_k^-1 log p(x)  = lse_k l_k(x)                           (stable log-sum-exp: max + log sum exp(l_k
//   - max)) r_k(x)    = exp(l_k - log p)                        (responsibilities, sum to 1, always finite)
//   a_k(x)    = -P_k (x - mu_k)                         (gradient of l_k)
//   g(x)      = d log p / dx = sum_k r_k a_k
//   H(x)      = d2 log p / dx2 = sum_k r_k (a_k - g)(a_k - g)^T - sum_k r_k P_k
//
// H is written in the centred form sum_k r_k (a_k - g)(a_k - g)^T rather than the equivalent
// sum_k r_k a_k a_k^T - g g^T: far from the mixture (|x - mu| ~ 1 km, |a_k| ~ 1e7) the two terms of the
// second form are ~1e14 each and cancel, while the centred form only subtracts vectors.
// The cost used by the OCP is -log p, whose derivatives are -g and -H (neg_log_pdf_*); -H is not convex
// in general, and neg_log_pdf_gauss_newton gives the positive definite part sum_k r_k P_k.
//
// GmmModel<S, D> holds the components (weights, means, covariances, and the derived Cholesky factors,
// precisions and log-coefficients) and never changes. GmmData<S, D> holds every buffer an evaluation
// writes, sized once by its constructor: evaluation allocates nothing. K is a run-time number; for
// evaluation the components are also stored "structure of arrays" in chunks of kGmmChunk (8) components
// with the chunk dimension contiguous, so that one point against 8 components is a handful of SIMD
// instructions (and one vectorised exponential); the last chunk is padded with masked components
// (zero precision, multiplied by 0), which contribute exactly 0 to every sum. The log-sum-exp is
// evaluated unshifted when the sum of exponentials is safely representable, shifted otherwise (far
// points; see gmm_evaluate), and the exponents are clamped at -600 (no subnormal arithmetic; exp_clamp).
// Templated on the scalar S (double, float, Eigen::AutoDiffScalar; `using std::exp;` for ADL).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "proxima/core/config.hpp"
#include "proxima/core/exception.hpp"
#include "proxima/core/fwd.hpp"
#include "proxima/core/random.hpp"
#include "proxima/density/fast_exp.hpp"

namespace proxima {

/// Components per evaluation chunk (one AVX-512 register of doubles).
constexpr int kGmmChunk = 8;

/// One Gaussian of a mixture, with the quantities derived from its covariance.
template <class S, int D>
struct GaussianComponent {
  using Vec = Eigen::Matrix<S, D, 1>;
  using Mat = Eigen::Matrix<S, D, D>;
  S weight = S(0);
  Vec mean = Vec::Zero();
  Mat covariance = Mat::Identity();
  Mat chol = Mat::Identity();       ///< lower-triangular L with Sigma = L L^T
  Mat precision = Mat::Identity();  ///< P = Sigma^-1
  S log_det_covariance = S(0);      ///< log |Sigma|
  S log_coefficient = S(0);         ///< log w - D/2 log(2 pi) - 1/2 log |Sigma|
};

namespace detail {

/// Index of entry (i, j) of a symmetric D x D matrix in its packed upper triangle (row by row).
constexpr int sym_index(int D, int i, int j) {
  if (i > j) {
    const int t = i;
    i = j;
    j = t;
  }
  return i * D - (i * (i - 1)) / 2 + (j - i);
}

template <class S>
S log_two_pi() {
  return S(kLogTwoPi);
}

/// The lower Cholesky factor L of C and log det C = 2 sum_i log L_ii. False if C is not positive
/// definite or the log-determinant is not finite. (GmmModel's components and the EM's workspace.)
template <class Mat, class S>
bool cholesky_log_det(const Mat& C, Mat& L, S& log_det) {
  using std::isfinite;
  using std::log;
  Eigen::LLT<Mat> llt(C);
  if (llt.info() != Eigen::Success) return false;
  L = llt.matrixL();
  S half(0);
  for (Index i = 0; i < L.rows(); ++i) {
    if (!(L(i, i) > S(0))) return false;
    half += log(L(i, i));
  }
  log_det = S(2) * half;
  return isfinite(scalar_value(log_det));
}

/// Structure-of-arrays storage of 8 components: row i of `mean` holds coordinate i of the 8 means.
template <class S, int D>
struct GmmChunk {
  static constexpr int T = D * (D + 1) / 2;
  Eigen::Array<S, D, kGmmChunk, Eigen::RowMajor> mean;
  Eigen::Array<S, T, kGmmChunk, Eigen::RowMajor> precision;  ///< packed upper triangle, row by row
  Eigen::Array<S, 1, kGmmChunk> log_coefficient;
  Eigen::Array<S, 1, kGmmChunk> mask;  ///< 1 for a component, 0 for padding
};

/// The smallest eigenvalue of a symmetric matrix (for messages).
template <class M>
double smallest_eigenvalue(const M& C) {
  Eigen::Matrix<double, M::RowsAtCompileTime, M::ColsAtCompileTime> A(C.rows(), C.cols());
  for (Index i = 0; i < C.rows(); ++i)
    for (Index j = 0; j < C.cols(); ++j) A(i, j) = scalar_value(C(i, j));
  return Eigen::SelfAdjointEigenSolver<decltype(A)>(A, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
}

}  // namespace detail

/// A Gaussian mixture model: K >= 1 components in dimension D. Immutable after construction.
template <class S, int D>
class GmmModel {
 public:
  static_assert(D >= 1, "the dimension is >= 1");
  using Scalar = S;
  static constexpr int dim = D;
  using Vec = Eigen::Matrix<S, D, 1>;
  using Mat = Eigen::Matrix<S, D, D>;
  using VecN = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  using Component = GaussianComponent<S, D>;
  using Chunk = detail::GmmChunk<S, D>;

  /// An empty mixture (K = 0); log_pdf of it is -inf. Only useful as a placeholder.
  GmmModel() = default;

  /// Validates and builds a mixture. Throws DimensionError if the three lists differ in length or are
  /// empty; FieldError (a ValueError naming "weights[k]", "means[k][i]", "covariances[k]"...) if a weight
  /// is not > 0 and finite, the weights do not sum to 1 (within 1e-6), a mean is not finite, or a
  /// covariance is not symmetric (within 1e-9 relative) positive definite.
  GmmModel(const std::vector<S>& weights, const std::vector<Vec>& means,
           const std::vector<Mat>& covariances) {
    using std::abs;
    using std::isfinite;
    using std::log;
    using std::max;
    const std::size_t K = weights.size();
    PROXIMA_CHECK(K >= 1, DimensionError, "GmmModel: no components (weights is empty)");
    PROXIMA_CHECK(means.size() == K && covariances.size() == K, DimensionError,
                  "GmmModel: " << K << " weights, " << means.size() << " means and " << covariances.size()
                               << " covariances; expected as many of each");
    // "name[k]" (built only for a message)
    auto at = [](const char* name, std::size_t k) {
      return std::string(name) + "[" + std::to_string(k) + "]";
    };
    S sum(0);
    for (std::size_t k = 0; k < K; ++k) {
      PROXIMA_CHECK_FIELD(isfinite(scalar_value(weights[k])) && weights[k] > S(0), at("weights", k),
                          "expected a finite number > 0, got " << scalar_value(weights[k]));
      sum += weights[k];
    }
    PROXIMA_CHECK_FIELD(abs(scalar_value(sum) - 1.0) <= 1e-6, "weights",
                        "the weights sum to " << scalar_value(sum) << ", expected 1 (within 1e-6)");
    components_.resize(K);
    for (std::size_t k = 0; k < K; ++k) {
      for (int i = 0; i < D; ++i)
        PROXIMA_CHECK_FIELD(isfinite(scalar_value(means[k](i))),
                            at("means", k) + "[" + std::to_string(i) + "]",
                            "expected a finite number, got " << scalar_value(means[k](i)));
      const Mat& C = covariances[k];
      double scale = 0.0;
      for (int i = 0; i < D; ++i)
        for (int j = 0; j < D; ++j) {
          PROXIMA_CHECK_FIELD(isfinite(scalar_value(C(i, j))),
                              at("covariances", k) + "[" + std::to_string(i) + "][" + std::to_string(j) + "]",
                              "expected a finite number, got " << scalar_value(C(i, j)));
          scale = max(scale, abs(scalar_value(C(i, j))));
        }
      for (int i = 0; i < D; ++i)
        for (int j = i + 1; j < D; ++j)
          PROXIMA_CHECK_FIELD(
              abs(scalar_value(C(i, j)) - scalar_value(C(j, i))) <= 1e-9 * scale, at("covariances", k),
              "not symmetric: entry (" << i << ", " << j << ") = " << scalar_value(C(i, j)) << ", entry ("
                                       << j << ", " << i << ") = " << scalar_value(C(j, i)));
      Component& c = components_[std::size_t(k)];
      c.weight = weights[k];
      c.mean = means[k];
      c.covariance = S(0.5) * (C + C.transpose());
      PROXIMA_CHECK_FIELD(
          set_derived(c), at("covariances", k),
          "not positive definite (smallest eigenvalue " << detail::smallest_eigenvalue(C) << ")");
    }
    build_chunks();
  }

  Index num_components() const { return Index(components_.size()); }
  const std::vector<Component>& components() const { return components_; }
  const Component& component(Index k) const { return components_[std::size_t(k)]; }
  const std::vector<Chunk>& chunks() const { return chunks_; }

  std::vector<S> weights() const {
    std::vector<S> w;
    for (const auto& c : components_) w.push_back(c.weight);
    return w;
  }
  std::vector<Vec> means() const {
    std::vector<Vec> m;
    for (const auto& c : components_) m.push_back(c.mean);
    return m;
  }
  std::vector<Mat> covariances() const {
    std::vector<Mat> m;
    for (const auto& c : components_) m.push_back(c.covariance);
    return m;
  }

  /// Mean of the mixture, sum_k w_k mu_k.
  Vec mixture_mean() const {
    Vec m = Vec::Zero();
    for (const auto& c : components_) m += c.weight * c.mean;
    return m;
  }
  /// Covariance of the mixture, sum_k w_k (Sigma_k + mu_k mu_k^T) - mean mean^T.
  Mat mixture_covariance() const {
    const Vec m = mixture_mean();
    Mat C = Mat::Zero();
    for (const auto& c : components_)
      C += c.weight * (c.covariance + (c.mean - m) * (c.mean - m).transpose());
    return C;
  }

  /// The same mixture for another scalar type. Every stored quantity, the derived ones included, is
  /// converted from S (no refactorisation in T, so that AD types need no Cholesky).
  template <class T>
  GmmModel<T, D> cast() const {
    GmmModel<T, D> out;
    out.components_.resize(components_.size());
    for (std::size_t k = 0; k < components_.size(); ++k) {
      const Component& c = components_[k];
      auto& o = out.components_[k];
      o.weight = T(c.weight);
      o.mean = c.mean.template cast<T>();
      o.covariance = c.covariance.template cast<T>();
      o.chol = c.chol.template cast<T>();
      o.precision = c.precision.template cast<T>();
      o.log_det_covariance = T(c.log_det_covariance);
      o.log_coefficient = T(c.log_coefficient);
    }
    out.build_chunks();
    return out;
  }

 private:
  template <class, int>
  friend class GmmModel;

  static bool set_derived(Component& c) {
    using std::log;
    if (!detail::cholesky_log_det(c.covariance, c.chol, c.log_det_covariance)) return false;
    const Mat Linv = c.chol.template triangularView<Eigen::Lower>().solve(Mat::Identity());
    c.precision = Linv.transpose() * Linv;
    c.precision = (S(0.5) * (c.precision + c.precision.transpose())).eval();
    c.log_coefficient =
        log(c.weight) - S(0.5) * S(D) * detail::log_two_pi<S>() - S(0.5) * c.log_det_covariance;
    return true;
  }

  void build_chunks() {
    const Index K = num_components();
    const Index nc = (K + kGmmChunk - 1) / kGmmChunk;
    chunks_.resize(std::size_t(nc));
    for (Index b = 0; b < nc; ++b) {
      Chunk& ch = chunks_[std::size_t(b)];
      ch.mean.setZero();
      ch.precision.setZero();
      ch.log_coefficient.setConstant(S(-1e30));  // padding: finite (no inf - inf), clamped, masked out
      ch.mask.setZero();
      for (int s = 0; s < kGmmChunk; ++s) {
        const Index k = b * kGmmChunk + s;
        if (k >= K) break;
        const Component& c = components_[std::size_t(k)];
        for (int i = 0; i < D; ++i) {
          ch.mean(i, s) = c.mean(i);
          for (int j = i; j < D; ++j) ch.precision(detail::sym_index(D, i, j), s) = c.precision(i, j);
        }
        ch.log_coefficient(s) = c.log_coefficient;
        ch.mask(s) = S(1);
      }
    }
  }

  std::vector<Component> components_;
  std::vector<Chunk> chunks_;
};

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

}  // namespace detail

/// log p(x). Also leaves the responsibilities in data (data.responsibility(k)). Allocates nothing.
template <class S, int D, class Dx>
S log_pdf(const GmmModel<S, D>& model, GmmData<S, D>& data, const Eigen::MatrixBase<Dx>& x) {
  detail::check_point_size(x, D, "log_pdf");
  detail::check_gmm_data(model, data, "log_pdf");
  return detail::gmm_evaluate<0>(model, data, x);
}

/// log p(x) and dlogp_dx = d log p / dx (also in data.dlogp_dx).
template <class S, int D, class Dx>
S log_pdf_gradient(const GmmModel<S, D>& model, GmmData<S, D>& data, const Eigen::MatrixBase<Dx>& x,
                   Eigen::Ref<typename GmmModel<S, D>::Vec> dlogp_dx) {
  detail::check_point_size(x, D, "log_pdf_gradient");
  detail::check_gmm_data(model, data, "log_pdf_gradient");
  const S lp = detail::gmm_evaluate<1>(model, data, x);
  dlogp_dx = data.dlogp_dx;
  return lp;
}

/// log p(x), its gradient and its Hessian d2logp_dx2 (also in data.dlogp_dx, data.d2logp_dx2).
template <class S, int D, class Dx>
S log_pdf_hessian(const GmmModel<S, D>& model, GmmData<S, D>& data, const Eigen::MatrixBase<Dx>& x,
                  Eigen::Ref<typename GmmModel<S, D>::Vec> dlogp_dx,
                  Eigen::Ref<typename GmmModel<S, D>::Mat> d2logp_dx2) {
  detail::check_point_size(x, D, "log_pdf_hessian");
  detail::check_gmm_data(model, data, "log_pdf_hessian");
  const S lp = detail::gmm_evaluate<2>(model, data, x);
  dlogp_dx = data.dlogp_dx;
  d2logp_dx2 = data.d2logp_dx2;
  return lp;
}

/// The OCP cost -log p(x) and its gradient dcost_dx = -d log p / dx.
template <class S, int D, class Dx>
S neg_log_pdf_gradient(const GmmModel<S, D>& model, GmmData<S, D>& data, const Eigen::MatrixBase<Dx>& x,
                       Eigen::Ref<typename GmmModel<S, D>::Vec> dcost_dx) {
  detail::check_point_size(x, D, "neg_log_pdf_gradient");
  detail::check_gmm_data(model, data, "neg_log_pdf_gradient");
  const S lp = detail::gmm_evaluate<1>(model, data, x);
  dcost_dx = -data.dlogp_dx;
  return -lp;
}

/// -log p(x), its gradient and its exact Hessian d2cost_dx2 = -d2 log p / dx2 (indefinite in general).
template <class S, int D, class Dx>
S neg_log_pdf_hessian(const GmmModel<S, D>& model, GmmData<S, D>& data, const Eigen::MatrixBase<Dx>& x,
                      Eigen::Ref<typename GmmModel<S, D>::Vec> dcost_dx,
                      Eigen::Ref<typename GmmModel<S, D>::Mat> d2cost_dx2) {
  detail::check_point_size(x, D, "neg_log_pdf_hessian");
  detail::check_gmm_data(model, data, "neg_log_pdf_hessian");
  const S lp = detail::gmm_evaluate<2>(model, data, x);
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
  detail::check_point_size(x, D, "neg_log_pdf_gauss_newton");
  detail::check_gmm_data(model, data, "neg_log_pdf_gauss_newton");
  const S lp = detail::gmm_evaluate<1>(model, data, x);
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

/// n points drawn from the mixture (D x n): a component by its weight, then mu + L z, z ~ N(0, I).
template <class S, int D>
Eigen::Matrix<S, D, Eigen::Dynamic> draw(const GmmModel<S, D>& model, Rng& rng, Index n) {
  PROXIMA_CHECK(model.num_components() >= 1, ValueError, "draw: the mixture has no components");
  PROXIMA_CHECK(n >= 0, ValueError, "draw: n = " << n << ", expected >= 0");
  Eigen::Matrix<S, D, Eigen::Dynamic> X(D, n);
  std::vector<double> cumulative;
  double acc = 0.0;
  for (const auto& c : model.components()) cumulative.push_back(acc += double(c.weight));
  for (Index m = 0; m < n; ++m) {
    const double u = rng.uniform() * acc;
    std::size_t k = 0;
    while (k + 1 < cumulative.size() && cumulative[k] <= u) ++k;
    const auto& c = model.components()[k];
    Eigen::Matrix<S, D, 1> z;
    for (int i = 0; i < D; ++i) z(i) = S(rng.normal());
    X.col(m) = c.mean + c.chol.template triangularView<Eigen::Lower>() * z;
  }
  return X;
}

using GmmModel3d = GmmModel<double, 3>;
using GmmData3d = GmmData<double, 3>;

}  // namespace proxima

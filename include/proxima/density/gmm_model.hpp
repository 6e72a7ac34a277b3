// proxima/density/gmm_model.hpp: a full-covariance Gaussian mixture in dimension D, its components
// with the quantities derived from their covariances, and draws from it.
//
// clang-format off
//   p(x)    = sum_k w_k N(x; mu_k, Sigma_k),   N(x; mu, Sigma) = exp(-m/2) / sqrt((2 pi)^D |Sigma|),
//             m = (x - mu)^T Sigma^-1 (x - mu)
//   Sigma_k = L_k L_k^T                        (Cholesky factor, chol)
//   P_k     = Sigma_k^-1                       (precision)
//   c_k     = log w_k - D/2 log(2 pi) - 1/2 log|Sigma_k|            (log_coefficient)
//   draw:     k with probability w_k, then x = mu_k + L_k z,  z ~ N(0, I)
// clang-format on
//
// GmmModel<S, D> holds the components (weights, means, covariances, and the derived Cholesky factors,
// precisions and log-coefficients) and never changes. K is a run-time number; for evaluation
// (density/gmm_evaluation.hpp) the components are also stored "structure of arrays" in chunks of
// kGmmChunk (8) components with the chunk dimension contiguous, so that one point against 8 components
// is a handful of SIMD instructions; the last chunk is padded with masked components (zero precision,
// multiplied by 0), which contribute exactly 0 to every sum.
// Templated on the scalar S (double, float, Eigen::AutoDiffScalar; `using std::log;` for ADL).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>
#include <vector>

#include "proxima/core/config.hpp"
#include "proxima/core/exception.hpp"
#include "proxima/core/fwd.hpp"
#include "proxima/core/random.hpp"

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

}  // namespace proxima

// proxima/density/kde.hpp: isotropic Gaussian kernel density estimate of a point cloud in dimension D.
//
//   p(x) = (1/N) sum_n N(x; x_n, h^2 I)
//   log p(x) = -log N - D/2 log(2 pi h^2) + lse_n ( -|x - x_n|^2 / (2 h^2) )
//   d log p / dx = sum_n w_n (x_n - x) / h^2,     w_n = exp(-|x - x_n|^2 / (2 h^2)) / sum_m (same)
//
// The log-sum-exp is shifted by the nearest sample (two passes: squared distances into a buffer and
// their minimum, then the sum of exponentials), so that log p is finite and accurate at any distance.
// Bandwidth rules on the spread sigma = sqrt(trace(Cov) / D) of the samples (the root mean of the
// per-axis variances: the kernel is isotropic, so one scale):
//   Scott:      h = sigma * N^(-1/(D+4))
//   Silverman:  h = sigma * (4 / ((D + 2) N))^(1/(D+4))
// Drawing: pick a sample uniformly, add h z with z ~ N(0, I).
//
// KdeModel<S, D> stores the samples as N x D (each coordinate contiguous, so that the distance pass
// and the exponentials vectorise over the samples) and never changes; KdeData<S, D> holds the N-sized
// buffer, sized once: evaluation allocates nothing. One exponential per sample per query.
//
// For double, evaluation is one fused pass over the samples in blocks of 8 lanes (distances, the
// branch-free exponential of density/fast_exp.hpp, and 8 partial sums added in a fixed order at the end,
// so the result does not depend on the SIMD width), unshifted: exp(-|x - x_n|^2 / (2 h^2)) directly.
// It is accepted when the sum is >= sqrt(DBL_MIN) = 1.5e-154 (the query is within ~26 h of a sample);
// otherwise the shifted two-pass evaluation above runs (far queries). Other scalar types always take
// the shifted Eigen path.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <type_traits>

#include "proxima/core/config.hpp"
#include "proxima/core/exception.hpp"
#include "proxima/core/fwd.hpp"
#include "proxima/core/random.hpp"
#include "proxima/density/fast_exp.hpp"

namespace proxima {

enum class BandwidthRule { Scott, Silverman };

inline const char* to_string(BandwidthRule r) {
  return r == BandwidthRule::Scott ? "scott" : "silverman";
}

/// Parses "scott" or "silverman"; throws ValueError otherwise.
inline BandwidthRule bandwidth_rule_from_string(const std::string& s) {
  if (s == "scott") return BandwidthRule::Scott;
  if (s == "silverman") return BandwidthRule::Silverman;
  PROXIMA_THROW(ValueError, "unknown bandwidth rule '" << s << "', expected scott or silverman");
}

namespace detail {

template <class S, class DX>
void check_samples(const Eigen::MatrixBase<DX>& X, int D, const char* where) {
  using std::isfinite;
  PROXIMA_CHECK(X.rows() == D, DimensionError,
                where << ": the samples have " << X.rows() << " rows, expected " << D);
  PROXIMA_CHECK(X.cols() >= 1, ValueError, where << ": no samples (the matrix has 0 columns)");
  for (Index n = 0; n < X.cols(); ++n)
    for (int i = 0; i < D; ++i)
      PROXIMA_CHECK(
          isfinite(X(i, n)), ValueError,
          where << ": sample " << n << " has a non-finite coordinate " << i << " (" << X(i, n) << ")");
}

}  // namespace detail

template <class S, int D>
class KdeModel {
 public:
  using Scalar = S;
  static constexpr int dim = D;
  using Vec = Eigen::Matrix<S, D, 1>;
  using Points = Eigen::Matrix<S, Eigen::Dynamic, D>;  ///< N x D, column-major
  using VecN = Eigen::Matrix<S, Eigen::Dynamic, 1>;

  /// Samples as columns of X (D x N), bandwidth by a rule. Throws ValueError for no samples, a
  /// non-finite coordinate, or samples with zero spread.
  template <class DX>
  explicit KdeModel(const Eigen::MatrixBase<DX>& X, BandwidthRule rule = BandwidthRule::Scott)
      : KdeModel(X, bandwidth_from_rule(X, rule), 0) {}

  /// Samples as columns of X (D x N), bandwidth h > 0 given.
  template <class DX>
  KdeModel(const Eigen::MatrixBase<DX>& X, S bandwidth) : KdeModel(X, bandwidth, 0) {}

  /// sigma = sqrt(trace(Cov) / D) times the rule's factor (see the header comment).
  template <class DX>
  static S bandwidth_from_rule(const Eigen::MatrixBase<DX>& X, BandwidthRule rule) {
    using std::pow;
    using std::sqrt;
    detail::check_samples<S>(X, D, "KdeModel");
    const Index N = X.cols();
    const Vec mean = X.rowwise().mean();
    S var(0);
    for (Index n = 0; n < N; ++n) var += (X.col(n) - mean).squaredNorm();
    var /= S(N > 1 ? N - 1 : 1) * S(D);
    const S sigma = sqrt(var);
    PROXIMA_CHECK(sigma > S(0), ValueError,
                  "KdeModel: the " << N << " samples have zero spread; give the bandwidth explicitly");
    const S e = S(-1) / S(D + 4);
    if (rule == BandwidthRule::Scott) return sigma * pow(S(N), e);
    return sigma * pow(S(D + 2) * S(N) / S(4), e);
  }

  Index size() const { return points_.rows(); }
  /// The samples padded to a multiple of 8 rows (copies of sample 0), and the mask (1 for a sample,
  /// 0 for padding), for the blocked evaluation.
  const Points& padded_points() const { return padded_; }
  const Eigen::Array<S, Eigen::Dynamic, 1>& padding_mask() const { return mask_; }
  S bandwidth() const { return h_; }
  /// The samples, N x D.
  const Points& points() const { return points_; }
  /// -log N - D/2 log(2 pi h^2).
  S log_normalizer() const { return log_norm_; }
  /// 1 / (2 h^2).
  S inv_two_h2() const { return inv_two_h2_; }

 private:
  template <class DX>
  KdeModel(const Eigen::MatrixBase<DX>& X, S bandwidth, int) {
    using std::isfinite;
    using std::log;
    detail::check_samples<S>(X, D, "KdeModel");
    PROXIMA_CHECK(isfinite(bandwidth) && bandwidth > S(0), ValueError,
                  "KdeModel: bandwidth " << bandwidth << ", expected a finite number > 0");
    points_ = X.transpose();
    const Index N = points_.rows();
    const Index Np = (N + 7) / 8 * 8;
    padded_.resize(Np, D);
    mask_.setZero(Np);
    padded_.topRows(N) = points_;
    for (Index n = N; n < Np; ++n) padded_.row(n) = points_.row(0);
    mask_.head(N).setOnes();
    h_ = bandwidth;
    inv_two_h2_ = S(1) / (S(2) * h_ * h_);
    log_norm_ = -log(S(X.cols())) - S(0.5) * S(D) * log(S(kTwoPi) * h_ * h_);
  }

  Points points_;
  Points padded_;
  Eigen::Array<S, Eigen::Dynamic, 1> mask_;
  S h_ = S(1);
  S inv_two_h2_ = S(0.5);
  S log_norm_ = S(0);
};

/// The N-sized buffer of one evaluation thread.
template <class S, int D>
struct KdeData {
  Eigen::Array<S, Eigen::Dynamic, 1> buffer;  ///< squared distances, then kernel weights
  Eigen::Matrix<S, D, 1> dlogp_dx = Eigen::Matrix<S, D, 1>::Zero();
  explicit KdeData(const KdeModel<S, D>& model) : buffer(model.size()) { buffer.setZero(); }
};

namespace detail {

/// sum_n mask_n exp(max((shift - |x - x_n|^2) c, kExpClamp)) and, with Grad, sum_n (same) (x_n - x) into g,
/// over the padded samples (a multiple of 8), in blocks of 64: simple loops the compiler vectorises,
/// accumulated into 8 partial sums (lane j takes the samples n = j mod 8), folded in a fixed order.
template <int D, bool Grad>
double kde_blocked_sum(const Eigen::Matrix<double, Eigen::Dynamic, D>& P, const Eigen::ArrayXd& mask,
                       const double* x, double c, double shift, double* g) {
  constexpr Index B = 64;
  const Index Np = P.rows();
  const double* col[D];
  for (int i = 0; i < D; ++i) col[i] = P.col(i).data();
  const double* m = mask.data();
  double acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  double gacc[D][8];
  for (int i = 0; i < D; ++i)
    for (int j = 0; j < 8; ++j) gacc[i][j] = 0.0;
  alignas(64) double w[B];
  for (Index n0 = 0; n0 < Np; n0 += B) {
    const Index len = Np - n0 < B ? Np - n0 : B;
    for (Index k = 0; k < len; ++k) {
      double d2 = 0.0;
#pragma GCC unroll 8
      for (int i = 0; i < D; ++i) {
        const double d = col[i][n0 + k] - x[i];
        d2 += d * d;
      }
      w[k] = std::max((shift - d2) * c, kExpClamp);
    }
    for (Index k = 0; k < len; ++k) w[k] = exp_reduced(w[k]) * m[n0 + k];
    for (Index b = 0; b < len; b += 8)
      for (int j = 0; j < 8; ++j) acc[j] += w[b + j];
    if constexpr (Grad) {
      for (int i = 0; i < D; ++i)
        for (Index b = 0; b < len; b += 8)
          for (int j = 0; j < 8; ++j) gacc[i][j] += w[b + j] * (col[i][n0 + b + j] - x[i]);
    }
  }
  auto fold = [](const double* a) {
    return ((a[0] + a[1]) + (a[2] + a[3])) + ((a[4] + a[5]) + (a[6] + a[7]));
  };
  if constexpr (Grad)
    for (int i = 0; i < D; ++i) g[i] = fold(gacc[i]);
  return fold(acc);
}

template <class S, int D, class Dx>
S kde_evaluate_double(const KdeModel<S, D>& model, KdeData<S, D>& data, const Eigen::MatrixBase<Dx>& x,
                      bool gradient) {
  using std::log;
  double xv[D], g[D];
  for (int i = 0; i < D; ++i) xv[i] = x(i);
  const double c = model.inv_two_h2();
  const auto& P = model.padded_points();
  double sum = gradient ? kde_blocked_sum<D, true>(P, model.padding_mask(), xv, c, 0.0, g)
                        : kde_blocked_sum<D, false>(P, model.padding_mask(), xv, c, 0.0, g);
  double shift = 0.0;
  if (!(sum >= unshifted_floor<double>())) {
    // Far query: shift by the nearest sample.
    auto& d2 = data.buffer;
    const auto& Q = model.points();
    d2 = (Q.col(0).array() - xv[0]).square();
    for (int i = 1; i < D; ++i) d2 += (Q.col(i).array() - xv[i]).square();
    shift = d2.minCoeff();
    sum = gradient ? kde_blocked_sum<D, true>(P, model.padding_mask(), xv, c, shift, g)
                   : kde_blocked_sum<D, false>(P, model.padding_mask(), xv, c, shift, g);
  }
  if (gradient) {
    const double scale = 2.0 * c / sum;  // 1 / (h^2 sum)
    for (int i = 0; i < D; ++i) data.dlogp_dx(i) = scale * g[i];
  }
  return model.log_normalizer() - shift * c + log(sum);
}

template <class S, int D, class Dx>
S kde_evaluate(const KdeModel<S, D>& model, KdeData<S, D>& data, const Eigen::MatrixBase<Dx>& x,
               bool gradient) {
  using std::log;
  PROXIMA_CHECK(x.size() == D, DimensionError, "KDE log_pdf: x has size " << x.size() << ", expected " << D);
  PROXIMA_CHECK(
      data.buffer.size() == model.size(), DimensionError,
      "KDE log_pdf: KdeData built for " << data.buffer.size() << " samples, the model has " << model.size());
  if constexpr (std::is_same<S, double>::value) return kde_evaluate_double(model, data, x, gradient);
  const auto& P = model.points();
  auto& d2 = data.buffer;
  d2 = (P.col(0).array() - x(0)).square();
  for (int i = 1; i < D; ++i) d2 += (P.col(i).array() - x(i)).square();
  const S dmin = d2.minCoeff();
  const S c = model.inv_two_h2();
  // exp(-(d2 - dmin) / (2 h^2)) in (0, 1], the nearest sample giving 1; arguments clamped (-600 for
  // double, -70 for float; see fast_exp.hpp) so that no operation is on subnormal numbers.
  const S clamp = S(exp_clamp<S>());
  if (!gradient) {
    const S sum = ((dmin - d2) * c).max(clamp).exp().sum();
    return model.log_normalizer() - dmin * c + log(sum);
  }
  d2 = ((dmin - d2) * c).max(clamp).exp();
  const S sum = d2.sum();
  const S scale = S(2) * c / sum;  // 1 / (h^2 sum)
  for (int i = 0; i < D; ++i) data.dlogp_dx(i) = scale * ((P.col(i).array() - x(i)) * d2).sum();
  return model.log_normalizer() - dmin * c + log(sum);
}

}  // namespace detail

/// log p(x). Allocates nothing.
template <class S, int D, class Dx>
S log_pdf(const KdeModel<S, D>& model, KdeData<S, D>& data, const Eigen::MatrixBase<Dx>& x) {
  return detail::kde_evaluate(model, data, x, false);
}

/// log p(x) and its gradient (also in data.dlogp_dx).
template <class S, int D, class Dx>
S log_pdf_gradient(const KdeModel<S, D>& model, KdeData<S, D>& data, const Eigen::MatrixBase<Dx>& x,
                   Eigen::Ref<typename KdeModel<S, D>::Vec> dlogp_dx) {
  const S lp = detail::kde_evaluate(model, data, x, true);
  dlogp_dx = data.dlogp_dx;
  return lp;
}

/// log p at each column of X (D x M) into out (size M). Allocates nothing.
template <class S, int D, class DX>
void log_pdf(const KdeModel<S, D>& model, KdeData<S, D>& data, const Eigen::MatrixBase<DX>& X,
             Eigen::Ref<typename KdeModel<S, D>::VecN> out) {
  PROXIMA_CHECK(X.rows() == D, DimensionError, "KDE log_pdf: X has " << X.rows() << " rows, expected " << D);
  PROXIMA_CHECK(out.size() == X.cols(), DimensionError,
                "KDE log_pdf: out has size " << out.size() << ", expected X.cols() = " << X.cols());
  for (Index m = 0; m < X.cols(); ++m) out(m) = detail::kde_evaluate(model, data, X.col(m), false);
}

/// n points drawn from the KDE (D x n): a sample chosen uniformly, plus h z, z ~ N(0, I).
template <class S, int D>
Eigen::Matrix<S, D, Eigen::Dynamic> draw(const KdeModel<S, D>& model, Rng& rng, Index n) {
  PROXIMA_CHECK(n >= 0, ValueError, "KDE draw: n = " << n << ", expected >= 0");
  Eigen::Matrix<S, D, Eigen::Dynamic> X(D, n);
  const S h = model.bandwidth();
  for (Index m = 0; m < n; ++m) {
    const Index k = Index(rng.index(std::uint64_t(model.size())));
    for (int i = 0; i < D; ++i) X(i, m) = model.points()(k, i) + h * S(rng.normal());
  }
  return X;
}

using KdeModel3d = KdeModel<double, 3>;
using KdeData3d = KdeData<double, 3>;

}  // namespace proxima

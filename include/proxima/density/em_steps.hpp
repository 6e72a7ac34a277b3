// proxima/density/em_steps.hpp: the E-step and the M-step of expectation-maximisation for a
// Gaussian mixture (density/em.hpp runs them), on a workspace sized once.
//
// Data x_1..x_N in R^D, K components. Each EM iteration t, from parameters theta_t = (w_k, mu_k, Sigma_k):
// clang-format off
//   E-step  l_nk = log w_k + log N(x_n; mu_k, Sigma_k)
//           L(theta_t) = (1/N) sum_n lse_k l_nk                                    (mean log-likelihood)
//           r_nk = exp(l_nk - lse_k l_nk)                                          (responsibilities)
//   M-step  N_k = sum_n r_nk,  w_k = N_k / N,  mu_k = sum_n r_nk x_n / N_k,
//           Sigma_k = sum_n r_nk (x_n - mu_k)(x_n - mu_k)^T / N_k   (two passes: centred, no cancellation)
//           then the covariance floor: eigenvalues of Sigma_k below `covariance_floor` are raised to it
//           (Sigma_k = V max(Lambda, floor) V^T).
// clang-format on
// The floor only acts on (nearly) degenerate components; when it does not act, the M-step is the exact
// maximiser and L(theta_{t+1}) >= L(theta_t). A component that loses all its points (N_k <= 10 eps N)
// keeps its mean and covariance with weight 10 eps (renormalised).
//
// Vectorisation: the data is stored N x D (each coordinate contiguous) and the E-step works component
// by component over all the points (Mahalanobis distances through the inverse Cholesky factor, a
// vectorised exponential), writing an N x K matrix that then holds the responsibilities. No allocation
// per iteration: every buffer lives in the workspace of a restart.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <type_traits>
#include <vector>

#include "proxima/core/fwd.hpp"
#include "proxima/density/fast_exp.hpp"
#include "proxima/density/gmm_model.hpp"

namespace proxima {
namespace detail {

template <class S, int D>
struct EmWorkspace {
  using Vec = Eigen::Matrix<S, D, 1>;
  using Mat = Eigen::Matrix<S, D, D>;
  Index N = 0, K = 0;
  Eigen::Matrix<S, Eigen::Dynamic, D> X;                 // N x D
  Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> R;    // N x K: log-terms, then responsibilities
  Eigen::Array<S, Eigen::Dynamic, 1> neg_max, sum, tmp;  // per point
  Eigen::Array<int, Eigen::Dynamic, 1> label;
  std::vector<S> nk, weights, log_coefficient;
  std::vector<Vec> means, offsets;         // offsets b_k = U_k mu_k
  std::vector<Mat> covariances, inv_chol;  // U_k = L_k^-1 (lower), Sigma_k = L_k L_k^T
  int floored = 0;                         ///< covariance floor activations

  template <class DX>
  EmWorkspace(const Eigen::MatrixBase<DX>& data, Index k)
      : N(data.cols()),
        K(k),
        X(data.transpose()),
        R(data.cols(), k),
        neg_max(data.cols()),
        sum(data.cols()),
        tmp(data.cols()),
        label(data.cols()),
        nk(std::size_t(k)),
        weights(std::size_t(k)),
        log_coefficient(std::size_t(k)),
        means(std::size_t(k)),
        offsets(std::size_t(k)),
        covariances(std::size_t(k)),
        inv_chol(std::size_t(k)) {}
};

/// Cholesky factors, offsets and log-coefficients from the weights, means and covariances.
template <class S, int D>
bool em_prepare(EmWorkspace<S, D>& w) {
  using Mat = typename EmWorkspace<S, D>::Mat;
  using std::isfinite;
  using std::log;
  for (Index k = 0; k < w.K; ++k) {
    const std::size_t kk = std::size_t(k);
    Mat L;
    S log_det;
    if (!cholesky_log_det(w.covariances[kk], L, log_det)) return false;
    w.inv_chol[kk] = L.template triangularView<Eigen::Lower>().solve(Mat::Identity());
    w.offsets[kk] = w.inv_chol[kk] * w.means[kk];
    w.log_coefficient[kk] = log(w.weights[kk]) - S(0.5) * S(D) * log_two_pi<S>() - S(0.5) * log_det;
    if (!isfinite(w.log_coefficient[kk])) return false;
  }
  return true;
}

/// E-step: R := responsibilities; returns the mean log-likelihood of the current parameters.
template <class S, int D>
S em_e_step(EmWorkspace<S, D>& w) {
  const Index K = w.K;
  for (Index k = 0; k < K; ++k) {
    const auto& U = w.inv_chol[std::size_t(k)];
    const auto& b = w.offsets[std::size_t(k)];
    const S lc = w.log_coefficient[std::size_t(k)];
    auto col = w.R.col(k).array();
    if constexpr (D == 3) {
      const auto x0 = w.X.col(0).array();
      const auto x1 = w.X.col(1).array();
      const auto x2 = w.X.col(2).array();
      col = lc - S(0.5) * ((U(0, 0) * x0 - b(0)).square() + (U(1, 0) * x0 + U(1, 1) * x1 - b(1)).square() +
                           (U(2, 0) * x0 + U(2, 1) * x1 + U(2, 2) * x2 - b(2)).square());
    } else {
      col.setZero();
      for (int j = 0; j < D; ++j) {
        w.tmp = U(j, 0) * w.X.col(0).array() - b(j);
        for (int i = 1; i <= j; ++i) w.tmp += U(j, i) * w.X.col(i).array();
        col += w.tmp.square();
      }
      col = lc - S(0.5) * col;
    }
  }
  w.neg_max = -w.R.col(0).array();
  for (Index k = 1; k < K; ++k) w.neg_max = w.neg_max.min(-w.R.col(k).array());
  w.sum.setZero();
  for (Index k = 0; k < K; ++k) {
    auto col = w.R.col(k).array();
    if constexpr (std::is_same<S, double>::value) {
      exp_clamped_in_place(w.R.col(k).data(), w.neg_max.data(), long(w.N));
    } else {
      col = (col + w.neg_max).max(S(exp_clamp<S>())).exp();
    }
    w.sum += col;
  }
  const S mean_ll = (w.sum.log() - w.neg_max).mean();
  w.tmp = w.sum.inverse();
  for (Index k = 0; k < K; ++k) w.R.col(k).array() *= w.tmp;
  return mean_ll;
}

/// Raises the eigenvalues of C below `floor` to it; true if it did.
template <class S, int D>
bool floor_covariance(Eigen::Matrix<S, D, D>& C, S floor) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<S, D, D>> es(C);
  if (es.info() != Eigen::Success) return false;
  if (!(es.eigenvalues().minCoeff() < floor)) return false;
  const Eigen::Matrix<S, D, 1> lam = es.eigenvalues().cwiseMax(floor);
  C = es.eigenvectors() * lam.asDiagonal() * es.eigenvectors().transpose();
  C = (S(0.5) * (C + C.transpose())).eval();
  return true;
}

/// M-step from the responsibilities in R.
template <class S, int D>
void em_m_step(EmWorkspace<S, D>& w, S floor) {
  using Vec = typename EmWorkspace<S, D>::Vec;
  using Mat = typename EmWorkspace<S, D>::Mat;
  const S dead = S(10) * Eigen::NumTraits<S>::epsilon() * S(w.N);
  S total(0);
  for (Index k = 0; k < w.K; ++k) {
    const std::size_t kk = std::size_t(k);
    const auto r = w.R.col(k).array();
    const S nk = r.sum();
    if (!(nk > dead)) {  // an empty component keeps its mean and covariance
      w.nk[kk] = dead;
      total += dead;
      continue;
    }
    Vec mu;
    for (int i = 0; i < D; ++i) mu(i) = (r * w.X.col(i).array()).sum() / nk;
    Mat C;
    for (int i = 0; i < D; ++i)
      for (int j = i; j < D; ++j) {
        C(i, j) = (r * (w.X.col(i).array() - mu(i)) * (w.X.col(j).array() - mu(j))).sum() / nk;
        C(j, i) = C(i, j);
      }
    if (floor_covariance(C, floor)) ++w.floored;
    w.means[kk] = mu;
    w.covariances[kk] = C;
    w.nk[kk] = nk;
    total += nk;
  }
  for (Index k = 0; k < w.K; ++k) w.weights[std::size_t(k)] = w.nk[std::size_t(k)] / total;
}

}  // namespace detail
}  // namespace proxima

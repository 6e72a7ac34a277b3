// proxima/density/em.hpp: maximum-likelihood Gaussian mixture by expectation-maximisation.
//
// Data x_1..x_N in R^D, K components. Each EM iteration t, from parameters theta_t = (w_k, mu_k, Sigma_k):
//   E-step  l_nk = log w_k + log N(x_n; mu_k, Sigma_k),  L(theta_t) = (1/N) sum_n lse_k l_nk   (mean
//   log-likelihood)
//           r_nk = exp(l_nk - lse_k l_nk)                                             (responsibilities)
//   M-step  N_k = sum_n r_nk,  w_k = N_k / N,  mu_k = sum_n r_nk x_n / N_k,
//           Sigma_k = sum_n r_nk (x_n - mu_k)(x_n - mu_k)^T / N_k   (two passes: centred, no cancellation)
//           then the covariance floor: eigenvalues of Sigma_k below `covariance_floor` are raised to it
//           (Sigma_k = V max(Lambda, floor) V^T). The floor only acts on (nearly) degenerate components;
//           when it does not act, the M-step is the exact maximiser and L(theta_{t+1}) >= L(theta_t).
// It stops when L(theta_t) - L(theta_{t-1}) < tolerance (Converged), at max_iterations M-steps
// (IterationLimit), or on a non-finite L (NumericalFailure, with the last finite parameters). The returned
// model is the one whose mean log-likelihood is reported (no M-step after the last E-step).
//
// Initialisation: k-means++ seeding (Arthur & Vassilvitskii 2007: the first centre uniform, each next
// one drawn with probability proportional to the squared distance to the nearest centre chosen), a few
// Lloyd iterations, then one M-step from the hard assignment. A component that loses all its points
// (N_k <= 10 eps N) keeps its mean and covariance with weight 10 eps (renormalised). `restarts`
// initialisations (restart i draws from Rng(seed, i)) run independently, in parallel on `threads`
// threads; the best final log-likelihood is kept (ties: the lowest restart). Deterministic per seed,
// whatever the number of threads.
//
// Vectorisation: the data is stored N x D (each coordinate contiguous) and the E-step works component
// by component over all the points (Mahalanobis distances through the inverse Cholesky factor, a
// vectorised exponential), writing an N x K matrix that then holds the responsibilities. No allocation
// per iteration: every buffer lives in the workspace of a restart.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

#include "proxima/core/exception.hpp"
#include "proxima/core/fwd.hpp"
#include "proxima/core/random.hpp"
#include "proxima/core/status.hpp"
#include "proxima/core/thread_pool.hpp"
#include "proxima/density/fast_exp.hpp"
#include "proxima/density/gmm.hpp"

namespace proxima {

struct EmOptions {
  int components = 1;              ///< K >= 1 (and <= N)
  int max_iterations = 1000;       ///< cap on the M-steps after the initialisation
  double tolerance = 1e-6;         ///< stop when the mean log-likelihood gains less (nats per sample)
  double covariance_floor = 1e-6;  ///< smallest eigenvalue of a covariance (data units squared; m^2 here)
  int restarts = 1;                ///< initialisations; the best final log-likelihood is kept
  int kmeans_iterations = 10;      ///< Lloyd iterations after the k-means++ seeding
  std::uint64_t seed = 1;
  int threads = 1;  ///< restarts in parallel (0: the hardware's count)
};

template <class S, int D>
struct EmResult {
  GmmModel<S, D> model;
  SolveStatus status = SolveStatus::InvalidProblem;
  int iterations = 0;                      ///< M-steps of the kept restart
  S mean_log_likelihood = S(0);            ///< (1/N) sum_n log p(x_n) of `model`
  std::vector<S> history;                  ///< mean log-likelihood at each E-step of the kept restart
  int restart = 0;                         ///< index of the kept restart
  std::vector<S> restart_log_likelihoods;  ///< final mean log-likelihood of each restart
  std::vector<int> restart_iterations;     ///< M-steps of each restart
  int floor_activations = 0;               ///< times the covariance floor changed a covariance (kept restart)
};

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

/// k-means++ seeding and Lloyd iterations; leaves one-hot responsibilities in R and, for the M-step,
/// the cluster centres as means and the data covariance as covariances (kept by empty clusters).
template <class S, int D>
void em_initialise(EmWorkspace<S, D>& w, Rng& rng, int lloyd_iterations, S floor) {
  using Vec = typename EmWorkspace<S, D>::Vec;
  using Mat = typename EmWorkspace<S, D>::Mat;
  const Index N = w.N, K = w.K;
  std::vector<Vec> centres(static_cast<std::size_t>(K));
  // k-means++: w.tmp holds the squared distance of each point to its nearest centre.
  auto sq_dist = [&](const Vec& c, Eigen::Array<S, Eigen::Dynamic, 1>& out) {
    out = (w.X.col(0).array() - c(0)).square();
    for (int i = 1; i < D; ++i) out += (w.X.col(i).array() - c(i)).square();
  };
  centres[0] = w.X.row(Index(rng.index(std::uint64_t(N)))).transpose();
  sq_dist(centres[0], w.tmp);
  for (Index k = 1; k < K; ++k) {
    const S total = w.tmp.sum();
    Index pick = N - 1;
    if (total > S(0)) {
      const S u = S(rng.uniform()) * total;
      S acc(0);
      Index last_positive = 0;
      for (Index n = 0; n < N; ++n) {
        if (w.tmp(n) > S(0)) last_positive = n;
        acc += w.tmp(n);
        if (acc > u) {
          pick = n;
          break;
        }
        pick = last_positive;
      }
    } else {
      pick = Index(rng.index(std::uint64_t(N)));
    }
    centres[std::size_t(k)] = w.X.row(pick).transpose();
    sq_dist(centres[std::size_t(k)], w.sum);
    w.tmp = w.tmp.min(w.sum);
  }
  // Lloyd: assign each point to its nearest centre (w.tmp: best squared distance so far, w.sum: distance
  // to centre k), move the centres to the means of their points (an empty cluster keeps its centre).
  const std::size_t nk = std::size_t(K);
  std::vector<Vec> sums(nk);
  std::vector<Index> counts(nk);
  Eigen::Array<int, Eigen::Dynamic, 1> previous(N);
  for (int it = 0;; ++it) {
    sq_dist(centres[0], w.tmp);
    w.label.setZero();
    for (Index k = 1; k < K; ++k) {
      sq_dist(centres[std::size_t(k)], w.sum);
      for (Index n = 0; n < N; ++n)
        if (w.sum(n) < w.tmp(n)) {
          w.tmp(n) = w.sum(n);
          w.label(n) = int(k);
        }
    }
    const bool changed = it == 0 || (w.label != previous).any();
    if (!changed || it >= lloyd_iterations) break;
    previous = w.label;
    for (Index k = 0; k < K; ++k) {
      sums[std::size_t(k)].setZero();
      counts[std::size_t(k)] = 0;
    }
    for (Index n = 0; n < N; ++n) {
      sums[std::size_t(w.label(n))] += w.X.row(n).transpose();
      ++counts[std::size_t(w.label(n))];
    }
    for (Index k = 0; k < K; ++k)
      if (counts[std::size_t(k)] > 0)
        centres[std::size_t(k)] = sums[std::size_t(k)] / S(counts[std::size_t(k)]);
  }
  // Fallbacks kept by empty clusters: the centre and the data covariance (floored).
  const Vec mean = w.X.colwise().mean().transpose();
  Mat C = Mat::Zero();
  for (Index n = 0; n < N; ++n) C += (w.X.row(n).transpose() - mean) * (w.X.row(n) - mean.transpose());
  C /= S(N);
  floor_covariance(C, floor);
  for (Index k = 0; k < K; ++k) {
    w.means[std::size_t(k)] = centres[std::size_t(k)];
    w.covariances[std::size_t(k)] = C;
  }
  w.R.setZero();
  for (Index n = 0; n < N; ++n) w.R(n, w.label(n)) = S(1);
  em_m_step(w, floor);
}

template <class S, int D>
GmmModel<S, D> em_model(const EmWorkspace<S, D>& w) {
  return GmmModel<S, D>(w.weights, w.means, w.covariances);
}

struct EmRun {
  SolveStatus status = SolveStatus::InvalidProblem;
  int iterations = 0;
};

/// One restart: initialise, then iterate. On return the workspace holds the parameters whose mean
/// log-likelihood is history.back() (for NumericalFailure: the last finite ones).
template <class S, int D>
EmRun em_run(EmWorkspace<S, D>& w, const EmOptions& options, std::uint64_t restart, std::vector<S>& history) {
  using std::isfinite;
  Rng rng(options.seed, restart);
  const S floor = S(options.covariance_floor);
  em_initialise(w, rng, options.kmeans_iterations, floor);
  w.floored = 0;  // count the activations of the EM iterations (not of the initial hard assignment)
  EmRun run;
  history.clear();
  // everything the iterations write is allocated here: they allocate nothing (up to 100 000 iterations,
  // beyond which the history grows by doubling)
  history.reserve(std::size_t(std::min(options.max_iterations, 100000)) + 1);
  std::vector<S> prev_weights = w.weights;
  std::vector<typename EmWorkspace<S, D>::Vec> prev_means = w.means;
  std::vector<typename EmWorkspace<S, D>::Mat> prev_covs = w.covariances;
  for (int it = 0;; ++it) {
    const bool ok = em_prepare(w);
    const S ll = ok ? em_e_step(w) : S(std::numeric_limits<double>::quiet_NaN());
    if (!isfinite(ll)) {
      run.status = SolveStatus::NumericalFailure;
      if (it > 0) {  // back to the last finite parameters
        w.weights = prev_weights;
        w.means = prev_means;
        w.covariances = prev_covs;
      }
      return run;
    }
    history.push_back(ll);
    if (it > 0 && ll - history[history.size() - 2] < S(options.tolerance)) {
      run.status = SolveStatus::Converged;
      return run;
    }
    if (it == options.max_iterations) {
      run.status = SolveStatus::IterationLimit;
      return run;
    }
    prev_weights = w.weights;
    prev_means = w.means;
    prev_covs = w.covariances;
    em_m_step(w, floor);
    run.iterations = it + 1;
  }
}

}  // namespace detail

/// Fits a K-component mixture to the columns of X (D x N). Throws DimensionError / ValueError for bad
/// input (no samples, a non-finite coordinate, K < 1 or K > N, bad options); numerical trouble is the
/// result's status.
template <class S, int D, class DX>
EmResult<S, D> fit_gmm(const Eigen::MatrixBase<DX>& X, const EmOptions& options) {
  using std::isfinite;
  PROXIMA_CHECK(X.rows() == D, DimensionError,
                "fit_gmm: the samples have " << X.rows() << " rows, expected " << D);
  const Index N = X.cols();
  PROXIMA_CHECK(N >= 1, ValueError, "fit_gmm: no samples (the matrix has 0 columns)");
  for (Index n = 0; n < N; ++n)
    for (int i = 0; i < D; ++i)
      PROXIMA_CHECK(
          isfinite(X(i, n)), ValueError,
          "fit_gmm: sample " << n << " has a non-finite coordinate " << i << " (" << X(i, n) << ")");
  PROXIMA_CHECK(options.components >= 1 && Index(options.components) <= N, ValueError,
                "fit_gmm: components K = " << options.components << ", expected 1 <= K <= N = " << N);
  PROXIMA_CHECK(options.max_iterations >= 0, ValueError,
                "fit_gmm: max_iterations = " << options.max_iterations << ", expected >= 0");
  PROXIMA_CHECK(options.tolerance >= 0 && std::isfinite(options.tolerance), ValueError,
                "fit_gmm: tolerance = " << options.tolerance << ", expected a finite number >= 0");
  PROXIMA_CHECK(
      options.covariance_floor > 0 && std::isfinite(options.covariance_floor), ValueError,
      "fit_gmm: covariance_floor = " << options.covariance_floor << ", expected a finite number > 0");
  PROXIMA_CHECK(options.restarts >= 1, ValueError,
                "fit_gmm: restarts = " << options.restarts << ", expected >= 1");
  PROXIMA_CHECK(options.kmeans_iterations >= 0, ValueError,
                "fit_gmm: kmeans_iterations = " << options.kmeans_iterations << ", expected >= 0");
  PROXIMA_CHECK(options.threads >= 0, ValueError,
                "fit_gmm: threads = " << options.threads << ", expected >= 0");

  const Index R = options.restarts;
  const std::size_t nr = std::size_t(R);
  std::vector<std::vector<S>> histories(nr);
  std::vector<detail::EmRun> runs(nr);
  std::vector<std::vector<S>> weights(nr);
  std::vector<std::vector<Eigen::Matrix<S, D, 1>>> means(nr);
  std::vector<std::vector<Eigen::Matrix<S, D, D>>> covs(nr);
  std::vector<int> floored(nr, 0);
  parallel_for(R, options.threads, [&](Index r, int) {
    detail::EmWorkspace<S, D> w(X, options.components);
    runs[std::size_t(r)] = detail::em_run(w, options, std::uint64_t(r), histories[std::size_t(r)]);
    weights[std::size_t(r)] = w.weights;
    means[std::size_t(r)] = w.means;
    covs[std::size_t(r)] = w.covariances;
    floored[std::size_t(r)] = w.floored;
  });

  EmResult<S, D> result;
  Index best = -1;
  for (Index r = 0; r < R; ++r) {
    const auto& h = histories[std::size_t(r)];
    const S ll = h.empty() ? S(-std::numeric_limits<double>::infinity()) : h.back();
    result.restart_log_likelihoods.push_back(ll);
    result.restart_iterations.push_back(runs[std::size_t(r)].iterations);
    if (!h.empty() && (best < 0 || ll > histories[std::size_t(best)].back())) best = r;
  }
  if (best < 0) {  // every restart failed before a finite log-likelihood
    result.status = SolveStatus::NumericalFailure;
    result.mean_log_likelihood = S(-std::numeric_limits<double>::infinity());
    return result;
  }
  const std::size_t b = std::size_t(best);
  result.model = GmmModel<S, D>(weights[b], means[b], covs[b]);
  result.status = runs[b].status;
  result.iterations = runs[b].iterations;
  result.history = histories[b];
  result.mean_log_likelihood = histories[b].back();
  result.restart = int(best);
  result.floor_activations = floored[b];
  return result;
}

/// Mean log-likelihood (1/N) sum_n log p(x_n) of a mixture on the columns of X (D x N).
template <class S, int D, class DX>
S mean_log_likelihood(const GmmModel<S, D>& model, const Eigen::MatrixBase<DX>& X) {
  PROXIMA_CHECK(
      X.rows() == D && X.cols() >= 1, DimensionError,
      "mean_log_likelihood: X is " << X.rows() << " x " << X.cols() << ", expected " << D << " x N, N >= 1");
  GmmData<S, D> data(model);
  S sum(0);
  for (Index n = 0; n < X.cols(); ++n) sum += log_pdf(model, data, X.col(n));
  return sum / S(X.cols());
}

using EmResult3d = EmResult<double, 3>;

}  // namespace proxima

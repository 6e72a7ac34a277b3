// proxima/density/em.hpp: maximum-likelihood Gaussian mixture by expectation-maximisation.
//
// Data x_1..x_N in R^D, K components. Each iteration t maps theta_t = (w_k, mu_k, Sigma_k) to theta_{t+1}
// by an E-step and an M-step (density/em_steps.hpp, with the covariance floor), from the mean
// log-likelihood L(theta_t) = (1/N) sum_n log p(x_n).
// It stops when L(theta_t) - L(theta_{t-1}) < tolerance (Converged), at max_iterations M-steps
// (IterationLimit), or on a non-finite L (NumericalFailure, with the last finite parameters). The returned
// model is the one whose mean log-likelihood is reported (no M-step after the last E-step).
//
// Initialisation (density/em_init.hpp): k-means++ seeding, a few Lloyd iterations, then one M-step from
// the hard assignment. `restarts` initialisations (restart i draws from Rng(seed, i)) run independently,
// in parallel on `threads` threads; the best final log-likelihood is kept (ties: the lowest restart).
// Deterministic per seed, whatever the number of threads.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "proxima/core/exception.hpp"
#include "proxima/core/fwd.hpp"
#include "proxima/core/random.hpp"
#include "proxima/core/status.hpp"
#include "proxima/core/thread_pool.hpp"
#include "proxima/density/em_init.hpp"
#include "proxima/density/em_steps.hpp"
#include "proxima/density/gmm_evaluation.hpp"
#include "proxima/density/gmm_model.hpp"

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

// proxima/density/em_init.hpp: the initialisation of an EM restart (density/em.hpp).
//
// k-means++ seeding (Arthur & Vassilvitskii 2007: the first centre uniform, each next one drawn with
// probability proportional to the squared distance to the nearest centre chosen), a few Lloyd
// iterations, then one M-step (density/em_steps.hpp) from the hard assignment. An empty cluster keeps
// its centre as mean and the (floored) covariance of all the data.
#pragma once

#include <cstdint>
#include <vector>

#include "proxima/core/fwd.hpp"
#include "proxima/core/random.hpp"
#include "proxima/density/em_steps.hpp"

namespace proxima {
namespace detail {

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

}  // namespace detail
}  // namespace proxima

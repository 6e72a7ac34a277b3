// Shared helpers of the density tests: random mixtures, an independent log-density computed in long
// double from the weights, means and covariances (not from the model's derived quantities), and a
// check of error messages.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <string>
#include <vector>

#include "proxima/core/config.hpp"
#include "proxima/core/exception.hpp"
#include "proxima/core/random.hpp"
#include "proxima/density/gmm.hpp"

namespace proxima {
namespace test {

/// make() must throw a proxima::Error whose message contains `part`.
template <class F>
void expect_message(F&& make, const std::string& part) {
  try {
    make();
    ADD_FAILURE() << "no exception, expected one containing: " << part;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

/// K components with means spread over `spread`, covariances A A^T + 0.1 s^2 I with A of scale s, and
/// random weights summing to 1.
template <int D>
GmmModel<double, D> random_gmm(int K, Rng& rng, double spread = 0.3, double s = 0.05) {
  std::vector<double> w(static_cast<std::size_t>(K));
  std::vector<Eigen::Matrix<double, D, 1>> mu(static_cast<std::size_t>(K));
  std::vector<Eigen::Matrix<double, D, D>> cov(static_cast<std::size_t>(K));
  double sum = 0;
  for (int k = 0; k < K; ++k) {
    w[std::size_t(k)] = 0.2 + rng.uniform();
    sum += w[std::size_t(k)];
    Eigen::Matrix<double, D, D> A;
    for (int i = 0; i < D; ++i) {
      mu[std::size_t(k)](i) = spread * (2 * rng.uniform() - 1);
      for (int j = 0; j < D; ++j) A(i, j) = s * rng.normal();
    }
    cov[std::size_t(k)] = A * A.transpose() + 0.1 * s * s * Eigen::Matrix<double, D, D>::Identity();
  }
  for (auto& x : w) x /= sum;
  return GmmModel<double, D>(w, mu, cov);
}

/// log p(x) in long double: lse_k [log w_k - D/2 log 2 pi - 1/2 log|S_k| - 1/2 d^T S_k^-1 d], with the
/// inverse and determinant from an LU decomposition of the covariance.
template <int D>
long double direct_log_pdf(const GmmModel<double, D>& m, const Eigen::Matrix<double, D, 1>& x) {
  using LD = long double;
  std::vector<LD> terms;
  for (const auto& c : m.components()) {
    const Eigen::Matrix<LD, D, D> S = c.covariance.template cast<LD>();
    Eigen::FullPivLU<Eigen::Matrix<LD, D, D>> lu(S);
    const Eigen::Matrix<LD, D, 1> d = (x - c.mean).template cast<LD>();
    const LD maha = d.dot(lu.solve(d));
    terms.push_back(std::log(LD(c.weight)) - LD(0.5) * LD(D) * std::log(LD(2) * LD(kPi)) -
                    LD(0.5) * std::log(lu.determinant()) - LD(0.5) * maha);
  }
  LD mx = terms[0];
  for (LD t : terms) mx = std::max(mx, t);
  LD s = 0;
  for (LD t : terms) s += std::exp(t - mx);
  return mx + std::log(s);
}

}  // namespace test
}  // namespace proxima

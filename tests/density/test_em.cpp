// EM: recovery of a known mixture, monotone log-likelihood, the K = 1 closed form, reported values
// recomputed independently, restarts, determinism, the covariance floor, statuses, invalid input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "density_fixtures.hpp"
#include "proxima/density/em.hpp"

namespace proxima {
namespace {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

GmmModel3d known_mixture() {
  Mat3 S0, S1, S2;
  S0 << 0.010, 0.004, 0.000, 0.004, 0.006, 0.001, 0.000, 0.001, 0.003;
  S1 << 0.004, -0.001, 0.000, -0.001, 0.009, 0.002, 0.000, 0.002, 0.005;
  S2 << 0.002, 0.000, 0.000, 0.000, 0.002, 0.000, 0.000, 0.000, 0.012;
  return GmmModel3d({0.5, 0.3, 0.2}, {Vec3(0.0, 0.0, 0.0), Vec3(0.6, 0.1, 0.0), Vec3(0.2, 0.7, 0.3)},
                    {S0, S1, S2});
}

/// Index of the fitted component nearest (in mean) to each true component.
std::vector<Index> match(const GmmModel3d& truth, const GmmModel3d& fit) {
  std::vector<Index> m;
  for (const auto& c : truth.components()) {
    Index best = 0;
    for (Index k = 1; k < fit.num_components(); ++k)
      if ((fit.component(k).mean - c.mean).norm() < (fit.component(best).mean - c.mean).norm()) best = k;
    m.push_back(best);
  }
  return m;
}

TEST(Em, RecoversAKnownThreeComponentMixture) {
  const GmmModel3d truth = known_mixture();
  Rng rng(1);
  const Eigen::Matrix3Xd X = draw(truth, rng, 30000);
  EmOptions o;
  o.components = 3;
  o.seed = 5;
  o.tolerance = 1e-8;
  o.max_iterations = 5000;
  o.restarts = 4;  // a single start can end in a local optimum (two true components merged)
  const auto r = fit_gmm<double, 3>(X, o);
  ASSERT_EQ(r.status, SolveStatus::Converged);
  const auto m = match(truth, r.model);
  std::vector<Index> sorted = m;
  std::sort(sorted.begin(), sorted.end());
  ASSERT_EQ(std::unique(sorted.begin(), sorted.end()) - sorted.begin(), 3)
      << "two true components share a fit";
  for (std::size_t k = 0; k < 3; ++k) {
    const auto& t = truth.component(Index(k));
    const auto& f = r.model.component(m[k]);
    // Sampling error of 30000 draws: weights ~0.003, means ~0.001 m; 5 sigma margins.
    EXPECT_NEAR(f.weight, t.weight, 0.015) << "component " << k;
    EXPECT_LT((f.mean - t.mean).norm(), 0.006) << "component " << k;
    EXPECT_LT((f.covariance - t.covariance).norm() / t.covariance.norm(), 0.06) << "component " << k;
  }
  // The maximum-likelihood fit explains its training data at least as well as the true model does.
  EXPECT_GE(r.mean_log_likelihood, mean_log_likelihood(truth, X));
  EXPECT_LT(r.mean_log_likelihood - mean_log_likelihood(truth, X), 2e-3);
}

TEST(Em, LogLikelihoodNeverDecreases) {
  Rng rng(2);
  const Eigen::Matrix3Xd X = draw(test::random_gmm<3>(6, rng, 0.3, 0.06), rng, 5000);
  for (int K : {1, 2, 4, 7, 12}) {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      EmOptions o;
      o.components = K;
      o.seed = seed;
      o.tolerance = 0.0;  // run to the cap: the whole slow tail must be monotone too
      o.max_iterations = 300;
      const auto r = fit_gmm<double, 3>(X, o);
      ASSERT_EQ(r.floor_activations, 0);  // the floor did not act: every M-step is exact
      ASSERT_GE(r.history.size(), 2u);
      for (std::size_t t = 1; t < r.history.size(); ++t)
        ASSERT_GE(r.history[t], r.history[t - 1] - 1e-13 * std::abs(r.history[t - 1]))
            << "K = " << K << ", seed " << seed << ", iteration " << t;
    }
  }
}

TEST(Em, ReportedValuesAreThoseOfTheReturnedModel) {
  Rng rng(3);
  const Eigen::Matrix3Xd X = draw(test::random_gmm<3>(4, rng), rng, 4000);
  EmOptions o;
  o.components = 4;
  o.restarts = 3;
  const auto r = fit_gmm<double, 3>(X, o);
  EXPECT_NEAR(r.mean_log_likelihood, mean_log_likelihood(r.model, X),
              1e-12 * std::abs(r.mean_log_likelihood));
  EXPECT_EQ(r.history.back(), r.mean_log_likelihood);
  EXPECT_EQ(int(r.history.size()), r.iterations + 1);
  ASSERT_EQ(r.restart_log_likelihoods.size(), 3u);
  EXPECT_EQ(r.mean_log_likelihood,
            *std::max_element(r.restart_log_likelihoods.begin(), r.restart_log_likelihoods.end()));
  EXPECT_EQ(r.restart_log_likelihoods[std::size_t(r.restart)], r.mean_log_likelihood);
  double wsum = 0;
  for (const auto& c : r.model.components()) wsum += c.weight;
  EXPECT_NEAR(wsum, 1.0, 1e-14);
}

TEST(Em, OneComponentIsTheSampleMeanAndCovariance) {
  Rng rng(4);
  const Eigen::Matrix3Xd X = draw(known_mixture(), rng, 3000);
  EmOptions o;
  o.components = 1;
  const auto r = fit_gmm<double, 3>(X, o);
  EXPECT_EQ(r.status, SolveStatus::Converged);
  EXPECT_EQ(r.iterations, 1);  // the M-step of the hard assignment is already the maximiser
  const Vec3 mean = X.rowwise().mean();
  const Mat3 cov = (X.colwise() - mean) * (X.colwise() - mean).transpose() / double(X.cols());
  EXPECT_LT((r.model.component(0).mean - mean).norm(), 1e-14);
  EXPECT_LT((r.model.component(0).covariance - cov).norm(), 1e-14);
}

TEST(Em, DeterministicPerSeedWhateverTheThreads) {
  Rng rng(5);
  const Eigen::Matrix3Xd X = draw(test::random_gmm<3>(5, rng), rng, 3000);
  EmOptions o;
  o.components = 5;
  o.restarts = 4;
  o.seed = 9;
  o.threads = 1;
  const auto a = fit_gmm<double, 3>(X, o);
  o.threads = 3;
  const auto b = fit_gmm<double, 3>(X, o);
  ASSERT_EQ(a.model.num_components(), b.model.num_components());
  for (Index k = 0; k < a.model.num_components(); ++k) {
    EXPECT_EQ(a.model.component(k).weight, b.model.component(k).weight);
    EXPECT_EQ(a.model.component(k).mean, b.model.component(k).mean);
    EXPECT_EQ(a.model.component(k).covariance, b.model.component(k).covariance);
  }
  EXPECT_EQ(a.history, b.history);
  EXPECT_EQ(a.restart_log_likelihoods, b.restart_log_likelihoods);
  o.seed = 10;
  const auto c = fit_gmm<double, 3>(X, o);
  EXPECT_NE(a.restart_log_likelihoods, c.restart_log_likelihoods);  // another seed, other starts
}

TEST(Em, StatusesAndIterationCap) {
  Rng rng(6);
  const Eigen::Matrix3Xd X = draw(test::random_gmm<3>(5, rng), rng, 2000);
  EmOptions o;
  o.components = 5;
  o.max_iterations = 3;
  o.tolerance = 0.0;
  const auto r = fit_gmm<double, 3>(X, o);
  EXPECT_EQ(r.status, SolveStatus::IterationLimit);
  EXPECT_EQ(r.iterations, 3);
  EXPECT_EQ(r.history.size(), 4u);
  o.max_iterations = 0;  // the initialisation only
  const auto r0 = fit_gmm<double, 3>(X, o);
  EXPECT_EQ(r0.iterations, 0);
  EXPECT_EQ(r0.history.size(), 1u);
}

TEST(Em, CovarianceFloorKeepsDegenerateDataFinite) {
  // All points on the plane z = 0, a quarter of them duplicated: without a floor the covariances are
  // singular.
  Rng rng(7);
  Eigen::Matrix3Xd X(3, 2000);
  for (Index n = 0; n < X.cols(); ++n) X.col(n) << rng.normal() * 0.1, rng.normal() * 0.1, 0.0;
  for (Index n = 0; n < 500; ++n) X.col(n) = X.col(1999);
  EmOptions o;
  o.components = 4;
  o.covariance_floor = 1e-6;
  const auto r = fit_gmm<double, 3>(X, o);
  ASSERT_NE(r.status, SolveStatus::NumericalFailure);
  EXPECT_TRUE(std::isfinite(r.mean_log_likelihood));
  EXPECT_GT(r.floor_activations, 0);
  for (const auto& c : r.model.components()) {
    const double lmin = Eigen::SelfAdjointEigenSolver<Mat3>(c.covariance).eigenvalues().minCoeff();
    EXPECT_GE(lmin, 1e-6 * (1 - 1e-9));
  }
  // More components than distinct points: duplicates everywhere, still finite.
  Eigen::Matrix3Xd Y(3, 20);
  for (Index n = 0; n < Y.cols(); ++n) Y.col(n) = Vec3(double(n % 3), 0.5, 0.25);
  o.components = 6;
  const auto r2 = fit_gmm<double, 3>(Y, o);
  EXPECT_TRUE(std::isfinite(r2.mean_log_likelihood));
  EXPECT_NEAR(double(r2.model.num_components()), 6.0, 0.0);
}

TEST(Em, RejectsInvalidInput) {
  using test::expect_message;
  EmOptions o;
  o.components = 3;
  const Eigen::Matrix3Xd empty(3, 0);
  expect_message([&] { fit_gmm<double, 3>(empty, o); }, "no samples");
  const Eigen::Matrix3Xd two = Eigen::Matrix3Xd::Random(3, 2);
  expect_message([&] { fit_gmm<double, 3>(two, o); }, "components K = 3, expected 1 <= K <= N = 2");
  Eigen::Matrix3Xd nan = Eigen::Matrix3Xd::Random(3, 50);
  nan(2, 31) = NAN;
  expect_message([&] { fit_gmm<double, 3>(nan, o); }, "sample 31 has a non-finite coordinate 2");
  const Eigen::MatrixXd wrong = Eigen::MatrixXd::Random(4, 50);
  expect_message([&] { fit_gmm<double, 3>(wrong, o); }, "the samples have 4 rows, expected 3");
  const Eigen::Matrix3Xd ok = Eigen::Matrix3Xd::Random(3, 50);
  EmOptions bad = o;
  bad.components = 0;
  expect_message([&] { fit_gmm<double, 3>(ok, bad); }, "components K = 0");
  bad = o;
  bad.covariance_floor = 0;
  expect_message([&] { fit_gmm<double, 3>(ok, bad); }, "covariance_floor = 0");
  bad = o;
  bad.restarts = 0;
  expect_message([&] { fit_gmm<double, 3>(ok, bad); }, "restarts = 0");
  bad = o;
  bad.tolerance = -1;
  expect_message([&] { fit_gmm<double, 3>(ok, bad); }, "tolerance = -1");
}

TEST(Em, TwoDimensionalDataUsesTheGenericPath) {
  const GmmModel<double, 2> truth({0.4, 0.6}, {Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0.5)},
                                  {Eigen::Matrix2d(Eigen::Vector2d(0.01, 0.02).asDiagonal()),
                                   Eigen::Matrix2d(Eigen::Vector2d(0.03, 0.01).asDiagonal())});
  Rng rng(8);
  const Eigen::Matrix2Xd X = draw(truth, rng, 20000);
  EmOptions o;
  o.components = 2;
  const auto r = fit_gmm<double, 2>(X, o);
  ASSERT_EQ(r.status, SolveStatus::Converged);
  const Index a = (r.model.component(0).mean.norm() < r.model.component(1).mean.norm()) ? 0 : 1;
  EXPECT_NEAR(r.model.component(a).weight, 0.4, 0.015);
  EXPECT_LT((r.model.component(1 - a).mean - Eigen::Vector2d(1, 0.5)).norm(), 0.006);
  EXPECT_NEAR(r.mean_log_likelihood, mean_log_likelihood(r.model, X),
              1e-12 * std::abs(r.mean_log_likelihood));
}

}  // namespace
}  // namespace proxima

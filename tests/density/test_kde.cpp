// KdeModel: log-density against a direct long-double sum, gradient against finite differences,
// bandwidth rules, a one-point KDE against the Gaussian, draws, float, validation.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "density_fixtures.hpp"
#include "proxima/core/config.hpp"
#include "proxima/core/numdiff.hpp"
#include "proxima/density/kde.hpp"

namespace proxima {
namespace {

using Vec3 = Eigen::Vector3d;

Eigen::Matrix3Xd cloud(Index n, Rng& rng) {
  // A non-Gaussian, anisotropic cloud: a bent band plus noise.
  Eigen::Matrix3Xd X(3, n);
  for (Index k = 0; k < n; ++k) {
    const double t = 2 * rng.uniform() - 1;
    X.col(k) << 0.3 * t, 0.05 * rng.normal(), 0.2 * t * t + 0.03 * rng.normal();
  }
  return X;
}

/// log (1/N) sum_n N(x; x_n, h^2 I) in long double, shifted by the largest exponent.
long double direct_log_pdf(const Eigen::Matrix3Xd& X, double h, const Vec3& x) {
  using LD = long double;
  LD mx = -INFINITY;
  std::vector<LD> e(std::size_t(X.cols()));
  for (Index n = 0; n < X.cols(); ++n) {
    LD d2 = 0;
    for (int i = 0; i < 3; ++i) d2 += (LD(X(i, n)) - LD(x(i))) * (LD(X(i, n)) - LD(x(i)));
    e[std::size_t(n)] = -d2 / (LD(2) * LD(h) * LD(h));
    mx = std::max(mx, e[std::size_t(n)]);
  }
  LD s = 0;
  for (LD v : e) s += std::exp(v - mx);
  return mx + std::log(s) - std::log(LD(X.cols())) - LD(1.5) * std::log(LD(2) * LD(kPi) * LD(h) * LD(h));
}

TEST(Kde, LogPdfMatchesDirectSumNearAndFar) {
  Rng rng(1);
  const Eigen::Matrix3Xd X = cloud(2003, rng);  // not a multiple of 8: padding is exercised
  const KdeModel3d kde(X);
  KdeData3d d(kde);
  double worst = 0;
  for (int t = 0; t < 100; ++t) {
    // From inside the cloud to 1 km away (the far ones take the shifted path).
    const double scale = t < 60 ? 0.4 : (t < 90 ? 3.0 : 1000.0);
    const Vec3 x(scale * (2 * rng.uniform() - 1), scale * (2 * rng.uniform() - 1),
                 scale * (2 * rng.uniform() - 1));
    const double lp = log_pdf(kde, d, x);
    ASSERT_TRUE(std::isfinite(lp)) << x.transpose();
    const double ref = double(direct_log_pdf(X, kde.bandwidth(), x));
    worst = std::max(worst, std::abs(lp - ref) / std::max(1.0, std::abs(ref)));
  }
  EXPECT_LT(worst, 1e-13);
}

TEST(Kde, ContinuousAcrossTheShiftedPath) {
  // Along a ray leaving the cloud, the unshifted sum underflows past ~26 h from the nearest sample;
  // the values stay equal to the direct sum on both sides.
  Rng rng(2);
  const Eigen::Matrix3Xd X = cloud(500, rng);
  const KdeModel3d kde(X, 0.01);
  KdeData3d d(kde);
  for (double r = 0.2; r < 1.5; r += 0.01) {
    const Vec3 x(r, 0.0, 0.1);
    const double ref = double(direct_log_pdf(X, 0.01, x));
    EXPECT_LT(std::abs(log_pdf(kde, d, x) - ref), 1e-12 * std::max(1.0, std::abs(ref))) << "r = " << r;
  }
}

TEST(Kde, GradientMatchesFiniteDifferences) {
  Rng rng(3);
  const Eigen::Matrix3Xd X = cloud(1000, rng);
  const KdeModel3d kde(X);
  KdeData3d d(kde);
  auto f = [&](const VecXd& x) { return log_pdf(kde, d, Vec3(x)); };
  for (int t = 0; t < 30; ++t) {
    const double scale = t < 25 ? 0.4 : 50.0;
    const Vec3 x(scale * (2 * rng.uniform() - 1), scale * (2 * rng.uniform() - 1),
                 scale * (2 * rng.uniform() - 1));
    Vec3 g;
    const double lp = log_pdf_gradient(kde, d, x, g);
    EXPECT_DOUBLE_EQ(lp, log_pdf(kde, d, x));
    const VecXd g_fd = numdiff::gradient<double>(f, VecXd(x));
    EXPECT_LT((g - g_fd).norm() / std::max(1.0, g.norm()), 1e-6) << x.transpose();
  }
}

TEST(Kde, BatchEqualsSinglePoint) {
  Rng rng(4);
  const Eigen::Matrix3Xd X = cloud(300, rng);
  const KdeModel3d kde(X);
  KdeData3d d(kde);
  const Eigen::Matrix3Xd Q = cloud(17, rng);
  VecXd out(Q.cols());
  log_pdf(kde, d, Q, out);
  for (Index n = 0; n < Q.cols(); ++n) EXPECT_EQ(out(n), log_pdf(kde, d, Vec3(Q.col(n))));
}

TEST(Kde, BandwidthRules) {
  Rng rng(5);
  const Eigen::Matrix3Xd X = cloud(4000, rng);
  // sigma^2 = mean of the per-axis unbiased variances.
  double var = 0;
  for (int i = 0; i < 3; ++i) {
    const double m = X.row(i).mean();
    var += (X.row(i).array() - m).square().sum() / double(X.cols() - 1);
  }
  const double sigma = std::sqrt(var / 3);
  EXPECT_NEAR(KdeModel3d(X, BandwidthRule::Scott).bandwidth(), sigma * std::pow(4000.0, -1.0 / 7.0), 1e-14);
  EXPECT_NEAR(KdeModel3d(X, BandwidthRule::Silverman).bandwidth(),
              sigma * std::pow(4.0 / (5.0 * 4000.0), 1.0 / 7.0), 1e-14);
  EXPECT_EQ(KdeModel3d(X, 0.02).bandwidth(), 0.02);
  EXPECT_EQ(bandwidth_rule_from_string("scott"), BandwidthRule::Scott);
  EXPECT_EQ(bandwidth_rule_from_string("silverman"), BandwidthRule::Silverman);
  EXPECT_THROW(bandwidth_rule_from_string("sheather"), ValueError);
}

TEST(Kde, OnePointIsAnIsotropicGaussian) {
  Eigen::Matrix3Xd X(3, 1);
  X << 0.1, -0.2, 0.3;
  const double h = 0.05;
  const KdeModel3d kde(X, h);
  KdeData3d d(kde);
  const Vec3 x(0.12, -0.15, 0.31);
  const double ref = -1.5 * std::log(2 * kPi * h * h) - (x - X.col(0)).squaredNorm() / (2 * h * h);
  Vec3 g;
  EXPECT_NEAR(log_pdf_gradient(kde, d, x, g), ref, 1e-13);
  EXPECT_LT((g - (X.col(0) - x) / (h * h)).norm(), 1e-11);
}

TEST(Kde, DrawsHaveTheKdeMoments) {
  Rng rng(6);
  const Eigen::Matrix3Xd X = cloud(2000, rng);
  const KdeModel3d kde(X);
  Rng r2(7);
  const Index n = 200000;
  const Eigen::Matrix3Xd Y = draw(kde, r2, n);
  const Vec3 mx = X.rowwise().mean(), my = Y.rowwise().mean();
  const Eigen::Matrix3d cx = (X.colwise() - mx) * (X.colwise() - mx).transpose() / double(X.cols()) +
                             kde.bandwidth() * kde.bandwidth() * Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d cy = (Y.colwise() - my) * (Y.colwise() - my).transpose() / double(n);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(my(i), mx(i), 6 * std::sqrt(cx(i, i) / double(n)));
  EXPECT_LT((cy - cx).norm() / cx.norm(), 0.02);
}

TEST(Kde, FloatAgreesWithDouble) {
  Rng rng(8);
  const Eigen::Matrix3Xd X = cloud(500, rng);
  const KdeModel3d kde(X);
  const KdeModel<float, 3> kf(Eigen::Matrix3Xf(X.cast<float>()), float(kde.bandwidth()));
  KdeData3d d(kde);
  KdeData<float, 3> df(kf);
  for (int t = 0; t < 20; ++t) {
    const Vec3 x(0.4 * (2 * rng.uniform() - 1), 0.1 * (2 * rng.uniform() - 1), 0.3 * rng.uniform());
    EXPECT_NEAR(log_pdf(kf, df, Eigen::Vector3f(x.cast<float>())), log_pdf(kde, d, x), 1e-4);
  }
}

TEST(Kde, RejectsInvalidInput) {
  using test::expect_message;
  Eigen::Matrix3Xd empty(3, 0);
  expect_message([&] { KdeModel3d k(empty); }, "no samples");
  Eigen::Matrix3Xd nan = Eigen::Matrix3Xd::Random(3, 10);
  nan(1, 7) = NAN;
  expect_message([&] { KdeModel3d k(nan); }, "sample 7 has a non-finite coordinate 1");
  Eigen::MatrixXd two = Eigen::MatrixXd::Random(2, 10);
  expect_message([&] { KdeModel3d k(two); }, "the samples have 2 rows, expected 3");
  Eigen::Matrix3Xd same = Eigen::Matrix3Xd::Ones(3, 10);
  expect_message([&] { KdeModel3d k(same); }, "zero spread");
  const Eigen::Matrix3Xd ok = Eigen::Matrix3Xd::Random(3, 10);
  expect_message([&] { KdeModel3d k(ok, -0.1); }, "bandwidth -0.1, expected a finite number > 0");
  const KdeModel3d k(ok);
  const KdeModel3d k2(Eigen::Matrix3Xd::Random(3, 11));
  KdeData3d d2(k2);
  EXPECT_THROW(log_pdf(k, d2, Vec3::Zero()), DimensionError);
}

}  // namespace
}  // namespace proxima

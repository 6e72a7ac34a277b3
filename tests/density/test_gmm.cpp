// GmmModel evaluation: log-density against an independent long-double computation, gradient and
// Hessian against central finite differences and against AutoDiff, far points, float, validation.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>
#include <unsupported/Eigen/AutoDiff>

#include "density_fixtures.hpp"
#include "proxima/core/config.hpp"
#include "proxima/core/numdiff.hpp"
#include "proxima/density/gmm.hpp"

namespace proxima {
namespace {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

template <int D>
Eigen::Matrix<double, D, 1> random_point(Rng& rng, double scale) {
  Eigen::Matrix<double, D, 1> x;
  for (int i = 0; i < D; ++i) x(i) = scale * (2 * rng.uniform() - 1);
  return x;
}

// K = 1, 3 (one padded chunk), 8 (one full chunk), 9 and 17 (several chunks, padded).
class GmmByK : public ::testing::TestWithParam<int> {};
INSTANTIATE_TEST_SUITE_P(Components, GmmByK, ::testing::Values(1, 3, 7, 8, 9, 17));

TEST_P(GmmByK, LogPdfMatchesDirectLongDoubleSum) {
  Rng rng(10 + GetParam());
  const auto m = test::random_gmm<3>(GetParam(), rng);
  GmmData3d d(m);
  double worst = 0;
  for (int t = 0; t < 200; ++t) {
    const Vec3 x = random_point<3>(rng, 0.5);
    const double lp = log_pdf(m, d, x);
    const double ref = double(test::direct_log_pdf(m, x));
    worst = std::max(worst, std::abs(lp - ref) / std::max(1.0, std::abs(ref)));
    double rsum = 0;
    for (Index k = 0; k < m.num_components(); ++k) rsum += d.responsibility(k);
    EXPECT_NEAR(rsum, 1.0, 1e-13);
  }
  EXPECT_LT(worst, 1e-13);
}

TEST_P(GmmByK, GradientAndHessianMatchFiniteDifferences) {
  Rng rng(20 + GetParam());
  const auto m = test::random_gmm<3>(GetParam(), rng);
  GmmData3d d(m);
  auto f = [&](const VecXd& x) { return log_pdf(m, d, Vec3(x)); };
  auto grad = [&](const VecXd& x) {
    Vec3 g;
    log_pdf_gradient(m, d, Vec3(x), g);
    return VecXd(g);
  };
  for (int t = 0; t < 50; ++t) {
    const Vec3 x = random_point<3>(rng, 0.4);
    Vec3 g;
    Mat3 H;
    const double lp = log_pdf_hessian(m, d, x, g, H);
    EXPECT_DOUBLE_EQ(lp, log_pdf(m, d, x));
    // Step 1e-6 m: the density varies on the scale of the covariances (~5 cm), so the default step
    // cbrt(eps) max(1, |x|) = 6e-6 m leaves a truncation error of ~1e-7; 1e-6 gives ~1e-9.
    const VecXd g_fd = numdiff::gradient<double>(f, VecXd(x), 1e-6);
    const MatXd H_fd = numdiff::hessian_from_gradient<double>(grad, VecXd(x), 1e-6);
    EXPECT_LT(numdiff::relative_error(g, g_fd), 1e-7) << "x = " << x.transpose();
    EXPECT_LT(numdiff::relative_error(H, H_fd), 1e-7) << "x = " << x.transpose();
    EXPECT_LT((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-12 * H.cwiseAbs().maxCoeff());
    Vec3 g2;
    EXPECT_DOUBLE_EQ(log_pdf_gradient(m, d, x, g2), lp);
    EXPECT_EQ(g2, g);
  }
}

TEST_P(GmmByK, FarPointsGiveFiniteValuesMatchingDifferences) {
  Rng rng(30 + GetParam());
  const auto m = test::random_gmm<3>(GetParam(), rng);
  GmmData3d d(m);
  auto f = [&](const VecXd& x) { return log_pdf(m, d, Vec3(x)); };
  auto grad = [&](const VecXd& x) {
    Vec3 g;
    log_pdf_gradient(m, d, Vec3(x), g);
    return VecXd(g);
  };
  for (int t = 0; t < 20; ++t) {
    Vec3 u(rng.normal(), rng.normal(), rng.normal());
    const Vec3 x = m.mixture_mean() + 1000.0 * u.normalized();  // 1 km away
    Vec3 g;
    Mat3 H;
    const double lp = log_pdf_hessian(m, d, x, g, H);
    ASSERT_TRUE(std::isfinite(lp));
    ASSERT_TRUE(g.allFinite()) << g.transpose();
    ASSERT_TRUE(H.allFinite()) << H;
    EXPECT_LT(lp, -1e6);  // ~ -|x - mu|^2 / (2 sigma^2)
    const double ref = double(test::direct_log_pdf(m, x));
    EXPECT_LT(std::abs(lp - ref) / std::abs(ref), 1e-13);
    const VecXd g_fd = numdiff::gradient<double>(f, VecXd(x));
    const MatXd H_fd = numdiff::hessian_from_gradient<double>(grad, VecXd(x));
    EXPECT_LT((g - g_fd).norm() / g.norm(), 1e-6);
    EXPECT_LT((H - H_fd).norm() / H.norm(), 1e-6);
    // Far away one component dominates: the Hessian is minus its precision (plus an O(r_j) correction).
    double rsum = 0;
    for (Index k = 0; k < m.num_components(); ++k) rsum += d.responsibility(k);
    EXPECT_NEAR(rsum, 1.0, 1e-12);
  }
  // A point 1e5 km away still gives finite numbers.
  Vec3 g;
  Mat3 H;
  EXPECT_TRUE(std::isfinite(log_pdf_hessian(m, d, Vec3(1e8, -2e8, 5e7), g, H)));
  EXPECT_TRUE(g.allFinite() && H.allFinite());
}

TEST_P(GmmByK, AnalyticDerivativesEqualAutoDiff) {
  using AD = Eigen::AutoDiffScalar<Eigen::Vector3d>;
  Rng rng(40 + GetParam());
  const auto m = test::random_gmm<3>(GetParam(), rng);
  const auto ma = m.cast<AD>();
  GmmData3d d(m);
  GmmData<AD, 3> da(ma);
  for (int t = 0; t < 20; ++t) {
    const Vec3 x = random_point<3>(rng, 0.4);
    Eigen::Matrix<AD, 3, 1> xa;
    for (int i = 0; i < 3; ++i) xa(i) = AD(x(i), 3, i);
    Vec3 g;
    Mat3 H;
    const double lp = log_pdf_hessian(m, d, x, g, H);
    // d(log p)/dx by AD of the value, and d(gradient)/dx by AD of the analytic gradient.
    Eigen::Matrix<AD, 3, 1> ga;
    const AD lpa = log_pdf_gradient(ma, da, xa, ga);
    EXPECT_NEAR(lpa.value(), lp, 1e-13 * std::max(1.0, std::abs(lp)));
    EXPECT_LT(numdiff::relative_error(g, lpa.derivatives()), 1e-12);
    Mat3 H_ad;
    for (int i = 0; i < 3; ++i) H_ad.row(i) = ga(i).derivatives().transpose();
    EXPECT_LT(numdiff::relative_error(H, H_ad), 1e-12);
  }
}

TEST_P(GmmByK, NegativeLogAndGaussNewtonVariants) {
  Rng rng(50 + GetParam());
  const auto m = test::random_gmm<3>(GetParam(), rng);
  GmmData3d d(m);
  const Vec3 x = random_point<3>(rng, 0.3);
  Vec3 g, gc, gn;
  Mat3 H, Hc, Hpsd;
  const double lp = log_pdf_hessian(m, d, x, g, H);
  EXPECT_DOUBLE_EQ(neg_log_pdf_hessian(m, d, x, gc, Hc), -lp);
  EXPECT_EQ(gc, -g);
  EXPECT_EQ(Hc, -H);
  EXPECT_DOUBLE_EQ(neg_log_pdf_gradient(m, d, x, gc), -lp);
  EXPECT_EQ(gc, -g);
  EXPECT_DOUBLE_EQ(neg_log_pdf_gauss_newton(m, d, x, gn, Hpsd), -lp);
  EXPECT_EQ(gn, -g);
  // sum_k r_k P_k, recomputed from the responsibilities and the component precisions.
  Mat3 ref = Mat3::Zero();
  for (Index k = 0; k < m.num_components(); ++k) ref += d.responsibility(k) * m.component(k).precision;
  EXPECT_LT(numdiff::relative_error(Hpsd, ref), 1e-13);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat3>(Hpsd).eigenvalues().minCoeff(), 0.0);
  // And the exact Hessian of -log p is it minus the responsibility-weighted covariance of the a_k.
  EXPECT_LT(numdiff::relative_error(Mat3(Hc - Hpsd), Mat3(Hc - Hpsd).transpose()), 1e-14);
  EXPECT_GE(Eigen::SelfAdjointEigenSolver<Mat3>(Mat3(Hpsd - Hc)).eigenvalues().minCoeff(),
            -1e-9 * Hpsd.norm());  // Hpsd - Hc = sum_k r_k (a_k - g)(a_k - g)^T >= 0
}

TEST_P(GmmByK, BatchEqualsSinglePoint) {
  Rng rng(60 + GetParam());
  const auto m = test::random_gmm<3>(GetParam(), rng);
  GmmData3d d(m);
  Eigen::Matrix3Xd X(3, 37);
  for (Index n = 0; n < X.cols(); ++n) X.col(n) = random_point<3>(rng, 0.5);
  VecXd out(X.cols());
  log_pdf(m, d, X, out);
  for (Index n = 0; n < X.cols(); ++n) EXPECT_EQ(out(n), log_pdf(m, d, Vec3(X.col(n))));
  VecXd wrong(3);
  EXPECT_THROW(log_pdf(m, d, X, wrong), DimensionError);
}

TEST(Gmm, FloatAgreesWithDouble) {
  Rng rng(7);
  const auto m = test::random_gmm<3>(7, rng);
  const auto mf = m.cast<float>();
  GmmData3d d(m);
  GmmData<float, 3> df(mf);
  for (int t = 0; t < 50; ++t) {
    const Vec3 x = random_point<3>(rng, 0.3);
    Vec3 g;
    Mat3 H;
    Eigen::Vector3f gf;
    Eigen::Matrix3f Hf;
    const double lp = log_pdf_hessian(m, d, x, g, H);
    const float lpf = log_pdf_hessian(mf, df, Eigen::Vector3f(x.cast<float>()), gf, Hf);
    EXPECT_NEAR(lpf, lp, 1e-4 * std::max(1.0, std::abs(lp)));
    EXPECT_LT(numdiff::relative_error(gf.cast<double>(), g), 1e-3);
    EXPECT_LT(numdiff::relative_error(Hf.cast<double>(), H), 1e-3);
  }
  // Far: finite in float too (1 km: exponents ~ -1e8, inside float's range).
  Eigen::Vector3f gf;
  Eigen::Matrix3f Hf;
  EXPECT_TRUE(std::isfinite(log_pdf_hessian(mf, df, Eigen::Vector3f(1000.f, 0.f, 0.f), gf, Hf)));
  EXPECT_TRUE(gf.allFinite() && Hf.allFinite());
}

template <int D>
void check_dimension() {
  Rng rng(100 + D);
  const auto m = test::random_gmm<D>(5, rng);
  GmmData<double, D> d(m);
  using V = Eigen::Matrix<double, D, 1>;
  auto f = [&](const VecXd& x) { return log_pdf(m, d, V(x)); };
  auto grad = [&](const VecXd& x) {
    V g;
    log_pdf_gradient(m, d, V(x), g);
    return VecXd(g);
  };
  for (int t = 0; t < 20; ++t) {
    const V x = random_point<D>(rng, 0.4);
    V g;
    Eigen::Matrix<double, D, D> H;
    const double lp = log_pdf_hessian(m, d, x, g, H);
    EXPECT_LT(std::abs(lp - double(test::direct_log_pdf(m, x))), 1e-12 * std::max(1.0, std::abs(lp)));
    EXPECT_LT(numdiff::relative_error(g, numdiff::gradient<double>(f, VecXd(x), 1e-6)), 1e-7);
    EXPECT_LT(numdiff::relative_error(H, numdiff::hessian_from_gradient<double>(grad, VecXd(x), 1e-6)), 1e-7);
  }
}

TEST(Gmm, OtherDimensions) {
  check_dimension<1>();
  check_dimension<2>();
  check_dimension<5>();
}

TEST(Gmm, MixtureMomentsAndDrawsAgree) {
  Rng rng(8);
  const auto m = test::random_gmm<3>(4, rng);
  Rng r2(9);
  const Index n = 200000;
  const Eigen::Matrix3Xd X = draw(m, r2, n);
  const Vec3 mean = X.rowwise().mean();
  const Mat3 cov = (X.colwise() - mean) * (X.colwise() - mean).transpose() / double(n - 1);
  const Mat3 C = m.mixture_covariance();
  // 6 standard errors of the sample mean; the covariance to a few percent.
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(mean(i), m.mixture_mean()(i), 6 * std::sqrt(C(i, i) / double(n)));
  EXPECT_LT((cov - C).norm() / C.norm(), 0.02);
  // The draws follow the density: their mean log-density matches that of draws made here independently
  // (component by inverse-CDF on the weights, then mean + chol(covariance) z with Eigen's LLT); both
  // estimate -H(p), within 6 standard errors.
  GmmData3d d(m);
  std::vector<Eigen::LLT<Mat3>> llt;
  for (const auto& c : m.components()) llt.emplace_back(c.covariance);
  Rng r3(10);
  double a = 0, b = 0, bb = 0;
  for (Index k = 0; k < n; ++k) {
    a += log_pdf(m, d, Vec3(X.col(k)));
    double u = r3.uniform();
    Index j = 0;
    while (j + 1 < m.num_components() && u >= m.component(j).weight) u -= m.component(j++).weight;
    const Vec3 z(r3.normal(), r3.normal(), r3.normal());
    const Vec3 y = m.component(j).mean + llt[std::size_t(j)].matrixL() * z;
    const double l = log_pdf(m, d, y);
    b += l;
    bb += l * l;
  }
  const double se = std::sqrt((bb / double(n) - (b / double(n)) * (b / double(n))) / double(n));
  EXPECT_NEAR(a / double(n), b / double(n), 6 * std::sqrt(2.0) * se);
}

TEST(Gmm, ConstructorRejectsInvalidInput) {
  const std::vector<Vec3> mu = {Vec3::Zero(), Vec3::Ones()};
  const std::vector<Mat3> cov = {Mat3::Identity(), Mat3::Identity()};
  using test::expect_message;
  expect_message([&] { GmmModel3d({}, {}, {}); }, "no components");
  expect_message(
      [&] {
        GmmModel3d({0.5, 0.5}, {Vec3::Zero()}, cov);
      },
      "2 weights, 1 means and 2 covariances");
  expect_message(
      [&] {
        GmmModel3d({1.2, -0.2}, mu, cov);
      },
      "weights[1]: expected a finite number > 0, got -0.2");
  expect_message([&] { GmmModel3d({0.5, 0.4}, mu, cov); }, "the weights sum to 0.9");
  expect_message(
      [&] {
        GmmModel3d({0.5, 0.5}, {Vec3::Zero(), Vec3(0, NAN, 0)}, cov);
      },
      "means[1][1]: expected a finite number, got nan");
  Mat3 nonpd = Mat3::Identity();
  nonpd(2, 2) = -1e-3;
  expect_message(
      [&] {
        GmmModel3d({0.5, 0.5}, mu, {Mat3::Identity(), nonpd});
      },
      "covariances[1]: not positive definite (smallest eigenvalue -0.001)");
  Mat3 asym = Mat3::Identity();
  asym(0, 1) = 0.1;
  expect_message(
      [&] {
        GmmModel3d({0.5, 0.5}, mu, {asym, Mat3::Identity()});
      },
      "covariances[0]: not symmetric: entry (0, 1) = 0.1, entry (1, 0) = 0");
  Mat3 inf = Mat3::Identity();
  inf(1, 1) = INFINITY;
  expect_message(
      [&] {
        GmmModel3d({0.5, 0.5}, mu, {Mat3::Identity(), inf});
      },
      "covariances[1][1][1]: expected a finite number, got inf");
  EXPECT_THROW(GmmModel3d({0.5, 0.5}, mu, {Mat3::Identity(), nonpd}), ValueError);
}

TEST(Gmm, DataOfAnotherModelAndWrongSizesAreRejected) {
  Rng rng(11);
  const auto m3 = test::random_gmm<3>(3, rng);
  const auto m9 = test::random_gmm<3>(9, rng);
  GmmData3d d3(m3);
  EXPECT_THROW(log_pdf(m9, d3, Vec3::Zero()), DimensionError);
  const VecXd x4 = VecXd::Zero(4);
  EXPECT_THROW(log_pdf(m3, d3, x4), DimensionError);
  const GmmModel3d empty;
  GmmData3d de(empty);
  EXPECT_EQ(log_pdf(empty, de, Vec3::Zero()), -std::numeric_limits<double>::infinity());
}

TEST(Gmm, OneComponentIsTheGaussian) {
  // log N(x; mu, S) written out: the closed form against the mixture code.
  const Vec3 mu(0.1, -0.2, 0.3);
  Mat3 S;
  S << 0.04, 0.01, 0.0, 0.01, 0.09, -0.02, 0.0, -0.02, 0.01;
  const GmmModel3d m({1.0}, {mu}, {S});
  GmmData3d d(m);
  const Vec3 x(0.2, 0.1, 0.25);
  const double maha = (x - mu).dot(S.inverse() * (x - mu));
  const double ref = -1.5 * std::log(2 * kPi) - 0.5 * std::log(S.determinant()) - 0.5 * maha;
  Vec3 g;
  Mat3 H;
  EXPECT_NEAR(log_pdf_hessian(m, d, x, g, H), ref, 1e-13);
  EXPECT_LT(numdiff::relative_error(g, Vec3(-S.inverse() * (x - mu))), 1e-13);
  EXPECT_LT(numdiff::relative_error(H, Mat3(-S.inverse())), 1e-13);
}

}  // namespace
}  // namespace proxima

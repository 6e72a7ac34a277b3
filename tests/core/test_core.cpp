#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "proxima/core/exception.hpp"
#include "proxima/core/file.hpp"
#include "proxima/core/fwd.hpp"
#include "proxima/core/log_sum_exp.hpp"
#include "proxima/core/numdiff.hpp"
#include "proxima/core/random.hpp"
#include "proxima/core/status.hpp"

namespace proxima {
namespace {

TEST(Exception, MessageNamesTypeFileAndLine) {
  try {
    PROXIMA_CHECK(1 + 1 == 3, DimensionError, "q has size " << 30 << ", expected " << 31);
    FAIL() << "no throw";
  } catch (const DimensionError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("proxima::DimensionError at "), std::string::npos) << what;
    EXPECT_NE(what.find("test_core.cpp:"), std::string::npos) << what;
    EXPECT_NE(what.find("q has size 30, expected 31"), std::string::npos) << what;
  }
  EXPECT_NO_THROW(PROXIMA_CHECK(true, ValueError, "never"));
  EXPECT_THROW(PROXIMA_THROW(ParseError, "x"), Error);
}

// read_file: a file's bytes as they are (a NUL, CR LF, a byte above 0x7f, no final newline), an empty
// file as an empty text, and nothing for a path that cannot be opened or names a directory.
TEST(ReadFile, GivesTheBytesAsTheyAreOrNothing) {
  const std::string path = ::testing::TempDir() + "proxima_read_file.bin";
  const std::string bytes("a\0b\r\n\xff{", 7);
  {
    std::ofstream f(path, std::ios::binary);
    f << bytes;
  }
  const auto text = read_file(path);
  ASSERT_TRUE(text.has_value());
  EXPECT_EQ(*text, bytes);
  { std::ofstream f(path, std::ios::binary | std::ios::trunc); }
  const auto empty = read_file(path);
  ASSERT_TRUE(empty.has_value());
  EXPECT_TRUE(empty->empty());
  std::remove(path.c_str());
  EXPECT_FALSE(read_file(path).has_value());
  EXPECT_FALSE(read_file(::testing::TempDir() + "no/such/dir/file.json").has_value());
  EXPECT_FALSE(read_file(::testing::TempDir()).has_value());  // a directory
}

TEST(Status, EveryStatusHasAName) {
  for (auto s : {SolveStatus::Converged, SolveStatus::Acceptable, SolveStatus::IterationLimit,
                 SolveStatus::TimeLimit, SolveStatus::Infeasible, SolveStatus::NumericalFailure,
                 SolveStatus::NonFiniteValue, SolveStatus::InvalidProblem}) {
    EXPECT_STRNE(to_string(s), "unknown");
  }
}

TEST(LogSumExp, MatchesDirectSumAndStaysFiniteFarAway) {
  Eigen::Vector3d a(0.1, -2.0, 1.5);
  const double direct = std::log(std::exp(0.1) + std::exp(-2.0) + std::exp(1.5));
  EXPECT_NEAR(log_sum_exp(a), direct, 1e-15);
  Eigen::Vector3d far(-1e7, -1e7 - 1.0, -2e7);  // the naive sum underflows to log(0)
  const double v = log_sum_exp(far);
  EXPECT_TRUE(std::isfinite(v));
  EXPECT_NEAR(v, -1e7 + std::log1p(std::exp(-1.0)), 1e-8);
  Eigen::Vector3d r = far;
  const double v2 = softmax_in_place(r);
  EXPECT_DOUBLE_EQ(v, v2);
  EXPECT_NEAR(r.sum(), 1.0, 1e-15);
  EXPECT_NEAR(r(0) / r(1), std::exp(1.0), 1e-12);
  EXPECT_EQ(r(2), 0.0);
}

TEST(NumDiff, GradientJacobianHessianOfKnownFunctions) {
  auto f = [](const VecXd& x) { return std::sin(x(0)) * x(1) * x(1) + std::exp(x(2)); };
  auto grad = [](const VecXd& x) {
    VecXd g(3);
    g << std::cos(x(0)) * x(1) * x(1), 2 * std::sin(x(0)) * x(1), std::exp(x(2));
    return g;
  };
  VecXd x(3);
  x << 0.3, -1.2, 0.5;
  EXPECT_LT(numdiff::relative_error(numdiff::gradient<double>(f, x), grad(x)), 1e-9);
  MatXd H(3, 3);
  H << -std::sin(x(0)) * x(1) * x(1), 2 * std::cos(x(0)) * x(1), 0, 2 * std::cos(x(0)) * x(1),
      2 * std::sin(x(0)), 0, 0, 0, std::exp(x(2));
  EXPECT_LT(numdiff::relative_error(numdiff::hessian_from_gradient<double>(grad, x), H), 1e-9);
  EXPECT_LT(numdiff::relative_error(numdiff::hessian<double>(f, x), H), 1e-6);
}

TEST(Rng, SameSeedSameStreamDifferentStreamsDiffer) {
  Rng a(42, 3), b(42, 3), c(42, 4), d(43, 3);
  for (int i = 0; i < 100; ++i) {
    const auto va = a();
    EXPECT_EQ(va, b());
    EXPECT_NE(va, c());
    EXPECT_NE(va, d());
  }
}

TEST(Rng, UniformAndNormalMoments) {
  Rng rng(7);
  const int n = 200000;
  double su = 0, suu = 0, sn = 0, snn = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    su += u;
    suu += u * u;
    const double z = rng.normal();
    sn += z;
    snn += z * z;
  }
  // Mean and variance within 5 standard errors.
  EXPECT_NEAR(su / n, 0.5, 5 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(suu / n - (su / n) * (su / n), 1.0 / 12, 5 * 0.0745 / std::sqrt(n));
  EXPECT_NEAR(sn / n, 0.0, 5 / std::sqrt(n));
  EXPECT_NEAR(snn / n, 1.0, 5 * std::sqrt(2.0 / n));
}

TEST(Rng, IndexIsUniformAndInRange) {
  Rng rng(11);
  int counts[7] = {0};
  const int n = 70000;
  for (int i = 0; i < n; ++i) {
    const auto k = rng.index(7);
    ASSERT_LT(k, 7u);
    ++counts[k];
  }
  for (int c : counts) EXPECT_NEAR(c, n / 7.0, 5 * std::sqrt(n / 7.0));
  EXPECT_THROW(rng.index(0), ValueError);
}

}  // namespace
}  // namespace proxima

#include "proxima/core/sincos.hpp"

namespace proxima {
namespace {

double ulp_error(double a, double ref) {
  if (a == ref) return 0;
  const double u = std::nextafter(std::abs(ref), INFINITY) - std::abs(ref);
  return std::abs(a - ref) / std::max(u, 1e-300);
}

TEST(SinCos, MatchesLibmWithinTwoUlpOrAbsolute1e16) {
  Rng rng(17);
  std::vector<double> x;
  for (int i = 0; i < 200000; ++i) x.push_back(rng.uniform(-4.0, 4.0));
  for (int i = 0; i < 20000; ++i) x.push_back(rng.uniform(-1e5, 1e5));
  for (int k = -8; k <= 8; ++k) {  // around the quadrant boundaries
    x.push_back(k * 1.5707963267948966);
    x.push_back(std::nextafter(k * 1.5707963267948966, 10.0));
    x.push_back(std::nextafter(k * 1.5707963267948966, -10.0));
  }
  std::vector<double> s(x.size()), c(x.size());
  sincos_array(x.data(), s.data(), c.data(), int(x.size()));
  double worst = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double es = std::abs(s[i] - std::sin(x[i])) <= 1e-16 ? 0 : ulp_error(s[i], std::sin(x[i]));
    const double ec = std::abs(c[i] - std::cos(x[i])) <= 1e-16 ? 0 : ulp_error(c[i], std::cos(x[i]));
    worst = std::max({worst, es, ec});
    ASSERT_LE(std::max(es, ec), 2.0) << "x = " << x[i];
  }
  std::printf("[ info     ] worst error: %.2f ulp\n", worst);
}

TEST(SinCos, LargeAndNonFiniteAnglesFallBackToLibm) {
  double x[3] = {1e7, std::numeric_limits<double>::quiet_NaN(), 0.5}, s[3], c[3];
  sincos_array(x, s, c, 3);
  EXPECT_EQ(s[0], std::sin(1e7));
  EXPECT_TRUE(std::isnan(s[1]) && std::isnan(c[1]));
  EXPECT_EQ(c[2], std::cos(0.5));
  float xf[2] = {0.25f, -3.0f}, sf[2], cf[2];
  sincos_array(xf, sf, cf, 2);
  EXPECT_EQ(sf[1], std::sin(-3.0f));
}

}  // namespace
}  // namespace proxima

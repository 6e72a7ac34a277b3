// The branch-free exponential of density/fast_exp.hpp against libm.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "proxima/core/random.hpp"
#include "proxima/density/fast_exp.hpp"

namespace proxima {
namespace {

/// Distance in units in the last place between two positive doubles.
std::int64_t ulp_distance(double a, double b) {
  std::int64_t ia, ib;
  std::memcpy(&ia, &a, 8);
  std::memcpy(&ib, &b, 8);
  return ia > ib ? ia - ib : ib - ia;
}

TEST(FastExp, WithinThreeUlpOfLibmOverTheRange) {
  Rng rng(1);
  std::int64_t worst = 0;
  double worst_x = 0;
  std::vector<double> xs;
  for (int k = 0; k < 2000000; ++k) xs.push_back(-700.0 + 1409.0 * rng.uniform());
  for (double x : {-700.0, -699.999, -1e-300, 0.0, 1e-300, 0.34657359027997264, -0.34657359027997264, 1.0,
                   709.0, 708.9999, -0.5, 0.5})
    xs.push_back(x);
  for (double x : xs) {
    const std::int64_t u = ulp_distance(detail::exp_reduced(x), std::exp(x));
    if (u > worst) {
      worst = u;
      worst_x = x;
    }
  }
  EXPECT_LE(worst, 3) << "at x = " << worst_x;
  EXPECT_EQ(detail::exp_reduced(0.0), 1.0);
}

TEST(FastExp, ClampedInPlaceAgreesWithTheScalarOne) {
  Rng rng(2);
  std::vector<double> p(101), shift(101);
  for (std::size_t k = 0; k < p.size(); ++k) {
    p[k] = -900.0 + 1500.0 * rng.uniform();
    shift[k] = 100.0 * (rng.uniform() - 0.5);
  }
  std::vector<double> q = p;
  detail::exp_clamped_in_place(q.data(), shift.data(), long(q.size()));
  int clamped = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    EXPECT_EQ(q[k], detail::exp_reduced(std::max(p[k] + shift[k], -600.0)));
    EXPECT_GE(q[k], 2.6e-261);  // exp(-600): products with it stay normal numbers
    clamped += p[k] + shift[k] < -600.0;
  }
  EXPECT_GT(clamped, 0);
}

}  // namespace
}  // namespace proxima

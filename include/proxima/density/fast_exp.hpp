// proxima/density/fast_exp.hpp: a branch-free exponential for double that compilers vectorise.
//
// For x in [-700, 709]: k = round(x / ln 2) (by the 1.5 * 2^52 shifter), r = x - k ln2 by a two-part
// Cody-Waite reduction (ln2_hi has 32 significant bits, so k ln2_hi is exact for |k| < 2^21), then
// exp(r) on |r| <= ln2 / 2 by its Taylor series to degree 12 (truncation r^13 / 13! < 1.7e-16
// relative; Estrin's scheme), times 2^k written into the exponent bits. Measured error against libm
// (tests/density/test_fast_exp, 2e6 points over the range): <= 3 ulp. No division and no branch: one loop
// over 8 lanes becomes a few SIMD instructions (AVX-512: one register), where Eigen's exp has a division. The
// density kernels clamp the arguments at kExpClamp = -600, which keeps every result and every product with it
// a normal number (subnormal operations cost a ~20 ns microcode assist on x86).
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace proxima {
namespace detail {

/// exp(x) for x in [-700, 709] (no check; see the header comment).
inline double exp_reduced(double x) {
  constexpr double log2e = 1.4426950408889634074;
  constexpr double shifter = 6755399441055744.0;         // 1.5 * 2^52
  constexpr double ln2_hi = 6.93147180369123816490e-01;  // 0x3FE62E42FEE00000 (fdlibm)
  constexpr double ln2_lo = 1.90821492927058770002e-10;  // 0x3DEA39EF35793C76
  const double t = x * log2e + shifter;
  const double kd = t - shifter;
  const double r = (x - kd * ln2_hi) - kd * ln2_lo;
  // Estrin's scheme: depth 5 instead of Horner's 12, for a few more multiplications.
  constexpr double c2 = 0.5, c3 = 1.0 / 6.0, c4 = 1.0 / 24.0, c5 = 1.0 / 120.0, c6 = 1.0 / 720.0,
                   c7 = 1.0 / 5040.0, c8 = 1.0 / 40320.0, c9 = 1.0 / 362880.0, c10 = 1.0 / 3628800.0,
                   c11 = 1.0 / 39916800.0, c12 = 1.0 / 479001600.0;
  const double r2 = r * r;
  const double r4 = r2 * r2;
  const double r8 = r4 * r4;
  const double q01 = 1.0 + r, q23 = c2 + c3 * r, q45 = c4 + c5 * r, q67 = c6 + c7 * r, q89 = c8 + c9 * r,
               q1011 = c10 + c11 * r;
  const double q03 = q01 + q23 * r2, q47 = q45 + q67 * r2, q811 = q89 + q1011 * r2;
  const double q07 = q03 + q47 * r4, q812 = q811 + c12 * r4;
  const double p = q07 + q812 * r8;
  // 2^k: the low bits of t hold k (two's complement), so bits(t) - bits(shifter) = k.
  std::uint64_t tb, sb;
  std::memcpy(&tb, &t, 8);
  std::memcpy(&sb, &shifter, 8);
  const std::uint64_t kb = tb - sb;
  const std::uint64_t scale_bits = (kb + 1023u) << 52;
  double scale;
  std::memcpy(&scale, &scale_bits, 8);
  return p * scale;
}

/// The density kernels clamp their exponents at -600: exp(-600) = 2.7e-261 is far enough above the
/// subnormal range (< 2.2e-308) that neither the exponentials nor their products with the other
/// factors of a density's derivatives are subnormal; every subnormal operation costs a microcode
/// assist (~20 ns) on x86. The clamped terms weigh < 1e-106 of the sums the kernels accept.
constexpr double kExpClamp = -600.0;

/// Smallest sum of exponentials the unshifted evaluation accepts: sqrt of the smallest normal number,
/// so that the terms lost to underflow weigh less than 1e-154 (double) or 1e-19 (float) of the sum.
template <class S>
double unshifted_floor() {
  if constexpr (std::is_same<S, float>::value) {
    return 1.0842021724855044e-19;  // sqrt(FLT_MIN)
  } else {
    return 1.4916681462400413e-154;  // sqrt(DBL_MIN)
  }
}

/// Lower clamp of the exponents: exp(-600) = 2.7e-261 (double), exp(-70) = 4e-31 (float). Far below
/// the normal range's end, so that neither the exponential nor its products with the a_k and the
/// Hessian terms are subnormal numbers, each of which costs a microcode assist on x86 (measured: with
/// a clamp at -700, such assists cost 10-20 ns per evaluation at some points).
/// A clamped term changes the sum by less than 2.7e-261, i.e. < 1e-106 relative to a sum accepted
/// above unshifted_floor (fast path) or >= 1 (shifted path); float: < 4e-12.
template <class S>
double exp_clamp() {
  if constexpr (std::is_same<S, float>::value) {
    return -70.0;
  } else {
    return kExpClamp;
  }
}

/// p[k] = exp(max(p[k] + shift[k], kExpClamp)) for k < n, in place (the arguments <= 709, not NaN).
/// Two simple loops, both vectorised (fused, g++ 12 does not vectorise the clamp for baseline SSE2).
inline void exp_clamped_in_place(double* p, const double* shift, long n) {
  for (long k = 0; k < n; ++k) p[k] = std::max(p[k] + shift[k], kExpClamp);
  for (long k = 0; k < n; ++k) p[k] = exp_reduced(p[k]);
}

}  // namespace detail
}  // namespace proxima

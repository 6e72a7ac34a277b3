// proxima/core/sincos.hpp: sine and cosine of an array of angles, vectorisable.
//
// For double, with every |x| <= 1e5: x = k pi/2 + r with k = round(2x/pi) and r obtained by a
// three-part Cody-Waite reduction (exact to ~1 ulp there), then the Taylor series of sin and cos on
// |r| <= pi/4 to degrees 19 and 18 (truncation < 1e-20, below half an ulp), then the quadrant k mod 4
// permutes and negates. The loop has no branch, so the compiler vectorises it: forward kinematics
// evaluates all joint angles at once instead of calling libm's sincos per joint. Maximum error
// against libm: 2 ulp over [-1e5, 1e5] (tests/core). Other scalar types, larger or non-finite
// angles: std::sin and std::cos (found by ADL for AD types).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#include "proxima/core/config.hpp"

namespace proxima {

namespace detail {

/// Horner's rule with the leading coefficient first: horner(x, c_n, c_n-1, ..., c_0) = (c_n x + c_n-1) x
/// + ... + c_0, one multiplication and one addition per coefficient, in that order (inlined: the
/// coefficients stay compile-time constants).
PROXIMA_ALWAYS_INLINE double horner(double, double p) {
  return p;
}
template <class... C>
PROXIMA_ALWAYS_INLINE double horner(double x, double p, double c, C... rest) {
  return horner(x, p * x + c, rest...);
}

// Without -mavx2, GCC on x86-64 Linux also compiles an AVX2 clone of the kernel and picks it at load
// time (function multi-versioning): 4 lanes instead of 2 where the CPU has them. The clone has no FMA,
// so both versions perform the same IEEE operations and give the same bits on every x86-64 CPU.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__) && \
    !defined(__AVX2__)
#define PROXIMA_SINCOS_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define PROXIMA_SINCOS_CLONES
#endif

PROXIMA_SINCOS_CLONES inline void sincos_reduced(const double* x, double* s, double* c, int n) {
  constexpr double two_over_pi = 0.63661977236758134308;
  // pi/2 = p1 + p2 + p3 + O(1e-37), p1 and p2 with 33 significant bits so that k p1 and k p2 are
  // exact for |k| < 2^20 (|x| <= 1e5 gives |k| < 2^16).
  constexpr double p1 = 0x1.921fb544p+0;
  constexpr double p2 = 0x1.0b4611a6p-34;
  constexpr double p3 = 0x1.3198a2e037073p-69;
  constexpr double shifter = 6755399441055744.0;  // 1.5 * 2^52: adding it rounds to an integer
  for (int i = 0; i < n; ++i) {
    const double t = x[i] * two_over_pi + shifter;  // 1.5 2^52 + k: the low mantissa bits are k mod 2^51
    const double kd = t - shifter;
    const double r = ((x[i] - kd * p1) - kd * p2) - kd * p3;
    const double r2 = r * r;
    // sin r = r (1 - r^2/3! + r^4/5! - ...), cos r = 1 - r^2/2! + r^4/4! - ...
    // (p r2 - c is p r2 + (-c) to the bit, so the negative coefficients are written as such.)
    const double ps = horner(r2, -1.0 / 121645100408832000.0,  // -1/19!
                             1.0 / 355687428096000.0,          // 1/17!
                             -1.0 / 1307674368000.0,           // -1/15!
                             1.0 / 6227020800.0,               // 1/13!
                             -1.0 / 39916800.0,                // -1/11!
                             1.0 / 362880.0,                   // 1/9!
                             -1.0 / 5040.0,                    // -1/7!
                             1.0 / 120.0,                      // 1/5!
                             -1.0 / 6.0);                      // -1/3!
    const double sr = r + r * r2 * ps;
    const double pc = horner(r2, 1.0 / 6402373705728000.0,  // 1/18!
                             -1.0 / 20922789888000.0,       // -1/16!
                             1.0 / 87178291200.0,           // 1/14!
                             -1.0 / 479001600.0,            // -1/12!
                             1.0 / 3628800.0,               // 1/10!
                             -1.0 / 40320.0,                // -1/8!
                             1.0 / 720.0,                   // 1/6!
                             -1.0 / 24.0,                   // -1/4!
                             0.5);                          // 1/2!
    const double cr = 1.0 - r2 * pc;
    // Quadrant k mod 4 with integer operations on the bit patterns (no branch, no conversion), so
    // that the loop vectorises even on baseline x86-64 (SSE2):
    //   k = 0: (sin, cos) = ( sr,  cr)   k = 1: ( cr, -sr)   k = 2: (-sr, -cr)   k = 3: (-cr,  sr)
    std::uint64_t kb, sb, cb;
    std::memcpy(&kb, &t, 8);
    std::memcpy(&sb, &sr, 8);
    std::memcpy(&cb, &cr, 8);
    const std::uint64_t swap = 0 - (kb & 1);  // all ones for odd k
    std::uint64_t so = (cb & swap) | (sb & ~swap);
    std::uint64_t co = (sb & swap) | (cb & ~swap);
    so ^= (kb & 2) << 62;        // sign flip for k = 2, 3
    co ^= ((kb + 1) & 2) << 62;  // sign flip for k = 1, 2
    std::memcpy(&s[i], &so, 8);
    std::memcpy(&c[i], &co, 8);
  }
}

}  // namespace detail

/// s[i] = sin(x[i]), c[i] = cos(x[i]) for i < n.
template <class S>
void sincos_array(const S* x, S* s, S* c, int n) {
  using std::cos;
  using std::sin;
  for (int i = 0; i < n; ++i) {
    s[i] = sin(x[i]);
    c[i] = cos(x[i]);
  }
}

inline void sincos_array(const double* x, double* s, double* c, int n) {
  bool in_range = true;
  for (int i = 0; i < n; ++i) in_range &= std::abs(x[i]) <= 1e5;  // false for NaN too
  if (in_range) {
    detail::sincos_reduced(x, s, c, n);
  } else {
    for (int i = 0; i < n; ++i) {
      s[i] = std::sin(x[i]);
      c[i] = std::cos(x[i]);
    }
  }
}

}  // namespace proxima

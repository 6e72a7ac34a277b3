// proxima/core/config.hpp: the force-inline macro and the mathematical constants.
//
//   kPi       = pi
//   kTwoPi    = 2 pi
//   kLogTwoPi = log(2 pi)
//
// The constants are doubles, written with more digits than a double holds; code templated on the
// scalar S writes S(kPi) (AutoDiffScalar has no constexpr constructor).
#pragma once

/// Inlines a function even where the compiler's heuristics would not (the hot kernels: joint
/// placements, capsule tests, GMM chunks).
#if defined(__GNUC__)
#define PROXIMA_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define PROXIMA_ALWAYS_INLINE inline
#endif

namespace proxima {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 6.283185307179586476925286766559;
constexpr double kLogTwoPi = 1.8378770664093454835606594728112;

}  // namespace proxima

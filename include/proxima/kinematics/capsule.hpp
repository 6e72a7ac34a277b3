// proxima/kinematics/capsule.hpp: capsules (a segment [a, b] swept by a ball of radius r) and the
// distance between two of them.
//
// dist(C1, C2) = min_{x in [a1,b1], y in [a2,b2]} |x - y| - r1 - r2; the capsules intersect when it is
// < 0. The closest points of two segments are found by minimising |P1 + s d1 - P2 - t d2|^2 over the
// unit square: the unconstrained minimiser of the quadratic in (s, t), clamped to [0, 1], then the other
// parameter recomputed and clamped (exact for segments; parallel and degenerate segments handled).
#pragma once

#include <string>

#include "proxima/core/fwd.hpp"

namespace proxima {

template <class S>
struct Capsule {
  std::string name;             ///< the URDF link(s) it covers
  int body = 0;                 ///< body it is attached to
  Vec3<S> a = Vec3<S>::Zero();  ///< segment end points in the body frame, m
  Vec3<S> b = Vec3<S>::Zero();
  S radius = S(0);  ///< m

  /// Radius of the ball centred at (a + b) / 2 that contains the capsule.
  S bounding_radius() const { return S(0.5) * (b - a).norm() + radius; }
};

template <class S>
inline S clamp01(S x) {
  return x < S(0) ? S(0) : (x > S(1) ? S(1) : x);
}

namespace detail {

/// The parameters (s, t) in [0, 1]^2 of the closest points p1 + s d1 and p2 + t d2 of two segments,
/// d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2.
template <class S>
void segment_closest_parameters(const Vec3<S>& d1, const Vec3<S>& d2, const Vec3<S>& r, S& s, S& t) {
  const S a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  const S tiny = S(1e-24);
  if (a <= tiny && e <= tiny) {
    s = t = S(0);
  } else if (a <= tiny) {
    s = S(0);
    t = clamp01(f / e);
  } else {
    const S c = d1.dot(r);
    if (e <= tiny) {
      t = S(0);
      s = clamp01(-c / a);
    } else {
      const S bb = d1.dot(d2);
      const S denom = a * e - bb * bb;  // >= 0; 0 for parallel segments
      s = denom > tiny * a * e ? clamp01((bb * f - c * e) / denom) : S(0);
      t = (bb * s + f) / e;
      if (t < S(0)) {
        t = S(0);
        s = clamp01(-c / a);
      } else if (t > S(1)) {
        t = S(1);
        s = clamp01((bb - c) / a);
      }
    }
  }
}

/// x1 - x2 for the closest points x1 = p1 + s (q1 - p1) of [p1, q1] and x2 = p2 + t (q2 - p2) of
/// [p2, q2], with their parameters s and t.
template <class S>
Vec3<S> segment_closest_offset(const Vec3<S>& p1, const Vec3<S>& q1, const Vec3<S>& p2, const Vec3<S>& q2,
                               S& s, S& t) {
  const Vec3<S> d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  segment_closest_parameters(d1, d2, r, s, t);
  return r + s * d1 - t * d2;
}

}  // namespace detail

/// Squared distance between the segments [p1, q1] and [p2, q2].
template <class S>
S segment_segment_distance_squared(const Vec3<S>& p1, const Vec3<S>& q1, const Vec3<S>& p2,
                                   const Vec3<S>& q2) {
  S s, t;
  return detail::segment_closest_offset(p1, q1, p2, q2, s, t).squaredNorm();
}

/// Signed distance between two capsules given by their world end points and radii (< 0: overlap).
template <class S>
S capsule_distance(const Vec3<S>& a1, const Vec3<S>& b1, S r1, const Vec3<S>& a2, const Vec3<S>& b2, S r2) {
  using std::sqrt;
  return sqrt(segment_segment_distance_squared(a1, b1, a2, b2)) - r1 - r2;
}

}  // namespace proxima

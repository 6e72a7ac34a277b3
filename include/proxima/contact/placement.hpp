// proxima/contact/placement.hpp: rigid placements of contacts, M = (R, p) acting as x -> R x + p, and
// the SO(3) maps the swing trajectories interpolate with.
//
//   exp([w]x) = I + sin(t)/t [w]x + (1 - cos(t))/t^2 [w]x^2,  t = |w|     (Rodrigues)
//   log(R) = w with exp([w]x) = R, |w| in [0, pi]
//   roll-pitch-yaw (URDF): R = Rz(yaw) Ry(pitch) Rx(roll)
//
// (A Placement is what kinematics/se3.hpp calls SE3; contact/ keeps its own small type so that it
// depends on core/ only.)
#pragma once

#include <cmath>

#include <Eigen/Geometry>

#include "proxima/core/fwd.hpp"

namespace proxima {

template <class S>
struct Placement {
  Mat3<S> R = Mat3<S>::Identity();
  Vec3<S> p = Vec3<S>::Zero();

  Placement() = default;
  Placement(const Mat3<S>& R_, const Vec3<S>& p_) : R(R_), p(p_) {}

  /// R x + p: a point given in this frame, in the outer frame.
  template <class D>
  Vec3<S> act(const Eigen::MatrixBase<D>& x) const {
    return R * x + p;
  }
  /// The composition (R R_o, p + R p_o).
  Placement operator*(const Placement& o) const { return Placement(R * o.R, p + R * o.p); }
  bool operator==(const Placement& o) const { return R == o.R && p == o.p; }
  bool operator!=(const Placement& o) const { return !(*this == o); }
};

using Placementd = Placement<double>;

namespace so3 {

/// exp([w]x) by Rodrigues' formula (second-order series below |w| = 1e-8).
template <class S>
Mat3<S> exp(const Vec3<S>& w) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const S t2 = w.squaredNorm();
  const Mat3<S> W = skew(w);
  if (t2 < S(1e-16)) return Mat3<S>::Identity() + W + S(0.5) * W * W;
  const S t = sqrt(t2);
  return Mat3<S>::Identity() + (sin(t) / t) * W + ((S(1) - cos(t)) / t2) * W * W;
}

/// The rotation vector w, |w| <= pi, with exp(w) = R (R orthonormal).
template <class S>
Vec3<S> log(const Mat3<S>& R) {
  const Eigen::AngleAxis<S> aa(R);
  return aa.angle() * aa.axis();
}

/// URDF roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll).
template <class S>
Mat3<S> from_rpy(S roll, S pitch, S yaw) {
  return (Eigen::AngleAxis<S>(yaw, Vec3<S>::UnitZ()) * Eigen::AngleAxis<S>(pitch, Vec3<S>::UnitY()) *
          Eigen::AngleAxis<S>(roll, Vec3<S>::UnitX()))
      .toRotationMatrix();
}

/// max |R^T R - I|: how far R is from a rotation.
template <class S>
S orthonormality_error(const Mat3<S>& R) {
  return (R.transpose() * R - Mat3<S>::Identity()).cwiseAbs().maxCoeff();
}

}  // namespace so3
}  // namespace proxima

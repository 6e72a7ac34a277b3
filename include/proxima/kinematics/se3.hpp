// proxima/kinematics/se3.hpp: rigid transforms M = (R, p), acting as x -> R x + p.
//
// Composition M_a * M_b = (R_a R_b, p_a + R_a p_b); inverse (R^T, -R^T p). URDF's roll-pitch-yaw is
// R = Rz(yaw) Ry(pitch) Rx(roll). Quaternions are stored (x, y, z, w) in configuration vectors, as in
// Pinocchio; from_quaternion accepts non-unit quaternions and normalises them.
#pragma once

#include <cmath>

#include "proxima/core/fwd.hpp"

namespace proxima {

template <class S>
struct SE3 {
  Mat3<S> R = Mat3<S>::Identity();
  Vec3<S> p = Vec3<S>::Zero();

  SE3() = default;
  SE3(const Mat3<S>& R_, const Vec3<S>& p_) : R(R_), p(p_) {}

  static SE3 Identity() { return SE3(); }

  /// R x + p
  template <class D>
  Vec3<S> act(const Eigen::MatrixBase<D>& x) const {
    return R * x + p;
  }
  /// R^T (x - p): the point x (in the outer frame) expressed in this frame.
  template <class D>
  Vec3<S> act_inv(const Eigen::MatrixBase<D>& x) const {
    return R.transpose() * (x - p);
  }
  SE3 inverse() const { return SE3(R.transpose(), -(R.transpose() * p)); }
  SE3 operator*(const SE3& o) const { return SE3(R * o.R, p + R * o.p); }

  template <class T>
  SE3<T> cast() const {
    return SE3<T>(R.template cast<T>(), p.template cast<T>());
  }
  bool operator==(const SE3& o) const { return R == o.R && p == o.p; }
  bool operator!=(const SE3& o) const { return !(*this == o); }
  bool is_approx(const SE3& o, S tol) const {
    using std::abs;
    return (R - o.R).cwiseAbs().maxCoeff() <= tol && (p - o.p).cwiseAbs().maxCoeff() <= tol;
  }
};

using SE3d = SE3<double>;

/// URDF roll-pitch-yaw: R = Rz(y) Ry(p) Rx(r).
template <class S>
Mat3<S> rotation_from_rpy(S r, S p, S y) {
  using std::cos;
  using std::sin;
  const S cr = cos(r), sr = sin(r), cp = cos(p), sp = sin(p), cy = cos(y), sy = sin(y);
  Mat3<S> R;
  R << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,   //
      -sp, cp * sr, cp * cr;
  return R;
}

/// Rotation of a quaternion (x, y, z, w), normalised on the fly (any non-zero quaternion is accepted).
template <class S>
Mat3<S> rotation_from_quaternion(S x, S y, S z, S w) {
  const S n2 = x * x + y * y + z * z + w * w;
  const S s = S(2) / n2;
  const S xx = s * x * x, yy = s * y * y, zz = s * z * z;
  const S xy = s * x * y, xz = s * x * z, yz = s * y * z;
  const S wx = s * w * x, wy = s * w * y, wz = s * w * z;
  Mat3<S> R;
  R << S(1) - yy - zz, xy - wz, xz + wy,  //
      xy + wz, S(1) - xx - zz, yz - wx,   //
      xz - wy, yz + wx, S(1) - xx - yy;
  return R;
}

/// max |R^T R - I|: how far R is from a rotation.
template <class S>
S rotation_error(const Mat3<S>& R) {
  return (R.transpose() * R - Mat3<S>::Identity()).cwiseAbs().maxCoeff();
}

/// exp: so(3) -> SO(3), Rodrigues' formula (series near zero).
template <class D>
Mat3<typename D::Scalar> exp3(const Eigen::MatrixBase<D>& w) {
  using S = typename D::Scalar;
  using std::cos;
  using std::sin;
  using std::sqrt;
  const S t2 = w.squaredNorm();
  const Mat3<S> K = skew(w);
  S a, b;  // sin(t)/t, (1 - cos t)/t^2
  if (t2 < S(1e-8)) {
    a = S(1) - t2 / S(6);
    b = S(0.5) - t2 / S(24);
  } else {
    const S t = sqrt(t2);
    a = sin(t) / t;
    b = (S(1) - cos(t)) / t2;
  }
  return Mat3<S>::Identity() + a * K + b * K * K;
}

/// log: SO(3) -> so(3), the rotation vector of R (angle in [0, pi]).
template <class S>
Vec3<S> log3(const Mat3<S>& R) {
  using std::acos;
  using std::atan2;
  using std::max;
  using std::min;
  using std::sqrt;
  const Vec3<S> v(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  const S c = (R.trace() - S(1)) / S(2);
  const S s = v.norm() / S(2);
  const S t = atan2(s, c);
  if (s > S(1e-6)) return (t / (S(2) * s)) * v;
  if (c > S(0)) return S(0.5) * v;  // small angle: t/sin(t) ~ 1
  // Angle close to pi: the axis is the eigenvector of R for eigenvalue 1, from R + I = 2 a a^T.
  const Mat3<S> B = (R + Mat3<S>::Identity()) / S(2);
  Index k = 0;
  B.diagonal().maxCoeff(&k);
  Vec3<S> a = B.col(k) / sqrt(max(B(k, k), S(1e-300)));
  if (a.dot(v) < S(0)) a = -a;
  return t * a.normalized();
}

/// The right Jacobian of SO(3): exp3(w + d) = exp3(w) exp3(Jr(w) d + O(|d|^2)),
///   Jr(w) = I - (1 - cos t)/t^2 [w]x + (t - sin t)/t^3 [w]x^2,  t = |w| (series near zero).
/// A local parametrisation R = R0 exp3(w) moves with body angular velocity Jr(w) dw.
template <class D>
Mat3<typename D::Scalar> right_jacobian3(const Eigen::MatrixBase<D>& w) {
  using S = typename D::Scalar;
  using std::cos;
  using std::sin;
  using std::sqrt;
  const S t2 = w.squaredNorm();
  const Mat3<S> K = skew(w);
  S b, c;  // (1 - cos t)/t^2, (t - sin t)/t^3
  if (t2 < S(1e-8)) {
    b = S(0.5) - t2 / S(24);
    c = S(1) / S(6) - t2 / S(120);
  } else {
    const S t = sqrt(t2);
    b = (S(1) - cos(t)) / t2;
    c = (t - sin(t)) / (t2 * t);
  }
  return Mat3<S>::Identity() - b * K + c * K * K;
}

/// The inverse of right_jacobian3 (|w| < pi): d log3(R0^T R) = Jr^{-1}(w) (R^T dR)^v at R = R0 exp3(w),
///   Jr^{-1}(w) = I + [w]x / 2 + (1/t^2 - (1 + cos t) / (2 t sin t)) [w]x^2.
template <class D>
Mat3<typename D::Scalar> right_jacobian3_inverse(const Eigen::MatrixBase<D>& w) {
  using S = typename D::Scalar;
  using std::cos;
  using std::sin;
  using std::sqrt;
  const S t2 = w.squaredNorm();
  const Mat3<S> K = skew(w);
  S c;
  if (t2 < S(1e-8)) {
    c = S(1) / S(12) + t2 / S(720);
  } else {
    const S t = sqrt(t2);
    c = S(1) / t2 - (S(1) + cos(t)) / (S(2) * t * sin(t));
  }
  return Mat3<S>::Identity() + S(0.5) * K + c * K * K;
}

}  // namespace proxima

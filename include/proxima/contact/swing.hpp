// proxima/contact/swing.hpp: the trajectory of an end-effector moving between two contacts.
//
// From placement (R0, p0) at t0 to (R1, p1) at t1, with tau = (t - t0) / (t1 - t0) in [0, 1], a unit
// lift direction u (world up for a foot; for a gripper, back along its forearm), the lift fraction
// b in (0, 1/2) and the minimum-jerk blend s(x) = 10 x^3 - 15 x^4 + 6 x^5 (s, s', s'' = 0, 0, 0 at
// x = 0 and 1, 1, 0, 0 at x = 1):
//   along u:        q(tau) = u.p rises from q0 = u.p0 to q_top on [0, b] (blend), stays at q_top on
//                   [b, 1 - b], and falls to q1 = u.p1 on [1 - b, 1] (blend);
//   across u:       (I - u u^T)(p - p0) = (I - u u^T)(p1 - p0) s((tau - b) / (1 - 2b)) on [b, 1 - b];
//   orientation:    R(tau) = R0 exp(s((tau - b) / (1 - 2b)) log(R0^T R1))   (on SO(3)).
// So position, velocity and acceleration (linear and angular) are continuous, velocity and acceleration
// are zero at take-off and landing, and the end-effector moves across u only while at height q_top:
// a foot first rises above every obstacle, then travels, then comes down. For a foot climbing stairs,
// q_top = (highest step nose crossed, or the higher contact) + apex_height, and apex_height >=
// nose_margin, so the sole clears each nose by at least the margin provided the take-off and landing
// soles are at least the margin away from it horizontally (plan_swings checks both).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string_view>
#include <vector>

#include "proxima/core/exception.hpp"
#include "proxima/core/fwd.hpp"
#include "proxima/kinematics/se3.hpp"

namespace proxima {

/// Swing parameters (all in metres but lift_fraction).
struct SwingOptions {
  double apex_height = 0.05;    ///< sole apex above the highest nose crossed (or the higher contact)
  double nose_margin = 0.02;    ///< required clearance between a sole and a step nose
  double lift_fraction = 0.25;  ///< fraction of the swing spent rising (and, again, landing), in (0, 0.5)
  double hand_retreat = 0.08;   ///< how far a gripper backs off along its forearm between two grasps
  bool operator==(const SwingOptions& o) const {
    return apex_height == o.apex_height && nose_margin == o.nose_margin && lift_fraction == o.lift_fraction &&
           hand_retreat == o.hand_retreat;
  }
};

/// FieldError unless the lift fraction is in (0, 0.5).
inline void check_lift_fraction(double b, std::string_view field = "lift_fraction") {
  PROXIMA_CHECK_FIELD(b > 0 && b < 0.5, field, "expected in (0, 0.5), got " << b);
}

/// FieldError (fields "<field>.apex_height", ...) unless the options are in range: lift_fraction in
/// (0, 0.5), nose_margin >= 0, apex_height > 0 and >= nose_margin, hand_retreat > 0.
inline void check_swing_options(const SwingOptions& o, std::string_view field = "swing") {
  check_lift_fraction(o.lift_fraction, field_path(field, "lift_fraction"));
  PROXIMA_CHECK_FIELD(o.nose_margin >= 0, field_path(field, "nose_margin"),
                      "expected >= 0, got " << o.nose_margin);
  PROXIMA_CHECK_FIELD(o.apex_height >= o.nose_margin && o.apex_height > 0, field_path(field, "apex_height"),
                      "expected > 0 and >= nose_margin = " << o.nose_margin << ", got " << o.apex_height);
  PROXIMA_CHECK_FIELD(o.hand_retreat > 0, field_path(field, "hand_retreat"),
                      "expected > 0, got " << o.hand_retreat);
}

/// Position, orientation and their first two time derivatives (world frame; angular velocity and
/// acceleration as world vectors).
struct EndEffectorMotion {
  SE3d placement;
  Vec3d velocity = Vec3d::Zero();
  Vec3d acceleration = Vec3d::Zero();
  Vec3d angular_velocity = Vec3d::Zero();
  Vec3d angular_acceleration = Vec3d::Zero();
};

namespace detail {
/// s, ds/dx, d2s/dx2 of the minimum-jerk blend, clamped outside [0, 1].
inline Vec3d blend(double x) {
  if (x <= 0) return Vec3d(0, 0, 0);
  if (x >= 1) return Vec3d(1, 0, 0);
  const double x2 = x * x, x3 = x2 * x;
  return Vec3d(x3 * (10 - 15 * x + 6 * x2), 30 * x2 * (1 - x) * (1 - x), 60 * x * (1 - x) * (1 - 2 * x));
}
}  // namespace detail

class SwingSpline {
 public:
  SwingSpline() = default;
  /// t1 > t0; u: lift direction (normalised here); q_top >= max(u.p0, u.p1); lift_fraction in (0, 0.5).
  SwingSpline(double t0, double t1, const SE3d& from, const SE3d& to, const Vec3d& lift_direction,
              double q_top, double lift_fraction)
      : t0_(t0), t1_(t1), from_(from), to_(to), b_(lift_fraction) {
    PROXIMA_CHECK(t1 > t0, ValueError, "SwingSpline: expected t1 > t0, got t0 = " << t0 << ", t1 = " << t1);
    check_lift_fraction(lift_fraction);
    PROXIMA_CHECK(lift_direction.norm() > 0, ValueError, "SwingSpline: lift direction is zero");
    u_ = lift_direction.normalized();
    q0_ = u_.dot(from.p);
    q1_ = u_.dot(to.p);
    PROXIMA_CHECK(q_top >= std::max(q0_, q1_) - 1e-12, ValueError,
                  "SwingSpline: q_top = " << q_top << " is below a contact (" << q0_ << ", " << q1_ << ")");
    qtop_ = q_top;
    const Vec3d d = to.p - from.p;
    across_ = d - u_.dot(d) * u_;
    w_ = log3<double>(from.R.transpose() * to.R);
  }

  double t0() const { return t0_; }
  double t1() const { return t1_; }
  const SE3d& from() const { return from_; }
  const SE3d& to() const { return to_; }
  double q_top() const { return qtop_; }
  const Vec3d& lift_direction() const { return u_; }

  /// The motion at time t (clamped to [t0, t1]).
  EndEffectorMotion at(double t) const {
    using detail::blend;
    const double T = t1_ - t0_;
    const double tau = std::min(1.0, std::max(0.0, (t - t0_) / T));
    // along u
    double q, dq, ddq;
    if (tau <= b_) {
      const Vec3d s = blend(tau / b_);
      q = q0_ + (qtop_ - q0_) * s(0);
      dq = (qtop_ - q0_) * s(1) / (b_ * T);
      ddq = (qtop_ - q0_) * s(2) / (b_ * b_ * T * T);
    } else if (tau >= 1 - b_) {
      const Vec3d s = blend((tau - (1 - b_)) / b_);
      q = qtop_ + (q1_ - qtop_) * s(0);
      dq = (q1_ - qtop_) * s(1) / (b_ * T);
      ddq = (q1_ - qtop_) * s(2) / (b_ * b_ * T * T);
    } else {
      q = qtop_;
      dq = ddq = 0;
    }
    // across u and orientation
    const double Tm = (1 - 2 * b_) * T;
    const Vec3d s = blend((tau - b_) / (1 - 2 * b_));
    const Vec3d base = from_.p - q0_ * u_;  // from.p without its u component
    EndEffectorMotion m;
    m.placement.p = base + q * u_ + s(0) * across_;
    m.velocity = dq * u_ + (s(1) / Tm) * across_;
    m.acceleration = ddq * u_ + (s(2) / (Tm * Tm)) * across_;
    m.placement.R = from_.R * exp3(s(0) * w_);
    const Vec3d w_world = from_.R * w_;  // exp(s w) w = w: the world axis is constant
    m.angular_velocity = (s(1) / Tm) * w_world;
    m.angular_acceleration = (s(2) / (Tm * Tm)) * w_world;
    return m;
  }

 private:
  double t0_ = 0, t1_ = 1;
  SE3d from_, to_;
  Vec3d u_ = Vec3d::UnitZ();
  double q0_ = 0, q1_ = 0, qtop_ = 0, b_ = 0.25;
  Vec3d across_ = Vec3d::Zero();
  Vec3d w_ = Vec3d::Zero();
};

/// A step nose: the horizontal edge of a step, parallel to the world y axis, at (x, z) (stairs
/// climbing along world x).
struct Nose {
  double x = 0, z = 0;
};

/// The smallest vertical clearance, over `samples` + 1 instants, between the sole (points in the
/// end-effector frame, the lowest defines the sole) and each nose that the sole covers horizontally
/// to within `margin` (x_nose in [x_min - margin, x_max + margin] of the sole's world points). Returns
/// +inf when no nose is ever covered. `nose_index` and `time` report where the minimum was reached.
inline double min_nose_clearance(const SwingSpline& sw, const std::vector<Vec3d>& sole_points,
                                 const std::vector<Nose>& noses, double margin, int samples = 400,
                                 int* nose_index = nullptr, double* time = nullptr) {
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= samples; ++i) {
    const double t = sw.t0() + (sw.t1() - sw.t0()) * i / samples;
    const SE3d M = sw.at(t).placement;
    double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, zmin = xmin;
    for (const auto& r : sole_points) {
      const Vec3d w = M.act(r);
      xmin = std::min(xmin, w.x());
      xmax = std::max(xmax, w.x());
      zmin = std::min(zmin, w.z());
    }
    for (size_t j = 0; j < noses.size(); ++j) {
      if (noses[j].x < xmin - margin || noses[j].x > xmax + margin) continue;
      const double c = zmin - noses[j].z;
      if (c < best) {
        best = c;
        if (nose_index) *nose_index = int(j);
        if (time) *time = t;
      }
    }
  }
  return best;
}

}  // namespace proxima

// proxima/kinematics/joint.hpp: joint types known at compile time.
//
// A revolute joint j attaches its child body to its parent body through a constant origin placement
// O_j = (R_o, t) (URDF <origin>, with any fixed joints in between folded in) followed by a rotation of
// angle q about a unit axis a fixed in the child frame:
//
//   oM_child = oM_parent * O_j * (Rot(a, q), 0)
//
// The axis and the kind of origin are template parameters, so that forward kinematics has no runtime
// dispatch: AxisX/AxisY/AxisZ rotate two columns of the parent rotation (12 multiplications), AxisAny
// uses Rodrigues' formula; OriginTranslation skips the origin rotation (every revolute joint of TALOS
// and HRP-2 but the grippers), OriginPlacement applies it. The numbers (t, R_o, a, limits) are data of
// the model (JointParams), not of the type.
//
// Fixed URDF joints are not joints of the kinematic tree: their child links become frames of the
// movable body they hang from, and their masses are merged into it (see kinematics/description.hpp).
#pragma once

#include "proxima/core/config.hpp"
#include "proxima/core/fwd.hpp"

namespace proxima {

struct AxisX {
  static constexpr int index = 0;
};
struct AxisY {
  static constexpr int index = 1;
};
struct AxisZ {
  static constexpr int index = 2;
};
/// Any unit axis, stored in JointParams::axis.
struct AxisAny {
  static constexpr int index = -1;
};

/// The origin is a pure translation (R_o = I).
struct OriginTranslation {
  static constexpr bool has_rotation = false;
};
/// The origin has a rotation (stored in JointParams::origin_R).
struct OriginPlacement {
  static constexpr bool has_rotation = true;
};

/// Numbers of one revolute joint.
template <class S>
struct JointParams {
  Mat3<S> origin_R = Mat3<S>::Identity();  ///< used only with OriginPlacement
  Vec3<S> origin_p = Vec3<S>::Zero();      ///< origin translation in the parent body frame
  Vec3<S> axis = Vec3<S>::UnitZ();         ///< unit axis in the child frame (AxisX/Y/Z: e_x, e_y, e_z)
  S lower = S(0);                          ///< position limits, rad
  S upper = S(0);
  S velocity = S(0);  ///< velocity limit, rad/s (URDF; informative)
  S effort = S(0);    ///< effort limit, N m (URDF; informative)
};

/// A revolute joint about a compile-time axis kind with a compile-time origin kind.
template <class Axis, class Origin = OriginTranslation>
struct Revolute {
  using axis_type = Axis;
  using origin_type = Origin;
  static constexpr int nq = 1;

  /// Child placement (R, p) from the parent placement (Rp, pp), given c = cos q and s = sin q.
  template <class S>
  PROXIMA_ALWAYS_INLINE static void placement(const JointParams<S>& j, const Mat3<S>& Rp, const Vec3<S>& pp,
                                              const S& c, const S& s, Mat3<S>& R, Vec3<S>& p) {
    p.noalias() = pp + Rp * j.origin_p;
    if constexpr (Origin::has_rotation) {
      Mat3<S> Rb;
      Rb.noalias() = Rp * j.origin_R;
      rotate(j, Rb, c, s, R);
    } else {
      rotate(j, Rp, c, s, R);
    }
  }

  /// R = Rb * Rot(axis, q).
  template <class S>
  PROXIMA_ALWAYS_INLINE static void rotate(const JointParams<S>& j, const Mat3<S>& Rb, const S& c, const S& s,
                                           Mat3<S>& R) {
    if constexpr (Axis::index >= 0) {
      constexpr int a = Axis::index;
      constexpr int i1 = (a + 1) % 3;  // Rot_a(q) e_i1 = c e_i1 + s e_i2, Rot_a(q) e_i2 = -s e_i1 + c e_i2
      constexpr int i2 = (a + 2) % 3;
      R.col(a) = Rb.col(a);
      R.col(i1) = c * Rb.col(i1) + s * Rb.col(i2);
      R.col(i2) = c * Rb.col(i2) - s * Rb.col(i1);
    } else {
      // Rodrigues: Rot(a, q) = I + s [a]x + (1 - c) [a]x^2 = c I + s [a]x + (1 - c) a a^T
      const Vec3<S>& a = j.axis;
      Mat3<S> Rq = c * Mat3<S>::Identity() + s * skew(a);
      Rq.noalias() += (S(1) - c) * a * a.transpose();
      R.noalias() = Rb * Rq;
    }
  }
};

}  // namespace proxima

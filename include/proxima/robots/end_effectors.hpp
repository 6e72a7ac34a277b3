// proxima/robots/end_effectors.hpp: the four end-effectors of a humanoid, their names and the contact
// geometry a robot model provides for each (contact points in the end-effector frame).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "proxima/core/exception.hpp"
#include "proxima/core/fwd.hpp"
#include "proxima/kinematics/fwd.hpp"

namespace proxima {

/// The end-effectors whose frames carry a learned CoM density: right foot, left foot, right gripper,
/// left gripper. The integer values index arrays of per-end-effector data (kNumEndEffectors of them,
/// kinematics/fwd.hpp).
enum class EndEffector : int { RF = 0, LF = 1, RH = 2, LH = 3 };

namespace ee {
constexpr EndEffector RF = EndEffector::RF;
constexpr EndEffector LF = EndEffector::LF;
constexpr EndEffector RH = EndEffector::RH;
constexpr EndEffector LH = EndEffector::LH;
constexpr std::array<EndEffector, kNumEndEffectors> all = {RF, LF, RH, LH};
}  // namespace ee

/// "rf", "lf", "rh", "lh": the short names used in file names and JSON fields.
inline const char* to_string(EndEffector e) {
  switch (e) {
    case EndEffector::RF:
      return "rf";
    case EndEffector::LF:
      return "lf";
    case EndEffector::RH:
      return "rh";
    case EndEffector::LH:
      return "lh";
  }
  return "?";
}

/// Parses "rf", "lf", "rh", "lh" (case-sensitive); throws FieldError (a ValueError) naming the string
/// otherwise.
inline EndEffector end_effector_from_string(const std::string& s) {
  for (EndEffector e : ee::all)
    if (s == to_string(e)) return e;
  PROXIMA_THROW_FIELD("", "unknown end-effector '" << s << "', expected one of rf, lf, rh, lh");
}

inline constexpr int index(EndEffector e) {
  return static_cast<int>(e);
}

/// What a contact planner needs to know of a robot: its total mass and, for each end-effector, the
/// contact points expressed in the end-effector frame (the 4 sole vertices for a foot; the grasp
/// points for a gripper). The end-effector frame of a foot has z along the sole's outward normal
/// (pointing up when standing) and its origin on the sole plane.
struct ContactGeometry {
  std::string robot;                                        ///< "talos", "hrp2", ...
  double mass = 0.0;                                        ///< total mass, kg
  std::array<std::string, kNumEndEffectors> frame_names;    ///< URDF frame of each end-effector
  std::array<std::vector<Vec3d>, kNumEndEffectors> points;  ///< contact points in the end-effector frame, m

  const std::vector<Vec3d>& contact_points(EndEffector e) const { return points[index(e)]; }
};

}  // namespace proxima

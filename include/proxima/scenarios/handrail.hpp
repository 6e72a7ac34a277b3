// proxima/scenarios/handrail.hpp: a handrail beside stairs, and the gripper frame that grasps it.
//
// The handrail is a cylinder of radius `radius` parallel to the line of the stairs' noses, `height`
// above it (vertically), at y = -lateral_offset (side right) or +lateral_offset (left); beyond the first
// and last noses it continues along the same line (scenarios/stairs.hpp gives its axis).
// The gripper frame on the rail (contact/contact.hpp): origin on the axis, x along the rail (uphill),
// z = cos(a) s - sin(a) n, with s the horizontal unit vector toward the rail's side, n the unit normal
// to the rail in the vertical plane (pointing up) and a the grasp angle (0: forearm horizontal, reaching
// sideways; pi/2: from above).
#pragma once

#include <cmath>
#include <string>
#include <string_view>
#include <utility>

#include "proxima/core/exception.hpp"
#include "proxima/kinematics/se3.hpp"

namespace proxima {

enum class Side { Right, Left };
inline const char* to_string(Side s) {
  return s == Side::Right ? "right" : "left";
}
/// Parses "right" or "left"; throws FieldError (a ValueError) naming the string otherwise.
inline Side side_from_string(const std::string& s) {
  if (s == "right") return Side::Right;
  if (s == "left") return Side::Left;
  PROXIMA_THROW_FIELD("", "unknown side '" << s << "', expected right or left");
}

struct Handrail {
  double height = 0.9;          ///< m, axis above the line of the noses
  double lateral_offset = 0.5;  ///< m, |y| of the axis
  Side side = Side::Right;
  double radius = 0.02;  ///< m
  bool operator==(const Handrail& o) const {
    return height == o.height && lateral_offset == o.lateral_offset && side == o.side && radius == o.radius;
  }
};

/// FieldError (fields "<field>.height", ...) unless height, lateral_offset and radius are finite and > 0.
inline void check_handrail(const Handrail& h, std::string_view field = "handrail") {
  for (const auto& [v, name] : {std::pair{h.height, "height"}, std::pair{h.lateral_offset, "lateral_offset"},
                                std::pair{h.radius, "radius"}})
    check_positive(v, field_path(field, name));
}

/// The gripper frame grasping the rail `h` at `point` on its axis, the axis going uphill along the unit
/// vector `along`, `up` the axis's unit normal in the vertical plane (pointing up), forearm tilted by
/// `angle` below the horizontal (see the header comment).
inline SE3d rail_grasp_frame(const Handrail& h, const Vec3d& point, const Vec3d& along, const Vec3d& up,
                             double angle) {
  const Vec3d s(0, h.side == Side::Right ? -1.0 : 1.0, 0);
  const Vec3d ez = std::cos(angle) * s - std::sin(angle) * up;
  Mat3d R;
  R.col(0) = along;
  R.col(1) = ez.cross(along);
  R.col(2) = ez;
  return SE3d(R, point);
}

}  // namespace proxima

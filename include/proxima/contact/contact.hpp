// proxima/contact/contact.hpp: a contact = an end-effector, its placement in the world (SE(3)), its
// contact points in the end-effector frame, a friction coefficient and a cone model.
//
// Each contact point has a position and a unit normal in the end-effector frame: the normal is the
// direction in which the environment pushes the robot at that point, the axis of its friction cone.
// In world coordinates, with the placement M = (R, p): point p_k = R r_k + p, normal R n_k.
//
// Feet: the 4 sole vertices, normal = the sole frame's z axis (foot frames: origin on the sole plane,
// x forward, z up).
//
// Gripper on a handrail (a bounded grasp written as point forces, docs/scenarios.md): the hand closes
// around a cylindrical rail of radius r. Gripper frame convention: origin on the rail's axis at the
// centre of the grasp, x along the rail's axis, z along the forearm pointing out of the hand. The grasp
// has `rings` rings of `points_per_ring` points on the rail's surface, ring i at x = (i - (rings-1)/2)
// ring_spacing, point j at angle th_j = 2 pi j / points_per_ring from +y toward +z:
//   r_ij = (x_i, r cos th_j, r sin th_j),   n_ij = (0, cos th_j, sin th_j)
// (the rail pushes the hand outward from its axis). With points_per_ring >= 3 the normals positively
// span the plane orthogonal to the rail, so the hand can be pushed and pulled in every direction across
// the rail, and along the rail through friction; an optional bound on each normal force (the grip
// force) keeps the squeeze, hence the friction along the rail, finite.
#pragma once

#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "proxima/contact/friction_cone.hpp"
#include "proxima/core/config.hpp"
#include "proxima/core/exception.hpp"
#include "proxima/kinematics/se3.hpp"
#include "proxima/robots/end_effectors.hpp"

namespace proxima {

struct ContactPoint {
  Vec3d position = Vec3d::Zero();  ///< in the end-effector frame, m
  Vec3d normal = Vec3d::UnitZ();   ///< unit, in the end-effector frame
  bool operator==(const ContactPoint& o) const { return position == o.position && normal == o.normal; }
};

/// The rail grasp model of a gripper (see the header comment).
struct GraspModel {
  double rail_radius = 0.02;      ///< m
  int rings = 1;                  ///< >= 1
  int points_per_ring = 4;        ///< >= 3
  double ring_spacing = 0.04;     ///< m, distance between rings along the rail (rings > 1)
  double max_normal_force = 0.0;  ///< N per point, 0 = unbounded
  bool operator==(const GraspModel& o) const {
    return rail_radius == o.rail_radius && rings == o.rings && points_per_ring == o.points_per_ring &&
           ring_spacing == o.ring_spacing && max_normal_force == o.max_normal_force;
  }
};

struct Contact {
  EndEffector ee = EndEffector::RF;
  SE3d placement;                    ///< end-effector frame in the world
  std::vector<ContactPoint> points;  ///< in the end-effector frame
  double mu = 0.3;
  ConeSpec cone;
  double max_normal_force = 0.0;  ///< N per point, 0 = unbounded

  Index num_points() const { return Index(points.size()); }
  Vec3d world_point(Index k) const { return placement.act(points[size_t(k)].position); }
  Vec3d world_normal(Index k) const { return placement.R * points[size_t(k)].normal; }

  /// The friction cone of point k in the world frame. Its first tangent is the end-effector's x axis
  /// projected on the tangent plane (the sole's forward edge for a foot, the rail for a gripper), or
  /// its y axis where x is along the normal.
  FrictionConed cone_at(Index k) const {
    const Vec3d n = world_normal(k).normalized();
    Vec3d t = placement.R.col(0) - placement.R.col(0).dot(n) * n;
    if (t.norm() < 1e-6) t = placement.R.col(1) - placement.R.col(1).dot(n) * n;
    return FrictionConed(mu, n, t.normalized(), cone, max_normal_force);
  }
  bool operator==(const Contact& o) const {
    return ee == o.ee && placement == o.placement && points == o.points && mu == o.mu && cone == o.cone &&
           max_normal_force == o.max_normal_force;
  }
};

/// Whether an end-effector is a foot (RF, LF) or a gripper (RH, LH).
inline bool is_foot(EndEffector e) {
  return e == EndEffector::RF || e == EndEffector::LF;
}

/// FieldError unless a contact normal is a unit vector (within 1e-9).
inline void check_contact_normal(const Vec3d& n, std::string_view field = "normal") {
  PROXIMA_CHECK_FIELD(std::abs(n.norm() - 1) <= 1e-9, field, "expected a unit vector, got norm " << n.norm());
}

/// FieldError unless there is at least one point and every normal is a unit vector ("<field>[k].normal").
inline void check_contact_points(const std::vector<ContactPoint>& points, std::string_view field = "points") {
  PROXIMA_CHECK_FIELD(!points.empty(), field, "expected at least one contact point, got none");
  for (size_t k = 0; k < points.size(); ++k)
    check_contact_normal(points[k].normal, field_path(field, "[" + std::to_string(k) + "].normal"));
}

/// FieldError unless the placement is finite and its rotation a rotation (orthonormal within 1e-9, det > 0).
inline void check_placement(const SE3d& M, std::string_view field = "placement") {
  PROXIMA_CHECK_FIELD(
      M.p.allFinite() && M.R.allFinite() && rotation_error(M.R) <= 1e-9 && M.R.determinant() > 0, field,
      "the rotation is not a rotation matrix (or is not finite)");
}

/// FieldError (fields "<field>.points", "<field>.mu", ...) unless every part of the contact is valid.
inline void check_contact(const Contact& c, std::string_view field = "") {
  check_contact_points(c.points, field_path(field, "points"));
  check_friction(c.mu, field_path(field, "mu"));
  check_cone_spec(c.cone, field_path(field, "cone"));
  check_max_normal_force(c.max_normal_force, field_path(field, "max_normal_force"));
  check_placement(c.placement, field_path(field, "placement"));
}

/// FieldError unless the robot's mass is finite and > 0.
inline void check_mass(double mass, std::string_view field = "robot.mass") {
  check_positive(mass, field);
}

/// FieldError unless a sole has at least 3 vertices.
inline void check_sole(const std::vector<Vec3d>& vertices, std::string_view field) {
  PROXIMA_CHECK_FIELD(vertices.size() >= 3, field,
                      "expected at least 3 sole vertices, got " << vertices.size());
}

/// A foot's contact points from the robot's geometry: its sole vertices, normal = the foot's z axis.
inline std::vector<ContactPoint> foot_contact_points(const ContactGeometry& g, EndEffector foot) {
  PROXIMA_CHECK(is_foot(foot), ValueError, "foot_contact_points: " << to_string(foot) << " is not a foot");
  const auto& pts = g.contact_points(foot);
  check_sole(pts, "robot '" + g.robot + "': " + to_string(foot));
  std::vector<ContactPoint> out;
  for (const auto& p : pts) out.push_back(ContactPoint{p, Vec3d::UnitZ()});
  return out;
}

/// FieldError (fields "<field>.rings", ...) unless the grasp model is valid: rail_radius > 0, rings >= 1,
/// points_per_ring >= 3, ring_spacing >= 0 (> 0 with several rings), max_normal_force >= 0.
inline void check_grasp_model(const GraspModel& m, std::string_view field = "grasp") {
  check_positive(m.rail_radius, field_path(field, "rail_radius"));
  PROXIMA_CHECK_FIELD(m.rings >= 1, field_path(field, "rings"), "expected >= 1, got " << m.rings);
  PROXIMA_CHECK_FIELD(m.points_per_ring >= 3, field_path(field, "points_per_ring"),
                      "expected >= 3, got " << m.points_per_ring);
  PROXIMA_CHECK_FIELD(
      m.ring_spacing >= 0 && (m.rings == 1 || m.ring_spacing > 0), field_path(field, "ring_spacing"),
      "expected " << (m.rings == 1 ? ">= 0" : "> 0 with " + std::to_string(m.rings) + " rings") << ", got "
                  << m.ring_spacing);
  check_max_normal_force(m.max_normal_force, field_path(field, "max_normal_force"));
}

/// The points of the rail grasp model, in the gripper frame.
inline std::vector<ContactPoint> grasp_contact_points(const GraspModel& m) {
  check_grasp_model(m);
  std::vector<ContactPoint> out;
  for (int i = 0; i < m.rings; ++i) {
    const double x = (i - 0.5 * (m.rings - 1)) * m.ring_spacing;
    for (int j = 0; j < m.points_per_ring; ++j) {
      const double th = 2 * kPi * j / m.points_per_ring;
      const Vec3d n(0, std::cos(th), std::sin(th));
      out.push_back(ContactPoint{Vec3d(x, 0, 0) + m.rail_radius * n, n});
    }
  }
  return out;
}

}  // namespace proxima

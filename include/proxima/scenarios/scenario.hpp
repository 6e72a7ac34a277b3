// proxima/scenarios/scenario.hpp: a scenario (a robot, stairs, contact and swing parameters, and the
// phases: the stairs builder's or explicit ones) and the contact sequence it describes.
//
// Files: scenarios/scenario_io.hpp reads and writes scenarios as JSON (docs/scenarios.md).
// to_contact_sequence builds the sequence; errors name the scenario and the field
// ("scenario 'x': stairs.tread: 0.25 m cannot hold the 0.2412 m sole of rf ...").
#pragma once

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "proxima/contact/contact.hpp"
#include "proxima/contact/sequence.hpp"
#include "proxima/core/exception.hpp"
#include "proxima/scenarios/stairs.hpp"

namespace proxima {

/// A contact of an explicit phase as the file gives it: unset optionals take the scenario's defaults
/// (the robot's sole vertices for a foot, the grasp model's points for a gripper; contact.mu ...).
struct ContactSpec {
  EndEffector ee = EndEffector::RF;
  SE3d placement;
  std::optional<std::vector<ContactPoint>> points;
  std::optional<double> mu;
  std::optional<ConeSpec> cone;
  std::optional<double> max_normal_force;
  bool operator==(const ContactSpec& o) const {
    return ee == o.ee && placement == o.placement && points == o.points && mu == o.mu && cone == o.cone &&
           max_normal_force == o.max_normal_force;
  }
};

struct PhaseSpec {
  double duration = 0;
  std::vector<ContactSpec> contacts;
  bool operator==(const PhaseSpec& o) const { return duration == o.duration && contacts == o.contacts; }
};

/// Phases given one by one (the file's "phases").
using ExplicitPhases = std::vector<PhaseSpec>;

struct Scenario {
  std::string name;
  std::string description;
  std::string robot;                                            ///< "hrp2", "talos", ...
  std::optional<double> robot_mass;                             ///< kg, optional in the file
  std::optional<std::array<std::vector<Vec3d>, 2>> robot_feet;  ///< rf, lf sole vertices, optional
  /// Required by the stairs builder; with explicit phases, optional (it gives the noses the swings
  /// must clear).
  std::optional<StairsGeometry> stairs;
  StairsPlan plan;  ///< mu, cone, swing, grasp and the builder's choices
  /// The phases: built by the stairs builder with this timing (the file's "sequence"; the builder's
  /// other choices are in `plan`), or explicit.
  std::variant<StairsTiming, ExplicitPhases> sequence;

  bool operator==(const Scenario& o) const {
    return name == o.name && description == o.description && robot == o.robot && robot_mass == o.robot_mass &&
           robot_feet == o.robot_feet && stairs == o.stairs && plan == o.plan && sequence == o.sequence;
  }
};

/// The robot geometry the scenario file embeds (robot.mass and robot.feet); ParseError naming the
/// missing field otherwise. Gripper points are left empty (the grasp model provides them).
inline ContactGeometry contact_geometry(const Scenario& s) {
  PROXIMA_CHECK(
      s.robot_mass.has_value(), ParseError,
      "scenario '" << s.name << "': robot.mass: missing (pass the robot's ContactGeometry instead)");
  PROXIMA_CHECK(
      s.robot_feet.has_value(), ParseError,
      "scenario '" << s.name << "': robot.feet: missing (pass the robot's ContactGeometry instead)");
  ContactGeometry g;
  g.robot = s.robot;
  g.mass = *s.robot_mass;
  g.points[index(EndEffector::RF)] = (*s.robot_feet)[0];
  g.points[index(EndEffector::LF)] = (*s.robot_feet)[1];
  return g;
}

namespace detail {

/// The contacts of explicit phases, their unset fields taken from the scenario and the robot.
inline std::vector<Phase> resolve_phases(const Scenario& s, const ExplicitPhases& specs,
                                         const ContactGeometry& robot) {
  GraspModel grasp = s.plan.grasp;
  if (s.stairs && s.stairs->has_handrail) grasp.rail_radius = s.stairs->handrail.radius;
  std::vector<Phase> phases;
  for (const auto& ps : specs) {
    Phase ph;
    ph.duration = ps.duration;
    for (const auto& cs : ps.contacts) {
      Contact c;
      c.ee = cs.ee;
      c.placement = cs.placement;
      if (cs.points)
        c.points = *cs.points;
      else
        c.points = is_foot(cs.ee) ? foot_contact_points(robot, cs.ee) : grasp_contact_points(grasp);
      c.mu = cs.mu.value_or(s.plan.mu);
      c.cone = cs.cone.value_or(s.plan.cone);
      c.max_normal_force = cs.max_normal_force.value_or(is_foot(cs.ee) ? 0.0 : grasp.max_normal_force);
      ph.contacts.push_back(c);
    }
    phases.push_back(ph);
  }
  return phases;
}

/// The sequence, without the scenario's name in the errors.
inline ContactSequence build_sequence(const Scenario& s, const ContactGeometry& robot) {
  if (const auto* timing = std::get_if<StairsTiming>(&s.sequence)) {
    PROXIMA_CHECK_FIELD(s.stairs.has_value(), "stairs", "missing (required by the stairs builder)");
    return build_stairs_sequence(*s.stairs, *timing, s.plan, robot);
  }
  std::vector<Phase> phases = resolve_phases(s, std::get<ExplicitPhases>(s.sequence), robot);
  const std::string err = check_phases(phases);
  PROXIMA_CHECK(err.empty(), ValueError, err);
  ContactSequence seq(std::move(phases));
  seq.set_swings(plan_swings(seq, s.plan.swing, s.stairs ? s.stairs->noses() : std::vector<Nose>{}));
  return seq;
}

}  // namespace detail

/// The contact sequence (with its swings) the scenario describes, for the robot `robot` (whose name
/// must be the scenario's). ValueError naming the scenario and the field otherwise.
inline ContactSequence to_contact_sequence(const Scenario& s, const ContactGeometry& robot) {
  PROXIMA_CHECK(robot.robot == s.robot, ValueError,
                "scenario '" << s.name << "': robot.name: the scenario is for '" << s.robot
                             << "', the contact geometry given is for '" << robot.robot << "'");
  try {
    return detail::build_sequence(s, robot);
  } catch (const ValueError& e) {  // a builder's error, given the scenario's name
    PROXIMA_THROW(ValueError, "scenario '" << s.name << "': " << e.message());
  }
}

/// With the geometry embedded in the file.
inline ContactSequence to_contact_sequence(const Scenario& s) {
  return to_contact_sequence(s, contact_geometry(s));
}

}  // namespace proxima

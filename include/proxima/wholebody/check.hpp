// proxima/wholebody/check.hpp: the whole-body check of a plan of ocp/planner.hpp, for the robot the
// plan names (hrp2, talos): track_plan (or track_plan_accelerations) with that robot's model, and the
// texts of wholebody.csv and reachability.csv.
#pragma once

#include <string>

#include "proxima/ocp/planner.hpp"
#include "proxima/robots/hrp2.hpp"
#include "proxima/robots/talos.hpp"
#include "proxima/wholebody/check_with.hpp"

namespace proxima {
namespace wholebody {

/// Tracks a solved plan's trajectory with its robot's inverse kinematics (ValueError for a robot
/// proxima has no model of).
inline PlanCheck check_plan(const std::string& robot, const ocp::Trajectory& trajectory,
                            const ContactSequence& seq, const TrackOptions& options = {},
                            TrackingScheme scheme = TrackingScheme::Position) {
  if (robot == "hrp2") return check_with(robots::hrp2(), trajectory, seq, options, scheme);
  if (robot == "talos") return check_with(robots::talos(), trajectory, seq, options, scheme);
  PROXIMA_THROW(ValueError,
                "check_plan: robot '" << robot << "' has no model in proxima (expected hrp2 or talos)");
}

inline PlanCheck check_plan(const ocp::Plan& plan, const TrackOptions& options = {},
                            TrackingScheme scheme = TrackingScheme::Position) {
  return check_plan(plan.robot, plan.trajectory, plan.sequence, options, scheme);
}

}  // namespace wholebody
}  // namespace proxima

// proxima/wholebody/check.hpp: the whole-body check of a plan of ocp/planner.hpp, for the robot the
// plan names (hrp2, talos): track_plan (or track_plan_accelerations) with that robot's model, and the
// texts of wholebody.csv and reachability.csv.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

#include "proxima/ocp/planner.hpp"
#include "proxima/robots/hrp2.hpp"
#include "proxima/robots/talos.hpp"
#include "proxima/wholebody/acceleration.hpp"
#include "proxima/wholebody/track.hpp"

namespace proxima {
namespace wholebody {

/// How the plan is followed: the IK at every instant (track_plan, the default) or the second-order
/// tracking (track_plan_accelerations).
enum class TrackingScheme { Position, Acceleration };

inline const char* to_string(TrackingScheme s) {
  return s == TrackingScheme::Position ? "position" : "acceleration";
}

struct PlanCheck {
  IkSummary summary;
  std::string wholebody_csv;     ///< wholebody.csv's text
  std::string reachability_csv;  ///< reachability.csv's text
};

/// Tracks a solved plan's trajectory with its robot's inverse kinematics (ValueError for a robot
/// proxima has no model of).
inline PlanCheck check_plan(const std::string& robot, const ocp::Trajectory& trajectory,
                            const ContactSequence& seq, const TrackOptions& options = {},
                            TrackingScheme scheme = TrackingScheme::Position) {
  auto run = [&](const auto& model) {
    const auto m = scheme == TrackingScheme::Position
                       ? track_plan(model, trajectory, seq, options)
                       : track_plan_accelerations(model, trajectory, seq, options);
    return PlanCheck{m.summary, wholebody_csv_text(model, m), reachability_csv_text(m)};
  };
  if (robot == "hrp2") return run(robots::hrp2());
  if (robot == "talos") return run(robots::talos());
  PROXIMA_THROW(ValueError,
                "check_plan: robot '" << robot << "' has no model in proxima (expected hrp2 or talos)");
}

inline PlanCheck check_plan(const ocp::Plan& plan, const TrackOptions& options = {},
                            TrackingScheme scheme = TrackingScheme::Position) {
  return check_plan(plan.robot, plan.trajectory, plan.sequence, options, scheme);
}

/// Writes DIR/wholebody.csv and DIR/reachability.csv (creating DIR).
inline void write_check(const PlanCheck& check, const std::string& dir) {
  std::filesystem::create_directories(dir);
  for (const auto& [name, text] :
       {std::pair<std::string, const std::string*>{"wholebody.csv", &check.wholebody_csv},
        {"reachability.csv", &check.reachability_csv}}) {
    const std::string path = dir + "/" + name;
    std::ofstream f(path, std::ios::binary);
    PROXIMA_CHECK(f.good(), IoError, "write_check: cannot open '" << path << "' for writing");
    f << *text;
    PROXIMA_CHECK(f.good(), IoError, "write_check: writing '" << path << "' failed");
  }
}

}  // namespace wholebody
}  // namespace proxima

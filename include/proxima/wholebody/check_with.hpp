// proxima/wholebody/check_with.hpp: the whole-body check of a trajectory with one robot's model, by
// either tracking scheme, and the texts of wholebody.csv and reachability.csv. Light: it needs neither
// the OCP nor the robot headers, so a program can compile each robot's check in a translation unit of
// its own (check.hpp picks the robot a plan names).
#pragma once

#include "proxima/wholebody/acceleration.hpp"
#include "proxima/wholebody/outputs.hpp"

namespace proxima {
namespace wholebody {

/// The check with one robot's model (the per-robot part of check_plan, which a program can compile
/// in a translation unit of its own).
template <class St>
PlanCheck check_with(const TreeModel<double, St>& model, const ocp::Trajectory& trajectory,
                     const ContactSequence& seq, const TrackOptions& options = {},
                     TrackingScheme scheme = TrackingScheme::Position) {
  const auto m = scheme == TrackingScheme::Position
                     ? track_plan(model, trajectory, seq, options)
                     : track_plan_accelerations(model, trajectory, seq, options);
  return PlanCheck{m.summary, wholebody_csv_text(model, m), reachability_csv_text(m)};
}

}  // namespace wholebody
}  // namespace proxima

// examples/stairs/stairs_check.hpp: the whole-body check of the stairs examples, one translation unit
// per robot (stairs_check_hrp2.cpp, stairs_check_talos.cpp), so that the two robots' IK compile in
// parallel with the command line.
#pragma once

#include "proxima/ocp/trajectory.hpp"
#include "proxima/wholebody/outputs.hpp"

namespace proxima {
namespace examples {

wholebody::PlanCheck check_hrp2(const ocp::Trajectory& trajectory, const ContactSequence& seq,
                                const wholebody::TrackOptions& options, wholebody::TrackingScheme scheme);
wholebody::PlanCheck check_talos(const ocp::Trajectory& trajectory, const ContactSequence& seq,
                                 const wholebody::TrackOptions& options, wholebody::TrackingScheme scheme);

}  // namespace examples
}  // namespace proxima

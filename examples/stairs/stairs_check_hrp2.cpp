// examples/stairs/stairs_check_hrp2.cpp: the whole-body check with the hrp2 model (stairs_check.hpp).
#include "proxima/robots/hrp2.hpp"
#include "proxima/wholebody/check_with.hpp"
#include "stairs/stairs_check.hpp"

namespace proxima {
namespace examples {

wholebody::PlanCheck check_hrp2(const ocp::Trajectory& trajectory, const ContactSequence& seq,
                                const wholebody::TrackOptions& options, wholebody::TrackingScheme scheme) {
  return wholebody::check_with(robots::hrp2(), trajectory, seq, options, scheme);
}

}  // namespace examples
}  // namespace proxima

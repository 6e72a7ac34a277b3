// examples/stairs/stairs_check_talos.cpp: the whole-body check with the talos model (stairs_check.hpp).
#include "proxima/robots/talos.hpp"
#include "proxima/wholebody/check_with.hpp"
#include "stairs/stairs_check.hpp"

namespace proxima {
namespace examples {

wholebody::PlanCheck check_talos(const ocp::Trajectory& trajectory, const ContactSequence& seq,
                                 const wholebody::TrackOptions& options, wholebody::TrackingScheme scheme) {
  return wholebody::check_with(robots::talos(), trajectory, seq, options, scheme);
}

}  // namespace examples
}  // namespace proxima

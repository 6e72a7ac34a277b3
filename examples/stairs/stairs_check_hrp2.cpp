// examples/stairs/stairs_check_hrp2.cpp: the whole-body check with the hrp2 model (stairs_check.hpp).
#include "proxima/robots/hrp2.hpp"
#include "proxima/wholebody/acceleration.hpp"
#include "stairs/stairs_check.hpp"

namespace proxima {
namespace examples {

wholebody::PlanCheck check_hrp2(const ocp::Trajectory& trajectory, const ContactSequence& seq,
                                const wholebody::TrackOptions& options, wholebody::TrackingScheme scheme) {
  const auto& model = robots::hrp2();
  const auto m = scheme == wholebody::TrackingScheme::Position
                     ? wholebody::track_plan(model, trajectory, seq, options)
                     : wholebody::track_plan_accelerations(model, trajectory, seq, options);
  return wholebody::PlanCheck{m.summary, wholebody::wholebody_csv_text(model, m),
                              wholebody::reachability_csv_text(m)};
}

}  // namespace examples
}  // namespace proxima

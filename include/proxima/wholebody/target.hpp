// proxima/wholebody/target.hpp: what the inverse kinematics of one instant is given and returns (the
// target, the options, the report and its measures; ik.hpp solves), and the reference posture placed
// on a contact.
#pragma once

#include <algorithm>
#include <array>
#include <limits>
#include <optional>

#include "proxima/kinematics/collision.hpp"
#include "proxima/robots/end_effectors.hpp"

namespace proxima {
namespace wholebody {

/// What one instant asks of the whole body (world frame).
struct IkTarget {
  double t = 0;
  Vec3d com = Vec3d::Zero();
  std::array<std::optional<SE3d>, kNumEndEffectors> placement;  ///< none: the end-effector is free
};

struct IkOptions {
  double w_previous = 1.0;             ///< weight of |v|^2, the distance to the warm start
  double w_reference = 1e-2;           ///< weight of |q_a - q_ref,a|^2, the distance to the reference posture
  double collision_margin = 1e-3;      ///< capsule distance every constrained pair keeps, m
  double collision_activation = 0.03;  ///< pairs closer than this at the warm start are constrained, m
  int max_collision_constraints = 12;
  double equality_tolerance = 1e-9;  ///< NLopt's tolerance on each equality row (m, rad)
  double xtol_abs = 1e-6;            ///< NLopt's step tolerance on every scaled variable z
  int max_evaluations = 60;          ///< per SLSQP run: bounds each instant's time
  double com_weight =
      1e6;  ///< final weight of |c - c*|^2 when the CoM is relaxed (1/m^2), reached from 1e4 by x100
  double com_tolerance = 1e-3;          ///< reachability: CoM error, m
  double position_tolerance = 1e-3;     ///< reachability: end-effector position error, m
  double orientation_tolerance = 1e-2;  ///< reachability: end-effector orientation error, rad
};

/// The measures of one instant (IkReport of InverseKinematics::solve and measure).
struct IkReport {
  double t = 0;
  bool reachable = false;
  bool com_relaxed = false;         ///< the CoM could not be met as a constraint (second solve)
  int evaluations = 0;              ///< NLopt's function evaluations, both solves
  int nlopt_result = 0;             ///< the last nlopt_optimize's result code
  double com_error = 0;             ///< |c(q) - c*|, m
  double position_error = 0;        ///< max over the targeted end-effectors of |p_i - p_i*|, m
  double orientation_error = 0;     ///< max over the targeted end-effectors of |log3(R_i*^T R_i)|, rad
  double joint_limit_margin = 0;    ///< min over the joints of min(q - lower, upper - q), rad (< 0: outside)
  int limiting_joint = -1;          ///< the joint reaching it
  double min_capsule_distance = 0;  ///< min over model.collision_pairs, m (< 0: penetration)
  int closest_pair = -1;            ///< the pair reaching it
};

/// Posture q (its joint angles; its free flyer is ignored) placed so that end-effector `anchor`'s frame
/// lies on `placement`.
template <class St>
typename TreeModel<double, St>::ConfigVector posture_on(const TreeModel<double, St>& model,
                                                        typename TreeModel<double, St>::ConfigVector q,
                                                        EndEffector anchor, const SE3d& placement) {
  TreeData<double, St> data(model);
  q.template head<3>().setZero();
  q.template segment<4>(3) << 0, 0, 0, 1;
  forward_kinematics(model, data, q);
  end_effector_placements(model, data);
  const SE3d& M = data.end_effector_placement[std::size_t(index(anchor))];
  // base' = placement * M^-1 (the base was at the identity)
  const Mat3d R = placement.R * M.R.transpose();
  const Vec3d p = placement.p - R * M.p;
  Eigen::Quaterniond quat(R);
  quat.normalize();
  q.template head<3>() = p;
  q(3) = quat.x();
  q(4) = quat.y();
  q(5) = quat.z();
  q(6) = quat.w();
  return q;
}

/// The reference posture placed so that end-effector `anchor`'s frame lies on `placement`.
template <class St>
typename TreeModel<double, St>::ConfigVector reference_on(const TreeModel<double, St>& model,
                                                          EndEffector anchor, const SE3d& placement) {
  return posture_on(model, model.reference, anchor, placement);
}

/// The measures of configuration q against the target into r (IkReport's fields but t, evaluations,
/// nlopt_result and com_relaxed), with the reachability thresholds of `options`.
template <class St>
void measure_configuration(const TreeModel<double, St>& model_, TreeData<double, St>& data_,
                           const IkOptions& options_, const IkTarget& target,
                           const typename TreeModel<double, St>::ConfigVector& q, IkReport& r) {
  constexpr int nj = St::nj;
  forward_kinematics(model_, data_, q);
  center_of_mass(model_, data_);
  r.com_error = (data_.com - target.com).norm();
  r.position_error = 0;
  r.orientation_error = 0;
  for (EndEffector e : ee::all) {
    const auto& t = target.placement[std::size_t(index(e))];
    if (!t) continue;
    const SE3d M = frame_placement(model_, data_, model_.end_effector_frames[std::size_t(index(e))]);
    r.position_error = std::max(r.position_error, (M.p - t->p).norm());
    r.orientation_error = std::max(r.orientation_error, log3(Mat3d(t->R.transpose() * M.R)).norm());
  }
  r.joint_limit_margin = std::numeric_limits<double>::infinity();
  for (int j = 0; j < nj; ++j) {
    const auto& J = model_.joints[std::size_t(j)];
    const double m = std::min(q(7 + j) - J.lower, J.upper - q(7 + j));
    if (m < r.joint_limit_margin) {
      r.joint_limit_margin = m;
      r.limiting_joint = j;
    }
  }
  if (!model_.collision_pairs.empty()) {
    update_capsules(model_, data_);
    r.min_capsule_distance = min_capsule_distance(model_, data_, &r.closest_pair);
  } else {
    r.min_capsule_distance = std::numeric_limits<double>::infinity();
    r.closest_pair = -1;
  }
  r.reachable = r.com_error <= options_.com_tolerance && r.position_error <= options_.position_tolerance &&
                r.orientation_error <= options_.orientation_tolerance && r.joint_limit_margin >= 0 &&
                r.min_capsule_distance > 0;
}

}  // namespace wholebody
}  // namespace proxima

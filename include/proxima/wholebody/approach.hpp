// proxima/wholebody/approach.hpp: how an end-effector free before a contact (a gripper before its
// first grasp) reaches it over the last approach_time seconds before the contact, so that the joint
// trajectory has no jump where the contact begins (track.hpp's header comment; docs/wholebody.md#approach):
// along the straight Cartesian path (position and rotation vector blended by the swings' minimum-jerk
// profile), or along a path set by the caller, such as posture_path's (the straight joint-space motion
// between two postures).
#pragma once

#include <array>
#include <functional>
#include <vector>

#include "proxima/contact/swing.hpp"
#include "proxima/wholebody/target.hpp"

namespace proxima {
namespace wholebody {

namespace detail {

/// The approaches of the end-effectors free before a contact (the header comment): each starts at the
/// first instant within approach_time of the contact, from where the end-effector is then, and is a
/// function of time until the contact begins.
class Approaches {
 public:
  Approaches(const std::vector<double>& t, const std::vector<IkTarget>& targets, double approach_time)
      : t_(t), targets_(targets), approach_time_(approach_time) {}

  /// At instant i (>= 1): ends the approaches whose contact has begun and starts those beginning now,
  /// from current(e), the placement of end-effector e at instant i - 1.
  template <class Current>
  void update(std::size_t i, Current&& current) {
    for (EndEffector e : ee::all) {
      const auto ie = std::size_t(index(e));
      State& a = state_[ie];
      if (targets_[i].placement[ie]) {
        a.active = false;
        continue;
      }
      if (a.active && a.contact > i) continue;
      a.active = false;
      for (std::size_t k = i + 1; k < t_.size() && t_[k] - t_[i] <= approach_time_ + 1e-9; ++k)
        if (targets_[k].placement[ie]) {
          a.active = true;
          a.start = i;
          a.contact = k;
          a.path = nullptr;
          a.from = current(e);
          a.t0 = t_[i - 1];
          a.t1 = t_[k];
          a.to = *targets_[k].placement[ie];
          break;
        }
    }
  }

  /// True if end-effector e's approach began at the last update (instant i); contact(e) is then the
  /// instant its contact begins.
  bool started(std::size_t i, EndEffector e) const {
    const State& a = state_[std::size_t(index(e))];
    return a.active && a.start == i;
  }
  std::size_t contact(EndEffector e) const { return state_[std::size_t(index(e))].contact; }

  /// Replaces end-effector e's active approach by path(x), x in [0, 1] the minimum-jerk profile of
  /// time: path(0) should be where e is at the approach's start and path(1) its contact placement
  /// (posture_path's meets it within the IK's tolerances).
  void set_path(EndEffector e, std::function<SE3d(double)> path) {
    state_[std::size_t(index(e))].path = std::move(path);
  }

  /// Adds the active approaches' placements at target.t to target.
  void apply(IkTarget& target) const {
    for (std::size_t ie = 0; ie < state_.size(); ++ie) {
      const State& a = state_[ie];
      if (!a.active || target.placement[ie]) continue;
      const double x = proxima::detail::blend((target.t - a.t0) / (a.t1 - a.t0))(0);
      if (a.path) {
        target.placement[ie] = a.path(x);
        continue;
      }
      SE3d m;
      m.p = a.from.p + x * (a.to.p - a.from.p);
      m.R = a.from.R * exp3(Vec3d(x * log3(Mat3d(a.from.R.transpose() * a.to.R))));
      target.placement[ie] = m;
    }
  }

 private:
  struct State {
    bool active = false;
    std::size_t start = 0, contact = 0;
    std::function<SE3d(double)> path;  ///< the posture path's placement, if any (track_plan)
    double t0 = 0, t1 = 0;
    SE3d from, to;
  };
  const std::vector<double>& t_;
  const std::vector<IkTarget>& targets_;
  double approach_time_;
  std::array<State, kNumEndEffectors> state_{};
};

/// The placement of frame f along the straight path from q0 to q1 (base position and joints linear,
/// base orientation by slerp), x in [0, 1]: an approach that follows a motion of the whole body.
template <class St>
std::function<SE3d(double)> posture_path(const TreeModel<double, St>& model,
                                         const typename TreeModel<double, St>::ConfigVector& q0,
                                         const typename TreeModel<double, St>::ConfigVector& q1, int f) {
  // each copy of the function owns its workspace; the model must outlive it
  return [&model, q0, q1, f, data = TreeData<double, St>(model)](double x) mutable {
    typename TreeModel<double, St>::ConfigVector q = q0 + x * (q1 - q0);
    const Eigen::Quaterniond a(q0(6), q0(3), q0(4), q0(5)), b(q1(6), q1(3), q1(4), q1(5));
    const Eigen::Quaterniond c = a.slerp(x, b).normalized();
    q(3) = c.x();
    q(4) = c.y();
    q(5) = c.z();
    q(6) = c.w();
    forward_kinematics(model, data, q);
    return frame_placement(model, data, f);
  };
}

}  // namespace detail
}  // namespace wholebody
}  // namespace proxima

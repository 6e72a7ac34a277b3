// proxima/wholebody/track.hpp: the whole-body check of a centroidal plan: inverse kinematics at every
// instant (100 Hz by default, the plan's node times among them), warm-started from the previous one.
//
//   instants    k / rate_hz for k = 0, 1, ... up to the plan's duration, merged with the node times
//               (a node time replaces an instant closer than 1e-9 s)
//   CoM target  the plan's exact flow on the interval holding t: with constant forces on [t_k, t_k+1),
//               c(t) = c_k + s v_k + s^2/2 (F_k / m + g), s = t - t_k (ocp/trajectory.hpp's dynamics)
//   end-effectors  ContactSequence::end_effector_motion: the contact placement, or the swing spline;
//               free end-effectors (no contact yet or any more) have no target
//   approach    an end-effector free before a contact (a gripper before its first grasp) reaches it
//               over the last approach_time seconds before the contact, so that the joint trajectory
//               has no jump where the contact begins. By default its path is that of the straight
//               joint-space motion from the posture at the approach's start to a posture solved for
//               the contact's first instant (posture_path); without one, the straight Cartesian path
//               (position and rotation vector blended by the swings' minimum-jerk profile); both in
//               approach.hpp
//   first instant  the reference posture placed on the first foot in contact (reference_on), then
//               solved until reachable or first_instant_solves runs
//   recovery    an instant the warm start cannot reach is solved again from the reference posture on
//               each foot in contact, then from recovery_starts postures drawn around it
//               (TrackOptions::recovery_solves runs each; after a failed recovery none for
//               recovery_interval instants, doubled by each failure): the local IK can lose its way
//               where the plan is reachable (docs/wholebody.md#recovery). A recovered instant starts
//               a new posture: the joint trajectory jumps there, as it does at an instant that stays
//               unreachable.
//
// The outputs (wholebody.csv, reachability.csv and the report's "ik" object) are wholebody/outputs.hpp's.
#pragma once

#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "proxima/contact/sequence.hpp"
#include "proxima/core/random.hpp"
#include "proxima/ocp/trajectory.hpp"
#include "proxima/wholebody/approach.hpp"
#include "proxima/wholebody/ik.hpp"

namespace proxima {
namespace wholebody {

struct TrackOptions {
  double rate_hz = 100;        ///< IK instants per second
  double approach_time = 1.0;  ///< s an end-effector free before a contact takes to reach it
  /// The approach follows the straight joint-space path from the posture at its start to a posture
  /// solved for the contact's first instant (docs/wholebody.md#approach); false, or if that posture
  /// is out of reach: the straight Cartesian path.
  bool approach_by_posture = true;
  int first_instant_solves = 8;  ///< SLSQP runs allowed to bring the reference posture onto the first target
  /// An instant the warm start cannot reach is solved again from the reference posture placed on each
  /// foot in contact, at most recovery_solves SLSQP runs each (0: never), then from the drawn postures
  /// below; the first reachable solution replaces the warm-started one (IkSummary::recovered counts
  /// them). After a failed recovery the next is tried recovery_interval instants later, a wait doubled
  /// by each failure up to recovery_interval_max; a reachable instant resets it, and its next miss is
  /// recovered at once. A stretch the robot cannot reach of L instants costs about
  /// L / recovery_interval_max recoveries.
  int recovery_solves = 4;
  int recovery_interval = 5;
  int recovery_interval_max = 20;
  /// After the reference posture, a recovery tries recovery_starts postures drawn around it: each
  /// joint uniform within +-recovery_spread rad of the reference, clipped to its limits, from the
  /// stream (recovery_seed, instant index) of core/random.hpp, so that a check is the same run to run.
  int recovery_starts = 8;
  double recovery_spread = 0.6;
  std::uint64_t recovery_seed = 1;
  /// After the forward pass, each stretch of unreachable instants that ends on a reachable one is
  /// tracked backward from it, warm-started from the instant after, while the instants it solves are
  /// reachable (IkSummary::back_filled counts them).
  bool backward_fill = true;
  IkOptions ik;
};

/// What the whole-body check measured over every instant.
struct IkSummary {
  int instants = 0;
  int reachable = 0;
  double reachable_fraction = 0;
  int com_relaxed = 0;  ///< instants where the CoM had to be moved into the objective
  int recovered = 0;    ///< instants reached from a fresh posture (recovery) after the warm start failed
  int back_filled = 0;  ///< unreachable instants reached by the backward pass (TrackOptions::backward_fill)
  double max_com_error = 0, max_position_error = 0, max_orientation_error = 0;
  double min_joint_limit_margin = 0, min_capsule_distance = 0;
  long evaluations = 0;
  double max_joint_acceleration = 0;  ///< rad/s^2, by second differences of the joint angles between instants
  double time_s = 0;                  ///< wall time of the whole check
  double rate_hz = 0;
};

template <class St>
struct WholeBodyMotion {
  std::vector<double> t;
  std::vector<typename TreeModel<double, St>::ConfigVector> q;
  std::vector<IkReport> reports;
  IkSummary summary;
};

/// The IK instants of a plan: the rate's grid merged with the node times, increasing.
inline std::vector<double> tracking_instants(const ocp::Trajectory& tr, double rate_hz) {
  PROXIMA_CHECK(rate_hz > 0 && std::isfinite(rate_hz), ValueError,
                "tracking_instants: rate_hz must be > 0, got " << rate_hz);
  PROXIMA_CHECK(tr.nodes.size() >= 2, ValueError,
                "tracking_instants: the trajectory has " << tr.nodes.size() << " nodes, expected >= 2");
  const double T = tr.nodes.back().t;
  std::vector<double> out;
  std::size_t k = 0;  // next node
  for (long i = 0;; ++i) {
    const double ti = double(i) / rate_hz;
    if (ti > T + 1e-9) break;
    while (k < tr.nodes.size() && tr.nodes[k].t < ti - 1e-9) out.push_back(tr.nodes[k++].t);
    if (k < tr.nodes.size() && std::abs(tr.nodes[k].t - ti) <= 1e-9) {
      out.push_back(tr.nodes[k++].t);
    } else {
      out.push_back(ti);
    }
  }
  while (k < tr.nodes.size()) out.push_back(tr.nodes[k++].t);
  return out;
}

/// The plan's CoM at time t (the exact flow with the interval's constant forces).
inline Vec3d plan_com(const ocp::Trajectory& tr, double t) {
  const auto& n = tr.nodes;
  std::size_t k =
      std::size_t(std::upper_bound(n.begin(), n.end(), t,
                                   [](double a, const ocp::TrajectoryNode& b) { return a < b.t; }) -
                  n.begin());
  k = k == 0 ? 0 : k - 1;
  if (k + 1 >= n.size()) return n.back().x.head<3>();
  Vec3d F = Vec3d::Zero();
  for (const auto& c : n[k].contacts)
    for (const auto& f : c.forces) F += f;
  const double s = t - n[k].t;
  return n[k].x.head<3>() + s * n[k].x.segment<3>(3) + 0.5 * s * s * (F / tr.mass + tr.gravity);
}

inline IkTarget plan_target(const ocp::Trajectory& tr, const ContactSequence& seq, double t) {
  IkTarget target;
  target.t = t;
  target.com = plan_com(tr, t);
  for (EndEffector e : ee::all)
    if (const auto m = seq.end_effector_motion(e, std::min(std::max(t, 0.0), seq.duration())))
      target.placement[std::size_t(index(e))] = m->placement;
  return target;
}

/// plan_target at every instant.
inline std::vector<IkTarget> plan_targets(const ocp::Trajectory& tr, const ContactSequence& seq,
                                          const std::vector<double>& t) {
  std::vector<IkTarget> out;
  out.reserve(t.size());
  for (double ti : t) out.push_back(plan_target(tr, seq, ti));
  return out;
}

namespace detail {

/// The reference posture placed on the first end-effector with a placement (feet first).
template <class St>
typename TreeModel<double, St>::ConfigVector first_configuration(const TreeModel<double, St>& model,
                                                                 const IkTarget& first) {
  for (EndEffector e : {ee::RF, ee::LF, ee::RH, ee::LH})
    if (first.placement[std::size_t(index(e))])
      return reference_on(model, e, *first.placement[std::size_t(index(e))]);
  PROXIMA_THROW(ValueError, "track_plan: no end-effector has a placement at t = " << first.t);
}

/// The first instant: solved from the reference posture until reachable, at most `solves` runs; the
/// report counts the evaluations of every run.
template <class St>
IkReport solve_first_instant(InverseKinematics<St>& ik, const IkTarget& first,
                             typename TreeModel<double, St>::ConfigVector& q, int solves) {
  IkReport r;
  int evaluations = 0;
  for (int i = 0; i < std::max(1, solves); ++i) {
    r = ik.solve(first, q);
    evaluations += r.evaluations;
    if (r.reachable) break;
  }
  r.evaluations = evaluations;
  return r;
}

/// An unreachable instant solved again from the reference posture on each foot with a target (right
/// first), at most options.recovery_solves runs each, then from options.recovery_starts postures drawn
/// around the reference (TrackOptions) on the first of those feet: true, with q and report replaced,
/// if one is reachable. `instant` names the random stream, so the draws do not depend on the history.
template <class St>
bool recover(const TreeModel<double, St>& model, InverseKinematics<St>& ik, const IkTarget& target,
             const TrackOptions& options, std::size_t instant,
             typename TreeModel<double, St>::ConfigVector& q, IkReport& report) {
  using Config = typename TreeModel<double, St>::ConfigVector;
  int evaluations = report.evaluations;
  auto attempt = [&](Config qr) {
    IkReport r = solve_first_instant(ik, target, qr, options.recovery_solves);
    evaluations += r.evaluations;
    if (!r.reachable) return false;
    q = qr;
    report = r;
    return true;
  };
  const SE3d* anchor = nullptr;
  EndEffector anchor_foot = ee::RF;
  bool found = false;
  for (EndEffector foot : {ee::RF, ee::LF}) {
    const auto& placement = target.placement[std::size_t(index(foot))];
    if (!placement) continue;
    if (!anchor) {
      anchor = &*placement;
      anchor_foot = foot;
    }
    if ((found = attempt(reference_on(model, foot, *placement)))) break;
  }
  if (anchor) {
    Rng rng(options.recovery_seed, instant);
    Config posture = model.reference;
    for (int s = 0; s < options.recovery_starts && !found; ++s) {
      for (int j = 0; j < St::nj; ++j) {
        const auto& J = model.joints[std::size_t(j)];
        const double x =
            model.reference(7 + j) + rng.uniform(-options.recovery_spread, options.recovery_spread);
        posture(7 + j) = std::clamp(x, J.lower, J.upper);
      }
      found = attempt(posture_on(model, posture, anchor_foot, *anchor));
    }
  }
  report.evaluations = evaluations;
  return found;
}

/// The backward pass (TrackOptions::backward_fill): from the last instant to the first, an unreachable
/// instant followed by a reachable one is solved from that one's q; if reachable, its q and report are
/// replaced, so that the pass goes on backward through the stretch. Its evaluations are added to the
/// instant's. Returns the number of instants it reached.
template <class St>
int fill_backward(InverseKinematics<St>& ik, const std::vector<IkTarget>& targets, WholeBodyMotion<St>& out) {
  PROXIMA_CHECK(targets.size() == out.q.size() && out.reports.size() == out.q.size(), DimensionError,
                "fill_backward: " << targets.size() << " targets, " << out.q.size() << " configurations and "
                                  << out.reports.size() << " reports; expected one of each per instant");
  int filled = 0;
  if (out.q.size() < 2) return filled;
  for (std::size_t i = out.q.size() - 1; i-- > 0;) {
    if (out.reports[i].reachable || !out.reports[i + 1].reachable) continue;
    auto q = out.q[i + 1];
    IkReport r = ik.solve(targets[i], q);
    out.reports[i].evaluations += r.evaluations;
    if (!r.reachable) continue;
    r.evaluations = out.reports[i].evaluations;
    out.reports[i] = r;
    out.q[i] = q;
    ++filled;
  }
  return filled;
}

/// ValueError naming the first TrackOptions field track_plan cannot work with.
inline void check_track_options(const TrackOptions& o) {
  PROXIMA_CHECK(std::isfinite(o.approach_time) && o.approach_time >= 0, ValueError,
                "track_plan: approach_time: expected a finite value >= 0 (s), got " << o.approach_time);
  PROXIMA_CHECK(o.recovery_solves >= 0 && o.recovery_starts >= 0, ValueError,
                "track_plan: recovery_solves and recovery_starts: expected >= 0, got "
                    << o.recovery_solves << " and " << o.recovery_starts);
  PROXIMA_CHECK(std::isfinite(o.recovery_spread) && o.recovery_spread >= 0, ValueError,
                "track_plan: recovery_spread: expected a finite value >= 0 (rad), got " << o.recovery_spread);
  PROXIMA_CHECK(o.recovery_interval >= 1 && o.recovery_interval_max >= o.recovery_interval, ValueError,
                "track_plan: recovery_interval and recovery_interval_max: expected 1 <= interval <= max, got "
                    << o.recovery_interval << " and " << o.recovery_interval_max);
}

/// The summary of every instant's report; the largest joint acceleration by second differences of q.
template <class St>
void summarize(WholeBodyMotion<St>& out, double rate_hz, std::chrono::steady_clock::time_point t0) {
  IkSummary& s = out.summary;
  s.rate_hz = rate_hz;
  s.instants = int(out.t.size());
  s.min_joint_limit_margin = s.min_capsule_distance = std::numeric_limits<double>::infinity();
  for (const IkReport& x : out.reports) {
    s.reachable += x.reachable ? 1 : 0;
    s.com_relaxed += x.com_relaxed ? 1 : 0;
    s.max_com_error = std::max(s.max_com_error, x.com_error);
    s.max_position_error = std::max(s.max_position_error, x.position_error);
    s.max_orientation_error = std::max(s.max_orientation_error, x.orientation_error);
    s.min_joint_limit_margin = std::min(s.min_joint_limit_margin, x.joint_limit_margin);
    s.min_capsule_distance = std::min(s.min_capsule_distance, x.min_capsule_distance);
    s.evaluations += x.evaluations;
  }
  s.reachable_fraction = double(s.reachable) / double(s.instants);
  s.max_joint_acceleration = 0;
  for (std::size_t i = 1; i + 1 < out.q.size(); ++i) {
    const double h0 = out.t[i] - out.t[i - 1], h1 = out.t[i + 1] - out.t[i];
    const auto a = (2 / (h0 + h1)) * ((out.q[i + 1] - out.q[i]) / h1 - (out.q[i] - out.q[i - 1]) / h0);
    s.max_joint_acceleration =
        std::max(s.max_joint_acceleration, a.template tail<St::nj>().cwiseAbs().maxCoeff());
  }
  s.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace detail

/// Inverse kinematics at every instant of the plan (tracking_instants), each warm-started from the last.
template <class St>
WholeBodyMotion<St> track_plan(const TreeModel<double, St>& model, const ocp::Trajectory& tr,
                               const ContactSequence& seq, const TrackOptions& options = {}) {
  const auto t0 = std::chrono::steady_clock::now();
  detail::check_track_options(options);
  WholeBodyMotion<St> out;
  out.t = tracking_instants(tr, options.rate_hz);
  InverseKinematics<St> ik(model, options.ik);
  const IkTarget first = plan_target(tr, seq, out.t.front());
  auto q = detail::first_configuration(model, first);
  std::vector<IkTarget> targets = plan_targets(tr, seq, out.t);
  detail::Approaches approaches(out.t, targets, options.approach_time);
  TreeData<double, St> data(model);
  auto placement_now = [&](int f) {  // at q, the last instant's solution
    forward_kinematics(model, data, q);
    return frame_placement(model, data, f);
  };
  out.q.reserve(out.t.size());
  out.reports.reserve(out.t.size());
  out.reports.push_back(detail::solve_first_instant(ik, first, q, options.first_instant_solves));
  out.q.push_back(q);
  // later instants start from the last instant's displacement, rescaled to the new time step (the
  // first-order prediction of the motion); the objective still measures the distance to the last q
  typename TreeModel<double, St>::TangentVector step = TreeModel<double, St>::TangentVector::Zero();
  std::size_t next_recovery = 1;  // the first instant a recovery may be tried at
  const auto first_wait = std::size_t(options.recovery_interval);
  std::size_t wait = first_wait;  // doubled by each failure
  for (std::size_t i = 1; i < out.t.size(); ++i) {
    const double h = out.t[i] - out.t[i - 1], h_last = i >= 2 ? out.t[i - 1] - out.t[i - 2] : 0.0;
    const auto start = (h_last > 0 ? (h / h_last) * step : step).eval();
    IkTarget& target = targets[i];
    approaches.update(
        i, [&](EndEffector e) { return placement_now(model.end_effector_frames[std::size_t(index(e))]); });
    int approach_evaluations = 0;  // counted with this instant's
    if (options.approach_by_posture)
      for (EndEffector e : ee::all)
        if (approaches.started(i, e)) {
          // the posture at the contact's first instant, solved from q (or recovered)
          const IkTarget& at_contact = targets[approaches.contact(e)];
          auto q1 = q;
          IkReport r1 = detail::solve_first_instant(ik, at_contact, q1, options.first_instant_solves);
          const bool found = r1.reachable ||
                             (options.recovery_solves > 0 &&
                              detail::recover(model, ik, at_contact, options, approaches.contact(e), q1, r1));
          approach_evaluations += r1.evaluations;
          if (found)
            approaches.set_path(
                e, detail::posture_path(model, q, q1, model.end_effector_frames[std::size_t(index(e))]));
        }
    approaches.apply(target);
    IkReport report = ik.solve(target, q, &start);
    report.evaluations += approach_evaluations;
    step = ik.last_step();
    if (!report.reachable && options.recovery_solves > 0 && i >= next_recovery) {
      if (detail::recover(model, ik, target, options, i, q, report)) {
        step.setZero();  // no motion to predict from: the posture is a new one
        ++out.summary.recovered;
      } else {
        next_recovery = i + wait;
        wait = std::min(2 * wait, std::size_t(options.recovery_interval_max));
      }
    }
    if (report.reachable) {  // back on the plan: the next miss is recovered at once
      wait = first_wait;
      next_recovery = i + 1;
    }
    out.reports.push_back(report);
    out.q.push_back(q);
  }
  if (options.backward_fill) out.summary.back_filled = detail::fill_backward(ik, targets, out);
  detail::summarize(out, options.rate_hz, t0);
  return out;
}

}  // namespace wholebody
}  // namespace proxima

// proxima/wholebody/acceleration.hpp: a second-order (acceleration-level) tracking of a plan, the
// alternative to the instant-by-instant IK of track.hpp that issue #13 asks to compare.
//
// State (q, v), v the tangent velocity (base velocity in the base frame, then the joints). At each
// instant t_i, with h = t_{i+1} - t_i:
//
//   min_a  1/2 |a - a_post|^2    s.t.  J_k a = xdd*_k + Kp e_k + Kd edot_k - Jdot_k v   for every task k
//   a_post = (-Kd_post v_base, Kp_post (q_ref,a - q_a) - Kd_post v_a)
//   v <- v + h a,  q <- integrate(q, h v)                                (semi-implicit Euler)
//
// Tasks: the CoM (J = com_jacobian) and every end-effector with a target (frame_jacobian, world axes;
// orientation error R log3(R^T R*)). The target's velocity and acceleration come from central
// differences in time of the targets the IK tracks (plan_target, with the approaches along their
// Cartesian paths: track_plan's posture paths and recoveries are not used here); Jdot v by
// a forward difference of J v along v. The equality-constrained least squares is solved in closed form,
// a = a_post + J^T (J J^T + damping I)^{-1} (b - J a_post). Joint limits are enforced by clamping (the
// velocity of a clamped joint is zeroed); self-collision is measured, not enforced. The first instant is
// the IK's (track.hpp), the plan starting at rest.
#pragma once

#include <Eigen/Cholesky>

#include "proxima/wholebody/track.hpp"

namespace proxima {
namespace wholebody {

struct AccelerationOptions {
  double kp = 400;          ///< task stiffness, 1/s^2 (natural frequency 20 rad/s)
  double kd = 40;           ///< task damping, 1/s (critical)
  double posture_kp = 10;   ///< pull toward the reference posture, 1/s^2
  double posture_kd = 6.3;  ///< 1/s (about critical for posture_kp)
  double damping = 1e-8;    ///< Tikhonov term of J J^T
  double time_step = 1e-3;  ///< s, the central differences of the targets in time
};

namespace detail {

/// Task positions, Jacobian rows (world axes) and velocities of the CoM and the targeted end-effectors.
template <class St>
struct TaskKinematics {
  static constexpr int nv = St::nv;
  static constexpr int kMaxRows = 3 + 6 * kNumEndEffectors;
  Eigen::Matrix<double, Eigen::Dynamic, nv, 0, kMaxRows, nv> J;
  std::array<SE3d, kNumEndEffectors> placement;
  Vec3d com = Vec3d::Zero();

  void compute(const TreeModel<double, St>& model, TreeData<double, St>& data,
               const typename TreeModel<double, St>::ConfigVector& q, const IkTarget& target) {
    forward_kinematics(model, data, q);
    center_of_mass(model, data);
    com_jacobian(model, data);
    com = data.com;
    int rows = 3;
    for (const auto& p : target.placement)
      if (p) rows += 6;
    J.resize(rows, nv);
    J.template topRows<3>() = data.com_jacobian;
    Eigen::Matrix<double, 6, nv> Jf;
    int r = 3;
    for (EndEffector e : ee::all) {
      const auto ie = std::size_t(index(e));
      if (!target.placement[ie]) continue;
      const int f = model.end_effector_frames[ie];
      placement[ie] = frame_placement(model, data, f);
      frame_jacobian(model, data, f, Jf);
      J.template middleRows<6>(r) = Jf;
      r += 6;
    }
  }
};

}  // namespace detail

/// The second-order tracking of a plan over the instants of track_plan, with its targets (the
/// approaches along their Cartesian paths; TrackOptions' recovery, approach_by_posture and backward_fill
/// unused).
template <class St>
WholeBodyMotion<St> track_plan_accelerations(const TreeModel<double, St>& model, const ocp::Trajectory& tr,
                                             const ContactSequence& seq, const TrackOptions& options = {},
                                             const AccelerationOptions& ao = {}) {
  using Model = TreeModel<double, St>;
  constexpr int nv = St::nv, nj = St::nj;
  using Tangent = typename Model::TangentVector;
  const auto t0 = std::chrono::steady_clock::now();
  WholeBodyMotion<St> out;
  out.t = tracking_instants(tr, options.rate_hz);
  InverseKinematics<St> ik(model, options.ik);
  const IkTarget first = plan_target(tr, seq, out.t.front());
  auto q = detail::first_configuration(model, first);
  out.reports.push_back(detail::solve_first_instant(ik, first, q, options.first_instant_solves));
  out.q.push_back(q);

  std::vector<IkTarget> targets = plan_targets(tr, seq, out.t);
  detail::Approaches approaches(out.t, targets, options.approach_time);
  TreeData<double, St> data(model);
  detail::TaskKinematics<St> kin, kin_ahead;
  const double d = ao.time_step;
  // the target at time t with the active approaches (plan_target is a function of time)
  auto target_at = [&](double t) {
    IkTarget x = plan_target(tr, seq, std::min(std::max(t, 0.0), out.t.back()));
    x.t = t;
    approaches.apply(x);
    return x;
  };
  Tangent v = Tangent::Zero();
  for (std::size_t i = 0; i + 1 < out.t.size(); ++i) {
    const double h = out.t[i + 1] - out.t[i];
    IkTarget target = targets[i];
    approaches.apply(target);
    const IkTarget before = target_at(out.t[i] - d), after = target_at(out.t[i] + d);
    kin.compute(model, data, q, target);
    // Jdot v: forward difference of J v along v
    const double eps = 1e-6;
    kin_ahead.compute(model, data, integrate(model, q, Tangent(eps * v)), target);
    const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 27, 1> Jv = kin.J * v;
    const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 27, 1> drift = (kin_ahead.J * v - Jv) / eps;
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 27, 1> b(kin.J.rows());
    // CoM
    {
      const Vec3d vel = (after.com - before.com) / (2 * d);
      const Vec3d acc = (after.com - 2 * target.com + before.com) / (d * d);
      b.template head<3>() = acc + ao.kp * (target.com - kin.com) + ao.kd * (vel - Jv.template head<3>());
    }
    int row = 3;
    for (EndEffector e : ee::all) {
      const auto ie = std::size_t(index(e));
      if (!target.placement[ie]) continue;
      const SE3d& M = kin.placement[ie];
      const SE3d &P = *target.placement[ie], &Pb = before.placement[ie] ? *before.placement[ie] : P,
                 &Pa = after.placement[ie] ? *after.placement[ie] : P;
      const Vec3d vel = (Pa.p - Pb.p) / (2 * d), acc = (Pa.p - 2 * P.p + Pb.p) / (d * d);
      const Vec3d w_plus = P.R * log3(Mat3d(P.R.transpose() * Pa.R)) / d;
      const Vec3d w_minus = Pb.R * log3(Mat3d(Pb.R.transpose() * P.R)) / d;
      const Vec3d w = 0.5 * (w_plus + w_minus), wdot = (w_plus - w_minus) / d;
      const Vec3d e_rot = M.R * log3(Mat3d(M.R.transpose() * P.R));
      b.template segment<3>(row) = acc + ao.kp * (P.p - M.p) + ao.kd * (vel - Jv.template segment<3>(row));
      b.template segment<3>(row + 3) = wdot + ao.kp * e_rot + ao.kd * (w - Jv.template segment<3>(row + 3));
      row += 6;
    }
    b -= drift;
    Tangent a_post;
    a_post.template head<6>() = -ao.posture_kd * v.template head<6>();
    for (int j = 0; j < nj; ++j)
      a_post(6 + j) = ao.posture_kp * (model.reference(7 + j) - q(7 + j)) - ao.posture_kd * v(6 + j);
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 27, 27> A = kin.J * kin.J.transpose();
    A.diagonal().array() += ao.damping;
    const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 27, 1> y = A.ldlt().solve(b - kin.J * a_post);
    const Tangent a = a_post + kin.J.transpose() * y;
    v += h * a;
    q = integrate(model, q, Tangent(h * v));
    for (int j = 0; j < nj; ++j) {
      const auto& lim = model.joints[std::size_t(j)];
      if (q(7 + j) < lim.lower || q(7 + j) > lim.upper) {
        q(7 + j) = std::min(std::max(q(7 + j), lim.lower), lim.upper);
        v(6 + j) = 0;
      }
    }
    approaches.update(i + 1, [&](EndEffector e) {
      forward_kinematics(model, data, q);
      return frame_placement(model, data, model.end_effector_frames[std::size_t(index(e))]);
    });
    IkTarget next = targets[i + 1];
    approaches.apply(next);
    out.q.push_back(q);
    out.reports.push_back(ik.measure(next, q));
  }
  (void)nv;
  detail::summarize(out, options.rate_hz, t0);
  return out;
}

}  // namespace wholebody
}  // namespace proxima

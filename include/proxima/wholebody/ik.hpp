// proxima/wholebody/ik.hpp: inverse kinematics of one instant of a centroidal plan, solved by NLopt.
//
// Given a target (the CoM, and a placement for each end-effector that has one: on its contact, or on
// its swing spline), find q = integrate(q_w, D z) near the warm start q_w:
//
//   min_z  1/2 w_prev |v|^2 + 1/2 w_ref |q_a - q_ref,a|^2          (v = D z, q_a the joint angles)
//   s.t.   c(q) = c*                                                 (3 rows)
//          p_i(q) = p_i*,  log3(R_i*^T R_i(q)) = 0                   (6 rows per end-effector target)
//          d_k(q) >= collision_margin                                (capsule pairs near contact)
//          lower_a <= q_a <= upper_a                                 (bounds on z)
//
// The variables z live in the tangent space at the warm start: the base moves by the decoupled
// retraction of kinematics/configuration.hpp (orientation R_w exp3(w)), so the free-flyer's orientation
// is handled on SO(3), never as an unnormalised quaternion. D = diag(1/sqrt(w_prev + w_ref [joint]))
// makes the objective's Hessian the identity, the Hessian SLSQP's BFGS starts from. Gradients are
// analytic: with J the kinematic Jacobians in Pinocchio's base-frame convention (kinematics/com.hpp),
// d q / d v maps v to the body velocity M(v) = blockdiag(exp3(w)^T, Jr(w), I) (se3.hpp), so that
// d r / d z = J M(v) D; the orientation residual's Jacobian is Jr^{-1}(e) R_i^T J_w,i.
//
// Capsule pairs: only those closer than collision_activation at the warm start get a constraint (at
// most max_collision_constraints, the closest first); every pair is measured in the report.
//
// When SLSQP cannot meet every equality (the plan's CoM is out of reach), the instant is solved again
// with the CoM moved into the objective (com_weight |c - c*|^2) and the end-effectors kept as
// constraints: the reported CoM error is then how far the closest reachable CoM is. The instant is
// reachable when the CoM error <= com_tolerance, every end-effector error <= position_tolerance and
// orientation_tolerance, the joints inside their limits and no capsule pair in contact.
//
// Allocation: the callbacks and the measures allocate nothing (fixed-size Eigen storage sized by the
// structure); NLopt allocates its own work arrays in each nlopt_optimize call.
#pragma once

#include <nlopt.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <string>

#include "proxima/core/exception.hpp"
#include "proxima/kinematics/collision.hpp"
#include "proxima/kinematics/configuration.hpp"
#include "proxima/robots/end_effectors.hpp"
#include "proxima/wholebody/target.hpp"

namespace proxima {
namespace wholebody {

template <class St>
class InverseKinematics {
 public:
  using Model = TreeModel<double, St>;
  using Data = TreeData<double, St>;
  static constexpr int nv = St::nv;
  static constexpr int nj = St::nj;
  static constexpr int kMaxTaskRows = 3 + 6 * kNumEndEffectors;
  static constexpr int kMaxPairs = 32;
  using ConfigVector = typename Model::ConfigVector;
  using TangentVector = typename Model::TangentVector;
  using TaskMatrix = Eigen::Matrix<double, Eigen::Dynamic, nv, Eigen::RowMajor, kMaxTaskRows, nv>;
  using TaskVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxTaskRows, 1>;
  using PairMatrix = Eigen::Matrix<double, Eigen::Dynamic, nv, Eigen::RowMajor, kMaxPairs, nv>;
  using PairVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxPairs, 1>;

  // The options are checked before NLopt's object is created (options_ is initialised first): a bad
  // option throws without leaving it behind (LeakSanitizer found the leak).
  explicit InverseKinematics(const Model& model, const IkOptions& options = {})
      : model_(model),
        data_(model),
        options_(checked(options)),
        opt_(nlopt_create(NLOPT_LD_SLSQP, unsigned(nv))) {
    PROXIMA_CHECK(opt_ != nullptr, Error, "InverseKinematics: nlopt_create failed");
    for (int i = 0; i < nv; ++i) {
      const double h = options.w_previous + (i >= 6 ? options.w_reference : 0.0);
      scale_(i) = 1.0 / std::sqrt(h);
    }
    nlopt_set_xtol_abs1(opt_, options.xtol_abs);
    nlopt_set_maxeval(opt_, options.max_evaluations);
    tol_.fill(options.equality_tolerance);
    pair_tol_.fill(0.0);
  }
  ~InverseKinematics() { nlopt_destroy(opt_); }
  InverseKinematics(const InverseKinematics&) = delete;
  InverseKinematics& operator=(const InverseKinematics&) = delete;

  const Model& model() const { return model_; }
  /// The tangent displacement v of the last solve: its solution is integrate(warm start, v).
  const TangentVector& last_step() const { return last_step_; }
  const IkOptions& options() const { return options_; }

  /// Solves the instant from the warm start q (overwritten by the solution) and measures it. The
  /// iterations start at integrate(q, start) when `start` is given (a predicted displacement, e.g. the
  /// last instant's); the objective's "previous q" is q either way.
  IkReport solve(const IkTarget& target, ConfigVector& q, const TangentVector* start = nullptr) {
    proxima::detail::check_configuration_size(model_, q, "InverseKinematics::solve");
    proxima::detail::check_configuration_values(model_, q, "InverseKinematics::solve");
    PROXIMA_CHECK(target.com.allFinite(), ValueError,
                  "InverseKinematics::solve: the CoM target at t = " << target.t << " is not finite");
    target_ = &target;
    q_warm_ = q;
    select_pairs();
    IkReport report;
    report.t = target.t;
    // the joint limits as bounds on z
    std::array<double, nv> lb, ub;
    for (int i = 0; i < 6; ++i) {
      lb[std::size_t(i)] = -HUGE_VAL;
      ub[std::size_t(i)] = HUGE_VAL;
    }
    for (int j = 0; j < nj; ++j) {
      const auto& J = model_.joints[std::size_t(j)];
      const double qa = q_warm_(7 + j), s = scale_(6 + j);
      // a warm start outside its limits starts on the bound (clamp_to_bounds)
      lb[std::size_t(6 + j)] = (J.lower - qa) / s;
      ub[std::size_t(6 + j)] = (J.upper - qa) / s;
    }
    nlopt_set_lower_bounds(opt_, lb.data());
    nlopt_set_upper_bounds(opt_, ub.data());

    std::array<double, nv> z{};
    if (start)
      for (int i = 0; i < nv; ++i) z[std::size_t(i)] = (*start)(i) / scale_(i);
    clamp_to_bounds(z, lb, ub);
    bool ok = run(z, false, report);
    if (!ok || !equalities_met()) {
      // the CoM in the objective, its weight raised by 100 per run up to com_weight (continuation: a
      // large weight alone makes the first steps of SLSQP's identity-started BFGS far too long). From
      // 1e4 first; when that leaves the CoM where the warm start had it, again from 1e2.
      forward_kinematics(model_, data_, q_warm_);
      const double warm_error = (center_of_mass(model_, data_) - target.com).norm();
      for (const double w0 : {1e4, 1e2}) {
        std::array<double, nv> z2{};
        clamp_to_bounds(z2, lb, ub);
        for (double w = std::min(w0, options_.com_weight);; w = std::min(100 * w, options_.com_weight)) {
          com_weight_ = w;
          run(z2, true, report);
          if (w >= options_.com_weight) break;
        }
        z = z2;
        evaluate(z.data());
        if (com_error_.norm() < 0.999 * warm_error || w0 <= 1e2 || options_.com_weight <= 1e2) break;
      }
      report.com_relaxed = true;
    }
    last_step_ = scale_.cwiseProduct(Eigen::Map<const TangentVector>(z.data()));
    q = integrate(model_, q_warm_, last_step_);
    measure_configuration(model_, data_, options_, target, q, report);
    return report;
  }

  /// The equality rows (CoM, then each targeted end-effector's position and orientation errors) at
  /// q = integrate(warm, D z), and their Jacobian d/dz: what SLSQP sees (for the derivative tests).
  void task_residuals(const IkTarget& target, const ConfigVector& warm, const TangentVector& z, TaskVector& r,
                      TaskMatrix& J) {
    target_ = &target;
    q_warm_ = warm;
    relaxed_ = false;
    num_pairs_ = 0;
    num_task_rows_ = 3;
    for (const auto& p : target.placement)
      if (p) num_task_rows_ += 6;
    have_point_ = false;
    evaluate(z.data());
    r = residual_;
    J = jacobian_;
  }
  /// The scaling D of the variables (v = D z).
  const TangentVector& scaling() const { return scale_; }

  /// The measures of configuration q against the target (no solve).
  IkReport measure(const IkTarget& target, const ConfigVector& q) {
    IkReport r;
    r.t = target.t;
    measure_configuration(model_, data_, options_, target, q, r);
    return r;
  }

 private:
  static void clamp_to_bounds(std::array<double, nv>& z, const std::array<double, nv>& lb,
                              const std::array<double, nv>& ub) {
    for (std::size_t i = 0; i < z.size(); ++i) z[i] = std::min(std::max(z[i], lb[i]), ub[i]);
  }

  /// One SLSQP run from z; relaxed: the CoM in the objective rather than in the constraints.
  bool run(std::array<double, nv>& z, bool relaxed, IkReport& report) {
    relaxed_ = relaxed;
    num_task_rows_ = (relaxed ? 0 : 3);
    for (const auto& p : target_->placement)
      if (p) num_task_rows_ += 6;
    nlopt_remove_equality_constraints(opt_);
    nlopt_remove_inequality_constraints(opt_);
    if (num_task_rows_ > 0)
      nlopt_add_equality_mconstraint(opt_, unsigned(num_task_rows_), &InverseKinematics::equality_callback,
                                     this, tol_.data());
    if (num_pairs_ > 0)
      nlopt_add_inequality_mconstraint(opt_, unsigned(num_pairs_), &InverseKinematics::inequality_callback,
                                       this, pair_tol_.data());
    nlopt_set_min_objective(opt_, &InverseKinematics::objective_callback, this);
    have_point_ = false;
    double f = 0;
    const nlopt_result r = nlopt_optimize(opt_, z.data(), &f);
    report.evaluations += nlopt_get_numevals(opt_);
    report.nlopt_result = int(r);
    // the last evaluated point need not be z: evaluate there for the equality check
    evaluate(z.data());
    return r > 0;
  }

  bool equalities_met() const {
    if (num_task_rows_ == 0) return true;
    return residual_.head(num_task_rows_).cwiseAbs().maxCoeff() <= 1e3 * options_.equality_tolerance;
  }

  /// The pairs constrained at this instant: closer than the activation distance at the warm start.
  void select_pairs() {
    num_pairs_ = 0;
    if (options_.max_collision_constraints == 0 || model_.collision_pairs.empty()) return;
    forward_kinematics(model_, data_, q_warm_);
    update_capsules(model_, data_);
    std::array<std::pair<double, int>, kMaxPairs> best;
    int count = 0;
    for (std::size_t k = 0; k < model_.collision_pairs.size(); ++k) {
      const CapsulePair<double> pair = capsule_pair(model_, k, options_.collision_activation);
      if (!capsules_overlap(data_, pair)) continue;
      const double d = capsule_pair_distance(model_, data_, k);
      const std::pair<double, int> e(d, int(k));
      if (count < options_.max_collision_constraints) {
        best[std::size_t(count++)] = e;
      } else {
        auto worst = std::max_element(best.begin(), best.begin() + count);
        if (e < *worst) *worst = e;
      }
    }
    std::sort(best.begin(), best.begin() + count);
    for (int i = 0; i < count; ++i) pairs_[std::size_t(i)] = best[std::size_t(i)].second;
    num_pairs_ = count;
  }

  /// Kinematics, residuals and their z-Jacobians at z (skipped when z is the last point evaluated).
  void evaluate(const double* z) {
    if (have_point_ && std::memcmp(z, last_z_.data(), sizeof(double) * nv) == 0) return;
    std::memcpy(last_z_.data(), z, sizeof(double) * nv);
    have_point_ = true;
    const TangentVector v = scale_.cwiseProduct(Eigen::Map<const TangentVector>(z));
    v_ = v;
    q_ = integrate(model_, q_warm_, v);
    forward_kinematics(model_, data_, q_);
    center_of_mass(model_, data_);
    com_jacobian(model_, data_);
    // the retraction's derivative: body velocity = M(v) dv
    const Vec3d w = v.template segment<3>(3);
    const Mat3d Et = exp3(w).transpose();
    const Mat3d Jr = right_jacobian3(w);
    auto chain = [&](auto&& G) {  // G (rows x nv): d/d(body velocity) -> d/dz
      for (Index r = 0; r < G.rows(); ++r) {
        const Eigen::Matrix<double, 1, 3> lin = G.row(r).template head<3>() * Et;
        const Eigen::Matrix<double, 1, 3> ang = G.row(r).template segment<3>(3) * Jr;
        G.row(r).template head<3>() = lin;
        G.row(r).template segment<3>(3) = ang;
        G.row(r) = G.row(r).cwiseProduct(scale_.transpose());
      }
    };
    com_error_ = data_.com - target_->com;
    com_grad_ = data_.com_jacobian;
    chain(com_grad_);
    Index row = 0;
    residual_.resize(num_task_rows_);
    jacobian_.resize(num_task_rows_, nv);
    if (!relaxed_) {
      residual_.template head<3>() = com_error_;
      jacobian_.template topRows<3>() = com_grad_;  // chained already
      row = 3;
    }
    const Index chained = row;
    for (EndEffector e : ee::all) {
      const auto& target = target_->placement[std::size_t(index(e))];
      if (!target) continue;
      const int f = model_.end_effector_frames[std::size_t(index(e))];
      const SE3d M = frame_placement(model_, data_, f);
      frame_jacobian(model_, data_, f, frame_jac_);
      const Vec3d er = log3(Mat3d(target->R.transpose() * M.R));
      residual_.template segment<3>(row) = M.p - target->p;
      residual_.template segment<3>(row + 3) = er;
      jacobian_.template middleRows<3>(row) = frame_jac_.template topRows<3>();
      jacobian_.template middleRows<3>(row + 3).noalias() =
          (right_jacobian3_inverse(er) * M.R.transpose()) * frame_jac_.template bottomRows<3>();
      row += 6;
    }
    auto rest = jacobian_.bottomRows(num_task_rows_ - chained);
    chain(rest);
    pair_value_.resize(num_pairs_);
    pair_grad_.resize(num_pairs_, nv);
    if (num_pairs_ > 0) {
      for (int i = 0; i < num_pairs_; ++i) {
        const auto k = std::size_t(pairs_[std::size_t(i)]);
        place_capsule(model_, data_, std::size_t(model_.collision_pairs[k][0]));
        place_capsule(model_, data_, std::size_t(model_.collision_pairs[k][1]));
      }
      for (int i = 0; i < num_pairs_; ++i) {
        Eigen::Matrix<double, 1, nv> g;
        const double d = capsule_pair_distance(model_, data_, std::size_t(pairs_[std::size_t(i)]), &g);
        pair_value_(i) = options_.collision_margin - d;  // <= 0
        pair_grad_.row(i) = -g;
      }
      chain(pair_grad_);
    }
  }

  static double objective_callback(unsigned n, const double* z, double* grad, void* self_) {
    auto* self = static_cast<InverseKinematics*>(self_);
    const IkOptions& o = self->options_;
    double f = 0;
    for (unsigned i = 0; i < n; ++i) {
      const double s = self->scale_(Index(i));
      const double vi = s * z[i];
      double g = o.w_previous * vi;
      f += 0.5 * o.w_previous * vi * vi;
      if (i >= 6) {
        const double e = self->q_warm_(Index(i) + 1) + vi - self->model_.reference(Index(i) + 1);
        f += 0.5 * o.w_reference * e * e;
        g += o.w_reference * e;
      }
      if (grad) grad[i] = s * g;
    }
    if (self->relaxed_) {
      self->evaluate(z);
      const double w = self->com_weight_;
      f += 0.5 * w * self->com_error_.squaredNorm();
      if (grad)
        for (unsigned i = 0; i < n; ++i) grad[i] += w * self->com_grad_.col(Index(i)).dot(self->com_error_);
    }
    return f;
  }

  static void equality_callback(unsigned m, double* result, unsigned n, const double* z, double* grad,
                                void* self_) {
    auto* self = static_cast<InverseKinematics*>(self_);
    self->evaluate(z);
    for (unsigned i = 0; i < m; ++i) result[i] = self->residual_(Index(i));
    if (grad) std::memcpy(grad, self->jacobian_.data(), sizeof(double) * m * n);
  }

  static void inequality_callback(unsigned m, double* result, unsigned n, const double* z, double* grad,
                                  void* self_) {
    auto* self = static_cast<InverseKinematics*>(self_);
    self->evaluate(z);
    for (unsigned i = 0; i < m; ++i) result[i] = self->pair_value_(Index(i));
    if (grad) std::memcpy(grad, self->pair_grad_.data(), sizeof(double) * m * n);
  }

  static const IkOptions& checked(const IkOptions& options) {
    PROXIMA_CHECK(options.w_previous > 0 && options.w_reference >= 0, ValueError,
                  "IkOptions: w_previous must be > 0 and w_reference >= 0, got "
                      << options.w_previous << " and " << options.w_reference);
    PROXIMA_CHECK(options.max_evaluations > 0, ValueError,
                  "IkOptions: max_evaluations must be > 0, got " << options.max_evaluations);
    PROXIMA_CHECK(options.max_collision_constraints >= 0 && options.max_collision_constraints <= kMaxPairs,
                  ValueError,
                  "IkOptions: max_collision_constraints must be in [0, "
                      << kMaxPairs << "], got " << options.max_collision_constraints);
    return options;
  }

  const Model& model_;
  Data data_;
  IkOptions options_;
  nlopt_opt opt_;
  TangentVector scale_;
  std::array<double, kMaxTaskRows> tol_;
  std::array<double, kMaxPairs> pair_tol_;
  const IkTarget* target_ = nullptr;
  ConfigVector q_warm_, q_;
  TangentVector v_;
  TangentVector last_step_ = TangentVector::Zero();
  bool relaxed_ = false;
  double com_weight_ = 0;  ///< the relaxed runs' current weight
  int num_task_rows_ = 0;
  std::array<int, kMaxPairs> pairs_{};
  int num_pairs_ = 0;
  bool have_point_ = false;
  std::array<double, nv> last_z_{};
  Vec3d com_error_ = Vec3d::Zero();
  Eigen::Matrix<double, 3, nv> com_grad_;
  TaskVector residual_;
  TaskMatrix jacobian_;
  PairVector pair_value_;
  PairMatrix pair_grad_;
  Eigen::Matrix<double, 6, nv> frame_jac_;
};

}  // namespace wholebody
}  // namespace proxima

// proxima/ocp/problem.hpp: the multiple-shooting transcription of a contact sequence into a solver::Nlp
// (the paper's OCP (3) with the cost (5)). The math is in ocp/stage.hpp; this file holds the layout: the
// rows, the patterns and the value offsets.
//
//   w = (x_0, u_0, x_1, u_1, ..., u_{N-1}, x_N)      (solver::MultipleShootingLayout; N = grid intervals)
//   min  sum_k l_k(x_k, u_k)
//   s.t. x_0 = (c_0, 0, 0)                                  9 rows
//        x_{k+1} - Phi_k(x_k, u_k) = 0,  k = 0..N-1         9 rows each
//        sum_j f_j + m g = 0,  sum_j (p_j - c*) x f_j = 0   on u_{N-1}: cdotdot(T) = 0, Ldot(T) = 0
//                                                           (with c(T) = c*, linear in u_{N-1})
//        x_N = (c*, 0, 0)                                   9 rows
//        cone rows of u_k, proxy rows of c_k >= 0           (stage.hpp), k = 0..N-1
// The rows are laid out by solver::MultipleShootingRows, each block with its stage (the KKT orders
// them by these stages): initial (stage 0), then defect k (stage k) for k = 0..N-1, the terminal
// acceleration rows (stage N-1) after the last defect, and the terminal state (stage N) last; the
// inequality rows of stage k in stage order.
#pragma once

#include <memory>
#include <vector>

#include "proxima/contact/sequence.hpp"
#include "proxima/ocp/stage.hpp"
#include "proxima/ocp/time_grid.hpp"
#include "proxima/solver/nlp.hpp"

namespace proxima {
namespace ocp {

enum class HessianMode {
  Exact,       ///< the Lagrangian Hessian with the curvature of the defects and of the cones
  CostOnly,    ///< the cost's Hessian only (the constraint curvature dropped)
  GaussNewton  ///< CostOnly with the Gauss-Newton part of w_x |xdot|^2 (2 w_x J^T J)
};

struct OcpOptions {
  double dt = 0.05;      ///< longest interval, s
  int rk4_substeps = 1;  ///< RK4 is exact for these dynamics: more sub-steps change nothing but rounding
  double wx = 10;        ///< weight of |xdot|^2 (the paper's w_x)
  /// Weight of the force regularisation sum_j |f_j / (m |g|)|^2 (dimensionless: the point forces in
  /// body weights), added to the stage integrand. It removes the internal forces the rest of the cost
  /// cannot see (docs/ocp.md#cost): 0 leaves them free.
  double wu = 0;
  /// Weight of the internal-force regularisation |P f / (m |g|)|^2, P the projector onto the point
  /// forces that exert no net wrench (ocp/stage.hpp, internal_force_projector): the squeeze between
  /// contacts, which the dynamics and the rest of the cost cannot see. Unlike wu, it leaves the sharing
  /// of the load between the contacts, and so the CoM, to the rest of the cost. Without it the handrail
  /// plans squeezed the rail with up to 13 000 body weights; 2 keeps every contact within 1.2 (the scan
  /// of docs/ocp.md#internal-forces).
  double wi = 2;
  /// Relative weight of the angular term: |xdot|^2 = |cdot|^2 + |cddot|^2 + wl |Ldot / m|^2 (Ldot / m,
  /// m^2/s^2, is an acceleration per metre of lever arm, comparable with cddot). With the raw |Ldot|^2
  /// ((N m)^2, m^2 times larger) experiment 1 took 60 iterations and dipped below the GMM's 5th
  /// percentile at 2 nodes; normalised, 24-27 iterations and above its 30th (docs/ocp.md#results).
  double wl = 1;
  /// Weight of a gripper's term -log p_i(c_i) in the cost (the feet's weigh 1; 1 everywhere is the
  /// paper's cost). With 1, 94 instants of TALOS's handrail plan, around a foot's swing, are out of the
  /// whole body's reach; from 1.5 to 3 every instant of both handrail plans is reachable, and above 3
  /// HRP-2's right foot pays for its gripper. Chosen by the scan of docs/ocp.md#gripper-weight.
  double wh = 2.5;
  /// N; the NLP's controls are the forces divided by it (0: the robot's weight m |g|), so that they
  /// are O(1) like the states (the inertia correction delta_w I is not invariant to variable scaling).
  double force_scale = 0;
  /// N, a lower bound on every normal force. Positive by default: the concave cone row is undefined at
  /// f_n <= 0, and the solver relaxes bounds by 1e-8 max(1, |bound|), so a bound of 0 lets its iterates
  /// reach f_n < 0 (experiment 1 then fails in restoration; 1 N: 84 iterations, 5 N: 60; docs/ocp.md).
  double min_normal_force = 5;
  ConeForm cone_form = ConeForm::Concave;  ///< how the exact cone is written (ocp/cone.hpp)
  HessianMode hessian = HessianMode::Exact;
  bool gmm_convex = false;  ///< the positive definite part of -log p's Hessian (sum_k r_k P_k)
  Vec3d gravity = Vec3d(0, 0, -9.81);
};

/// Where the CoM starts and ends (the states are (c, 0, 0)).
struct BoundaryConditions {
  Vec3d c_initial = Vec3d::Zero();
  Vec3d c_final = Vec3d::Zero();
};

class CentroidalOcp : public solver::Nlp {
 public:
  using Vec = solver::Vec;
  using VecRef = solver::VecRef;
  using VecCRef = solver::VecCRef;
  static constexpr int nx = 9;

  CentroidalOcp(const ContactSequence& seq, double mass, Proxy proxy, const BoundaryConditions& bc,
                const OcpOptions& opt = OcpOptions());

  const TimeGrid& grid() const { return grid_; }
  const solver::MultipleShootingLayout& layout() const { return *layout_; }
  const ContactSequence& sequence() const { return seq_; }
  const Proxy& proxy() const { return proxy_; }
  const OcpOptions& options() const { return opt_; }
  const BoundaryConditions& boundary() const { return bc_; }
  double mass() const { return mass_; }
  /// s_f: u_k = f_k / s_f.
  double force_scale() const { return force_scale_; }
  Index num_intervals() const { return grid_.num_intervals(); }
  const StageModel& stage(Index k) const { return stages_.at(std::size_t(k)); }
  /// The rows and their stages (solver::MultipleShootingRows).
  const solver::MultipleShootingRows& rows() const { return *rows_; }
  /// Row of the defect of interval k in c; of stage k's first inequality row in g.
  Index defect_row(Index k) const { return defect_row_.at(std::size_t(k)); }
  Index ineq_row(Index k) const { return ineq_off_.at(std::size_t(k)); }
  Index initial_row() const { return initial_row_; }
  Index terminal_acceleration_row() const { return terminal_acc_row_; }
  Index terminal_state_row() const { return terminal_state_row_; }

  /// The starting point of the solve (initial_point): the CoM at the height of c_initial above the
  /// support, interpolated linearly in time between the centroids of the phases' foot points (at the
  /// phases' mid-times), zero velocity and momentum, the weight shared equally among the feet's
  /// points as vertical forces, and a push along every point's normal that keeps each normal force
  /// above 2 f_min + 1 % of the weight per point (a gripper's ring squeezes the rail). It satisfies
  /// neither the dynamics nor the boundary states.
  void initial_guess(VecRef w) const;

  // --- solver::Nlp ---
  solver::NlpDims dims() const override { return dims_; }
  void jacobian_eq_pattern(solver::SparsityPattern& p) const override { p = jac_eq_; }
  void jacobian_ineq_pattern(solver::SparsityPattern& p) const override { p = jac_in_; }
  void hessian_pattern(solver::SparsityPattern& p) const override { p = hess_; }
  void initial_point(VecRef w) const override { initial_guess(w); }
  std::vector<Index> variable_stages() const override { return layout_->variable_stages(); }
  std::vector<Index> equality_row_stages() const override { return rows_->equality_stages(); }
  std::vector<solver::VariableBlock> control_blocks() const override { return layout_->control_blocks(); }
  /// The log-densities' Hessians that gradient() stores for hessian() are forgotten.
  void new_point(const VecCRef& /*w*/) override { gmm_hessians_stored_ = false; }
  bool objective(const VecCRef& w, double& f) override;
  bool gradient(const VecCRef& w, VecRef grad) override;
  bool constraints_eq(const VecCRef& w, VecRef c) override;
  bool constraints_ineq(const VecCRef& w, VecRef g) override;
  bool jacobian_eq(const VecCRef& w, VecRef values) override;
  bool jacobian_ineq(const VecCRef& w, VecRef values) override;
  bool hessian(const VecCRef& w, double sigma, const VecCRef& y_eq, const VecCRef& y_ineq,
               VecRef values) override;

 private:
  struct StageOffsets {
    solver::MultipleShootingLayout::DefectOffsets defect;
    Index hessian = 0;             ///< lower triangle of the (x_k, u_k) block
    std::vector<Index> cone_jac;   ///< per point: nr x 3 block on f_j
    std::vector<Index> proxy_jac;  ///< per frame: nr x 3 block on c_k
  };
  Eigen::Map<const Vec9d> x_of(const VecCRef& w, Index k) const {
    return Eigen::Map<const Vec9d>(w.data() + layout_->x_offset(k));
  }
  Eigen::Ref<const VecXd> u_of(const VecCRef& w, Index k) const {
    return w.segment(layout_->u_offset(k), stages_[std::size_t(k)].nu());
  }
  void build_stages();
  void build_patterns();

  ContactSequence seq_;
  double mass_;
  double force_scale_ = 1;
  Proxy proxy_;
  BoundaryConditions bc_;
  OcpOptions opt_;
  TimeGrid grid_;
  std::unique_ptr<solver::MultipleShootingLayout> layout_;
  std::vector<StageModel> stages_;
  std::vector<StageData> data_;
  std::vector<StageOffsets> off_;
  std::unique_ptr<solver::MultipleShootingRows> rows_;
  std::vector<Index> defect_row_, ineq_off_;
  Index initial_row_ = 0, terminal_acc_row_ = 0, terminal_state_row_ = 0;
  Index terminal_acc_jac_ = 0, terminal_state_jac_ = 0, last_hessian_ = 0;
  /// gradient() evaluated the log-densities' Hessians with their gradients at the current point
  /// (StageData::gmm_hessians); hessian() at the same point uses them (Nlp::new_point resets it).
  bool gmm_hessians_stored_ = false;
  bool has_floors_ = false;  ///< the gmm proxy has a floor row for some end-effector
  solver::NlpDims dims_;
  solver::SparsityPattern jac_eq_, jac_in_, hess_;
  // work
  MatXd H_;
  Vec9d gx_;
  Dynamics::Control gu_;
  MatXd Jrows_;
};

}  // namespace ocp
}  // namespace proxima

#include "proxima/ocp/problem.hxx"

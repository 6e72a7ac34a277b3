// proxima/centroidal/dynamics.hpp: the centroidal dynamics of a legged robot under point contact forces.
//
// State x = (c, cdot, L) in R^9: centre of mass c, its velocity cdot, angular momentum L about c (all in
// the world frame). Control u = (f_1, ..., f_n) in R^3n: the world-frame forces at the n active contact
// points p_1..p_n (world frame, fixed during a contact phase). With F = sum_k f_k and
// tau = sum_k p_k x f_k,
//
//   xdot = f(x, u) = ( cdot,  F / m + g,  sum_k (p_k - c) x f_k ) = ( cdot,  F / m + g,  tau - c x F ),
//   g = (0, 0, -9.81) by default.
//
// Jacobians (only four 3x3 blocks are not zero in df_dx; df_du is two block rows):
//   df_dx = [ 0   I   0 ]        df_du = [   0      ...     0      ]
//           [ 0   0   0 ]                [  I/m     ...    I/m     ]
//           [ [F]x 0  0 ]                [ [p_1-c]x ... [p_n-c]x  ]
// ([a]x is the cross-product matrix, d(-c x F)/dc = [F]x). df_dx depends on u only, not on x.
//
// The model also provides the structured products the RK4 integrator (centroidal/rk4.hpp) uses instead
// of dense ones: assign_fx (out = df_dx), assign_fu (out = df_du), add_fx_times (out += s df_dx A), each
// reading what calc() stored in the data at the same (x, u).
//
// The number of contact points n is a run-time value bounded by the compile-time MaxPoints (default 16:
// two feet and two grippers of four points each), so that every buffer is fixed-capacity: no heap.
#pragma once

#include <Eigen/Geometry>
#include <cassert>
#include <cmath>

#include "proxima/core/config.hpp"
#include "proxima/core/exception.hpp"
#include "proxima/core/fwd.hpp"

namespace proxima {

namespace detail {
/// Writes the off-diagonal entries of [v]x into the 3 x 3 block of `out` at (i, j); its diagonal is
/// left as it is (zero in every caller).
template <class M, class V>
PROXIMA_ALWAYS_INLINE void set_skew_block(M& out, Index i, Index j, const V& v) {
  out(i, j + 1) = -v(2);
  out(i, j + 2) = v(1);
  out(i + 1, j) = v(2);
  out(i + 1, j + 2) = -v(0);
  out(i + 2, j) = -v(1);
  out(i + 2, j + 1) = v(0);
}
}  // namespace detail

/// Default compile-time bound on the number of contact points of one phase.
constexpr int kMaxContactPoints = 16;

template <class S, int MaxPoints = kMaxContactPoints>
struct CentroidalData;
template <class S, int MaxPoints = kMaxContactPoints>
struct CentroidalTangent;

/// The model of the centroidal dynamics: mass, gravity and the world positions of the contact points
/// of one phase (3 x n). Change the points (set_contact_points) between phases, never inside calc.
template <class S, int MaxPoints = kMaxContactPoints>
struct CentroidalModel {
  static_assert(MaxPoints >= 1, "MaxPoints must be positive");
  using Scalar = S;
  static constexpr int nx = 9;
  static constexpr int max_points = MaxPoints;
  static constexpr int nu_max = 3 * MaxPoints;
  /// This dynamics provides assign_fx, assign_fu and add_fx_times (used by rk4_step_diff).
  static constexpr bool structured_tangent = true;

  using State = Vec9<S>;
  using Control = Eigen::Matrix<S, Eigen::Dynamic, 1, 0, nu_max, 1>;
  using Points = Eigen::Matrix<S, 3, Eigen::Dynamic, 0, 3, MaxPoints>;
  using StateJacobian = Eigen::Matrix<S, 9, 9, Eigen::RowMajor>;
  using ControlJacobian = Eigen::Matrix<S, 9, Eigen::Dynamic, Eigen::RowMajor, 9, nu_max>;
  using Data = CentroidalData<S, MaxPoints>;
  /// rk4_step_diff propagates the 11-number sensitivity representation of CentroidalTangent.
  using TangentPolicy = CentroidalTangent<S, MaxPoints>;

  S mass = S(1);
  S inv_mass = S(1);
  Vec3<S> gravity = Vec3<S>(S(0), S(0), S(-9.81));
  Points points;  ///< world positions of the active contact points, 3 x n

  /// mass > 0 (kg); points: 3 x n world positions, 0 <= n <= MaxPoints (n = 0 is a flight phase).
  template <class D>
  CentroidalModel(S mass_, const Eigen::MatrixBase<D>& points_,
                  const Vec3<S>& gravity_ = Vec3<S>(S(0), S(0), S(-9.81)))
      : gravity(gravity_) {
    set_mass(mass_);
    set_contact_points(points_);
  }
  explicit CentroidalModel(S mass_) : points(3, 0) { set_mass(mass_); }

  void set_mass(S m) {
    PROXIMA_CHECK(m > S(0) && std::isfinite(scalar_value(m)), ValueError,
                  "CentroidalModel: mass: expected a finite value > 0, got " << m);
    mass = m;
    inv_mass = S(1) / m;
  }

  /// Replaces the contact points (3 x n, n <= MaxPoints). Allocates nothing.
  template <class D>
  void set_contact_points(const Eigen::MatrixBase<D>& P) {
    PROXIMA_CHECK(P.rows() == 3, DimensionError,
                  "CentroidalModel: contact points have " << P.rows() << " rows, expected 3");
    PROXIMA_CHECK(P.cols() <= MaxPoints, DimensionError,
                  "CentroidalModel: " << P.cols() << " contact points, at most MaxPoints = " << MaxPoints);
    points = P;
  }

  Index num_points() const { return points.cols(); }
  Index nu() const { return 3 * points.cols(); }

  /// xdot = f(x, u). Stores F, tau and c in data (read by calc_diff and the structured products).
  void calc(Data& d, const State& x, const Control& u, State& xdot) const {
    const Index n = points.cols();
    PROXIMA_CHECK(
        u.size() == 3 * n, DimensionError,
        "CentroidalModel::calc: u has size " << u.size() << ", expected 3 x " << n << " contact points");
    d.F.setZero();
    d.tau.setZero();
    for (Index k = 0; k < n; ++k) {
      const Vec3<S> fk = u.template segment<3>(3 * k);
      d.F += fk;
      d.tau += points.col(k).cross(fk);
    }
    d.c = x.template head<3>();
    xdot.template head<3>() = x.template segment<3>(3);
    xdot.template segment<3>(3) = inv_mass * d.F + gravity;
    xdot.template tail<3>() = d.tau - d.c.cross(d.F);
  }

  /// Dense Jacobians: data.fx = df_dx (9 x 9), data.fu = df_du (9 x 3n). Calls calc first.
  void calc_diff(Data& d, const State& x, const Control& u) const {
    State xdot;
    calc(d, x, u, xdot);
    assign_fx(d, d.fx);
    d.fu.resize(9, nu());
    assign_fu(d, d.fu);
  }

  // --- structured products, reading what calc() stored in d --------------------------------------

  /// out = df_dx.
  void assign_fx(const Data& d, StateJacobian& out) const {
    out.setZero();
    out(0, 3) = out(1, 4) = out(2, 5) = S(1);
    out(6, 1) = -d.F(2);
    out(6, 2) = d.F(1);
    out(7, 0) = d.F(2);
    out(7, 2) = -d.F(0);
    out(8, 0) = -d.F(1);
    out(8, 1) = d.F(0);
  }

  /// out = df_du (out must be 9 x nu()).
  void assign_fu(const Data& d, ControlJacobian& out) const {
    assert(out.cols() == nu());
    out.setZero();
    for (Index k = 0; k < points.cols(); ++k) {
      const Index j = 3 * k;
      out(3, j) = out(4, j + 1) = out(5, j + 2) = inv_mass;
      const Vec3<S> r = points.col(k) - d.c;
      detail::set_skew_block(out, 6, j, r);
    }
  }

  /// out += s * df_dx * A, for any 9-row A (row-major): rows 0-2 get s A(3:5, :), rows 6-8 get
  /// s [F]x A(0:2, :); rows 3-5 are untouched. 6 row updates in place of a dense 9 x 9 product.
  template <class M>
  void add_fx_times(const Data& d, S s, const M& A, M& out) const {
    const S F0 = s * d.F(0), F1 = s * d.F(1), F2 = s * d.F(2);
    out.row(0) += s * A.row(3);
    out.row(1) += s * A.row(4);
    out.row(2) += s * A.row(5);
    out.row(6) += F1 * A.row(2) - F2 * A.row(1);
    out.row(7) += F2 * A.row(0) - F0 * A.row(2);
    out.row(8) += F0 * A.row(1) - F1 * A.row(0);
  }
};

/// What calc() writes: the force resultant, the moment about the world origin, the CoM at which calc
/// was evaluated and, after calc_diff, the dense Jacobians. Sized once from the model.
template <class S, int MaxPoints>
struct CentroidalData {
  using Model = CentroidalModel<S, MaxPoints>;
  Vec3<S> F = Vec3<S>::Zero();    ///< sum_k f_k
  Vec3<S> tau = Vec3<S>::Zero();  ///< sum_k p_k x f_k
  Vec3<S> c = Vec3<S>::Zero();    ///< CoM of the last calc
  typename Model::StateJacobian fx = Model::StateJacobian::Zero();
  typename Model::ControlJacobian fu;

  explicit CentroidalData(const Model& model) : fu(9, model.nu()) { fu.setZero(); }
};

/// The RK4 tangent policy of the centroidal dynamics (see centroidal/rk4.hpp for the protocol).
///
/// Every sensitivity met in an RK4 step (start-of-step T, stage K_i, accumulated T+) of these dynamics
/// lies in one family, closed under linear combination, under left multiplication by df_dx and under
/// adding [0 df_du] (F, the force resultant, is constant over a step because u is):
///   dc/dc0 = cc I   dc/dcdot0 = cv I   dc/dL0 = 0      dc/df_k = (cu / m) I
///   dv/dc0 = 0      dv/dcdot0 = vv I   dv/dL0 = 0      dv/df_k = (vu / m) I
///   dL/dc0 = pc [F]x  dL/dcdot0 = pv [F]x  dL/dL0 = LL I  dL/df_k = [rho p_k + b]x
/// so a stage K_i = df_dx (T + a K_{i-1}) + [0 df_du] is 11 numbers: with Y = T + a K_{i-1},
///   K.cc = 0, K.cv = Y.vv, K.cu = Y.vu, K.vv = 0, K.vu = 1, K.LL = 0, K.pc = Y.cc, K.pv = Y.cv,
///   K.rho = 1, K.b = (Y.cu / m) F - c_i.
/// The step costs O(1) in the number of contact points; only expand() writes the 9 x (9 + 3n) matrices.
/// The dense and structured-product policies compute the same numbers (tests/centroidal checks it).
template <class S, int MaxPoints>
struct CentroidalTangent {
  using Model = CentroidalModel<S, MaxPoints>;
  using Data = CentroidalData<S, MaxPoints>;
  struct Tangent {
    S cc = S(0), cv = S(0), cu = S(0), vv = S(0), vu = S(0), LL = S(0), pc = S(0), pv = S(0), rho = S(0);
    Vec3<S> b = Vec3<S>::Zero();
  };
  static void init(const Model&, Tangent& T) { T = Tangent(); }
  static void set_identity(const Model&, Tangent& T) {
    T = Tangent();
    T.cc = T.vv = T.LL = S(1);
  }
  static void stage(const Model& model, Data& d, const typename Model::State&, const typename Model::Control&,
                    const Tangent& T, bool T_is_identity, S a, const Tangent& Kp, Tangent& K, Tangent&) {
    S ycc = S(1), ycv = S(0), ycu = S(0), yvv = S(1), yvu = S(0);
    if (!T_is_identity) {
      ycc = T.cc;
      ycv = T.cv;
      ycu = T.cu;
      yvv = T.vv;
      yvu = T.vu;
    }
    if (a != S(0)) {
      ycc += a * Kp.cc;
      ycv += a * Kp.cv;
      ycu += a * Kp.cu;
      yvv += a * Kp.vv;
      yvu += a * Kp.vu;
    }
    K.cc = S(0);
    K.cv = yvv;
    K.cu = yvu;
    K.vv = S(0);
    K.vu = S(1);
    K.LL = S(0);
    K.pc = ycc;
    K.pv = ycv;
    K.rho = S(1);
    K.b = (ycu * model.inv_mass) * d.F - d.c;
  }
  static void axpy(S w, const Tangent& K, Tangent& A) {
    A.cc += w * K.cc;
    A.cv += w * K.cv;
    A.cu += w * K.cu;
    A.vv += w * K.vv;
    A.vu += w * K.vu;
    A.LL += w * K.LL;
    A.pc += w * K.pc;
    A.pv += w * K.pv;
    A.rho += w * K.rho;
    A.b += w * K.b;
  }
  template <class JX, class JU>
  static void expand(const Model& model, const Data& d, const Tangent& A, JX& dx, JU& du) {
    const Vec3<S>& F = d.F;
    dx.setZero();
    for (int i = 0; i < 3; ++i) {
      dx(i, i) = A.cc;
      dx(i, 3 + i) = A.cv;
      dx(3 + i, 3 + i) = A.vv;
      dx(6 + i, 6 + i) = A.LL;
    }
    detail::set_skew_block(dx, 6, 0, A.pc * F);  // (-A.pc) F(2) = -(A.pc F(2)) exactly
    detail::set_skew_block(dx, 6, 3, A.pv * F);
    du.setZero();
    const S cu = A.cu * model.inv_mass, vu = A.vu * model.inv_mass;
    for (Index k = 0; k < model.points.cols(); ++k) {
      const Index j = 3 * k;
      const Vec3<S> r = A.rho * model.points.col(k) + A.b;
      du(0, j) = du(1, j + 1) = du(2, j + 2) = cu;
      du(3, j) = du(4, j + 1) = du(5, j + 2) = vu;
      detail::set_skew_block(du, 6, j, r);
    }
  }
};

using CentroidalModeld = CentroidalModel<double>;
using CentroidalDatad = CentroidalData<double>;

}  // namespace proxima

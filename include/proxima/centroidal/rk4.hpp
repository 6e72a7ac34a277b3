// proxima/centroidal/rk4.hpp: the classical Runge-Kutta step (RK4) with M sub-steps over any dynamics
// xdot = f(x, u), u constant over the step, with analytic sensitivities dxnext_dx and dxnext_du.
//
// One sub-step of length h = dt / M from x:
//   k1 = f(x),  k2 = f(x + h/2 k1),  k3 = f(x + h/2 k2),  k4 = f(x + h k3),
//   x+ = x + h/6 (k1 + 2 k2 + 2 k3 + k4).
// Sensitivities are the exact derivatives of this discrete map (not of the exact flow), propagated
// forward through the stages. With T = d x / d(x0, u) at the start of the sub-step ([I 0] for the
// first), stage states x_i = x + a_i h k_{i-1} (a = 0, 1/2, 1/2, 1) and K_i = d k_i / d(x0, u):
//   K_i = f_x(x_i) (T + a_i h K_{i-1}) + [0  f_u(x_i)],    T+ = T + h/6 (K_1 + 2 K_2 + 2 K_3 + K_4).
//
// How a sensitivity T is stored and how the stage product is formed is a tangent policy. Three exist:
//  * DenseTangent<Dyn>: T = (nx x nx, nx x nu) matrices, products with the dense data.fx, data.fu that
//    Dyn::calc_diff fills. Any dynamics providing
//      Scalar, nx, State, Control, StateJacobian, ControlJacobian, Data (constructible from the model),
//      Index nu() const, calc(Data&, const State&, const Control&, State& xdot) const,
//      calc_diff(Data&, const State&, const Control&) const      (fills data.fx, data.fu)
//    can use it. The policy calls calc_diff right after calc at the same (x, u) on the same Data, so a
//    calc_diff may reuse what calc stored there instead of evaluating f again.
//  * StructuredTangent<Dyn>: the same matrices, but the products are the dynamics' own structured
//    ones, reading what calc() stored at the stage state:
//      assign_fx(const Data&, StateJacobian& out)                out = f_x
//      assign_fu(const Data&, ControlJacobian& out)              out = f_u
//      add_fx_times(const Data&, Scalar s, const M& A, M& out)   out += s f_x A  (M: either Jacobian)
//    chosen by default when Dyn declares `static constexpr bool structured_tangent = true`.
//  * Dyn::TangentPolicy, when Dyn declares one: a representation of its own (the centroidal dynamics
//    keeps 11 numbers in place of the 9 x (9 + nu) matrices, see centroidal/dynamics.hpp).
// A policy provides: a Tangent type; init(model, T) (sizes it), set_identity(model, T) (T = [I 0]),
// stage(model, data, T, T_is_identity, a, K_prev, K, work) (K = f_x (T + a K_prev) + [0 f_u], with
// K_prev unused when a = 0), axpy(w, K, A) (A += w K) and expand(model, data, A, dxnext_dx, dxnext_du).
// Nothing is allocated per step when the Jacobian types are fixed-size or fixed-capacity.
#pragma once

#include <cmath>
#include <type_traits>

#include "proxima/core/config.hpp"
#include "proxima/core/exception.hpp"
#include "proxima/core/fwd.hpp"

namespace proxima {

/// T stored as two matrices; products with the dense Jacobians of Dyn::calc_diff.
template <class Dyn>
struct DenseTangent {
  using S = typename Dyn::Scalar;
  struct Tangent {
    typename Dyn::StateJacobian x;
    typename Dyn::ControlJacobian u;
  };
  static void init(const Dyn& model, Tangent& T) { T.u.resize(Dyn::nx, model.nu()); }
  static void set_identity(const Dyn&, Tangent& T) {
    T.x.setIdentity();
    T.u.setZero();
  }
  static void stage(const Dyn& model, typename Dyn::Data& d, const typename Dyn::State& xs,
                    const typename Dyn::Control& u, const Tangent& T, bool T_is_identity, S a,
                    const Tangent& Kprev, Tangent& K, Tangent& work) {
    model.calc_diff(d, xs, u);
    if (T_is_identity) {
      work.x.setIdentity();
      work.u.setZero();
    } else {
      work.x = T.x;
      work.u = T.u;
    }
    if (a != S(0)) {
      work.x += a * Kprev.x;
      work.u += a * Kprev.u;
    }
    K.x.noalias() = d.fx * work.x;
    K.u = d.fu;
    K.u.noalias() += d.fx * work.u;
  }
  static void axpy(S w, const Tangent& K, Tangent& A) {
    A.x += w * K.x;
    A.u += w * K.u;
  }
  template <class JX, class JU>
  static void expand(const Dyn&, const typename Dyn::Data&, const Tangent& A, JX& dx, JU& du) {
    dx = A.x;
    du = A.u;
  }
};

/// T stored as two matrices; products through the dynamics' assign_fx, assign_fu, add_fx_times.
template <class Dyn>
struct StructuredTangent : DenseTangent<Dyn> {
  using S = typename Dyn::Scalar;
  using Tangent = typename DenseTangent<Dyn>::Tangent;
  static void stage(const Dyn& model, typename Dyn::Data& d, const typename Dyn::State&,
                    const typename Dyn::Control&, const Tangent& T, bool T_is_identity, S a,
                    const Tangent& Kprev, Tangent& K, Tangent&) {
    model.assign_fu(d, K.u);
    if (T_is_identity) {
      model.assign_fx(d, K.x);
    } else {
      K.x.setZero();
      model.add_fx_times(d, S(1), T.x, K.x);
      model.add_fx_times(d, S(1), T.u, K.u);
    }
    if (a != S(0)) {
      model.add_fx_times(d, a, Kprev.x, K.x);
      model.add_fx_times(d, a, Kprev.u, K.u);
    }
  }
};

namespace detail {
template <class Dyn, class = void>
struct is_structured : std::false_type {};
template <class Dyn>
struct is_structured<Dyn, std::enable_if_t<Dyn::structured_tangent>> : std::true_type {};
template <class Dyn, class = void>
struct own_policy {
  using type = std::conditional_t<is_structured<Dyn>::value, StructuredTangent<Dyn>, DenseTangent<Dyn>>;
};
template <class Dyn>
struct own_policy<Dyn, std::void_t<typename Dyn::TangentPolicy>> {
  using type = typename Dyn::TangentPolicy;
};

/// The arguments of rk4_step and rk4_step_diff; `who` names the caller in the message.
template <class Dyn>
void check_rk4_step(const Dyn& model, const typename Dyn::Control& u, typename Dyn::Scalar dt, int substeps,
                    const char* who) {
  using S = typename Dyn::Scalar;
  PROXIMA_CHECK(u.size() == model.nu(), DimensionError,
                who << ": u has size " << u.size() << ", expected model.nu() = " << model.nu());
  PROXIMA_CHECK(substeps >= 1, ValueError, who << ": substeps: expected >= 1, got " << substeps);
  PROXIMA_CHECK(dt > S(0) && std::isfinite(scalar_value(dt)), ValueError,
                who << ": dt = " << dt << ", expected a finite step > 0");
}
}  // namespace detail

/// The policy rk4_step_diff uses for Dyn unless told otherwise: Dyn::TangentPolicy if declared, else
/// StructuredTangent if Dyn::structured_tangent, else DenseTangent.
template <class Dyn>
using DefaultTangent = typename detail::own_policy<Dyn>::type;

/// Buffers of rk4_step / rk4_step_diff for one dynamics model; build once, reuse at every step.
template <class Dyn, class Policy = DefaultTangent<Dyn>>
struct Rk4Data {
  using S = typename Dyn::Scalar;
  using State = typename Dyn::State;
  using Tangent = typename Policy::Tangent;

  typename Dyn::Data dyn;                   ///< the dynamics' data (last stage evaluated)
  State xnext;                              ///< output: the state at the end of the step
  typename Dyn::StateJacobian dxnext_dx;    ///< output: d xnext / d x   (nx x nx)
  typename Dyn::ControlJacobian dxnext_du;  ///< output: d xnext / d u   (nx x nu)

  // work buffers
  State xs, k, xsub;
  Tangent T, A, K[2], work;

  explicit Rk4Data(const Dyn& model) : dyn(model) { resize(model); }

  /// Sizes every buffer for model.nu() controls (no allocation for fixed-capacity types).
  void resize(const Dyn& model) {
    dxnext_du.resize(Dyn::nx, model.nu());
    for (Tangent* t : {&T, &A, &K[0], &K[1], &work}) Policy::init(model, *t);
  }
};

namespace detail {

/// The RK4 nodes a_i h and weights w_i h of a sub-step of length h.
template <class S>
struct Rk4Tableau {
  S a[4], w[4];
  explicit Rk4Tableau(const S& h)
      : a{S(0), h / S(2), h / S(2), h}, w{h / S(6), h / S(3), h / S(3), h / S(6)} {}
};

/// Stage i of the sub-step from data.xsub: data.k = f(x_i, u) at x_0 = xsub, x_i = xsub + a_i h k_{i-1}
/// (in data.xs), then data.xnext += w_i h k. Returns x_i.
template <class Dyn, class Policy>
PROXIMA_ALWAYS_INLINE const typename Dyn::State& rk4_stage(const Dyn& model, Rk4Data<Dyn, Policy>& data,
                                                           const typename Dyn::Control& u,
                                                           const Rk4Tableau<typename Dyn::Scalar>& t, int i) {
  if (i == 0) {
    model.calc(data.dyn, data.xsub, u, data.k);
  } else {
    data.xs = data.xsub + t.a[i] * data.k;
    model.calc(data.dyn, data.xs, u, data.k);
  }
  data.xnext += t.w[i] * data.k;
  return i == 0 ? data.xsub : data.xs;
}

}  // namespace detail

/// xnext = the RK4 flow of f over [0, dt] from x with u constant, by `substeps` equal sub-steps.
/// Writes data.xnext only.
template <class Dyn, class Policy>
void rk4_step(const Dyn& model, Rk4Data<Dyn, Policy>& data, const typename Dyn::State& x,
              const typename Dyn::Control& u, typename Dyn::Scalar dt, int substeps = 1) {
  using S = typename Dyn::Scalar;
  detail::check_rk4_step(model, u, dt, substeps, "rk4_step");
  const detail::Rk4Tableau<S> t(dt / S(substeps));
  data.xnext = x;
  for (int j = 0; j < substeps; ++j) {
    data.xsub = data.xnext;
    for (int i = 0; i < 4; ++i) detail::rk4_stage(model, data, u, t, i);
  }
}

/// As rk4_step, and the sensitivities data.dxnext_dx (nx x nx) and data.dxnext_du (nx x nu): the
/// exact derivatives of the computed xnext.
template <class Dyn, class Policy>
void rk4_step_diff(const Dyn& model, Rk4Data<Dyn, Policy>& data, const typename Dyn::State& x,
                   const typename Dyn::Control& u, typename Dyn::Scalar dt, int substeps = 1) {
  using S = typename Dyn::Scalar;
  detail::check_rk4_step(model, u, dt, substeps, "rk4_step_diff");
  if (data.dxnext_du.cols() != model.nu()) data.resize(model);
  const detail::Rk4Tableau<S> t(dt / S(substeps));
  data.xnext = x;
  Policy::set_identity(model, data.A);
  for (int j = 0; j < substeps; ++j) {
    const bool first = (j == 0);  // T = [I 0]
    data.xsub = data.xnext;
    if (!first) data.T = data.A;
    for (int i = 0; i < 4; ++i) {
      const int cur = i & 1;
      const typename Dyn::State& xi = detail::rk4_stage(model, data, u, t, i);
      Policy::stage(model, data.dyn, xi, u, data.T, first, t.a[i], data.K[cur ^ 1], data.K[cur], data.work);
      Policy::axpy(t.w[i], data.K[cur], data.A);
    }
  }
  Policy::expand(model, data.dyn, data.A, data.dxnext_dx, data.dxnext_du);
}

}  // namespace proxima

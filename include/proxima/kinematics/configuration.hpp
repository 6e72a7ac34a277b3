// proxima/kinematics/configuration.hpp: configurations of a floating-base tree.
//
//   integrate(model, q, v): base position p + R v_lin, base orientation R exp(w) (both from the base
//     frame, the decoupled retraction; its derivative at v = 0 equals that of Pinocchio's SE(3) exp),
//     joints q_a + v_a. Quaternion re-normalised.
//   random_configuration(model, rng): joints uniform inside their limits, base at the origin.
#pragma once

#include "proxima/core/random.hpp"
#include "proxima/kinematics/se3.hpp"
#include "proxima/kinematics/tree.hpp"

namespace proxima {

/// The base at the world origin, identity orientation, every joint at 0.
template <class S, class St>
typename TreeModel<S, St>::ConfigVector neutral_configuration(const TreeModel<S, St>&) {
  typename TreeModel<S, St>::ConfigVector q = TreeModel<S, St>::ConfigVector::Zero();
  q(6) = S(1);
  return q;
}

template <class S, class St, class DQ, class DV>
typename TreeModel<S, St>::ConfigVector integrate(const TreeModel<S, St>&, const Eigen::MatrixBase<DQ>& q,
                                                  const Eigen::MatrixBase<DV>& v) {
  using std::sqrt;
  typename TreeModel<S, St>::ConfigVector out = q;
  const Mat3<S> R = rotation_from_quaternion<S>(q(3), q(4), q(5), q(6));
  out.template head<3>() += R * v.template head<3>();
  const Mat3<S> Rn = R * exp3(v.template segment<3>(3));
  Eigen::Quaternion<S> quat(Rn);
  quat.normalize();
  out(3) = quat.x();
  out(4) = quat.y();
  out(5) = quat.z();
  out(6) = quat.w();
  out.template tail<St::nj>() += v.template tail<St::nj>();
  return out;
}

/// Joints drawn uniformly inside [lower, upper], base at the origin with identity orientation.
template <class S, class St>
typename TreeModel<S, St>::ConfigVector random_configuration(const TreeModel<S, St>& model, Rng& rng) {
  typename TreeModel<S, St>::ConfigVector q = neutral_configuration(model);
  for (int j = 0; j < St::nj; ++j)
    q(7 + j) = model.joints[j].lower + S(rng.uniform()) * (model.joints[j].upper - model.joints[j].lower);
  return q;
}

}  // namespace proxima

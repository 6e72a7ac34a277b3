// proxima/kinematics/com.hpp: whole-body centre of mass, its expression in the end-effector frames,
// and the Jacobians.
//
//   c(q)   = (1/m) sum_b m_b (p_b + R_b c_b)          (c_b: local CoM of body b, fixed children merged)
//   c_i(q) = R_i^T (c(q) - p_i)                        (CoM in end-effector frame M_i = (R_i, p_i))
//
// c_i does not depend on the floating base. Jacobians (v = (v_base, w_base) in the base frame, qdot):
//   dc/dv: base columns [R_0, -[c - p_0]x R_0]; joint j moving body b with world axis a_j:
//          a_j x (h_b - M_b p_b) / m, with M_b, h_b the mass and first moment of the subtree of b;
//   frame Jacobian (LocalWorldAligned: linear velocity of the frame origin and angular velocity, both
//          in world axes): joint column [a_j x (p_f - p_b); a_j] for the joints supporting the frame;
//   dc_i/dq_a = R_i^T (J_c - J_v,i + [c - p_i]x J_w,i), restricted to the joint columns.
#pragma once

#include "proxima/kinematics/forward.hpp"

namespace proxima {

enum class ReferenceFrame {
  LocalWorldAligned,  ///< at the frame origin, axes of the world
  Local,              ///< at the frame origin, axes of the frame
};

/// data.com, the whole-body CoM. Requires forward_kinematics.
template <class S, class St>
const Vec3<S>& center_of_mass(const TreeModel<S, St>& model, TreeData<S, St>& data) {
  Vec3<S> h = model.body_mass[0] * data.p[0] + data.R[0] * model.body_first_moment[0];
  for (int b = 1; b < St::nb; ++b) {
    h.noalias() += model.body_mass[b] * data.p[b];
    h.noalias() += data.R[b] * model.body_first_moment[b];
  }
  data.com = h / model.mass;
  return data.com;
}

/// data.subtree_moment[b] = sum over the subtree of b of m_k (world CoM of k). Requires
/// forward_kinematics.
template <class S, class St>
void subtree_moments(const TreeModel<S, St>& model, TreeData<S, St>& data) {
  constexpr int nb = St::nb;
  for (int b = 0; b < nb; ++b) {
    data.subtree_moment[b] = model.body_mass[b] * data.p[b];
    data.subtree_moment[b].noalias() += data.R[b] * model.body_first_moment[b];
  }
  for (int b = nb - 1; b > 0; --b)
    data.subtree_moment[TreeModel<S, St>::parents[b]] += data.subtree_moment[b];
}

/// Forward kinematics then the centre of mass.
template <class S, class St, class D>
const Vec3<S>& center_of_mass(const TreeModel<S, St>& model, TreeData<S, St>& data,
                              const Eigen::MatrixBase<D>& q) {
  forward_kinematics(model, data, q);
  return center_of_mass(model, data);
}

/// data.end_effector_placement and data.com_in_end_effector (c_i for RF, LF, RH, LH).
/// Requires forward_kinematics and center_of_mass.
template <class S, class St>
void com_in_end_effectors(const TreeModel<S, St>& model, TreeData<S, St>& data) {
  end_effector_placements(model, data);
  for (int i = 0; i < kNumEndEffectors; ++i) {
    const SE3<S>& M = data.end_effector_placement[i];
    data.com_in_end_effector[i].noalias() = M.R.transpose() * (data.com - M.p);
  }
}

/// Forward kinematics, centre of mass, and the CoM in the 4 end-effector frames: what the sampler
/// evaluates for every configuration.
template <class S, class St, class D>
void com_in_end_effectors(const TreeModel<S, St>& model, TreeData<S, St>& data,
                          const Eigen::MatrixBase<D>& q) {
  forward_kinematics(model, data, q);
  center_of_mass(model, data);
  com_in_end_effectors(model, data);
}

/// data.com_jacobian = dc/dv (3 x nv); also sets data.subtree_moment. Requires forward_kinematics
/// and center_of_mass.
template <class S, class St>
const Eigen::Matrix<S, 3, St::nv>& com_jacobian(const TreeModel<S, St>& model, TreeData<S, St>& data) {
  subtree_moments(model, data);
  auto& J = data.com_jacobian;
  J.template leftCols<3>() = data.R[0];
  J.template middleCols<3>(3).noalias() = -skew(data.com - data.p[0]) * data.R[0];
  for (int b = 1; b < St::nb; ++b) {
    const int j = b - 1;
    const Vec3<S> a = data.R[b] * model.joints[j].axis;
    const Vec3<S> r = data.subtree_moment[b] - model.subtree_mass[b] * data.p[b];
    J.col(6 + j) = a.cross(r) / model.mass;
  }
  return J;
}

namespace detail {

/// The nonzero columns of the point Jacobian (point_jacobian) into the 3 x nv rows J, zeroed by the
/// caller: the base's, and those of the joints between `body` and the root.
template <class S, class St, class DJ>
void point_jacobian_columns(const TreeModel<S, St>& model, const TreeData<S, St>& data, int body,
                            const Vec3<S>& x, DJ&& J) {
  J.template leftCols<3>() = data.R[0];
  J.template middleCols<3>(3).noalias() = -skew(Vec3<S>(x - data.p[0])) * data.R[0];
  for (int b = body; b > 0; b = TreeModel<S, St>::parents[b]) {
    const int j = b - 1;
    J.col(6 + j) = (data.R[b] * model.joints[j].axis).cross(x - data.p[b]);
  }
}

}  // namespace detail

/// Jacobian (6 x nv) of frame f: rows 0-2 linear velocity of its origin, rows 3-5 angular velocity,
/// in world axes (LocalWorldAligned) or frame axes (Local). Requires forward_kinematics.
template <class S, class St>
void frame_jacobian(const TreeModel<S, St>& model, const TreeData<S, St>& data, int f,
                    Eigen::Matrix<S, 6, St::nv>& J, ReferenceFrame rf = ReferenceFrame::LocalWorldAligned) {
  const SE3<S> M = frame_placement(model, data, f);  // checks f
  J.setZero();
  // linear rows: the velocity of the frame's origin, a point of its body
  detail::point_jacobian_columns(model, data, model.frames[f].body, M.p, J.template topRows<3>());
  J.template block<3, 3>(3, 3) = data.R[0];
  for (int b = model.frames[f].body; b > 0; b = TreeModel<S, St>::parents[b])
    J.template block<3, 1>(3, 6 + b - 1) = data.R[b] * model.joints[b - 1].axis;
  if (rf == ReferenceFrame::Local) {
    for (int k = 0; k < St::nv; ++k) {
      J.template block<3, 1>(0, k) = (M.R.transpose() * J.template block<3, 1>(0, k)).eval();
      J.template block<3, 1>(3, k) = (M.R.transpose() * J.template block<3, 1>(3, k)).eval();
    }
  }
}

/// Jacobian (3 x nv, world axes) of the velocity of a point fixed to `body`, at world position x.
/// Requires forward_kinematics.
template <class S, class St>
void point_jacobian(const TreeModel<S, St>& model, const TreeData<S, St>& data, int body, const Vec3<S>& x,
                    Eigen::Matrix<S, 3, St::nv>& J) {
  PROXIMA_CHECK(body >= 0 && body < St::nb, DimensionError,
                "point_jacobian: body " << body << " outside [0, " << St::nb << ")");
  J.setZero();
  detail::point_jacobian_columns(model, data, body, x, J);
}

/// The CoM expressed in frame f: R_f^T (c - p_f). Requires forward_kinematics and center_of_mass.
template <class S, class St>
Vec3<S> com_in_frame(const TreeModel<S, St>& model, const TreeData<S, St>& data, int f) {
  return frame_placement(model, data, f).act_inv(data.com);
}

/// J = d(R_f^T (c - p_f))/dq_a (3 x nj), the Jacobian of the CoM in frame f with respect to the
/// actuated joints. Requires forward_kinematics, center_of_mass and com_jacobian; uses
/// data.frame_jacobian_tmp.
template <class S, class St>
void com_in_frame_jacobian(const TreeModel<S, St>& model, TreeData<S, St>& data, int f,
                           Eigen::Matrix<S, 3, St::nj>& J) {
  const SE3<S> M = frame_placement(model, data, f);
  auto& Jf = data.frame_jacobian_tmp;
  frame_jacobian(model, data, f, Jf);
  const Mat3<S> Rt = M.R.transpose();
  const Mat3<S> K = skew(data.com - M.p);
  J.noalias() = Rt * data.com_jacobian.template rightCols<St::nj>();
  J.noalias() -= Rt * Jf.template block<3, St::nj>(0, 6);
  J.noalias() += (Rt * K) * Jf.template block<3, St::nj>(3, 6);
}

/// data.com_in_end_effector_jacobian[i] = dc_i/dq_a (3 x nj) for RF, LF, RH, LH.
/// Requires forward_kinematics and center_of_mass. Also updates com_jacobian.
template <class S, class St>
void com_in_end_effector_jacobians(const TreeModel<S, St>& model, TreeData<S, St>& data) {
  com_jacobian(model, data);
  for (int i = 0; i < kNumEndEffectors; ++i)
    com_in_frame_jacobian(model, data, model.end_effector_frames[i], data.com_in_end_effector_jacobian[i]);
}

}  // namespace proxima

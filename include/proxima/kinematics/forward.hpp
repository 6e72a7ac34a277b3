// proxima/kinematics/forward.hpp: forward kinematics of a TreeModel.
//
//   forward_kinematics(model, data, q)       body placements oM_b = (data.R[b], data.p[b])
//   update_frame_placements(model, data)     oM_f = oM_body(f) * bM_f for every frame
//   end_effector_placements(model, data)     the 4 end-effector frames only
//
// q = (base position, base quaternion (x, y, z, w), joint angles); the quaternion need not be unit
// (it is normalised on the fly). Nothing is allocated.
#pragma once

#include <cmath>
#include <string>
#include <type_traits>
#include <utility>

#include "proxima/core/exception.hpp"
#include "proxima/core/sincos.hpp"
#include "proxima/kinematics/tree.hpp"

namespace proxima {
namespace detail {

template <class Structure, class S, std::size_t NJ, std::size_t NB, std::size_t... K>
inline void tree_forward(const std::array<JointParams<S>, NJ>& joints, const std::array<S, NJ>& c,
                         const std::array<S, NJ>& s, std::array<Mat3<S>, NB>& R, std::array<Vec3<S>, NB>& p,
                         std::index_sequence<K...>) {
  constexpr auto offsets = Structure::offsets();
  (chain_forward<offsets[K], std::tuple_element_t<K, typename Structure::chains>>(
       joints, c, s, R, p,
       std::make_index_sequence<std::tuple_element_t<K, typename Structure::chains>::size>{}),
   ...);
}

template <class Model, class D>
inline void check_configuration_size(const Model& model, const Eigen::MatrixBase<D>& q, const char* where) {
  PROXIMA_CHECK(q.size() == Model::nq, DimensionError,
                where << ": q has size " << q.size() << ", expected model.nq = " << int(Model::nq)
                      << " (7 for the floating base + " << int(Model::nj) << " joints of '" << model.name
                      << "')");
}

/// Throws ValueError, naming the first bad entry, when q holds NaN or inf or its quaternion is zero:
/// such a configuration has no placement (FK would return NaN everywhere). The common case costs one
/// vectorised pass (x * 0 is 0 for finite x, NaN otherwise).
template <class Model, class D>
inline void check_configuration_values(const Model& model, const Eigen::MatrixBase<D>& q, const char* where) {
  using S = typename D::Scalar;
  double zero;
  if constexpr (std::is_arithmetic<S>::value) {
    zero = (q.array() * 0.0).sum();
  } else {
    zero = 0;
    for (Index i = 0; i < q.size(); ++i) zero += scalar_value(q(i)) * 0.0;
  }
  const double n2 = scalar_value(q(3)) * scalar_value(q(3)) + scalar_value(q(4)) * scalar_value(q(4)) +
                    scalar_value(q(5)) * scalar_value(q(5)) + scalar_value(q(6)) * scalar_value(q(6));
  if (zero == 0 && n2 > 0) return;
  for (Index i = 0; i < q.size(); ++i) {
    const double v = scalar_value(q(i));
    PROXIMA_CHECK(std::isfinite(v), ValueError,
                  where << ": q(" << i << ") = " << v << " ("
                        << (i < 3   ? std::string("base position")
                            : i < 7 ? std::string("base quaternion")
                                    : model.joint_names[std::size_t(i - 7)])
                        << "), expected a finite value");
  }
  PROXIMA_THROW(ValueError, where << ": the base quaternion q(3..6) = (" << scalar_value(q(3)) << ", "
                                  << scalar_value(q(4)) << ", " << scalar_value(q(5)) << ", "
                                  << scalar_value(q(6)) << ") is zero or too small to normalise");
}

}  // namespace detail

/// Sets data.cos_q, data.sin_q and the placement (data.R[b], data.p[b]) of every body.
template <class S, class St, class D>
void forward_kinematics(const TreeModel<S, St>& model, TreeData<S, St>& data, const Eigen::MatrixBase<D>& q) {
  constexpr int nj = St::nj;
  detail::check_configuration_size(model, q, "forward_kinematics");
  detail::check_configuration_values(model, q, "forward_kinematics");
  data.p[0] = q.template head<3>();
  data.R[0] = rotation_from_quaternion<S>(q(3), q(4), q(5), q(6));
  std::array<S, nj> qa;
  for (int j = 0; j < nj; ++j) qa[j] = q(7 + j);
  sincos_array(qa.data(), data.sin_q.data(), data.cos_q.data(), nj);
  detail::tree_forward<St>(model.joints, data.cos_q, data.sin_q, data.R, data.p,
                           std::make_index_sequence<St::num_chains>{});
}

namespace detail {
/// out = oM_f = oM_body(f) * bodyM_f, written in place.
template <class S, class St>
inline void place_frame(const TreeData<S, St>& data, const Frame<S>& fr, SE3<S>& out) {
  out.R.noalias() = data.R[fr.body] * fr.placement.R;
  out.p = data.p[fr.body];
  out.p.noalias() += data.R[fr.body] * fr.placement.p;
}
}  // namespace detail

/// Placement of frame f in the world. Requires forward_kinematics.
template <class S, class St>
SE3<S> frame_placement(const TreeModel<S, St>& model, const TreeData<S, St>& data, int f) {
  PROXIMA_CHECK(
      f >= 0 && f < int(model.frames.size()), ValueError,
      "frame index " << f << " out of range [0, " << model.frames.size() << ") of '" << model.name << "'");
  SE3<S> M;
  detail::place_frame(data, model.frames[std::size_t(f)], M);
  return M;
}

/// data.frame_placement[f] for every frame. Requires forward_kinematics.
template <class S, class St>
void update_frame_placements(const TreeModel<S, St>& model, TreeData<S, St>& data) {
  PROXIMA_CHECK(data.frame_placement.size() == model.frames.size(), DimensionError,
                "update_frame_placements: the data was built for "
                    << data.frame_placement.size() << " frames, the model '" << model.name << "' has "
                    << model.frames.size());
  for (std::size_t f = 0; f < model.frames.size(); ++f)
    detail::place_frame(data, model.frames[f], data.frame_placement[f]);
}

/// data.end_effector_placement[i] for RF, LF, RH, LH. Requires forward_kinematics.
template <class S, class St>
void end_effector_placements(const TreeModel<S, St>& model, TreeData<S, St>& data) {
  for (int i = 0; i < kNumEndEffectors; ++i)
    detail::place_frame(data, model.frames[std::size_t(model.end_effector_frames[i])],
                        data.end_effector_placement[i]);
}

}  // namespace proxima

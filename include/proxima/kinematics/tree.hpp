// proxima/kinematics/tree.hpp: a humanoid as a floating base plus a tree of compile-time chains.
//
//   TreeStructure<Chain<0, ...legs...>, Chain<0, ...torso...>, Chain<k, ...arm...>, ...>
//
// fixes the topology and the joint types at compile time. TreeModel<S, Structure> holds the numbers
// (joint origins, axes, limits, masses, local CoMs, frames, capsules) and never changes; TreeData<S,
// Structure> holds every buffer the algorithms write, sized once, and is never shared between threads.
//
// Configuration q (size nq = 7 + nj): base position (x, y, z) in the world, base orientation as a
// quaternion (qx, qy, qz, qw), then the joint angles in model order. Velocity v (size nv = 6 + nj):
// base linear and angular velocity expressed in the base frame (Pinocchio's free-flyer convention),
// then the joint velocities. See docs/kinematics.md.
#pragma once

#include <array>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "proxima/core/exception.hpp"
#include "proxima/core/fwd.hpp"
#include "proxima/kinematics/capsule.hpp"
#include "proxima/kinematics/chain.hpp"
#include "proxima/kinematics/fwd.hpp"
#include "proxima/kinematics/joint.hpp"
#include "proxima/kinematics/se3.hpp"

namespace proxima {

template <class... Chains>
struct TreeStructure {
  using chains = std::tuple<Chains...>;
  static constexpr int num_chains = sizeof...(Chains);
  static constexpr int nj = (0 + ... + Chains::size);  ///< actuated joints
  static constexpr int nb = nj + 1;                    ///< bodies, the floating base included
  static constexpr int nq = nj + 7;
  static constexpr int nv = nj + 6;

  /// Global index of the first joint of each chain.
  static constexpr std::array<int, num_chains> offsets() {
    std::array<int, num_chains> o{};
    constexpr std::array<int, num_chains> sizes = {Chains::size...};
    int acc = 0;
    for (int k = 0; k < num_chains; ++k) {
      o[k] = acc;
      acc += sizes[k];
    }
    return o;
  }
  /// Parent body of each body (-1 for the base).
  static constexpr std::array<int, nb> parents() {
    std::array<int, nb> par{};
    constexpr std::array<int, num_chains> sizes = {Chains::size...};
    constexpr std::array<int, num_chains> chain_parent = {Chains::parent...};
    par[0] = -1;
    int j = 0;
    for (int k = 0; k < num_chains; ++k) {
      for (int i = 0; i < sizes[k]; ++i, ++j) par[j + 1] = (i == 0) ? chain_parent[k] : j;
    }
    return par;
  }

  /// Axis index of each joint (0, 1, 2 for AxisX/Y/Z, -1 for AxisAny), in model order.
  static constexpr std::array<int, nj> axis_indices() {
    return concat<int>(std::make_index_sequence<num_chains>{}, [](auto chain) {
      using C = typename decltype(chain)::type;
      return axis_indices_of<C>(std::make_index_sequence<C::size>{});
    });
  }
  /// Whether each joint's origin has a rotation (OriginPlacement), in model order.
  static constexpr std::array<bool, nj> origin_rotations() {
    return concat<bool>(std::make_index_sequence<num_chains>{}, [](auto chain) {
      using C = typename decltype(chain)::type;
      return origin_rotations_of<C>(std::make_index_sequence<C::size>{});
    });
  }

  static constexpr bool topologically_sorted() {
    constexpr std::array<int, num_chains> chain_parent = {Chains::parent...};
    constexpr auto o = offsets();
    for (int k = 0; k < num_chains; ++k)
      if (chain_parent[k] > o[k]) return false;  // the parent body must exist before the chain
    return true;
  }

 private:
  template <class T>
  struct type_tag {
    using type = T;
  };
  template <class C, std::size_t... I>
  static constexpr std::array<int, C::size> axis_indices_of(std::index_sequence<I...>) {
    return {C::template joint<int(I)>::axis_type::index...};
  }
  template <class C, std::size_t... I>
  static constexpr std::array<bool, C::size> origin_rotations_of(std::index_sequence<I...>) {
    return {C::template joint<int(I)>::origin_type::has_rotation...};
  }
  template <class T, std::size_t... K, class F>
  static constexpr std::array<T, nj> concat(std::index_sequence<K...>, F per_chain) {
    std::array<T, nj> out{};
    int j = 0;
    auto append = [&](auto arr) {
      for (std::size_t i = 0; i < arr.size(); ++i) out[j++] = arr[i];
    };
    (append(per_chain(type_tag<std::tuple_element_t<K, chains>>{})), ...);
    return out;
  }
};

/// A frame attached to a body: every URDF link is one (movable bodies with the identity placement,
/// links behind fixed joints with their fixed placement in the body frame).
template <class S>
struct Frame {
  std::string name;
  int body = 0;
  SE3<S> placement;  ///< placement of the frame in its body's frame
};

template <class S, class Structure_>
struct TreeModel {
  using Scalar = S;
  using Structure = Structure_;
  static constexpr int nj = Structure::nj;
  static constexpr int nb = Structure::nb;
  static constexpr int nq = Structure::nq;
  static constexpr int nv = Structure::nv;
  using ConfigVector = Eigen::Matrix<S, nq, 1>;
  using TangentVector = Eigen::Matrix<S, nv, 1>;
  using JointVector = Eigen::Matrix<S, nj, 1>;
  static constexpr std::array<int, nb> parents = Structure::parents();
  static_assert(Structure::topologically_sorted(),
                "each chain must hang from the base or from a body of an earlier chain");

  std::string name;
  std::string source;  ///< where the numbers come from (URDF file, commit)
  std::array<std::string, nj> joint_names;
  std::array<std::string, nb> body_names;  ///< the URDF link each body is (body 0: the root link)
  std::array<JointParams<S>, nj> joints;
  std::array<S, nb> body_mass{};                            ///< mass of each body, fixed children merged, kg
  std::array<Vec3<S>, nb> body_com;                         ///< CoM of each body in its frame, m
  std::array<Vec3<S>, nb> body_first_moment;                ///< body_mass * body_com
  std::array<S, nb> subtree_mass{};                         ///< mass of each body and all its descendants
  S mass = S(0);                                            ///< total mass
  std::vector<Frame<S>> frames;                             ///< one per URDF link
  std::array<int, kNumEndEffectors> end_effector_frames{};  ///< frames of RF, LF, RH, LH (EndEffector order)
  ConfigVector reference = ConfigVector::Zero();            ///< reference posture (SRDF half_sitting)
  std::vector<Capsule<S>> capsules;                         ///< collision capsules, in their body frames
  std::vector<std::array<int, 2>> collision_pairs;  ///< capsule index pairs the self-collision test checks

  TreeModel() {
    for (auto& c : body_com) c.setZero();
    for (auto& c : body_first_moment) c.setZero();
  }

  /// Index of a joint by URDF name; throws ValueError if absent.
  int joint_index(const std::string& n) const {
    for (int j = 0; j < nj; ++j)
      if (joint_names[j] == n) return j;
    PROXIMA_THROW(ValueError, "model '" << name << "' has no joint named '" << n << "'");
  }
  /// Index of a frame by URDF link name; throws ValueError if absent.
  int frame_index(const std::string& n) const {
    for (std::size_t f = 0; f < frames.size(); ++f)
      if (frames[f].name == n) return int(f);
    PROXIMA_THROW(ValueError, "model '" << name << "' has no frame named '" << n << "'");
  }
  /// Recomputes the derived quantities (first moments, subtree masses, total mass) from body_mass
  /// and body_com. Called by the model builder; call it again after editing masses.
  void update_derived() {
    mass = S(0);
    for (int b = 0; b < nb; ++b) {
      body_first_moment[b] = body_mass[b] * body_com[b];
      subtree_mass[b] = body_mass[b];
      mass += body_mass[b];
    }
    for (int b = nb - 1; b > 0; --b) subtree_mass[parents[b]] += subtree_mass[b];
  }

  template <class T>
  TreeModel<T, Structure> cast() const {
    TreeModel<T, Structure> m;
    m.name = name;
    m.source = source;
    m.joint_names = joint_names;
    m.body_names = body_names;
    for (int j = 0; j < nj; ++j) {
      auto& o = m.joints[j];
      const auto& i = joints[j];
      o.origin_R = i.origin_R.template cast<T>();
      o.origin_p = i.origin_p.template cast<T>();
      o.axis = i.axis.template cast<T>();
      o.lower = T(i.lower);
      o.upper = T(i.upper);
      o.velocity = T(i.velocity);
      o.effort = T(i.effort);
    }
    for (int b = 0; b < nb; ++b) {
      m.body_mass[b] = T(body_mass[b]);
      m.body_com[b] = body_com[b].template cast<T>();
    }
    m.frames.reserve(frames.size());
    for (const auto& f : frames) m.frames.push_back(Frame<T>{f.name, f.body, f.placement.template cast<T>()});
    m.end_effector_frames = end_effector_frames;
    m.reference = reference.template cast<T>();
    for (const auto& c : capsules)
      m.capsules.push_back(
          Capsule<T>{c.name, c.body, c.a.template cast<T>(), c.b.template cast<T>(), T(c.radius)});
    m.collision_pairs = collision_pairs;
    m.update_derived();
    return m;
  }
};

template <class S, class Structure_>
struct TreeData {
  using Structure = Structure_;
  static constexpr int nj = Structure::nj;
  static constexpr int nb = Structure::nb;
  static constexpr int nv = Structure::nv;

  std::array<S, nj> cos_q{}, sin_q{};
  std::array<Mat3<S>, nb> R;               ///< body orientations in the world
  std::array<Vec3<S>, nb> p;               ///< body origins in the world
  std::array<Vec3<S>, nb> subtree_moment;  ///< sum over the subtree of m_b * (world CoM of b)
  Vec3<S> com = Vec3<S>::Zero();           ///< whole-body CoM in the world
  std::array<Vec3<S>, kNumEndEffectors> com_in_end_effector;    ///< c_i = R_i^T (c - p_i) for RF, LF, RH, LH
  std::array<SE3<S>, kNumEndEffectors> end_effector_placement;  ///< oM_i of RF, LF, RH, LH
  std::vector<SE3<S>> frame_placement;        ///< oM_f of every frame (update_frame_placements)
  std::vector<Vec3<S>> capsule_a, capsule_b;  ///< capsule end points in the world
  std::vector<Vec3<S>> capsule_center;        ///< mid points, for the bounding-sphere pre-test
  Eigen::Matrix<S, 3, nv> com_jacobian;       ///< dc/dv (com_jacobian())
  std::array<Eigen::Matrix<S, 3, nj>, kNumEndEffectors> com_in_end_effector_jacobian;  ///< dc_i/dq_a
  Eigen::Matrix<S, 6, nv> frame_jacobian_tmp;  ///< work buffer of com_in_end_effector_jacobian()

  explicit TreeData(const TreeModel<S, Structure>& model)
      : frame_placement(model.frames.size()),
        capsule_a(model.capsules.size()),
        capsule_b(model.capsules.size()),
        capsule_center(model.capsules.size()) {
    for (auto& r : R) r.setIdentity();
    for (auto& v : p) v.setZero();
    for (auto& v : subtree_moment) v.setZero();
    for (auto& v : com_in_end_effector) v.setZero();
    com_jacobian.setZero();
    for (auto& J : com_in_end_effector_jacobian) J.setZero();
    frame_jacobian_tmp.setZero();
  }
};

}  // namespace proxima

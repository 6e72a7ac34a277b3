// proxima/kinematics/chain.hpp: a kinematic chain as a compile-time list of joint types.
//
// Chain<P, J0, J1, ..., Jn-1> is a serial chain whose first joint hangs from body P of the tree and
// whose joint i moves the body of joint i + 1 ... . Forward kinematics over a chain is a fold
// expression over its joints: the compiler unrolls it, each joint type brings its own specialised
// placement update, and there is no virtual call, no heap and no runtime joint-type dispatch.
//
// Bodies are numbered tree-wide: body 0 is the floating base; the joint of global index j (counting
// over the chains in order) moves body j + 1.
#pragma once

#include <array>
#include <tuple>
#include <utility>

#include "proxima/kinematics/joint.hpp"

namespace proxima {

template <int ParentBody, class... Joints>
struct Chain {
  static_assert(sizeof...(Joints) > 0, "a chain has at least one joint");
  static_assert(ParentBody >= 0, "the parent body index is >= 0 (0 is the floating base)");
  static constexpr int parent = ParentBody;
  static constexpr int size = sizeof...(Joints);
  using joints = std::tuple<Joints...>;
  template <int I>
  using joint = std::tuple_element_t<I, joints>;
};

namespace detail {

/// Places the bodies of one chain whose first joint has global index Offset.
/// R, p: body placements (size nb); c, s: cos and sin of the joint angles (size nj).
template <int Offset, class C, class S, std::size_t NJ, std::size_t NB, std::size_t... I>
inline void chain_forward(const std::array<JointParams<S>, NJ>& joints, const std::array<S, NJ>& c,
                          const std::array<S, NJ>& s, std::array<Mat3<S>, NB>& R, std::array<Vec3<S>, NB>& p,
                          std::index_sequence<I...>) {
  // Joint Offset + I moves body Offset + I + 1; its parent is the chain's parent for I = 0 and the
  // body of the previous joint (Offset + I) otherwise.
  (C::template joint<int(I)>::placement(joints[Offset + I], R[I == 0 ? C::parent : Offset + I],
                                        p[I == 0 ? C::parent : Offset + I], c[Offset + I], s[Offset + I],
                                        R[Offset + I + 1], p[Offset + I + 1]),
   ...);
}

}  // namespace detail
}  // namespace proxima

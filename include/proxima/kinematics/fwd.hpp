// proxima/kinematics/fwd.hpp: the kinematics module's declarations that the modules after it share
// without needing the whole tree (the end-effector count, the model and data templates).
#pragma once

#include "proxima/core/fwd.hpp"

namespace proxima {

/// The end-effectors whose frames carry a learned CoM density: right foot, left foot, right gripper,
/// left gripper, in that order (robots/end_effectors.hpp names them). Every per-end-effector array
/// (frames, placements, CoM clouds, GMMs) has this size.
constexpr int kNumEndEffectors = 4;

template <class S, class Structure>
struct TreeModel;
template <class S, class Structure>
struct TreeData;

}  // namespace proxima

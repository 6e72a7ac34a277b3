// proxima/ocp/boundary.hpp: the boundary states of the OCP from the robot's kinematics.
//
// The CoM of the reference posture q_ref (the SRDF's half-sitting) standing on a phase's feet: with
// c_i(q_ref) = R_i^T (c - p_i) the CoM in foot i's frame at the reference posture (kinematics/com.hpp),
// the CoM the posture would have with foot i placed at M_i = (R_i, p_i) is p_i + R_i c_i(q_ref); with
// both feet in contact the two predictions are averaged (they differ when the feet are placed closer
// or farther than in the reference posture, or on different steps). Grippers do not count: the
// reference posture does not hold a rail. x(0) = (c(first phase), 0, 0), x(T) = (c(last phase), 0, 0).
#pragma once

#include "proxima/contact/sequence.hpp"
#include "proxima/kinematics/com.hpp"
#include "proxima/ocp/problem.hpp"

namespace proxima {
namespace ocp {

/// The reference posture's CoM standing on the feet of `phase` (ValueError if it has no foot).
template <class S, class St>
Vec3d reference_com(const TreeModel<S, St>& model, const Phase& phase, const char* which = "phase") {
  TreeData<S, St> data(model);
  com_in_end_effectors(model, data, model.reference);
  Vec3d sum = Vec3d::Zero();
  int feet = 0;
  for (const Contact& c : phase.contacts)
    if (is_foot(c.ee)) {
      sum +=
          c.placement.act(Vec3d(data.com_in_end_effector[std::size_t(index(c.ee))].template cast<double>()));
      ++feet;
    }
  PROXIMA_CHECK(
      feet > 0, ValueError,
      "reference_com: the " << which << " has no foot in contact (the reference CoM stands on the feet)");
  return sum / double(feet);
}

/// c_initial on the first phase's feet, c_final on the last phase's.
template <class S, class St>
BoundaryConditions reference_boundary(const TreeModel<S, St>& model, const ContactSequence& seq) {
  PROXIMA_CHECK(seq.size() > 0, ValueError, "reference_boundary: the contact sequence has no phase");
  BoundaryConditions bc;
  bc.c_initial = reference_com(model, seq.phase(0), "first phase");
  bc.c_final = reference_com(model, seq.phase(seq.size() - 1), "last phase");
  return bc;
}

}  // namespace ocp
}  // namespace proxima

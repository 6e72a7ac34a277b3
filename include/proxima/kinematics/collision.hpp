// proxima/kinematics/collision.hpp: the self-collision test over the model's capsule pairs.
//
// model.collision_pairs lists the capsule pairs to test: every pair of bodies except adjacent ones
// (parent and child), pairs an SRDF disables, and pairs that cannot collide; the list and how it was
// made are documented in each robot header and docs/kinematics.md. Each pair is tested first on the
// bounding spheres of its capsules, then exactly (segment-segment distance).
#pragma once

#include <limits>

#include "proxima/kinematics/capsule.hpp"
#include "proxima/kinematics/tree.hpp"

namespace proxima {

/// World end points of every capsule. Requires forward_kinematics.
template <class S, class St>
void update_capsules(const TreeModel<S, St>& model, TreeData<S, St>& data) {
  PROXIMA_CHECK(data.capsule_a.size() == model.capsules.size(), DimensionError,
                "update_capsules: the data was built for " << data.capsule_a.size() << " capsules, the model '"
                                                           << model.name << "' has " << model.capsules.size());
  for (std::size_t k = 0; k < model.capsules.size(); ++k) {
    const Capsule<S>& c = model.capsules[k];
    data.capsule_a[k] = data.p[c.body];
    data.capsule_a[k].noalias() += data.R[c.body] * c.a;
    data.capsule_b[k] = data.p[c.body];
    data.capsule_b[k].noalias() += data.R[c.body] * c.b;
    data.capsule_center[k] = S(0.5) * (data.capsule_a[k] + data.capsule_b[k]);
  }
}

/// Index in model.collision_pairs of the first pair closer than `margin` (overlapping for margin = 0),
/// or -1 when the configuration is free. Requires update_capsules.
template <class S, class St>
int first_collision(const TreeModel<S, St>& model, const TreeData<S, St>& data, S margin = S(0)) {
  for (std::size_t k = 0; k < model.collision_pairs.size(); ++k) {
    const int i = model.collision_pairs[k][0], j = model.collision_pairs[k][1];
    const Capsule<S>& ci = model.capsules[i];
    const Capsule<S>& cj = model.capsules[j];
    const S reach = ci.bounding_radius() + cj.bounding_radius() + margin;
    if ((data.capsule_center[i] - data.capsule_center[j]).squaredNorm() > reach * reach) continue;
    const S rr = ci.radius + cj.radius + margin;
    if (!(rr > S(0))) continue;  // a negative margin deeper than both radii: no distance is below it
    if (segment_segment_distance_squared(data.capsule_a[i], data.capsule_b[i], data.capsule_a[j],
                                         data.capsule_b[j]) < rr * rr)
      return int(k);
  }
  return -1;
}

/// True when some tested pair overlaps. Updates the capsules; requires forward_kinematics.
template <class S, class St>
bool self_collision(const TreeModel<S, St>& model, TreeData<S, St>& data, S margin = S(0)) {
  update_capsules(model, data);
  return first_collision(model, data, margin) >= 0;
}

/// Smallest signed distance over the tested pairs (< 0: penetration) and the pair reaching it.
/// Requires update_capsules.
template <class S, class St>
S min_capsule_distance(const TreeModel<S, St>& model, const TreeData<S, St>& data, int* pair = nullptr) {
  S best = std::numeric_limits<S>::infinity();
  int arg = -1;
  for (std::size_t k = 0; k < model.collision_pairs.size(); ++k) {
    const int i = model.collision_pairs[k][0], j = model.collision_pairs[k][1];
    const S d = capsule_distance(data.capsule_a[i], data.capsule_b[i], model.capsules[i].radius,
                                 data.capsule_a[j], data.capsule_b[j], model.capsules[j].radius);
    if (d < best) {
      best = d;
      arg = int(k);
    }
  }
  if (pair) *pair = arg;
  return best;
}

}  // namespace proxima

// proxima/kinematics/collision.hpp: the self-collision test over the model's capsule pairs.
//
// model.collision_pairs lists the capsule pairs to test: every pair of bodies except adjacent ones
// (parent and child), pairs an SRDF disables, and pairs that cannot collide; the list and how it was
// made are documented in each robot header and docs/kinematics.md. Each pair is tested first on the
// bounding spheres of its capsules, then exactly (segment-segment distance).
//
// The primitives (capsule_pair, place_capsule, capsules_overlap) are what every test here is made of;
// the sampler (sampling/config_sampler.hpp) calls them too, in its own pair order and placing only the
// capsules a tested pair needs, so that its decisions are those of first_collision bit for bit.
#pragma once

#include <cstddef>
#include <limits>
#include <vector>

#include "proxima/kinematics/capsule.hpp"
#include "proxima/kinematics/tree.hpp"

namespace proxima {

/// The test of one capsule pair at a margin, its thresholds computed once (capsule_pair): the pair is
/// closer than the margin when the centres of its capsules are within sqrt(reach2) (bounding spheres)
/// and their segments within sqrt(contact2).
template <class S>
struct CapsulePair {
  int i = 0, j = 0;   ///< indices in model.capsules
  S reach2 = S(0);    ///< (R_i + R_j + margin)^2, R = Capsule::bounding_radius()
  S contact2 = S(0);  ///< (r_i + r_j + margin)^2; 0 when r_i + r_j + margin <= 0 (no distance is below it)
};

/// The test of pair k of model.collision_pairs at `margin`.
template <class S, class St>
CapsulePair<S> capsule_pair(const TreeModel<S, St>& model, std::size_t k, S margin = S(0)) {
  const int i = model.collision_pairs[k][0], j = model.collision_pairs[k][1];
  const Capsule<S>& ci = model.capsules[std::size_t(i)];
  const Capsule<S>& cj = model.capsules[std::size_t(j)];
  const S reach = ci.bounding_radius() + cj.bounding_radius() + margin;
  const S rr = ci.radius + cj.radius + margin;
  return CapsulePair<S>{i, j, reach * reach, rr > S(0) ? rr * rr : S(0)};
}

/// World end points and mid point of capsule k (data.capsule_a, capsule_b, capsule_center).
/// Requires forward_kinematics.
template <class S, class St>
void place_capsule(const TreeModel<S, St>& model, TreeData<S, St>& data, std::size_t k) {
  const Capsule<S>& c = model.capsules[k];
  const std::size_t b = std::size_t(c.body);
  data.capsule_a[k] = data.p[b];
  data.capsule_a[k].noalias() += data.R[b] * c.a;
  data.capsule_b[k] = data.p[b];
  data.capsule_b[k].noalias() += data.R[b] * c.b;
  data.capsule_center[k] = S(0.5) * (data.capsule_a[k] + data.capsule_b[k]);
}

/// True when the pair is closer than the margin of its test. Requires its two capsules placed
/// (place_capsule or update_capsules).
template <class S, class St>
bool capsules_overlap(const TreeData<S, St>& data, const CapsulePair<S>& pair) {
  const std::size_t i = std::size_t(pair.i), j = std::size_t(pair.j);
  if ((data.capsule_center[i] - data.capsule_center[j]).squaredNorm() > pair.reach2) return false;
  return segment_segment_distance_squared(data.capsule_a[i], data.capsule_b[i], data.capsule_a[j],
                                          data.capsule_b[j]) < pair.contact2;
}

/// World end points of every capsule. Requires forward_kinematics.
template <class S, class St>
void update_capsules(const TreeModel<S, St>& model, TreeData<S, St>& data) {
  PROXIMA_CHECK(data.capsule_a.size() == model.capsules.size(), DimensionError,
                "update_capsules: the data was built for "
                    << data.capsule_a.size() << " capsules, the model '" << model.name << "' has "
                    << model.capsules.size());
  for (std::size_t k = 0; k < model.capsules.size(); ++k) place_capsule(model, data, k);
}

/// Index in model.collision_pairs of the first pair closer than `margin` (overlapping for margin = 0),
/// or -1 when the configuration is free. Requires update_capsules.
template <class S, class St>
int first_collision(const TreeModel<S, St>& model, const TreeData<S, St>& data, S margin = S(0)) {
  for (std::size_t k = 0; k < model.collision_pairs.size(); ++k)
    if (capsules_overlap(data, capsule_pair(model, k, margin))) return int(k);
  return -1;
}

/// out[k] = 1 when pair k of model.collision_pairs is closer than `margin`, 0 otherwise: every pair
/// tested. Requires update_capsules.
template <class S, class St>
void overlapping_pairs(const TreeModel<S, St>& model, const TreeData<S, St>& data, std::vector<char>& out,
                       S margin = S(0)) {
  out.assign(model.collision_pairs.size(), 0);
  for (std::size_t k = 0; k < model.collision_pairs.size(); ++k)
    out[k] = capsules_overlap(data, capsule_pair(model, k, margin)) ? 1 : 0;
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

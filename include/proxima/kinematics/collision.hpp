// proxima/kinematics/collision.hpp: the self-collision test over the model's capsule pairs.
//
// model.collision_pairs lists the capsule pairs to test: every pair of bodies except adjacent ones
// (parent and child), pairs an SRDF disables, and pairs that cannot collide; the list and how it was
// made are documented in each robot header and docs/kinematics.md. Each pair is tested first on the
// bounding spheres of its capsules, then exactly (segment-segment distance).
//
// One capsule placement (place_capsule) and one pair test (detail::capsules_overlap, with the thresholds
// of detail::pair_reach2 and pair_contact2) make every test here: update_capsules and first_collision
// are loops over them, and capsules_overlap(data, capsule_pair(model, k, margin)) is the pair test with
// its thresholds computed once. The sampler (sampling/config_sampler.hpp) calls these too, in its own
// pair order and placing only the capsules a tested pair needs, so that its decisions are those of
// first_collision bit for bit.
#pragma once

#include <cstddef>
#include <limits>
#include <vector>

#include "proxima/core/config.hpp"
#include "proxima/kinematics/capsule.hpp"
#include "proxima/kinematics/com.hpp"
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

namespace detail {

/// The two thresholds of the test of capsules i and j at a margin (the arithmetic of every test here).
template <class S>
S pair_reach2(const Capsule<S>& ci, const Capsule<S>& cj, S margin) {
  const S reach = ci.bounding_radius() + cj.bounding_radius() + margin;
  return reach * reach;
}
template <class S>
S pair_contact2(const Capsule<S>& ci, const Capsule<S>& cj, S margin) {
  const S rr = ci.radius + cj.radius + margin;
  return rr > S(0) ? rr * rr : S(0);
}

/// The test of placed capsules i and j, each threshold asked for (reach2(), contact2()) only when the
/// test gets to it: the centres farther apart than sqrt(reach2) cannot be closer; otherwise the
/// segments decide. capsules_overlap passes stored thresholds, first_collision computes them.
template <class S, class St, class Reach2, class Contact2>
PROXIMA_ALWAYS_INLINE bool capsules_overlap(const TreeData<S, St>& data, std::size_t i, std::size_t j,
                                            Reach2&& reach2, Contact2&& contact2) {
  const S r2 = reach2();
  if ((data.capsule_center[i] - data.capsule_center[j]).squaredNorm() > r2) return false;
  return segment_segment_distance_squared(data.capsule_a[i], data.capsule_b[i], data.capsule_a[j],
                                          data.capsule_b[j]) < contact2();
}

}  // namespace detail

/// The test of pair k of model.collision_pairs at `margin`.
template <class S, class St>
CapsulePair<S> capsule_pair(const TreeModel<S, St>& model, std::size_t k, S margin = S(0)) {
  const int i = model.collision_pairs[k][0], j = model.collision_pairs[k][1];
  const Capsule<S>& ci = model.capsules[std::size_t(i)];
  const Capsule<S>& cj = model.capsules[std::size_t(j)];
  return CapsulePair<S>{i, j, detail::pair_reach2(ci, cj, margin), detail::pair_contact2(ci, cj, margin)};
}

/// World end points and mid point of capsule k (data.capsule_a, capsule_b, capsule_center).
/// Requires forward_kinematics.
template <class S, class St>
PROXIMA_ALWAYS_INLINE void place_capsule(const TreeModel<S, St>& model, TreeData<S, St>& data,
                                         std::size_t k) {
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
PROXIMA_ALWAYS_INLINE bool capsules_overlap(const TreeData<S, St>& data, const CapsulePair<S>& pair) {
  return detail::capsules_overlap(
      data, std::size_t(pair.i), std::size_t(pair.j), [&] { return pair.reach2; },
      [&] { return pair.contact2; });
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
/// or -1 when the configuration is free. Requires update_capsules. Each pair's thresholds are computed
/// as the test gets to them (most pairs stop at the bounding spheres).
template <class S, class St>
int first_collision(const TreeModel<S, St>& model, const TreeData<S, St>& data, S margin = S(0)) {
  for (std::size_t k = 0; k < model.collision_pairs.size(); ++k) {
    const std::size_t i = std::size_t(model.collision_pairs[k][0]),
                      j = std::size_t(model.collision_pairs[k][1]);
    const Capsule<S>& ci = model.capsules[i];
    const Capsule<S>& cj = model.capsules[j];
    if (detail::capsules_overlap(
            data, i, j, [&] { return detail::pair_reach2(ci, cj, margin); },
            [&] { return detail::pair_contact2(ci, cj, margin); }))
      return int(k);
  }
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

/// Signed distance of pair k of model.collision_pairs (< 0: penetration) and, with grad, its gradient
/// dd/dv (1 x nv): with x_i, x_j the closest points of the two segments and n = (x_i - x_j)/|x_i - x_j|,
/// dd/dv = n^T (J_i(x_i) - J_j(x_j)), J the point Jacobians of the two bodies (the closest points'
/// own motion along the segments does not change the distance to first order). Defined where the
/// segments are apart; the gradient is zero where they meet. Requires forward_kinematics and
/// update_capsules. Allocates nothing.
template <class S, class St>
S capsule_pair_distance(const TreeModel<S, St>& model, const TreeData<S, St>& data, std::size_t k,
                        Eigen::Matrix<S, 1, St::nv>* grad = nullptr) {
  using std::sqrt;
  PROXIMA_CHECK(
      k < model.collision_pairs.size(), DimensionError,
      "capsule_pair_distance: pair " << k << " outside [0, " << model.collision_pairs.size() << ")");
  const std::size_t i = std::size_t(model.collision_pairs[k][0]),
                    j = std::size_t(model.collision_pairs[k][1]);
  const Vec3<S>&ai = data.capsule_a[i], &bi = data.capsule_b[i], &aj = data.capsule_a[j],
        &bj = data.capsule_b[j];
  S s, t;
  const Vec3<S> dx = detail::segment_closest_offset(ai, bi, aj, bj, s, t);  // x_i - x_j
  const S len = sqrt(dx.squaredNorm());                                     // capsule_distance's arithmetic
  if (grad) {
    grad->setZero();
    if (len > S(0)) {
      Eigen::Matrix<S, 3, St::nv> Ji, Jj;
      point_jacobian(model, data, model.capsules[i].body, Vec3<S>(ai + s * (bi - ai)), Ji);
      point_jacobian(model, data, model.capsules[j].body, Vec3<S>(aj + t * (bj - aj)), Jj);
      const Vec3<S> n = dx / len;
      grad->noalias() = n.transpose() * (Ji - Jj);
    }
  }
  return len - model.capsules[i].radius - model.capsules[j].radius;
}

/// Smallest signed distance over the tested pairs (< 0: penetration) and the pair reaching it.
/// Requires update_capsules.
template <class S, class St>
S min_capsule_distance(const TreeModel<S, St>& model, const TreeData<S, St>& data, int* pair = nullptr) {
  S best = std::numeric_limits<S>::infinity();
  int arg = -1;
  for (std::size_t k = 0; k < model.collision_pairs.size(); ++k) {
    const S d = capsule_pair_distance(model, data, k);
    if (d < best) {
      best = d;
      arg = int(k);
    }
  }
  if (pair) *pair = arg;
  return best;
}

}  // namespace proxima

// proxima/sampling/config_sampler.hpp: configurations drawn uniformly inside the joint limits, rejected
// when self-colliding, and the CoM of each accepted one in the end-effector frames.
//
// Candidate i (i = 0, 1, 2, ...) draws its actuated joints from its own stream Rng(seed, i):
//   q_a,j = lower_j + u_j (upper_j - lower_j),  u_j uniform in [0, 1),  j in model order,
// with the floating base at the identity (c_i does not depend on it). It is accepted when no capsule pair
// of model.collision_pairs overlaps (by more than -margin), the predicate of kinematics/collision.hpp.
// The result is the first N accepted candidates in increasing i, so it depends on (model, seed, N,
// margin) only: not on the number of threads, the block size, or the order in which the pairs are tested.
//
// Speed (the same results, faster): threads (core/thread_pool.hpp) take blocks of `block` consecutive
// candidates dynamically and stop once the blocks completed in order hold N acceptances. Per candidate:
// draw, forward kinematics, then the pairs in an order that rejects early (a pilot run on other streams
// finds, greedily, the pairs that cover the most colliding configurations; then by frequency), with
// each capsule placed only when a tested pair needs it (the primitives of kinematics/collision.hpp).
// Only accepted candidates get the CoM and the end-effector frames.
//
// Progress: when options.progress is set, it is called about every progress_interval seconds with the
// counts so far (SamplerProgress), from one of the sampling threads, never from two at once. The
// library prints nothing; examples/learn_proxy.cpp prints a progress line from it.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "proxima/core/exception.hpp"
#include "proxima/core/random.hpp"
#include "proxima/core/status.hpp"
#include "proxima/core/thread_pool.hpp"
#include "proxima/kinematics/collision.hpp"
#include "proxima/kinematics/com.hpp"
#include "proxima/kinematics/configuration.hpp"
#include "proxima/robots/end_effectors.hpp"
#include "proxima/sampling/com_cloud.hpp"

namespace proxima {

/// The counts of a sampling run so far, given to SamplerOptions::progress.
struct SamplerProgress {
  Index samples = 0;    ///< N, the accepted configurations wanted
  Index accepted = 0;   ///< accepted in the blocks evaluated so far (the last blocks may overrun N)
  Index evaluated = 0;  ///< candidates evaluated so far
  double seconds = 0;   ///< since sample_com started
};

struct SamplerOptions {
  Index samples = 20000;  ///< N, accepted configurations wanted (>= 1)
  std::uint64_t seed = 1;
  int threads = 0;              ///< 0: the hardware's count
  Index max_candidates = 0;     ///< stop after this many candidates (0: 1000 N + 100000)
  double collision_margin = 0;  ///< reject pairs closer than this (m); 0: overlapping pairs
  Index pilot = 1024;           ///< pilot candidates ordering the collision pairs (speed only)
  Index block = 64;             ///< candidates per work unit (speed only)
  /// Called about every progress_interval seconds during the run (header comment); empty: never.
  std::function<void(const SamplerProgress&)> progress;
  double progress_interval = 0.25;  ///< seconds between two progress calls (>= 0)
};

/// The self-collision predicate of kinematics/collision.hpp (some pair of model.collision_pairs closer
/// than margin), with the pairs tested in a chosen order and the capsules placed lazily. One per thread.
template <class Model>
class SelfCollisionChecker {
 public:
  using S = typename Model::Scalar;
  using Data = TreeData<S, typename Model::Structure>;

  /// The pairs in model order.
  explicit SelfCollisionChecker(const Model& model, S margin = S(0))
      : SelfCollisionChecker(model, identity_order(model), margin) {}

  /// The pairs in `order` (a permutation of the indices of model.collision_pairs).
  SelfCollisionChecker(const Model& model, std::vector<int> order, S margin)
      : order_(std::move(order)), stamp_(model.capsules.size(), 0u) {
    std::vector<char> seen(model.collision_pairs.size(), 0);
    PROXIMA_CHECK(order_.size() == model.collision_pairs.size(), ValueError,
                  "SelfCollisionChecker: the order has " << order_.size() << " pairs, the model "
                                                         << model.collision_pairs.size());
    for (int k : order_) {
      PROXIMA_CHECK(k >= 0 && std::size_t(k) < seen.size() && !seen[std::size_t(k)], ValueError,
                    "SelfCollisionChecker: the order is not a permutation of the pairs (entry " << k << ")");
      seen[std::size_t(k)] = 1;
      pairs_.push_back(capsule_pair(model, std::size_t(k), margin));  // thresholds computed once
    }
  }

  const std::vector<int>& order() const { return order_; }

  /// True when some pair overlaps. Requires forward_kinematics; writes the capsules it needs into data.
  bool collides(const Model& model, Data& data) {
    if (++now_ == 0) {  // wrapped: reset the stamps
      std::fill(stamp_.begin(), stamp_.end(), 0u);
      now_ = 1;
    }
    for (const CapsulePair<S>& pair : pairs_) {
      place(model, data, std::size_t(pair.i));
      place(model, data, std::size_t(pair.j));
      if (capsules_overlap(data, pair)) return true;
    }
    return false;
  }

 private:
  static std::vector<int> identity_order(const Model& model) {
    std::vector<int> o(model.collision_pairs.size());
    for (std::size_t k = 0; k < o.size(); ++k) o[k] = int(k);
    return o;
  }
  // Capsule k, unless this candidate has placed it already.
  void place(const Model& model, Data& data, std::size_t k) {
    if (stamp_[k] == now_) return;
    stamp_[k] = now_;
    place_capsule(model, data, k);
  }

  std::vector<int> order_;
  std::vector<CapsulePair<S>> pairs_;
  std::vector<unsigned> stamp_;
  unsigned now_ = 0;
};

namespace detail {

/// Candidate i into q: random_configuration from stream i of the seed (base at the identity,
/// q_a,j = lower_j + u_j (upper_j - lower_j)).
template <class Model>
void draw_candidate(const Model& model, std::uint64_t seed, std::uint64_t i,
                    typename Model::ConfigVector& q) {
  Rng rng(seed, i);
  q = random_configuration(model, rng);
}

/// A pair order that rejects early: greedily the pair overlapping in the most pilot configurations not
/// yet rejected by the pairs before it, then the others by decreasing frequency (ties: model order).
template <class Model>
std::vector<int> pilot_pair_order(const Model& model, std::uint64_t seed, Index pilot, double margin) {
  using S = typename Model::Scalar;
  const std::size_t P = model.collision_pairs.size();
  TreeData<S, typename Model::Structure> data(model);
  typename Model::ConfigVector q = neutral_configuration(model);
  std::vector<std::vector<char>> hits;  // per pilot configuration, the overlapping pairs
  std::vector<char> row;
  std::vector<Index> freq(P, 0);
  for (Index n = 0; n < pilot; ++n) {
    // Streams far from those of the candidates (which use 0, 1, 2, ...).
    draw_candidate(model, seed, (std::uint64_t(1) << 62) + std::uint64_t(n), q);
    forward_kinematics(model, data, q);
    update_capsules(model, data);
    overlapping_pairs(model, data, row, S(margin));
    bool any = false;
    for (std::size_t k = 0; k < P; ++k) {
      freq[k] += row[k];
      any |= row[k] != 0;
    }
    if (any) hits.push_back(row);
  }
  // Greedy set cover, with the cover counts of the pairs updated as configurations are removed.
  std::vector<int> order;
  std::vector<char> used(P, 0), alive(hits.size(), 1);
  std::vector<Index> cover = freq;
  for (;;) {
    std::size_t best = P;
    for (std::size_t k = 0; k < P; ++k)
      if (!used[k] && cover[k] > 0 && (best == P || cover[k] > cover[best])) best = k;
    if (best == P) break;
    used[best] = 1;
    order.push_back(int(best));
    for (std::size_t h = 0; h < hits.size(); ++h)
      if (alive[h] && hits[h][best]) {
        alive[h] = 0;
        for (std::size_t k = 0; k < P; ++k) cover[k] -= hits[h][k];
      }
  }
  std::vector<int> rest;
  for (std::size_t k = 0; k < P; ++k)
    if (!used[k]) rest.push_back(int(k));
  std::stable_sort(rest.begin(), rest.end(),
                   [&](int a, int b) { return freq[std::size_t(a)] > freq[std::size_t(b)]; });
  order.insert(order.end(), rest.begin(), rest.end());
  return order;
}

template <class S>
struct SampleBlock {
  bool done = false;
  std::vector<std::uint64_t> index;  ///< accepted candidates
  std::vector<S> joints;             ///< nj per accepted candidate
  std::vector<S> com;                ///< 3 kNumEndEffectors per accepted candidate (RF, LF, RH, LH)
};

/// What one sampling thread works with, on cache lines of its own.
template <class Model>
struct alignas(64) SamplerWorkspace {
  using S = typename Model::Scalar;
  TreeData<S, typename Model::Structure> data;
  SelfCollisionChecker<Model> checker;
  typename Model::ConfigVector q;
  SampleBlock<S> scratch;  ///< the current block's accepted samples (capacity kept across blocks)

  SamplerWorkspace(const Model& model, const std::vector<int>& order, S margin)
      : data(model), checker(model, order, margin), q(neutral_configuration(model)) {}
};

}  // namespace detail

/// Samples N self-collision-free configurations and the CoM in the end-effector frames (header
/// comment). Throws ValueError for bad options; if max_candidates is reached first, returns the
/// samples found with status IterationLimit.
template <class Model>
ComSamples<typename Model::Scalar> sample_com(const Model& model, const SamplerOptions& options) {
  using S = typename Model::Scalar;
  constexpr int nj = Model::nj;
  PROXIMA_CHECK(options.samples >= 1, ValueError,
                "sample_com: samples = " << options.samples << ", expected >= 1");
  PROXIMA_CHECK(options.threads >= 0, ValueError,
                "sample_com: threads = " << options.threads << ", expected >= 0");
  PROXIMA_CHECK(
      options.max_candidates >= 0, ValueError,
      "sample_com: max_candidates = " << options.max_candidates << ", expected >= 0 (0: automatic)");
  PROXIMA_CHECK(options.block >= 1 && options.pilot >= 0, ValueError,
                "sample_com: block = " << options.block << " (expected >= 1), pilot = " << options.pilot
                                       << " (expected >= 0)");
  PROXIMA_CHECK(
      options.collision_margin >= 0 && std::isfinite(options.collision_margin), ValueError,
      "sample_com: collision_margin = " << options.collision_margin << ", expected a finite number >= 0");
  PROXIMA_CHECK(options.progress_interval >= 0 && std::isfinite(options.progress_interval), ValueError,
                "sample_com: progress_interval = " << options.progress_interval
                                                   << ", expected a finite number >= 0 (seconds)");
  for (int j = 0; j < nj; ++j)
    PROXIMA_CHECK(std::isfinite(model.joints[std::size_t(j)].lower) &&
                      std::isfinite(model.joints[std::size_t(j)].upper) &&
                      model.joints[std::size_t(j)].lower <= model.joints[std::size_t(j)].upper,
                  ValueError,
                  "sample_com: joint '" << model.joint_names[std::size_t(j)] << "' has limits ["
                                        << model.joints[std::size_t(j)].lower << ", "
                                        << model.joints[std::size_t(j)].upper
                                        << "], expected finite limits with lower <= upper");
  const auto t0 = std::chrono::steady_clock::now();
  const Index N = options.samples;
  const Index max_candidates = options.max_candidates > 0 ? options.max_candidates : 1000 * N + 100000;
  const Index B = options.block;
  const Index max_blocks = (max_candidates + B - 1) / B;
  const int threads = resolve_threads(options.threads);

  const std::vector<int> order =
      detail::pilot_pair_order(model, options.seed, options.pilot, options.collision_margin);
  // Each thread builds its workspace on its first block, so that its buffers come from its own heap.
  std::vector<std::optional<detail::SamplerWorkspace<Model>>> work(static_cast<std::size_t>(threads));

  // Shared, under the mutex: the completed blocks, the prefix of consecutive completed blocks and its
  // acceptances, the counts over every completed block, the time of the last progress call.
  std::mutex mutex;
  std::vector<detail::SampleBlock<S>> blocks;
  Index prefix_blocks = 0, prefix_accepted = 0, evaluated = 0, accepted_total = 0;
  auto last_report = t0;

  // Block b: candidates [b B, (b + 1) B); false (no more blocks) once the prefix holds N acceptances.
  parallel_for_while(max_blocks, threads, [&](Index b, int t) {
    auto& slot = work[std::size_t(t)];
    if (!slot) slot.emplace(model, order, S(options.collision_margin));
    detail::SamplerWorkspace<Model>& w = *slot;
    // Accepted samples go to the thread's scratch block (capacity kept across blocks), then into an
    // exactly sized block: 12 % of TALOS's candidates are accepted, reserving per block would touch 8
    // times the memory.
    w.scratch.index.clear();
    w.scratch.joints.clear();
    w.scratch.com.clear();
    const Index begin = b * B, end = std::min(max_candidates, begin + B);
    for (Index i = begin; i < end; ++i) {
      detail::draw_candidate(model, options.seed, std::uint64_t(i), w.q);
      forward_kinematics(model, w.data, w.q);
      if (w.checker.collides(model, w.data)) continue;
      center_of_mass(model, w.data);
      com_in_end_effectors(model, w.data);
      w.scratch.index.push_back(std::uint64_t(i));
      for (int j = 0; j < nj; ++j) w.scratch.joints.push_back(w.q(7 + j));
      for (int e = 0; e < kNumEndEffectors; ++e)
        for (int k = 0; k < 3; ++k) w.scratch.com.push_back(w.data.com_in_end_effector[std::size_t(e)](k));
    }
    detail::SampleBlock<S> blk;
    blk.index.assign(w.scratch.index.begin(), w.scratch.index.end());
    blk.joints.assign(w.scratch.joints.begin(), w.scratch.joints.end());
    blk.com.assign(w.scratch.com.begin(), w.scratch.com.end());
    blk.done = true;
    std::lock_guard<std::mutex> lock(mutex);
    evaluated += end - begin;
    accepted_total += Index(blk.index.size());
    if (std::size_t(b) >= blocks.size()) blocks.resize(std::size_t(b) + 1);
    blocks[std::size_t(b)] = std::move(blk);
    while (std::size_t(prefix_blocks) < blocks.size() && blocks[std::size_t(prefix_blocks)].done) {
      prefix_accepted += Index(blocks[std::size_t(prefix_blocks)].index.size());
      ++prefix_blocks;
    }
    if (options.progress) {
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last_report).count() >= options.progress_interval) {
        last_report = now;
        options.progress(
            SamplerProgress{N, accepted_total, evaluated, std::chrono::duration<double>(now - t0).count()});
      }
    }
    return prefix_accepted < N;
  });

  ComSamples<S> out;
  out.robot = model.name;
  out.seed = options.seed;
  out.threads = threads;
  for (const auto& n : model.joint_names) out.joint_names.push_back(n);
  for (int e = 0; e < kNumEndEffectors; ++e)
    out.frame_names[std::size_t(e)] =
        model.frames[std::size_t(model.end_effector_frames[std::size_t(e)])].name;
  const Index count = std::min(prefix_accepted, N);
  out.joints.resize(nj, count);
  for (auto& c : out.com) c.resize(3, count);
  Index n = 0;
  for (Index b = 0; b < prefix_blocks && n < count; ++b) {
    const auto& blk = blocks[std::size_t(b)];
    for (std::size_t a = 0; a < blk.index.size() && n < count; ++a, ++n) {
      for (int j = 0; j < nj; ++j) out.joints(j, n) = blk.joints[a * std::size_t(nj) + std::size_t(j)];
      for (int e = 0; e < kNumEndEffectors; ++e)
        for (int k = 0; k < 3; ++k)
          out.com[std::size_t(e)](k, n) =
              blk.com[a * std::size_t(3 * kNumEndEffectors) + std::size_t(e) * 3 + std::size_t(k)];
      out.candidates = Index(blk.index[a]) + 1;
    }
  }
  if (count < N) out.candidates = std::min(max_candidates, prefix_blocks * B);
  out.evaluated = evaluated;
  out.status = count == N ? SolveStatus::Converged : SolveStatus::IterationLimit;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace proxima

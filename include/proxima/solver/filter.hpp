// proxima/solver/filter.hpp: the filter of the line search (filter_line_search.hpp) and the state the
// line search keeps between iterations.
//
// The filter is a set of pairs (theta_k, phi_k) (constraint violation, barrier objective); a trial
// point (theta, phi) is acceptable when theta <= theta_max and no entry has theta_k <= theta and
// phi_k <= phi. Adding a pair drops the entries it dominates. The storage is reserved once: a filter
// holds at most one entry per iteration since the last barrier update, and a full one drops its
// oldest entry (usually the one of largest theta) to make room, without allocating.
#pragma once

#include <cstddef>
#include <utility>
#include <vector>

namespace proxima {
namespace solver {
namespace detail {

class Filter {
 public:
  /// Cap of the storage (see reserve()).
  static constexpr std::size_t kMaxEntries = 10000;

  /// Reserves `capacity` entries (at least 16): the filter never holds more.
  void reserve(std::size_t capacity) {
    capacity_ = capacity;
    entries_.reserve(capacity_);
  }
  void clear() { entries_.clear(); }
  /// The envelope theta <= theta_max.
  void set_theta_max(double theta_max) { theta_max_ = theta_max; }

  bool acceptable(double theta, double phi) const {
    if (!(theta <= theta_max_)) return false;
    for (const auto& e : entries_)
      if (theta >= e.first && phi >= e.second) return false;
    return true;
  }

  /// Adds (theta, phi), dropping the entries it dominates; a full filter drops its oldest entry first.
  /// No allocation.
  void add(double theta, double phi) {
    // drop entries dominated by the new one
    std::size_t k = 0;
    for (std::size_t i = 0; i < entries_.size(); ++i)
      if (!(entries_[i].first >= theta && entries_[i].second >= phi)) entries_[k++] = entries_[i];
    entries_.resize(k);
    // full (capacity_ mutually non-dominated entries): the oldest entry, added first and so usually the
    // one of largest theta, makes room; the storage reserved is never exceeded
    if (entries_.size() >= capacity_) entries_.erase(entries_.begin());  // (capacity_ >= 16)
    entries_.emplace_back(theta, phi);
  }

 private:
  std::vector<std::pair<double, double>> entries_;
  std::size_t capacity_ = 0;
  double theta_max_ = 0;
};

/// What the line search keeps from one iteration to the next, and reports of the last search.
struct LineSearchState {
  Filter filter;
  double theta_min = 0;             ///< below it, the switching condition may allow an Armijo (f-type) step
  bool f_type = false;              ///< the last acceptance test was the Armijo one
  bool accepted_f_type = false;     ///< the accepted step was f-type (then the filter does not grow)
  bool eval_failures_only = false;  ///< every trial point of the last search failed to evaluate
  bool tiny_step = false;           ///< the last step was tiny and taken whole: forces a barrier decrease
  int trials = 0;                   ///< trial points of the last search (the log's ls)
};

}  // namespace detail
}  // namespace solver
}  // namespace proxima

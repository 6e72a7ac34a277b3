// proxima/ocp/time_grid.hpp: the shooting intervals of a contact sequence.
//
// Phase s of duration D_s is cut into n_s = ceil(D_s / dt_max) intervals of equal length h_s = D_s / n_s
// (at most dt_max, up to a relative 1e-9 so that 25 s / 0.05 s gives exactly 500), so that no interval
// straddles a phase boundary: the contact points and the active set are constant on each interval.
// Interval k spans [t_k, t_k + h_k) and belongs to one phase; the nodes are t_0 = 0 < t_1 < ... < t_N = T.
#pragma once

#include <cmath>
#include <vector>

#include "proxima/contact/sequence.hpp"
#include "proxima/core/exception.hpp"
#include "proxima/core/fwd.hpp"

namespace proxima {
namespace ocp {

struct Interval {
  Index phase = 0;  ///< index in the contact sequence
  double t0 = 0;    ///< start time, s
  double h = 0;     ///< length, s
};

class TimeGrid {
 public:
  TimeGrid() = default;

  /// dt_max: finite and > 0; at most max_intervals intervals in all (a guard against a tiny dt).
  TimeGrid(const ContactSequence& seq, double dt_max, Index max_intervals = 1000000) {
    PROXIMA_CHECK(std::isfinite(dt_max) && dt_max > 0, ValueError,
                  "TimeGrid: dt: expected a finite value > 0, got " << dt_max);
    PROXIMA_CHECK(seq.size() > 0, ValueError, "TimeGrid: the contact sequence has no phase");
    first_.resize(std::size_t(seq.size()) + 1);
    for (Index s = 0; s < seq.size(); ++s) {
      const double d = seq.phase(s).duration;
      const double ratio = d / dt_max;
      PROXIMA_CHECK(ratio <= double(max_intervals), ValueError,
                    "TimeGrid: phases[" << s << "] (" << d << " s) needs " << ratio << " intervals of dt = "
                                        << dt_max << " s, more than " << max_intervals);
      Index n = Index(std::ceil(ratio * (1 - 1e-9)));
      if (n < 1) n = 1;
      first_[std::size_t(s)] = Index(intervals_.size());
      const double h = d / double(n);
      for (Index j = 0; j < n; ++j) intervals_.push_back(Interval{s, seq.start_time(s) + double(j) * h, h});
      PROXIMA_CHECK(Index(intervals_.size()) <= max_intervals, ValueError,
                    "TimeGrid: more than " << max_intervals << " intervals of dt = " << dt_max << " s");
    }
    first_.back() = Index(intervals_.size());
    duration_ = seq.duration();
  }

  Index num_intervals() const { return Index(intervals_.size()); }
  const Interval& interval(Index k) const { return intervals_.at(std::size_t(k)); }
  const std::vector<Interval>& intervals() const { return intervals_; }
  /// Time of node k in [0, N]; node N is the end of the sequence.
  double node_time(Index k) const {
    return k == num_intervals() ? duration_ : intervals_.at(std::size_t(k)).t0;
  }
  /// The first interval of phase s, and one past its last.
  Index first_interval(Index s) const { return first_.at(std::size_t(s)); }
  Index end_interval(Index s) const { return first_.at(std::size_t(s) + 1); }
  double duration() const { return duration_; }

 private:
  std::vector<Interval> intervals_;
  std::vector<Index> first_;
  double duration_ = 0;
};

}  // namespace ocp
}  // namespace proxima

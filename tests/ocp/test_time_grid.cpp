// Tests of ocp/time_grid.hpp: an integer number of intervals per phase, none straddling a boundary,
// none longer than dt, contiguous, and the paper's 25 s at 0.05 s giving exactly 500.
#include <gtest/gtest.h>

#include "ocp/ocp_fixtures.hpp"
#include "proxima/ocp/time_grid.hpp"

namespace proxima {
namespace {

TEST(TimeGrid, IntervalsTilePhasesWithoutStraddling) {
  for (const auto& e : test::kExperiments) {
    const ContactSequence seq = test::sequence_of(e);
    for (double dt : {0.05, 0.07, 0.3, 1.0}) {
      const ocp::TimeGrid g(seq, dt);
      double t = 0;
      for (Index k = 0; k < g.num_intervals(); ++k) {
        const auto& iv = g.interval(k);
        EXPECT_NEAR(iv.t0, t, 1e-12) << e.scenario << " dt " << dt << " interval " << k;
        EXPECT_LE(iv.h, dt * (1 + 1e-9));
        EXPECT_GE(iv.t0, seq.start_time(iv.phase) - 1e-12);
        EXPECT_LE(iv.t0 + iv.h, seq.end_time(iv.phase) + 1e-12);  // inside its phase
        t += iv.h;
      }
      EXPECT_NEAR(t, seq.duration(), 1e-9);
      for (Index s = 0; s < seq.size(); ++s) {
        const Index n = g.end_interval(s) - g.first_interval(s);
        EXPECT_GE(n, 1);
        EXPECT_EQ(n, Index(std::ceil(seq.phase(s).duration / dt - 1e-9)));
      }
    }
  }
}

TEST(TimeGrid, ExperimentOneHas500Intervals) {
  const ocp::TimeGrid g(test::sequence_of(test::kExperiments[0]), 0.05);
  EXPECT_EQ(g.num_intervals(), 500);
  EXPECT_DOUBLE_EQ(g.node_time(500), 25.0);
}

TEST(TimeGrid, RejectsBadSteps) {
  const ContactSequence seq = test::sequence_of(test::kExperiments[0]);
  EXPECT_THROW(ocp::TimeGrid(seq, 0.0), ValueError);
  EXPECT_THROW(ocp::TimeGrid(seq, -1.0), ValueError);
  EXPECT_THROW(ocp::TimeGrid(seq, std::nan("")), ValueError);
  EXPECT_THROW(ocp::TimeGrid(seq, 1e-9), ValueError);  // 2.5e10 intervals: refused, not allocated
}

}  // namespace
}  // namespace proxima

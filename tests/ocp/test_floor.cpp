// Tests of the log-density floor placed by phase (GmmProxy::floor_phases) and of the planner's adaptive
// placement (ocp/floor.hpp): the rows are where the mask says, with their values against the mixtures
// evaluated independently and their derivatives against central differences; a warm start moves from
// one OCP to the other row for row; the violations found are those of an independent evaluation; and
// the adaptive solve is the solve without floor when nothing goes below, and holds the floor where the
// plan without it does not.
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <utility>

#include "ocp/ocp_fixtures.hpp"
#include "proxima/core/random.hpp"
#include "proxima/ocp/floor.hpp"
#include "proxima/ocp/planner.hpp"
#include "proxima/solver/derivative_check.hpp"

namespace proxima {
namespace {

const test::Experiment& handrail_hrp2() {
  return test::kExperiments[1];
}

// A mask over the phases: phase s has end-effector e's rows when (s + index(e) + parity) is even.
ocp::FloorPhases alternate_phases(Index phases, int parity) {
  ocp::FloorPhases where(std::size_t(phases), std::array<bool, kNumEndEffectors>{});
  for (Index s = 0; s < phases; ++s)
    for (EndEffector e : ee::all)
      where[std::size_t(s)][std::size_t(index(e))] = (s + index(e) + parity) % 2 == 0;
  return where;
}

ocp::CentroidalOcp floored_ocp(const ContactSequence& seq, ocp::GmmProxy g, const ocp::FloorPhases& where,
                               double dt) {
  g.floor_phases = where;
  ocp::OcpOptions opt;
  opt.dt = dt;
  return ocp::CentroidalOcp(seq, test::geometry_of(handrail_hrp2().robot).mass, ocp::Proxy(std::move(g)),
                            test::boundary_of(handrail_hrp2(), seq), opt);
}

// The initial guess with the CoM moved by up to 5 cm (velocity and momentum by 0.1).
solver::Vec moved_guess(const ocp::CentroidalOcp& p, Rng& rng) {
  solver::Vec w(p.dims().n);
  p.initial_guess(w);
  for (Index k = 0; k <= p.num_intervals(); ++k)
    for (int i = 0; i < 9; ++i) w(p.layout().x_offset(k) + i) += rng.uniform(-1, 1) * (i < 3 ? 0.05 : 0.1);
  return w;
}

TEST(FloorPhases, RowsOnlyWhereTheMaskSaysWithTheirDerivatives) {
  Rng rng(31);
  const ContactSequence seq = test::sequence_of(handrail_hrp2());
  const ocp::GmmProxy g = test::floored_gmms(handrail_hrp2().robot, 50);
  const ocp::FloorPhases where = alternate_phases(seq.size(), 0);
  ocp::CentroidalOcp p = floored_ocp(seq, g, where, 0.6);
  const solver::Vec w = moved_guess(p, rng);
  solver::Vec gv(p.dims().m_ineq);
  ASSERT_TRUE(p.constraints_ineq(w, gv));
  int rows = 0, absent = 0;
  for (Index k = 0; k < p.num_intervals(); ++k) {
    const auto& s = p.stage(k);
    const Vec3d c = w.segment<3>(p.layout().x_offset(k));
    Index r = p.ineq_row(k) + s.num_cone_rows;
    for (std::size_t i = 0; i < s.frames.size(); ++i) {
      const auto& f = s.frames[i];
      const bool there = where[std::size_t(s.phase)][std::size_t(index(f.ee))];
      ASSERT_EQ(s.proxy_rows[i], there ? 1 : 0) << "stage " << k << " " << to_string(f.ee);
      if (!there) {
        ++absent;
        continue;
      }
      const auto& m = *g.models[std::size_t(index(f.ee))];
      GmmData<double, 3> md(m);
      const double expected =
          log_pdf(m, md, Vec3d(f.R.transpose() * (c - f.p))) - g.floors[std::size_t(index(f.ee))];
      EXPECT_NEAR(gv(r), expected, 1e-12 * (1 + std::abs(expected)));
      ++r;
      ++rows;
    }
  }
  EXPECT_GT(rows, 0);
  EXPECT_GT(absent, 0);
  const auto err = test::derivative_errors(p, w, rng);
  EXPECT_LT(err.gradient, 1e-7);
  EXPECT_LT(err.jacobian_ineq, 1e-7);
  EXPECT_LT(err.hessian, 1e-6);
  // a mask of another length is refused, naming it
  ocp::GmmProxy bad = g;
  bad.floor_phases = ocp::FloorPhases(std::size_t(seq.size() + 1));
  try {
    ocp::CentroidalOcp q(seq, 56, ocp::Proxy(bad), test::boundary_of(handrail_hrp2(), seq));
    ADD_FAILURE() << "a floor_phases of " << seq.size() + 1 << " entries was accepted";
  } catch (const DimensionError& e) {
    EXPECT_NE(std::string(e.what()).find("floor_phases"), std::string::npos) << e.what();
  }
}

TEST(FloorPhases, AWarmStartMovesRowForRowToTheOcpWithMoreRows) {
  Rng rng(32);
  const ContactSequence seq = test::sequence_of(handrail_hrp2());
  const ocp::GmmProxy g = test::floored_gmms(handrail_hrp2().robot, 5);
  const ocp::FloorPhases fewer = alternate_phases(seq.size(), 0);
  ocp::FloorPhases more = fewer;
  for (std::size_t s = 0; s < more.size(); s += 3) more[s].fill(true);
  const ocp::CentroidalOcp a = floored_ocp(seq, g, fewer, 0.3);
  const ocp::CentroidalOcp b = floored_ocp(seq, g, more, 0.3);
  ASSERT_GT(b.dims().m_ineq, a.dims().m_ineq);
  solver::SqpResult r;
  r.w = moved_guess(a, rng);
  r.y_eq = solver::Vec::Random(a.dims().m_eq);
  r.y_ineq = solver::Vec::LinSpaced(a.dims().m_ineq, -1, -double(a.dims().m_ineq));  // every value distinct
  r.z_lower = solver::Vec::Random(a.dims().n);
  r.z_upper = solver::Vec::Random(a.dims().n);
  const solver::WarmStart ws = ocp::map_warm_start(a, b, r, 1e-4);
  EXPECT_EQ(ws.w, r.w);
  EXPECT_EQ(ws.y_eq, r.y_eq);
  EXPECT_EQ(ws.z_lower, r.z_lower);
  EXPECT_EQ(ws.z_upper, r.z_upper);
  EXPECT_EQ(ws.mu, 1e-4);
  ASSERT_EQ(ws.y_ineq.size(), b.dims().m_ineq);
  int kept = 0, added = 0;
  for (Index k = 0; k < b.num_intervals(); ++k) {
    const auto& sa = a.stage(k);
    const auto& sb = b.stage(k);
    for (int j = 0; j < sb.num_cone_rows; ++j)
      EXPECT_EQ(ws.y_ineq(b.ineq_row(k) + j), r.y_ineq(a.ineq_row(k) + j));
    Index ra = a.ineq_row(k) + sa.num_cone_rows, rb = b.ineq_row(k) + sb.num_cone_rows;
    for (std::size_t i = 0; i < sb.frames.size(); ++i) {
      if (sb.proxy_rows[i] == 1 && sa.proxy_rows[i] == 1) {
        EXPECT_EQ(ws.y_ineq(rb), r.y_ineq(ra)) << "stage " << k;
        ++kept;
      } else if (sb.proxy_rows[i] == 1) {
        EXPECT_EQ(ws.y_ineq(rb), 0.0) << "stage " << k;
        ++added;
      }
      ra += sa.proxy_rows[i];
      rb += sb.proxy_rows[i];
    }
  }
  EXPECT_GT(kept, 0);
  EXPECT_GT(added, 0);
  EXPECT_EQ(a.dims().m_ineq + added, b.dims().m_ineq);
  // OCPs on different grids are refused
  const ocp::CentroidalOcp c = floored_ocp(seq, g, more, 0.6);
  EXPECT_THROW(ocp::map_warm_start(a, c, r, 1e-4), DimensionError);
}

TEST(FloorPhases, TheViolationsFoundAreThoseOfAnIndependentEvaluation) {
  const ContactSequence seq = test::sequence_of(handrail_hrp2());
  const ocp::GmmProxy g = test::floored_gmms(handrail_hrp2().robot, 5);
  ocp::FloorPhases where(std::size_t(seq.size()), std::array<bool, kNumEndEffectors>{});
  where[2].fill(true);  // phase 2 has its rows already: not looked at
  const ocp::CentroidalOcp p = floored_ocp(seq, g, where, 0.2);
  solver::Vec w(p.dims().n);
  p.initial_guess(w);  // the CoM below the hand's 5th percentile at most of its nodes
  std::map<std::pair<Index, int>, int> expected;
  for (Index k = 0; k < p.num_intervals(); ++k) {
    const auto& s = p.stage(k);
    const Vec3d c = w.segment<3>(p.layout().x_offset(k));
    for (const auto& f : s.frames) {
      if (s.phase == 2) continue;
      const auto& m = *g.models[std::size_t(index(f.ee))];
      GmmData<double, 3> md(m);
      if (log_pdf(m, md, Vec3d(f.R.transpose() * (c - f.p))) < g.floors[std::size_t(index(f.ee))])
        ++expected[{s.phase, int(index(f.ee))}];
    }
  }
  ASSERT_GT(expected.size(), 1u);
  std::vector<ocp::AddedFloor> added;
  ocp::FloorPhases marked = where;
  EXPECT_EQ(ocp::mark_floor_violations(p, w, marked, added, 7), int(expected.size()));
  ASSERT_EQ(added.size(), expected.size());
  for (const auto& a : added) {
    const auto it = expected.find({a.phase, int(index(a.ee))});
    ASSERT_NE(it, expected.end()) << "phase " << a.phase << " " << to_string(a.ee);
    EXPECT_EQ(a.nodes_below, it->second);
    EXPECT_EQ(a.iteration, 7);
    EXPECT_TRUE(marked[std::size_t(a.phase)][std::size_t(index(a.ee))]);
  }
  for (Index s = 0; s < seq.size(); ++s)
    for (EndEffector e : ee::all)
      EXPECT_EQ(marked[std::size_t(s)][std::size_t(index(e))],
                where[std::size_t(s)][std::size_t(index(e))] || expected.count({s, int(index(e))}) > 0);
  EXPECT_EQ(ocp::mark_floor_violations(p, w, marked, added, 8), 0);  // all marked now
}

ocp::PlanRequest coarse_request(const test::Experiment& e) {
  ocp::PlanRequest req;
  req.scenario_path = test::source_path(std::string("examples/scenarios/") + e.scenario);
  req.data_dir = test::source_path("data");
  req.ocp.dt = 0.2;
  return req;
}

// Experiment 1: no node goes below its floor, so the adaptive solve adds no row and is the solve
// without floor, iterate for iterate.
TEST(AdaptiveFloor, WithNothingBelowItIsTheSolveWithoutFloor) {
  ocp::PlanRequest req = coarse_request(test::kExperiments[0]);
  ocp::Plan floored = ocp::prepare_plan(req);
  ocp::solve_plan(floored);
  req.log_density_floor = std::numeric_limits<double>::quiet_NaN();
  ocp::Plan plain = ocp::prepare_plan(req);
  ocp::solve_plan(plain);
  ASSERT_EQ(floored.result.status, SolveStatus::Converged);
  EXPECT_TRUE(floored.floor_log.added.empty());
  EXPECT_GT(floored.floor_log.check_iteration, 0);
  EXPECT_EQ(floored.floor_log.restarts, 0);
  EXPECT_EQ(floored.result.stats.iterations, plain.result.stats.iterations);
  EXPECT_EQ(floored.result.objective, plain.result.objective);
  EXPECT_EQ(floored.result.w, plain.result.w);
}

// Experiment 2: without the floor some right-hand nodes lie below its 5th percentile; the adaptive
// solve adds the hand's rows in their phases, warm-starts once, and ends with every contact node at or
// above its floor, the iterations of both solves counted.
TEST(AdaptiveFloor, HoldsTheFloorWhereThePlanWithoutItDoesNot) {
  ocp::PlanRequest req = coarse_request(handrail_hrp2());
  req.log_density_floor = std::numeric_limits<double>::quiet_NaN();
  ocp::Plan plain = ocp::prepare_plan(req);
  ocp::solve_plan(plain);
  req.log_density_floor = 5;
  ocp::Plan plan = ocp::prepare_plan(req);
  ocp::solve_plan(plan);
  ASSERT_EQ(plain.result.status, SolveStatus::Converged);
  ASSERT_EQ(plan.result.status, SolveStatus::Converged);
  ASSERT_FALSE(plan.floor_log.added.empty());
  EXPECT_EQ(plan.floor_log.nodes_below, 0);
  const auto& st = plan.result.stats;  // the statistics of both solves, the times too
  EXPECT_GE(st.time_total, st.time_evaluations + st.time_linear_algebra);
  EXPECT_LE(st.time_total, plan.times.solve + 1e-3);
  EXPECT_GE(plan.floor_log.restarts, 1);
  EXPECT_GT(plan.result.stats.iterations, plan.solver->iteration());  // the first solve's are counted too
  std::set<std::pair<Index, int>> added;
  for (const auto& a : plan.floor_log.added) {
    EXPECT_GT(a.nodes_below, 0);
    added.insert({a.phase, int(index(a.ee))});
  }
  int below_plain = 0, checked = 0, in_added_phases = 0;
  const auto& nodes = plan.trajectory.nodes;
  for (std::size_t n = 0; n + 1 < nodes.size(); ++n) {
    const Index phase = plan.problem->grid().interval(Index(n)).phase;
    for (std::size_t i = 0; i < nodes[n].contacts.size(); ++i) {
      const auto& ct = nodes[n].contacts[i];
      const auto& file = *plan.gmm[std::size_t(index(ct.ee))];
      GmmData<double, 3> d(file.model);
      const double tau = log_density_at_percentile(file.info, 5);
      const auto lp = [&](const Vec3d& c) {
        return log_pdf(file.model, d, Vec3d(ct.placement.R.transpose() * (c - ct.placement.p)));
      };
      EXPECT_GE(lp(nodes[n].x.head<3>()), tau - 1e-7) << to_string(ct.ee) << " at t = " << nodes[n].t;
      below_plain += lp(plain.trajectory.nodes[n].x.head<3>()) < tau;
      if (added.count({phase, int(index(ct.ee))})) ++in_added_phases;
      ++checked;
    }
  }
  EXPECT_GT(below_plain, 0);  // the floor was needed
  EXPECT_GT(in_added_phases, 0);
  EXPECT_LT(in_added_phases, checked);  // and added in some phases only
  EXPECT_GT(checked, 100);
}

// After convergence (the check at check_mu never reached, as with check_mu below the barrier's
// floor): without a round left the nodes below are counted, not fixed; with one, the rows are added
// where they are, the solver warm-started at restart_mu, and none is left below.
TEST(AdaptiveFloor, AfterConvergenceARoundAddsTheRowsWhereNodesAreBelow) {
  ocp::PlanRequest req = coarse_request(handrail_hrp2());
  req.floor.check_mu = 1e-300;
  req.floor.max_rounds = 0;
  ocp::Plan none_left = ocp::prepare_plan(req);
  ocp::solve_plan(none_left);
  ASSERT_EQ(none_left.result.status, SolveStatus::Converged);
  EXPECT_EQ(none_left.floor_log.check_iteration, -1);
  EXPECT_EQ(none_left.floor_log.restarts, 0);
  EXPECT_GT(none_left.floor_log.nodes_below, 0);
  req.floor.max_rounds = 1;
  ocp::Plan one = ocp::prepare_plan(req);
  ocp::solve_plan(one);
  ASSERT_EQ(one.result.status, SolveStatus::Converged);
  EXPECT_EQ(one.floor_log.restarts, 1);
  EXPECT_EQ(one.floor_log.nodes_below, 0);
  ASSERT_FALSE(one.floor_log.added.empty());
  int below = 0;
  for (const auto& a : one.floor_log.added) {
    EXPECT_EQ(a.iteration, none_left.result.stats.iterations);  // added at the first convergence
    below += a.nodes_below;
  }
  EXPECT_EQ(below, none_left.floor_log.nodes_below);
  EXPECT_GT(one.result.stats.iterations, none_left.result.stats.iterations);
  const auto& st = one.result.stats;  // both solves' times, each counted once
  EXPECT_GE(st.time_total, st.time_evaluations + st.time_linear_algebra);
  EXPECT_LE(st.time_total, one.times.solve + 1e-3);
}

// The solver's iteration limit bounds the whole adaptive solve, not each of its solves: with a limit
// a few iterations past the check, the warm start gets what is left and the solve stops there.
TEST(AdaptiveFloor, TheIterationLimitBoundsTheWholeSolve) {
  ocp::PlanRequest req = coarse_request(handrail_hrp2());
  ocp::Plan full = ocp::prepare_plan(req);
  ocp::solve_plan(full);
  ASSERT_EQ(full.result.status, SolveStatus::Converged);
  ASSERT_EQ(full.floor_log.restarts, 1);
  const int limit = full.floor_log.check_iteration + 3;
  ASSERT_LT(limit, full.result.stats.iterations);
  req.sqp.max_iterations = limit;
  ocp::Plan plan = ocp::prepare_plan(req);
  ocp::solve_plan(plan);
  EXPECT_EQ(plan.result.status, SolveStatus::IterationLimit);
  EXPECT_EQ(plan.floor_log.restarts, 1);
  EXPECT_EQ(plan.result.stats.iterations, limit);
}

}  // namespace
}  // namespace proxima

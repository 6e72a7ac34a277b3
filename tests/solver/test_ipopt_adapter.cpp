// Cross-check of SqpSolver against IPOPT through the same Nlp (built only when IPOPT is found).
#include <gtest/gtest.h>

#include <cmath>

#include "proxima/solver/ipopt_adapter.hpp"
#include "proxima/solver/sqp.hpp"
#include "test_problems.hpp"

namespace proxima {
namespace {

using solver::Vec;

TEST(IpoptAdapter, BothSolversAgreeOnTheHockSchittkowskiSet) {
  for (const test::DenseProblem& p : test::hock_schittkowski_set()) {
    test::DenseNlp nlp(p);
    const solver::IpoptResult ip = solver::solve_with_ipopt(nlp);
    ASSERT_EQ(ip.status, SolveStatus::Converged) << p.name << " (IPOPT status " << ip.ipopt_status << ")";
    solver::SqpSolver sqp(nlp);
    const solver::SqpResult r = sqp.solve();
    ASSERT_EQ(r.status, SolveStatus::Converged) << p.name;
    const double fs = std::max(1.0, std::fabs(p.f_star));
    EXPECT_NEAR(ip.objective, p.f_star, 1e-6 * fs) << p.name;
    EXPECT_NEAR(r.objective, ip.objective, 1e-7 * fs) << p.name;
    // degenerate problems (p.x_tol > 1e-6, see test_problems.hpp) get proportionally looser tolerances
    const double loose = p.x_tol / 1e-6;
    EXPECT_LT((r.w - ip.w).lpNorm<Eigen::Infinity>(), 1e-5 * loose) << p.name;
    // multipliers in the same convention (L = f + y^T c + y_ineq^T g, bound multipliers >= 0)
    if (p.me) {
      EXPECT_LT((r.y_eq - ip.y_eq).lpNorm<Eigen::Infinity>(),
                1e-4 * loose * (1 + ip.y_eq.lpNorm<Eigen::Infinity>()))
          << p.name;
    }
    if (p.mi) {
      EXPECT_LT((r.y_ineq - ip.y_ineq).lpNorm<Eigen::Infinity>(),
                1e-4 * loose * (1 + ip.y_ineq.lpNorm<Eigen::Infinity>()))
          << p.name;
    }
    std::printf("%-5s sqp %3d iterations, ipopt %3d iterations, |f_sqp - f_ipopt| = %.2e\n", p.name.c_str(),
                r.stats.iterations, ip.iterations, std::fabs(r.objective - ip.objective));
  }
}

// IPOPT's new_x reaches Nlp::new_point: every evaluation is at the last signalled point.
TEST(IpoptAdapter, ForwardsNewXAsTheNewPointSignal) {
  for (const test::DenseProblem& p : test::hock_schittkowski_set()) {
    test::DenseNlp inner(p);
    test::SignalCheckingNlp nlp(inner);
    const solver::IpoptResult ip = solver::solve_with_ipopt(nlp);
    EXPECT_EQ(ip.status, SolveStatus::Converged) << p.name;
    EXPECT_EQ(nlp.off_point, 0) << p.name;
    EXPECT_GT(nlp.signals, ip.iterations) << p.name;
    EXPECT_LT(nlp.signals, nlp.evaluations) << p.name;
  }
}

TEST(IpoptAdapter, SparseMultipleShootingNonConvexAndInfeasibleProblems) {
  test::LqOcp ocp(30, 9, 24, 2, 0.25, -0.1);
  const solver::IpoptResult ip = solver::solve_with_ipopt(ocp, {}, Vec::Zero(ocp.dims().n));
  ASSERT_EQ(ip.status, SolveStatus::Converged);
  solver::SqpSolver sqp(ocp);
  const solver::SqpResult r = sqp.solve(Vec::Zero(ocp.dims().n));
  ASSERT_EQ(r.status, SolveStatus::Converged);
  EXPECT_NEAR(r.objective, ip.objective, 1e-7 * std::max(1.0, std::fabs(ip.objective)));
  EXPECT_LT((r.w - ip.w).lpNorm<Eigen::Infinity>(), 1e-5);
  // the iteration history: one entry per iterate, 0 to iterations, on the clock of time_total, ending
  // at the returned optimum
  ASSERT_EQ(ip.history.size(), std::size_t(ip.iterations) + 1);
  for (std::size_t k = 0; k < ip.history.size(); ++k) {
    EXPECT_EQ(ip.history[k].iter, int(k));
    EXPECT_FALSE(ip.history[k].restoration);
    EXPECT_GT(ip.history[k].mu, 0.0);
    if (k > 0) {
      EXPECT_GE(ip.history[k].time, ip.history[k - 1].time);
    }
  }
  EXPECT_LE(ip.history.back().time, ip.time_total);
  EXPECT_NEAR(ip.history.back().objective, ip.objective, 1e-12 * std::max(1.0, std::fabs(ip.objective)));
  EXPECT_LE(ip.history.back().inf_pr, 1e-8);
  EXPECT_LE(ip.history.back().inf_du, 1e-6);
  EXPECT_GT(ip.history.front().inf_pr, 1e-3);  // x = 0 violates the initial-state constraint
  test::PendulumOcp pend(150, 15.0, 0.35);     // non-convex
  const Vec z = Vec::Zero(pend.dims().n);
  const solver::IpoptResult ipp = solver::solve_with_ipopt(pend, {}, z);
  ASSERT_EQ(ipp.status, SolveStatus::Converged);
  solver::SqpSolver sqpp(pend);
  const solver::SqpResult rp = sqpp.solve(z);
  ASSERT_EQ(rp.status, SolveStatus::Converged);
  EXPECT_NEAR(rp.objective, ipp.objective, 1e-7 * std::max(1.0, std::fabs(ipp.objective)));
  EXPECT_LT((rp.w - ipp.w).lpNorm<Eigen::Infinity>(), 1e-5);
  // both solvers report the infeasible problem infeasible
  test::DenseNlp inf(test::infeasible_circle());
  EXPECT_EQ(solver::solve_with_ipopt(inf).status, SolveStatus::Infeasible);
  solver::SqpSolver sqpi(inf);
  EXPECT_EQ(sqpi.solve().status, SolveStatus::Infeasible);
}

}  // namespace
}  // namespace proxima

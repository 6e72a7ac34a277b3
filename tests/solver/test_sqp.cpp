#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "proxima/solver/derivative_check.hpp"
#include "proxima/solver/sqp.hpp"
#include "test_problems.hpp"

namespace proxima {
namespace {

using solver::SqpOptions;
using solver::SqpResult;
using solver::SqpSolver;
using test::DenseNlp;

class HockSchittkowski : public ::testing::TestWithParam<int> {};

TEST_P(HockSchittkowski, ReachesPublishedOptimumFromStandardStart) {
  const test::DenseProblem p = test::hock_schittkowski_set()[std::size_t(GetParam())];
  DenseNlp nlp(p);
  SqpOptions opt;
  opt.print_level = std::getenv("PROXIMA_SQP_LOG") ? 1 : 0;
  SqpSolver solver(nlp, opt);
  const SqpResult r = solver.solve();
  ASSERT_EQ(r.status, SolveStatus::Converged) << p.name;
  EXPECT_NEAR(r.objective, p.f_star, 1e-6 * std::max(1.0, std::fabs(p.f_star))) << p.name;
  if (p.x_star.size()) {
    EXPECT_LT((r.w - p.x_star).lpNorm<Eigen::Infinity>(), p.x_tol) << p.name << "\n" << r.w.transpose();
  }
  std::printf("%-5s iterations %3d (restoration %d), f = %.10f\n", p.name.c_str(), r.stats.iterations,
              r.stats.restoration_iterations, r.objective);
}

// HS16 has a second KKT point, the local minimiser (-0.5, sqrt(1/2)) with f = 2.25 + 100 (sqrt(1/2) -
// 1/4)^2 = 23.1447 (x1 on its lower bound, x1 + x2^2 >= 0 active). From the standard start (-2, 1),
// with the gradient-based scaling computed there (as IPOPT does, not at the start pushed into the
// bounds), the solver reaches the published optimum (0.5, 0.25), f = 0.25, as IPOPT 3.11 does; and from
// a start in that optimum's basin too.
TEST(HockSchittkowski16, StandardStartAndBasinReachThePublishedOptimum) {
  DenseNlp nlp(test::hs016());
  SqpSolver solver(nlp);
  for (const Eigen::VectorXd& x0 : {nlp.problem().x0, test::vec({0.3, 0.3})}) {
    const SqpResult r = solver.solve(x0);
    ASSERT_EQ(r.status, SolveStatus::Converged) << x0.transpose();
    EXPECT_NEAR(r.objective, 0.25, 1e-6) << x0.transpose();
    EXPECT_LT((r.w - test::vec({0.5, 0.25})).lpNorm<Eigen::Infinity>(), 1e-6) << r.w.transpose();
  }
}

// Robustness: every problem of the set from 10 random starting points around the standard one
// (each coordinate moved by up to max(1, |x0_i|)). Non-convex problems may end at another local
// solution; what is asserted is that every solve ends at a KKT point (status Converged).
TEST(HockSchittkowskiRobustness, RandomStartingPointsAllConverge) {
  Rng rng(5);
  int runs = 0, at_published = 0;
  for (const test::DenseProblem& p : test::hock_schittkowski_set()) {
    DenseNlp nlp(p);
    SqpSolver solver(nlp);
    for (int t = 0; t < 10; ++t) {
      solver::Vec x0 = p.x0;
      for (Eigen::Index i = 0; i < x0.size(); ++i)
        x0(i) += rng.uniform(-1, 1) * std::max(1.0, std::fabs(x0(i)));
      const SqpResult r = solver.solve(x0);
      EXPECT_EQ(r.status, SolveStatus::Converged) << p.name << " from " << x0.transpose();
      ++runs;
      at_published += std::fabs(r.objective - p.f_star) <= 1e-6 * std::max(1.0, std::fabs(p.f_star));
    }
  }
  std::printf("random starts: %d solves, %d at the published optimum\n", runs, at_published);
  EXPECT_GT(at_published, runs * 9 / 10);
}

// A start from which the line search fails and the restoration reaches a feasible point that the filter
// rejects (higher phi): the filter is restarted and the solve converges (it used to stop "infeasible").
TEST(SqpRestoration, FeasiblePointRejectedByTheFilterIsNotInfeasibility) {
  DenseNlp nlp(test::hs027());
  SqpSolver solver(nlp);
  const SqpResult r = solver.solve(test::vec({2.4148347743688769, 2.5975529358847678, 0.46722818917094644}));
  ASSERT_EQ(r.status, SolveStatus::Converged);
  EXPECT_GT(r.stats.restoration_iterations, 0);
  EXPECT_NEAR(r.objective, 0.04, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Set, HockSchittkowski,
                         ::testing::Range(0, int(test::hock_schittkowski_set().size())),
                         [](const ::testing::TestParamInfo<int>& info) {
                           return test::hock_schittkowski_set()[std::size_t(info.param)].name;
                         });

}  // namespace
}  // namespace proxima

namespace proxima {
namespace {

using solver::Vec;
using test::Mat;

// --------------------------------------------------------------------------------------------------
// Random sparse convex QPs
// --------------------------------------------------------------------------------------------------

TEST(SqpQp, EqualityConstrainedQpMatchesDenseKktSolve) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    Rng rng(seed);
    const Eigen::Index n = 40, m = 12;
    test::SpMat M = test::random_sparse(n, n, 2, rng);
    test::SpMat I(n, n);
    I.setIdentity();
    test::SpMat P = test::SpMat(M.transpose() * M) + 0.1 * I;
    test::SpMat A = test::random_sparse(m, n, 1, rng);
    for (Eigen::Index r = 0; r < m; ++r) A.coeffRef(r, r) += 1.0;  // full row rank
    Vec q(n), b(m);
    for (Eigen::Index i = 0; i < n; ++i) q(i) = rng.normal();
    for (Eigen::Index i = 0; i < m; ++i) b(i) = rng.normal();
    // independent dense solution
    Mat K = Mat::Zero(n + m, n + m);
    K.topLeftCorner(n, n) = Mat(P);
    K.topRightCorner(n, m) = Mat(A).transpose();
    K.bottomLeftCorner(m, n) = Mat(A);
    Vec rhs(n + m);
    rhs << -q, b;
    const Vec sol = K.fullPivLu().solve(rhs);
    test::QpNlp qp(P, q, A, b, test::SpMat(0, n), Vec(0), test::inf_vec(int(n), -1),
                   test::inf_vec(int(n), 1));
    SqpSolver solver(qp);
    const SqpResult r = solver.solve(Vec::Zero(n));
    ASSERT_EQ(r.status, SolveStatus::Converged) << "seed " << seed;
    // to 8 digits of the solution's size (one Newton step: the linear solve's rounding, which differs
    // between compilers: clang 14's -O1 gave 1.09e-8 on seed 4)
    const double scale = std::max(1.0, sol.head(n).lpNorm<Eigen::Infinity>());
    EXPECT_LT((r.w - sol.head(n)).lpNorm<Eigen::Infinity>(), 1e-8 * scale) << "seed " << seed;
    EXPECT_LT((r.y_eq - sol.tail(m)).lpNorm<Eigen::Infinity>(), 1e-6) << "seed " << seed;
    EXPECT_LE(r.stats.iterations, 2) << "a QP without inequalities is one Newton step";
  }
}

TEST(SqpQp, InequalityQpWithPlantedSolution) {
  // KKT point planted: x*, active set, multipliers; q, b, h, bounds derived from it.
  for (std::uint64_t seed = 11; seed <= 16; ++seed) {
    Rng rng(seed);
    const Eigen::Index n = 50, m = 10, mi = 20;
    test::SpMat M = test::random_sparse(n, n, 2, rng);
    test::SpMat I(n, n);
    I.setIdentity();
    test::SpMat P = test::SpMat(M.transpose() * M) + 0.05 * I;
    test::SpMat A = test::random_sparse(m, n, 1, rng);
    for (Eigen::Index r = 0; r < m; ++r) A.coeffRef(r, r) += 1.0;
    test::SpMat G = test::random_sparse(mi, n, 1, rng);
    for (Eigen::Index r = 0; r < mi; ++r) G.coeffRef(r, m + r) += 1.0;
    Vec xs(n), ye(m), yi = Vec::Zero(mi), zl = Vec::Zero(n), zu = Vec::Zero(n);
    for (Eigen::Index i = 0; i < n; ++i) xs(i) = rng.uniform(-1, 1);
    for (Eigen::Index i = 0; i < m; ++i) ye(i) = rng.normal();
    Vec h = G * xs;
    for (Eigen::Index j = 0; j < mi; ++j) {
      if (j % 2 == 0)
        yi(j) = -rng.uniform(0.5, 2.0);  // active: g = 0, multiplier < 0 (convention of L = f + y^T g)
      else
        h(j) -= rng.uniform(0.5, 2.0);  // inactive
    }
    Vec lo = test::inf_vec(int(n), -1), hi = test::inf_vec(int(n), 1);
    for (Eigen::Index i = n - 6; i < n; ++i) {  // three active lower and three active upper bounds
      if (i % 2 == 0) {
        lo(i) = xs(i);
        zl(i) = rng.uniform(0.5, 2.0);
        hi(i) = xs(i) + 5;
      } else {
        hi(i) = xs(i);
        zu(i) = rng.uniform(0.5, 2.0);
      }
    }
    const Vec q = -(P * xs) - A.transpose() * ye - G.transpose() * yi + zl - zu;
    const Vec b = A * xs;
    test::QpNlp qp(P, q, A, b, G, h, lo, hi);
    SqpSolver solver(qp);
    const SqpResult r = solver.solve(Vec::Zero(n));
    ASSERT_EQ(r.status, SolveStatus::Converged) << "seed " << seed;
    EXPECT_LT((r.w - xs).lpNorm<Eigen::Infinity>(), 1e-6) << "seed " << seed;
    EXPECT_LT((r.y_eq - ye).lpNorm<Eigen::Infinity>(), 1e-5) << "seed " << seed;
    EXPECT_LT((r.y_ineq - yi).lpNorm<Eigen::Infinity>(), 1e-5) << "seed " << seed;
    EXPECT_LT((r.z_lower - zl).lpNorm<Eigen::Infinity>(), 1e-5) << "seed " << seed;
    EXPECT_LT((r.z_upper - zu).lpNorm<Eigen::Infinity>(), 1e-5) << "seed " << seed;
  }
}

TEST(SqpQp, LinearProgramWithoutHessian) {
  // min -x1 - x2  s.t.  x1 + 2 x2 <= 4,  3 x1 + x2 <= 6,  x >= 0: the vertex (1.6, 1.2), f = -2.8
  test::SpMat P(2, 2), A(0, 2), G(2, 2);
  G.insert(0, 0) = -1;
  G.insert(0, 1) = -2;
  G.insert(1, 0) = -3;
  G.insert(1, 1) = -1;
  test::QpNlp lp(P, test::vec({-1, -1}), A, Vec(0), G, test::vec({-4, -6}), Vec::Zero(2),
                 test::inf_vec(2, 1));
  SqpSolver solver(lp);
  const SqpResult r = solver.solve(Vec::Zero(2));
  ASSERT_EQ(r.status, SolveStatus::Converged);
  EXPECT_LT((r.w - test::vec({1.6, 1.2})).lpNorm<Eigen::Infinity>(), 1e-7);
  EXPECT_NEAR(r.objective, -2.8, 1e-7);
  // multipliers of g = G x - h >= 0 (convention y <= 0): -y solves G^T (-y) = -q, i.e. (0.4, 0.2)
  EXPECT_LT((r.y_ineq - test::vec({-0.4, -0.2})).lpNorm<Eigen::Infinity>(), 1e-6);
}

// --------------------------------------------------------------------------------------------------
// Linear-quadratic optimal control against the Riccati recursion
// --------------------------------------------------------------------------------------------------

SqpOptions with_elimination(bool eliminate) {
  SqpOptions opt;
  opt.kkt.eliminate_controls = eliminate;
  return opt;
}

TEST(SqpLqr, MatchesRiccatiSolution) {
  const int N = 30, nx = 4, nu = 2;
  test::LqOcp ocp(N, nx, nu, 7);
  // backward Riccati recursion, then forward rollout
  std::vector<Mat> Pk(N + 1), Kk(N);
  Pk[N] = ocp.Qf();
  for (int k = N - 1; k >= 0; --k) {
    const Mat& Pn = Pk[std::size_t(k + 1)];
    Kk[std::size_t(k)] =
        (ocp.R() + ocp.B().transpose() * Pn * ocp.B()).ldlt().solve(ocp.B().transpose() * Pn * ocp.A());
    Pk[std::size_t(k)] = ocp.Q() + ocp.A().transpose() * Pn * (ocp.A() - ocp.B() * Kk[std::size_t(k)]);
  }
  const auto& L = ocp.layout();
  Vec w(L.num_variables());
  Vec x = ocp.xbar();
  for (int k = 0; k < N; ++k) {
    const Vec u = -Kk[std::size_t(k)] * x;
    w.segment(L.x_offset(k), nx) = x;
    w.segment(L.u_offset(k), nu) = u;
    x = ocp.A() * x + ocp.B() * u;
  }
  w.segment(L.x_offset(N), nx) = x;
  for (bool eliminate : {true, false}) {  // the condensed path (default) and the full KKT
    SqpSolver solver(ocp, with_elimination(eliminate));
    EXPECT_EQ(solver.kkt().info().natural.available, true);
    EXPECT_EQ(solver.kkt().eliminates(), eliminate);
    if (eliminate) {
      EXPECT_EQ(solver.kkt().info().eliminated_blocks, N);
    }
    const SqpResult r = solver.solve(Vec::Zero(L.num_variables()));
    ASSERT_EQ(r.status, SolveStatus::Converged) << "eliminate " << eliminate;
    EXPECT_LT((r.w - w).lpNorm<Eigen::Infinity>(), 1e-8) << "eliminate " << eliminate;
    // multiplier of the defect x_{k+1} - A x_k - B u_k = 0 is -P_{k+1} x_{k+1}
    for (int k = 0; k < N; ++k) {
      const Vec lam = r.y_eq.segment(nx * (k + 1), nx);
      const Vec expect = -Pk[std::size_t(k + 1)] * w.segment(L.x_offset(k + 1), nx);
      EXPECT_LT((lam - expect).lpNorm<Eigen::Infinity>(), 1e-6) << "k = " << k << ", eliminate " << eliminate;
    }
  }
}

TEST(SqpLqr, BoundsAndStateInequalitiesAreSatisfiedAtTheSolution) {
  const int N = 25, nx = 3, nu = 2;
  test::LqOcp ocp(N, nx, nu, 3, 0.3, -0.05);
  SqpResult ref;
  for (bool eliminate : {true, false}) {
    SqpSolver solver(ocp, with_elimination(eliminate));
    EXPECT_EQ(solver.kkt().eliminates(), eliminate);
    const SqpResult r = solver.solve(Vec::Zero(ocp.layout().num_variables()));
    ASSERT_EQ(r.status, SolveStatus::Converged);
    const auto& L = ocp.layout();
    int active = 0;
    for (int k = 0; k < N; ++k) {
      const Vec u = r.w.segment(L.u_offset(k), nu);
      EXPECT_LE(u.lpNorm<Eigen::Infinity>(), 0.3 + 1e-7);
      active += (u.array().abs() > 0.3 - 1e-6).count();
      EXPECT_GE(r.w(L.x_offset(k + 1)), -0.05 - 1e-7);
    }
    EXPECT_GT(active, 0) << "the bounds should bind for this instance";
    EXPECT_LE(r.primal_infeasibility, 1e-8);
    if (eliminate) {
      ref = r;
    } else {  // a convex QP: both paths reach the same solution and multipliers
      EXPECT_LT((r.w - ref.w).lpNorm<Eigen::Infinity>(), 1e-7);
      EXPECT_LT((r.y_eq - ref.y_eq).lpNorm<Eigen::Infinity>(),
                1e-6 * (1 + ref.y_eq.lpNorm<Eigen::Infinity>()));
      EXPECT_LT((r.z_upper - ref.z_upper).lpNorm<Eigen::Infinity>(),
                1e-6 * (1 + ref.z_upper.lpNorm<Eigen::Infinity>()));
    }
  }
}

TEST(SqpPendulum, NonConvexSwingUpConvergesWithInertiaCorrection) {
  // 150 Euler intervals of 0.1 s, torque <= 0.35 (gravity torque 1): the swing-up needs several swings
  // (the optimal torque stays below the bound, max 0.28; IPOPT finds the same optimum, see
  // test_ipopt_adapter)
  test::PendulumOcp ocp(150, 15.0, 0.35);
  for (bool eliminate : {true, false}) {
    SqpSolver solver(ocp, with_elimination(eliminate));
    EXPECT_EQ(solver.kkt().info().chosen, solver::Ordering::Natural);  // banded stage ordering
    EXPECT_EQ(solver.kkt().eliminates(), eliminate);
    const SqpResult r = solver.solve(Vec::Zero(ocp.dims().n));
    ASSERT_EQ(r.status, SolveStatus::Converged) << "eliminate " << eliminate;
    EXPECT_GT(r.stats.inertia_corrections, 0) << "the indefinite Hessian should need convexification";
    EXPECT_LE(r.primal_infeasibility, 1e-8);  // includes x_N = (pi, 0)
    const auto& L = ocp.layout();
    EXPECT_NEAR(r.w(L.x_offset(150)), kPi, 1e-8);
    double umax = 0;
    for (int k = 0; k < 150; ++k) umax = std::max(umax, std::fabs(r.w(L.u_offset(k))));
    EXPECT_LE(umax, 0.35 + 1e-7);
    std::printf("pendulum, eliminate %d: %d iterations, %d inertia corrections, f = %.10f\n", int(eliminate),
                r.stats.iterations, r.stats.inertia_corrections, r.objective);
  }
}

/// Stationarity of the Lagrangian, computed from the callbacks and dense Jacobians (independently of
/// the solver): |grad f + J_c^T y_eq + J_g^T y_ineq - z_L + z_U|_inf.
double stationarity(solver::Nlp& nlp, const SqpResult& r) {
  const solver::NlpDims d = nlp.dims();
  solver::SparsityPattern pc, pg;
  nlp.jacobian_eq_pattern(pc);
  nlp.jacobian_ineq_pattern(pg);
  Vec g(d.n), vc(pc.nnz()), vg(pg.nnz());
  nlp.gradient(r.w, g);
  nlp.jacobian_eq(r.w, vc);
  nlp.jacobian_ineq(r.w, vg);
  const Vec grad_l = g + solver::dense_from_pattern(pc, vc, false).transpose() * r.y_eq +
                     solver::dense_from_pattern(pg, vg, false).transpose() * r.y_ineq - r.z_lower + r.z_upper;
  return grad_l.lpNorm<Eigen::Infinity>();
}

TEST(SqpCondensed, ControlsCoupledBeyondTheirStageGiveTheFullKktSolution) {
  // cross cost u^T S x, inequality rows on x_k(0) + u_k(0), a terminal row on the last control, bounds
  test::CoupledOcp ocp(40, 4, 3, 21);
  SqpSolver condensed(ocp), full(ocp, with_elimination(false));
  ASSERT_TRUE(condensed.kkt().eliminates());
  EXPECT_EQ(condensed.kkt().info().eliminated_blocks, 40);
  const SqpResult rc = condensed.solve(Vec::Zero(ocp.dims().n));
  const SqpResult rf = full.solve(Vec::Zero(ocp.dims().n));
  ASSERT_EQ(rc.status, SolveStatus::Converged);
  ASSERT_EQ(rf.status, SolveStatus::Converged);
  EXPECT_LT(std::fabs(rc.objective - rf.objective), 1e-9 * (1 + std::fabs(rf.objective)));
  EXPECT_LT((rc.w - rf.w).lpNorm<Eigen::Infinity>(), 1e-7);
  EXPECT_LT((rc.y_eq - rf.y_eq).lpNorm<Eigen::Infinity>(), 1e-6 * (1 + rf.y_eq.lpNorm<Eigen::Infinity>()));
  EXPECT_LT((rc.y_ineq - rf.y_ineq).lpNorm<Eigen::Infinity>(),
            1e-6 * (1 + rf.y_ineq.lpNorm<Eigen::Infinity>()));
  EXPECT_LT(stationarity(ocp, rc), 1e-6);
  int active = 0;  // the mixed rows bind somewhere: they are exercised
  for (Eigen::Index k = 0; k < 39; ++k) active += rc.y_ineq(k) < -1e-6;
  EXPECT_GT(active, 0);
  EXPECT_EQ(rc.stats.iterations, rf.stats.iterations);  // the same steps up to rounding
}

TEST(SqpCondensed, NonConvexControlBlocksFallBackAndTakeTheFullPathsSteps) {
  // R - beta I = -2 I: control blocks are indefinite until the barrier terms of the bounds or delta_w
  // make them definite; at such factorisations all of K is factorised (the default fallback), so the
  // iterates are the full path's
  const int N = 30, nu = 2;
  test::CoupledOcp ocp(N, 3, nu, 17, 3.0, 0.5);
  SqpSolver solver(ocp);
  ASSERT_TRUE(solver.kkt().eliminates());
  const SqpResult r = solver.solve(Vec::Zero(ocp.dims().n));
  ASSERT_EQ(r.status, SolveStatus::Converged);
  EXPECT_GT(r.stats.inertia_corrections, 0);
  EXPECT_GT(r.stats.full_factorizations, 0);
  EXPECT_LT(r.stats.full_factorizations, r.stats.factorizations);
  EXPECT_LE(r.primal_infeasibility, 1e-8);
  EXPECT_LT(stationarity(ocp, r), 1e-6);
  // a local minimiser of a concave control cost: most controls on a bound
  const auto& L = ocp.layout();
  int on_bound = 0;
  for (int k = 0; k < N; ++k)
    for (int i = 0; i < nu; ++i) on_bound += std::fabs(std::fabs(r.w(L.u_offset(k) + i)) - 0.5) < 1e-6;
  EXPECT_GT(on_bound, N);
  SqpSolver full(ocp, with_elimination(false));
  const SqpResult rf = full.solve(Vec::Zero(ocp.dims().n));
  ASSERT_EQ(rf.status, SolveStatus::Converged);
  EXPECT_EQ(r.stats.iterations, rf.stats.iterations);
  EXPECT_EQ(r.stats.inertia_corrections, rf.stats.inertia_corrections);
  EXPECT_LT((r.w - rf.w).lpNorm<Eigen::Infinity>(), 1e-7);
  EXPECT_LT(std::fabs(r.objective - rf.objective), 1e-9 * (1 + std::fabs(rf.objective)));
}

TEST(SqpCondensed, FallbackTakesTheFullPathsIteratesAcrossNonConvexInstances) {
  // the three policies for indefinite control blocks over concave control costs (1 - beta)/2 |u|^2
  // and two bounds: the signed factorisation of the blocks (default) and the fallback to the full
  // factorisation both reproduce the full path; the delta_w policy may convexify more (docs/solver.md
  // quotes the printed counts)
  for (double beta : {1.2, 1.5, 2.0, 3.0})
    for (double umax : {0.5, 1.0}) {
      test::CoupledOcp ocp(30, 3, 2, 17, beta, umax);
      SqpOptions raise, fall_back;
      raise.kkt.full_factorization_fallback = false;
      raise.kkt.signed_block_pivot_tol = -1;
      fall_back.kkt.signed_block_pivot_tol = -1;
      SqpSolver signed_blocks(ocp), fallback(ocp, fall_back), no_fallback(ocp, raise),
          full(ocp, with_elimination(false));
      const SqpResult rf = full.solve(Vec::Zero(ocp.dims().n));
      const SqpResult rs = signed_blocks.solve(Vec::Zero(ocp.dims().n));
      const SqpResult rb = fallback.solve(Vec::Zero(ocp.dims().n));
      const SqpResult rr = no_fallback.solve(Vec::Zero(ocp.dims().n));
      ASSERT_EQ(rf.status, SolveStatus::Converged) << "beta " << beta << " umax " << umax;
      EXPECT_EQ(rb.status, SolveStatus::Converged);
      EXPECT_EQ(rb.stats.iterations, rf.stats.iterations) << "beta " << beta << " umax " << umax;
      EXPECT_LT((rb.w - rf.w).lpNorm<Eigen::Infinity>(), 1e-7);
      EXPECT_GT(rb.stats.full_factorizations, 0);
      EXPECT_EQ(rs.status, SolveStatus::Converged);
      EXPECT_EQ(rs.stats.iterations, rf.stats.iterations) << "beta " << beta << " umax " << umax;
      EXPECT_LT((rs.w - rf.w).lpNorm<Eigen::Infinity>(), 1e-7);
      EXPECT_LT(rs.stats.full_factorizations, rb.stats.full_factorizations);
      EXPECT_TRUE(rr.status == SolveStatus::Converged || rr.status == SolveStatus::Acceptable);
      EXPECT_GE(rr.stats.iterations, rf.stats.iterations);
      std::printf(
          "beta %.1f umax %.1f: full path %d iterations, signed blocks %d (%d full factorisations), "
          "fallback %d (%d full factorisations of %d), delta_w policy %d (%s)\n",
          beta, umax, rf.stats.iterations, rs.stats.iterations, rs.stats.full_factorizations,
          rb.stats.iterations, rb.stats.full_factorizations, rb.stats.factorizations, rr.stats.iterations,
          to_string(rr.status));
    }
}

TEST(SqpCondensed, NonConvexControlBlocksWithoutFallbackAreConvexifiedByDeltaW) {
  // full_factorization_fallback = false: an indefinite block raises delta_w (more than the full path
  // needs, hence more iterations), and the solve still converges to a KKT point
  const int N = 30;
  test::CoupledOcp ocp(N, 3, 2, 17, 1.5, 0.5);
  SqpOptions opt;
  opt.kkt.full_factorization_fallback = false;
  opt.kkt.signed_block_pivot_tol = -1;
  SqpSolver solver(ocp, opt);
  ASSERT_TRUE(solver.kkt().eliminates());
  const SqpResult r = solver.solve(Vec::Zero(ocp.dims().n));
  ASSERT_EQ(r.status, SolveStatus::Converged);
  EXPECT_EQ(r.stats.full_factorizations, 0);
  EXPECT_LE(r.primal_infeasibility, 1e-8);
  EXPECT_LT(stationarity(ocp, r), 1e-6);
  SqpSolver full(ocp, with_elimination(false));
  const SqpResult rf = full.solve(Vec::Zero(ocp.dims().n));
  ASSERT_EQ(rf.status, SolveStatus::Converged);
  EXPECT_GT(r.stats.inertia_corrections, rf.stats.inertia_corrections);
  std::printf(
      "non-convex controls without fallback: %d iterations (%d corrections, f = %.8f); full path %d (%d, "
      "f = %.8f)\n",
      r.stats.iterations, r.stats.inertia_corrections, r.objective, rf.stats.iterations,
      rf.stats.inertia_corrections, rf.objective);
}

// --------------------------------------------------------------------------------------------------
// Failure modes: status, not crash
// --------------------------------------------------------------------------------------------------

TEST(SqpStatus, InfeasibleProblemsAreReportedInfeasible) {
  // where the solver stops: the minimiser of the infeasibility
  //  circle: 1/2 (x1^2 + x2^2 - 1)^2 + 1/2 (x1 + x2 - 3)^2  ->  x1 = x2 = t, 8 t^3 = 6
  //  linear: 1/2 (x1 + x2 - 1)^2 with x1 >= 2, x2 >= 0      ->  (2, 0)
  const double t = std::cbrt(0.75);
  const std::vector<std::pair<test::DenseProblem, Vec>> cases = {
      {test::infeasible_circle(), test::vec({t, t})}, {test::infeasible_linear(), test::vec({2, 0})}};
  for (const auto& c : cases) {
    DenseNlp nlp(c.first);
    SqpSolver solver(nlp);
    const SqpResult r = solver.solve();
    EXPECT_EQ(r.status, SolveStatus::Infeasible) << c.first.name;
    EXPECT_GT(r.primal_infeasibility, 0.5) << c.first.name;
    EXPECT_LT((r.w - c.second).lpNorm<Eigen::Infinity>(), 1e-3) << c.first.name << ": " << r.w.transpose();
  }
}

/// HS71 whose objective returns NaN from a given evaluation on, or in the region x3 < 3.7.
class NanNlp : public DenseNlp {
 public:
  NanNlp(int nan_after, bool region) : DenseNlp(test::hs071()), nan_after_(nan_after), region_(region) {}
  bool objective(const solver::VecCRef& w, double& f) override {
    DenseNlp::objective(w, f);
    if ((!region_ && ++count_ > nan_after_) || (region_ && w(2) < 3.7)) f = std::nan("");
    return true;
  }
  bool hessian(const solver::VecCRef& w, double s, const solver::VecCRef& ye, const solver::VecCRef& yi,
               solver::VecRef v) override {
    DenseNlp::hessian(w, s, ye, yi, v);
    if (!region_ && count_ > nan_after_) v(0) = std::numeric_limits<double>::infinity();
    return true;
  }

 private:
  int nan_after_, count_ = 0;
  bool region_;
};

TEST(SqpStatus, NanFromCallbackGivesStatus) {
  {
    NanNlp nlp(0, false);  // NaN at the starting point
    SqpSolver solver(nlp);
    EXPECT_EQ(solver.solve().status, SolveStatus::NonFiniteValue);
  }
  {
    NanNlp nlp(4, false);  // NaN from the fifth evaluation on: the iterate cannot be left
    SqpSolver solver(nlp);
    const SqpResult r = solver.solve();
    EXPECT_EQ(r.status, SolveStatus::NonFiniteValue);
    EXPECT_TRUE(r.w.allFinite());
  }
  {
    NanNlp nlp(0, true);  // NaN only for x3 < 3.7: trial steps there are cut back; the optimum has x3 = 3.82
    SqpSolver solver(nlp);
    const SqpResult r = solver.solve();
    ASSERT_EQ(r.status, SolveStatus::Converged);
    EXPECT_NEAR(r.objective, test::hs071().f_star, 1e-6);
  }
}

// A feasible point (theta = 0 exactly: no constraints) whose objective does not decrease along its own
// descent direction: f is constant while the gradient says 1. alpha_min = gamma_phi theta / -slope is
// then 0; the backtracking must still stop once alpha dx no longer moves x (alpha < eps / |dx|_rel),
// not halve alpha down to 0 (about 1080 trial points per iteration) or loop at alpha = 0.
TEST(SqpLineSearch, StopsAtAFeasiblePointWhereNoStepDecreasesTheObjective) {
  test::DenseProblem p = test::make_base("flat objective, unit gradient", 1, 0, 0);
  p.x0 = test::vec({0.5});
  p.f = [](const Vec&) { return 0.0; };
  p.grad = [](const Vec&) { return test::vec({1.0}); };
  p.hess = [](const Vec&, double s, const Vec&, const Vec&) { return Mat(Mat::Constant(1, 1, s)); };
  DenseNlp nlp(p);
  SqpOptions opt;
  opt.max_iterations = 5;
  SqpSolver solver(nlp, opt);
  const SqpResult r = solver.solve();
  EXPECT_NE(r.status, SolveStatus::Converged);
  ASSERT_GE(r.stats.iterations, 1);
  // one full step, then halvings down to eps / |dx| (about 53), per iteration and per restoration try
  EXPECT_LE(r.stats.objective_evaluations, 80 * (r.stats.iterations + r.stats.restoration_iterations + 1))
      << to_string(r.status) << " after " << r.stats.iterations << " iterations";
  EXPECT_TRUE(r.w.allFinite());
}

// The new-point signal (Nlp::new_point): every evaluation is at the last signalled point, the solver
// never signals the point it is already at (the derivatives at an accepted trial point come without a
// new signal), and the iterates are those of the solve without the decorator. Over the HS set, HS109,
// a restoration (HS27 from a point the filter rejects), infeasible problems, a non-convex OCP.
TEST(SqpNewPoint, EveryEvaluationIsAtTheSignalledPointAndNoSignalRepeatsIt) {
  struct Case {
    std::string name;
    std::function<std::unique_ptr<solver::Nlp>()> make;
    Vec start;  // empty: the problem's own
  };
  std::vector<Case> cases;
  for (const test::DenseProblem& p : test::hock_schittkowski_set())
    cases.push_back({p.name, [p] { return std::make_unique<DenseNlp>(p); }, Vec()});
  cases.push_back({"hs109", [] { return std::make_unique<DenseNlp>(test::hs109()); }, Vec()});
  cases.push_back({"hs027 restoration", [] { return std::make_unique<DenseNlp>(test::hs027()); },
                   test::vec({2.4148347743688769, 2.5975529358847678, 0.46722818917094644})});
  cases.push_back(
      {"infeasible circle", [] { return std::make_unique<DenseNlp>(test::infeasible_circle()); }, Vec()});
  cases.push_back(
      {"coupled", [] { return std::make_unique<test::CoupledOcp>(30, 3, 2, 17, 1.5, 0.5); }, Vec()});
  int restorations = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    auto plain = c.make();
    auto inner = c.make();
    test::SignalCheckingNlp checked(*inner);
    SqpSolver a(*plain), b(checked);
    const SqpResult ra = c.start.size() ? a.solve(c.start) : a.solve();
    const SqpResult rb = c.start.size() ? b.solve(c.start) : b.solve();
    EXPECT_EQ(checked.off_point, 0);
    EXPECT_EQ(checked.repeated_signals, 0);
    EXPECT_GT(checked.signals, rb.stats.iterations);  // one per trial point at least
    EXPECT_LT(checked.signals, checked.evaluations);  // the evaluations at a point share a signal
    EXPECT_EQ(rb.status, ra.status);
    EXPECT_EQ(rb.stats.iterations, ra.stats.iterations);
    EXPECT_EQ((rb.w - ra.w).lpNorm<Eigen::Infinity>(), 0.0);
    restorations += rb.stats.restoration_iterations > 0;
  }
  EXPECT_GE(restorations, 2);  // the cases do reach the restoration phase
}

TEST(SqpStatus, IterationLimit) {
  DenseNlp nlp(test::hs001());
  SqpOptions opt;
  opt.max_iterations = 3;
  SqpSolver solver(nlp, opt);
  const SqpResult r = solver.solve();
  EXPECT_EQ(r.status, SolveStatus::IterationLimit);
  EXPECT_EQ(r.stats.iterations, 3);
}

TEST(SqpStatus, AcceptableAndTimeLimit) {
  DenseNlp nlp(test::hs071());
  SqpOptions tight;
  tight.tol_primal = tight.tol_dual = tight.tol_compl = 1e-30;  // unreachable
  SqpSolver solver(nlp, tight);
  const SqpResult r = solver.solve();
  EXPECT_EQ(r.status, SolveStatus::Acceptable);
  EXPECT_NEAR(r.objective, test::hs071().f_star, 1e-5);
  SqpOptions no_time;
  no_time.max_wall_time = 0;
  SqpSolver timed(nlp, no_time);
  EXPECT_EQ(timed.solve().status, SolveStatus::TimeLimit);
}

TEST(SqpWarmStart, FromTheSolutionConvergesInFewIterations) {
  for (const test::DenseProblem& p : {test::hs071(), test::hs043(), test::hs076()}) {
    DenseNlp nlp(p);
    SqpSolver solver(nlp);
    const SqpResult cold = solver.solve();
    ASSERT_EQ(cold.status, SolveStatus::Converged);
    solver::WarmStart ws{cold.w, cold.y_eq, cold.y_ineq, cold.z_lower, cold.z_upper, 1e-9};
    const SqpResult warm = solver.solve(ws);
    ASSERT_EQ(warm.status, SolveStatus::Converged) << p.name;
    EXPECT_LE(warm.stats.iterations, 3) << p.name;
    EXPECT_LT(warm.stats.iterations, cold.stats.iterations) << p.name;
    EXPECT_NEAR(warm.objective, p.f_star, 1e-6 * std::max(1.0, std::fabs(p.f_star))) << p.name;
  }
}

TEST(SqpInput, BadSizesAndBoundsThrow) {
  test::DenseProblem p = test::hs071();
  p.xl(2) = 6;  // above the upper bound 5
  DenseNlp bad(p);
  EXPECT_THROW(SqpSolver{bad}, ValueError);
  DenseNlp nlp(test::hs071());
  SqpSolver solver(nlp);
  EXPECT_THROW(solver.solve(Vec::Zero(3)), DimensionError);
  SqpOptions opt;
  opt.tol_dual = 0;
  EXPECT_THROW(SqpSolver(nlp, opt), ValueError);
  // options that would make the inertia correction, the barrier update or the line search loop
  // without end are refused, with the option's name and value in the message
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<std::pair<const char*, void (*)(SqpOptions&)>> bad_options = {
      {"delta_w_first", [](SqpOptions& o) { o.delta_w_first = 0; }},
      {"delta_w_first", [](SqpOptions& o) { o.delta_w_first = -1e-4; }},
      {"delta_w_min", [](SqpOptions& o) { o.delta_w_min = 0; }},
      {"delta_w_max", [](SqpOptions& o) { o.delta_w_max = std::numeric_limits<double>::infinity(); }},
      {"delta_w_max", [](SqpOptions& o) { o.delta_w_max = 0.5 * o.delta_w_first; }},
      {"kappa_w_plus", [](SqpOptions& o) { o.kappa_w_plus = 1; }},
      {"kappa_w_plus", [](SqpOptions& o) { o.kappa_w_plus = std::nan(""); }},
      {"kappa_w_plus_first", [](SqpOptions& o) { o.kappa_w_plus_first = 0.5; }},
      {"kappa_w_minus", [](SqpOptions& o) { o.kappa_w_minus = 0; }},
      {"kappa_w_minus", [](SqpOptions& o) { o.kappa_w_minus = 1; }},
      {"kkt_singular_residual", [](SqpOptions& o) { o.kkt_singular_residual = 0; }},
      {"kkt_singular_residual",
       [](SqpOptions& o) { o.kkt_singular_residual = std::numeric_limits<double>::infinity(); }},
      {"delta_c_bar", [](SqpOptions& o) { o.delta_c_bar = 0; }},
      {"kappa_c", [](SqpOptions& o) { o.kappa_c = -1; }},
      {"mu_init", [](SqpOptions& o) { o.mu_init = std::numeric_limits<double>::infinity(); }},
      {"mu_min", [](SqpOptions& o) { o.mu_min = 0; }},
      {"kappa_eps", [](SqpOptions& o) { o.kappa_eps = std::nan(""); }},
      {"gamma_theta", [](SqpOptions& o) { o.gamma_theta = 0; }},
      {"gamma_phi", [](SqpOptions& o) { o.gamma_phi = 1; }},
      {"gamma_alpha", [](SqpOptions& o) { o.gamma_alpha = 0; }},
      {"s_theta", [](SqpOptions& o) { o.s_theta = 1; }},
      {"s_phi", [](SqpOptions& o) { o.s_phi = 0.5; }},
      {"eta_phi", [](SqpOptions& o) { o.eta_phi = 0.5; }},
      {"delta_switch", [](SqpOptions& o) { o.delta_switch = 0; }},
      {"theta_max_fact", [](SqpOptions& o) { o.theta_max_fact = -1; }},
      {"theta_min_fact", [](SqpOptions& o) { o.theta_min_fact = std::nan(""); }},
      {"kappa_soc", [](SqpOptions& o) { o.kappa_soc = 0; }},
      {"kappa_resto", [](SqpOptions& o) { o.kappa_resto = 1; }},
      {"max_restoration_iterations", [](SqpOptions& o) { o.max_restoration_iterations = -1; }},
      {"kappa_sigma", [](SqpOptions& o) { o.kappa_sigma = 0.5; }},
      {"s_max", [](SqpOptions& o) { o.s_max = 0; }},
      {"scaling_max_gradient", [](SqpOptions& o) { o.scaling_max_gradient = 0; }},
      {"scaling_min_value", [](SqpOptions& o) { o.scaling_min_value = -1; }},
      {"bound_mult_init", [](SqpOptions& o) { o.bound_mult_init = 0; }},
      {"warm_start_bound_push", [](SqpOptions& o) { o.warm_start_bound_push = 0; }},
      {"warm_start_mult_push", [](SqpOptions& o) { o.warm_start_mult_push = 0; }},
      {"max_wall_time", [](SqpOptions& o) { o.max_wall_time = std::nan(""); }},
      {"acceptable_iterations", [](SqpOptions& o) { o.acceptable_iterations = -1; }},
  };
  for (const auto& b : bad_options) {
    SqpOptions o;
    b.second(o);
    try {
      SqpSolver s(nlp, o);
      ADD_FAILURE() << b.first << ": no exception";
    } catch (const ValueError& e) {
      EXPECT_NE(std::string(e.what()).find(b.first), std::string::npos) << e.what();
    }
  }
  // the limits that remain allowed: no time limit, unbounded acceptable multipliers, a huge iteration
  // limit (the filter's storage is capped, not sized by max_iterations)
  SqpOptions ok;
  ok.max_wall_time = inf;
  ok.constr_mult_init_max = inf;
  ok.max_iterations = std::numeric_limits<int>::max();
  ok.max_restoration_iterations = std::numeric_limits<int>::max();
  SqpSolver big(nlp, ok);
  EXPECT_EQ(big.solve().status, SolveStatus::Converged);
}

TEST(SqpStatistics, TimesAndCountsAreConsistent) {
  DenseNlp nlp(test::hs071());
  SqpSolver solver(nlp);
  const SqpResult r = solver.solve();
  ASSERT_EQ(r.status, SolveStatus::Converged);
  EXPECT_GE(r.stats.factorizations, r.stats.iterations);
  EXPECT_EQ(r.stats.hessian_evaluations, r.stats.iterations + 1);
  EXPECT_GE(r.stats.time_total, r.stats.time_evaluations + r.stats.time_linear_algebra);
  // the assembly, the factorisations and the solves are timed inside the linear-algebra intervals
  EXPECT_GE(r.stats.time_linear_algebra + 1e-9,
            r.stats.time_factorization + r.stats.time_assembly + r.stats.time_solve);
  EXPECT_GT(r.stats.time_factorization, 0.0);
  EXPECT_GT(r.stats.time_assembly, 0.0);
  EXPECT_GT(r.stats.time_solve, 0.0);
  // solves through restoration (whose Hessian evaluations count as evaluations, not linear algebra),
  // on both clocks
  for (const bool cpu : {false, true}) {
    SqpOptions opt;
    opt.cpu_time_statistics = cpu;
    DenseNlp circle(test::infeasible_circle()), hs27(test::hs027());
    SqpSolver s_circle(circle, opt), s_hs27(hs27, opt);
    const SqpResult rc = s_circle.solve();
    const SqpResult r27 =
        s_hs27.solve(test::vec({2.4148347743688769, 2.5975529358847678, 0.46722818917094644}));
    ASSERT_EQ(rc.status, SolveStatus::Infeasible);
    ASSERT_EQ(r27.status, SolveStatus::Converged);
    for (const SqpResult* rr : {&rc, &r27}) {
      EXPECT_GT(rr->stats.restoration_iterations, 0);
      EXPECT_GE(rr->stats.time_total, rr->stats.time_evaluations + rr->stats.time_linear_algebra);
      EXPECT_GE(rr->stats.time_linear_algebra + 1e-9,
                rr->stats.time_factorization + rr->stats.time_assembly + rr->stats.time_solve);
      EXPECT_GT(rr->stats.time_evaluations, 0.0);
      EXPECT_GE(rr->stats.factorizations, rr->stats.iterations);
    }
  }
}

}  // namespace
}  // namespace proxima

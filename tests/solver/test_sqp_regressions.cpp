// Regression tests of two SQP defects (issue #12, item 5), found on standard test problems:
//
// (a) the gradient-based scaling (scaling.hpp) was computed at the starting point after it had been
//     pushed into the bounds, not at the user's start as IPOPT computes it: on HS109 from its standard
//     start the pushed point's trigonometric rows were scaled down 2-15x and the solve hit the
//     3000-iteration limit with mu stuck at 0.1;
// (b) SqpResult::w was returned outside the user's bounds (the iterate moves within the bounds relaxed
//     by bound_relax max(1, |bound|): 2000.00002 against an upper bound of 2000), with the objective of
//     that point: it is now projected onto the user's bounds and the objective evaluated there.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <vector>

#include "proxima/core/random.hpp"
#include "proxima/solver/derivative_check.hpp"
#include "proxima/solver/sqp.hpp"
#include "test_problems.hpp"

namespace proxima {
namespace {

using solver::SqpOptions;
using solver::SqpResult;
using solver::SqpSolver;
using solver::Vec;
using test::DenseNlp;

// --------------------------------------------------------------------------------------------------
// HS109: its derivatives, and its solve from the standard start
// --------------------------------------------------------------------------------------------------

// The hand-written derivatives of HS109 against central differences (derivative_check.hpp) at random
// points of the box (every term non-zero) and at the standard start, with random multipliers and sigma.
TEST(Hs109, DerivativesMatchFiniteDifferences) {
  const test::DenseProblem p = test::hs109();
  DenseNlp nlp(p);
  // the box, with finite stand-ins for x1, x2 (unbounded above): the published x1, x2 are ~675, ~1134
  const Vec lo = test::vec({0, 0, -0.55, -0.55, 196, 196, 196, -400, -400});
  const Vec hi = test::vec({1500, 1500, 0.55, 0.55, 252, 252, 252, 800, 800});
  Rng rng(109);
  for (int trial = 0; trial < 8; ++trial) {
    Vec w = p.x0;
    if (trial > 0)
      for (Eigen::Index i = 0; i < w.size(); ++i) w(i) = rng.uniform(lo(i), hi(i));
    Vec ye(p.me), yi(p.mi);
    for (Eigen::Index i = 0; i < ye.size(); ++i) ye(i) = rng.normal();
    for (Eigen::Index i = 0; i < yi.size(); ++i) yi(i) = rng.normal();
    const double sigma = trial == 0 ? 1.0 : rng.uniform(0.1, 2.0);
    const solver::DerivativeErrors e = solver::check_derivatives(nlp, w, sigma, ye, yi);
    // relative to max(1, |reference|): the rows reach ~1e5, the Hessian ~1e2
    EXPECT_LT(e.gradient, 1e-7) << "trial " << trial;
    EXPECT_LT(e.jacobian_eq, 1e-7) << "trial " << trial;
    EXPECT_LT(e.jacobian_ineq, 1e-7) << "trial " << trial;
    EXPECT_LT(e.hessian, 1e-6) << "trial " << trial;
  }
}

// Defect (a): from x0 = 0 (outside the bounds of x5, x6, x7) with the default options the solve used to
// hit the iteration limit (3000) with mu stuck at 0.1; IPOPT converges in 416 iterations.
TEST(Hs109, ConvergesFromTheStandardStartWithDefaultOptions) {
  const test::DenseProblem p = test::hs109();
  DenseNlp nlp(p);
  SqpOptions opt;
  opt.print_level = std::getenv("PROXIMA_SQP_LOG") ? 1 : 0;
  SqpSolver solver(nlp, opt);
  const SqpResult r = solver.solve();
  std::printf("HS109 iterations %d (restoration %d), final mu %.3g, f = %.10f\n", r.stats.iterations,
              r.stats.restoration_iterations, r.stats.final_mu, r.objective);
  ASSERT_EQ(r.status, SolveStatus::Converged) << to_string(r.status) << " after " << r.stats.iterations;
  EXPECT_NEAR(r.objective, p.f_star, 1e-6 * std::fabs(p.f_star));
  EXPECT_LT(r.stats.iterations, 1000);
  EXPECT_LE(r.primal_infeasibility, opt.tol_primal);
}

// --------------------------------------------------------------------------------------------------
// Defect (a): the objective scale is computed at the user's start
// --------------------------------------------------------------------------------------------------

// min 500 x^2 s.t. x >= 2 (optimum on the bound), grad f = 1000 x. The objective scale sigma_f the
// solver applied is the sigma it passes to Nlp::hessian (scaling.hpp): recorded here, with the points
// of the objective's evaluations. Below `domain_min` the callbacks fail (false).
class ScaleProbe : public solver::Nlp {
 public:
  explicit ScaleProbe(double domain_min = -std::numeric_limits<double>::infinity())
      : domain_min_(domain_min) {}

  std::vector<double> sigmas, objective_points;

  solver::NlpDims dims() const override { return {1, 0, 0}; }
  void hessian_pattern(solver::SparsityPattern& p) const override {
    p = solver::SparsityPattern(1, 1);
    p.add(0, 0);
  }
  void bounds(solver::VecRef l, solver::VecRef u) const override {
    l(0) = 2;
    u(0) = std::numeric_limits<double>::infinity();
  }
  bool objective(const solver::VecCRef& w, double& f) override {
    objective_points.push_back(w(0));
    f = 500 * w(0) * w(0);
    return w(0) >= domain_min_;
  }
  bool gradient(const solver::VecCRef& w, solver::VecRef g) override {
    g(0) = 1000 * w(0);
    return w(0) >= domain_min_;
  }
  bool hessian(const solver::VecCRef& w, double sigma, const solver::VecCRef&, const solver::VecCRef&,
               solver::VecRef h) override {
    sigmas.push_back(sigma);
    h(0) = 1000 * sigma;
    return w(0) >= domain_min_;
  }

 private:
  double domain_min_;
};

TEST(SqpScaling, ObjectiveScaleIsComputedAtTheUsersStart) {
  const SqpOptions opt;
  // (1) the user's start x0 = 1 is below the bound and pushed to ~2.02, where the gradient is 2.02
  // times larger: sigma_f is g_max / |grad f(x0)| = 100 / 1000, not 100 / 2020
  {
    ScaleProbe nlp;
    SqpSolver solver(nlp, opt);
    const SqpResult r = solver.solve(test::vec({1.0}));
    ASSERT_EQ(r.status, SolveStatus::Converged);
    ASSERT_FALSE(nlp.sigmas.empty());
    ASSERT_FALSE(nlp.objective_points.empty());
    // the values first at the user's start (the call order of nlp.hpp), then at the pushed point
    ASSERT_GE(nlp.objective_points.size(), 2u);
    EXPECT_EQ(nlp.objective_points[0], 1.0);
    const double pushed = nlp.objective_points[1];
    EXPECT_GT(pushed, 2.0);
    const double at_user_start = opt.scaling_max_gradient / (1000 * 1.0);
    const double at_pushed = opt.scaling_max_gradient / (1000 * pushed);
    EXPECT_NE(at_user_start, at_pushed);
    for (double s : nlp.sigmas) EXPECT_EQ(s, at_user_start) << "(at the pushed point: " << at_pushed << ")";
    EXPECT_EQ(r.w(0), 2.0);  // the optimum is on the bound: the result is projected onto it
  }
  // (2) a start inside the bounds is not moved: sigma_f from it
  {
    ScaleProbe nlp;
    SqpSolver solver(nlp, opt);
    const SqpResult r = solver.solve(test::vec({3.0}));
    ASSERT_EQ(r.status, SolveStatus::Converged);
    EXPECT_EQ(nlp.objective_points.front(), 3.0);
    for (double s : nlp.sigmas) EXPECT_EQ(s, opt.scaling_max_gradient / (1000 * 3.0));
  }
  // (3) the derivatives cannot be evaluated at the user's start (outside the NLP's domain x >= 1.5):
  // sigma_f from the pushed point instead
  {
    ScaleProbe nlp(1.5);
    SqpSolver solver(nlp, opt);
    const SqpResult r = solver.solve(test::vec({1.0}));
    ASSERT_EQ(r.status, SolveStatus::Converged);
    ASSERT_GE(nlp.objective_points.size(), 2u);
    EXPECT_EQ(nlp.objective_points[0], 1.0);  // tried there first, and failed
    const double pushed = nlp.objective_points[1];
    EXPECT_GT(pushed, 2.0);
    for (double s : nlp.sigmas) EXPECT_EQ(s, opt.scaling_max_gradient / (1000 * pushed));
  }
  // (4) without gradient scaling sigma_f is 1
  {
    ScaleProbe nlp;
    SqpOptions off;
    off.gradient_scaling = false;
    SqpSolver solver(nlp, off);
    ASSERT_EQ(solver.solve(test::vec({1.0})).status, SolveStatus::Converged);
    for (double s : nlp.sigmas) EXPECT_EQ(s, 1.0);
  }
}

// --------------------------------------------------------------------------------------------------
// Defect (b): the result within the user's bounds, with its objective
// --------------------------------------------------------------------------------------------------

// min (x1 - 3000)^2 + (x2 + 3000)^2  s.t.  x1 <= 2000, x2 >= -2000: the optimum (2000, -2000) is on
// both bounds, where the relaxation lets the iterate go 2e-5 beyond them; f* = 2e6.
inline test::DenseProblem bounds_2000() {
  test::DenseProblem p = test::make_base("bounds_2000", 2, 0, 0);
  p.x0 = test::vec({0, 0});
  p.xu(0) = 2000;
  p.xl(1) = -2000;
  p.f_star = 2e6;
  p.x_star = test::vec({2000, -2000});
  p.f = [](const Vec& x) { return std::pow(x(0) - 3000, 2) + std::pow(x(1) + 3000, 2); };
  p.grad = [](const Vec& x) { return test::vec({2 * (x(0) - 3000), 2 * (x(1) + 3000)}); };
  p.hess = [](const Vec&, double s, const Vec&, const Vec&) {
    return test::Mat(2 * s * test::Mat::Identity(2, 2));
  };
  return p;
}

/// Expects r.w within p's bounds exactly and r.objective = f(r.w) to 1e-15 relative; counts the
/// objectives equal to the last bit.
void expect_within_bounds_with_its_objective(const test::DenseProblem& p, const SqpResult& r,
                                             int& bit_equal) {
  ASSERT_EQ(r.w.size(), p.n) << p.name;
  for (Eigen::Index i = 0; i < r.w.size(); ++i) {
    EXPECT_LE(p.xl(i), r.w(i)) << p.name << " w(" << i << ") below its lower bound";
    EXPECT_LE(r.w(i), p.xu(i)) << p.name << " w(" << i << ") above its upper bound";
  }
  DenseNlp nlp(p);
  double f = 0;
  ASSERT_TRUE(nlp.objective(r.w, f));
  EXPECT_LE(std::fabs(r.objective - f), 1e-15 * std::fabs(f))
      << p.name << ": objective " << r.objective << ", f(w) = " << f;
  bit_equal += r.objective == f;
}

TEST(SqpResultPoint, WithinTheUsersBoundsWithTheObjectiveThere) {
  std::vector<test::DenseProblem> problems = test::hock_schittkowski_set();
  problems.push_back(test::hs109());
  problems.push_back(bounds_2000());
  int bit_equal = 0;
  for (const test::DenseProblem& p : problems) {
    DenseNlp nlp(p);
    SqpSolver solver(nlp);
    const SqpResult r = solver.solve();
    EXPECT_EQ(r.status, SolveStatus::Converged) << p.name;
    expect_within_bounds_with_its_objective(p, r, bit_equal);
  }
  std::printf("%d of %zu objectives equal f(w) to the last bit\n", bit_equal, problems.size());
}

// The point of the defect's report: an upper bound of 2000 active at the optimum. The iterate ends
// beyond the bounds (2000.00002 was returned); the result is on them, with f exactly f(2000, -2000).
TEST(SqpResultPoint, ActiveBoundOf2000IsReturnedOnTheBound) {
  const test::DenseProblem p = bounds_2000();
  DenseNlp nlp(p);
  SqpSolver solver(nlp);
  const SqpResult r = solver.solve();
  ASSERT_EQ(r.status, SolveStatus::Converged);
  EXPECT_EQ(r.w(0), 2000.0);
  EXPECT_EQ(r.w(1), -2000.0);
  EXPECT_EQ(r.objective, 2e6);
}

// Before the solve has finished, result() is the current iterate with its objective (the iteration
// histories of solver_convergence read it every iteration); the projection is for the point returned.
TEST(SqpResultPoint, DuringTheSolveTheCurrentIterate) {
  const test::DenseProblem p = test::hs071();
  DenseNlp nlp(p);
  SqpSolver solver(nlp);
  ASSERT_TRUE(solver.start(p.x0, nullptr));
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(solver.iterate());
  const SqpResult r = solver.result();
  double f = 0;
  ASSERT_TRUE(nlp.objective(r.w, f));
  EXPECT_GT(r.w.minCoeff(), 0.9) << r.w.transpose();  // HS71's bounds are [1, 5]: never the zero vector
  EXPECT_NEAR(r.objective, f, 1e-12 * std::fabs(f));
}

}  // namespace
}  // namespace proxima

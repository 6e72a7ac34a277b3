// No heap allocation inside SQP iterations once the solver is set up: neither through operator new,
// nor through Eigen, nor through CHOLMOD (SuiteSparse's allocator hooks are counted too); on the full
// KKT path and on the condensed one (control blocks eliminated; indefinite blocks by their signed
// factorisation, by the fallback to the full factorisation analysed at set-up, and by the delta_w
// correction). The fallback's analysis deferred to its first use allocates then, once.
#include "support/no_malloc.hpp"  // first: replaces operator new/delete, turns Eigen's check on

#include <SuiteSparse_config.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>

#include "proxima/solver/sqp.hpp"
#include "test_problems.hpp"

namespace proxima {
namespace {

std::atomic<long> g_ss_allocs{0};
void* counting_malloc(size_t n) {
  ++g_ss_allocs;
  return std::malloc(n);
}
void* counting_calloc(size_t n, size_t s) {
  ++g_ss_allocs;
  return std::calloc(n, s);
}
void* counting_realloc(void* p, size_t n) {
  ++g_ss_allocs;
  return std::realloc(p, n);
}

struct CountSuiteSparse {
  CountSuiteSparse() {
    SuiteSparse_config.malloc_func = counting_malloc;
    SuiteSparse_config.calloc_func = counting_calloc;
    SuiteSparse_config.realloc_func = counting_realloc;
  }
};
const CountSuiteSparse g_install;

using solver::Vec;
using solver::VecCRef;
using solver::VecRef;

/// HS71 with allocation-free callbacks (dense 4-variable patterns).
class Hs71 : public solver::Nlp {
 public:
  solver::NlpDims dims() const override { return {4, 1, 1}; }
  void hessian_pattern(solver::SparsityPattern& s) const override {
    s = solver::SparsityPattern(4, 4);
    s.add_lower_block(0, 4);
  }
  void jacobian_eq_pattern(solver::SparsityPattern& s) const override {
    s = solver::SparsityPattern(1, 4);
    s.add_block(0, 0, 1, 4);
  }
  void jacobian_ineq_pattern(solver::SparsityPattern& s) const override {
    s = solver::SparsityPattern(1, 4);
    s.add_block(0, 0, 1, 4);
  }
  void bounds(VecRef l, VecRef u) const override {
    l.setConstant(1);
    u.setConstant(5);
  }
  void initial_point(VecRef w) const override { w << 1, 5, 5, 1; }
  bool objective(const VecCRef& x, double& f) override {
    f = x(0) * x(3) * (x(0) + x(1) + x(2)) + x(2);
    return true;
  }
  bool gradient(const VecCRef& x, VecRef g) override {
    g << 2 * x(0) * x(3) + x(1) * x(3) + x(2) * x(3), x(0) * x(3), x(0) * x(3) + 1,
        x(0) * (x(0) + x(1) + x(2));
    return true;
  }
  bool constraints_eq(const VecCRef& x, VecRef c) override {
    c(0) = x.squaredNorm() - 40;
    return true;
  }
  bool constraints_ineq(const VecCRef& x, VecRef g) override {
    g(0) = x(0) * x(1) * x(2) * x(3) - 25;
    return true;
  }
  bool jacobian_eq(const VecCRef& x, VecRef v) override {
    v = 2 * x;
    return true;
  }
  bool jacobian_ineq(const VecCRef& x, VecRef v) override {
    v << x(1) * x(2) * x(3), x(0) * x(2) * x(3), x(0) * x(1) * x(3), x(0) * x(1) * x(2);
    return true;
  }
  bool hessian(const VecCRef& x, double s, const VecCRef& ye, const VecCRef& yi, VecRef v) override {
    Eigen::Matrix4d H = Eigen::Matrix4d::Zero();
    H(0, 0) = 2 * x(3);
    H(1, 0) = x(3);
    H(2, 0) = x(3);
    H(3, 0) = 2 * x(0) + x(1) + x(2);
    H(3, 1) = x(0);
    H(3, 2) = x(0);
    H *= s;
    H.diagonal().array() += 2 * ye(0);
    H(1, 0) += yi(0) * x(2) * x(3);
    H(2, 0) += yi(0) * x(1) * x(3);
    H(3, 0) += yi(0) * x(1) * x(2);
    H(2, 1) += yi(0) * x(0) * x(3);
    H(3, 1) += yi(0) * x(0) * x(2);
    H(3, 2) += yi(0) * x(0) * x(1);
    Eigen::Index k = 0;
    for (int j = 0; j < 4; ++j)
      for (int i = j; i < 4; ++i) v(k++) = H(i, j);
    return true;
  }
};

/// Allocation-free infeasible problem (x1^2 + x2^2 = 1, x1 + x2 >= 3): exercises the restoration.
class InfeasibleCircle : public solver::Nlp {
 public:
  solver::NlpDims dims() const override { return {2, 1, 1}; }
  void hessian_pattern(solver::SparsityPattern& s) const override {
    s = solver::SparsityPattern(2, 2);
    s.add_diagonal(0, 0, 2);
  }
  void jacobian_eq_pattern(solver::SparsityPattern& s) const override {
    s = solver::SparsityPattern(1, 2);
    s.add_block(0, 0, 1, 2);
  }
  void jacobian_ineq_pattern(solver::SparsityPattern& s) const override {
    s = solver::SparsityPattern(1, 2);
    s.add_block(0, 0, 1, 2);
  }
  void initial_point(VecRef w) const override { w << 0.5, 0.2; }
  bool objective(const VecCRef& x, double& f) override {
    f = x(0) * x(0) + 2 * x(1) * x(1);
    return true;
  }
  bool gradient(const VecCRef& x, VecRef g) override {
    g << 2 * x(0), 4 * x(1);
    return true;
  }
  bool constraints_eq(const VecCRef& x, VecRef c) override {
    c(0) = x.squaredNorm() - 1;
    return true;
  }
  bool constraints_ineq(const VecCRef& x, VecRef g) override {
    g(0) = x(0) + x(1) - 3;
    return true;
  }
  bool jacobian_eq(const VecCRef& x, VecRef v) override {
    v = 2 * x;
    return true;
  }
  bool jacobian_ineq(const VecCRef&, VecRef v) override {
    v.setOnes();
    return true;
  }
  bool hessian(const VecCRef&, double s, const VecCRef& ye, const VecCRef&, VecRef v) override {
    v << 2 * s + 2 * ye(0), 4 * s + 2 * ye(0);
    return true;
  }
};

struct Counts {
  long news = 0, suitesparse = 0;
  bool eliminates = false;  ///< the solver's KKT eliminated control blocks
};

/// Runs the whole solve after set-up and start() under the no-malloc scope (a second solve with the same
/// solver, from start() on, is covered as well).
template <class NlpT>
solver::SqpResult solve_counting(NlpT& nlp, Counts& counts, const solver::SqpOptions& opt = {}) {
  solver::SqpSolver solver(nlp, opt);  // set-up: every allocation happens here
  counts.eliminates = solver.kkt().eliminates();
  Vec w0(nlp.dims().n);
  nlp.initial_point(w0);
  solver.start(w0, nullptr);
  const long ss0 = g_ss_allocs.load();
  {
    test::NoMallocScope guard;
    while (solver.iterate()) {
    }
    counts.news = guard.allocations();
  }
  counts.suitesparse = g_ss_allocs.load() - ss0;
  const solver::SqpResult first = solver.result();
  const long ss1 = g_ss_allocs.load();
  {
    test::NoMallocScope guard;
    solver.start(w0, nullptr);
    while (solver.iterate()) {
    }
    counts.news += guard.allocations();
  }
  counts.suitesparse += g_ss_allocs.load() - ss1;
  return first;
}

TEST(SqpNoMalloc, Hs71IterationsAllocateNothing) {
  Hs71 nlp;
  Counts c;
  const solver::SqpResult r = solve_counting(nlp, c);
  EXPECT_EQ(r.status, SolveStatus::Converged);
  EXPECT_NEAR(r.objective, 17.0140173, 1e-6);
  EXPECT_EQ(c.news, 0);
  EXPECT_EQ(c.suitesparse, 0);
}

TEST(SqpNoMalloc, RestorationAllocatesNothing) {
  InfeasibleCircle nlp;
  Counts c;
  const solver::SqpResult r = solve_counting(nlp, c);
  EXPECT_EQ(r.status, SolveStatus::Infeasible);
  EXPECT_GT(r.stats.restoration_iterations, 0);
  EXPECT_EQ(c.news, 0);
  EXPECT_EQ(c.suitesparse, 0);
}

TEST(SqpNoMalloc, MultipleShootingWithBoundsAndInequalitiesAllocatesNothing) {
  test::LqOcp ocp(40, 9, 24, 4, 0.2, -0.1);
  for (bool eliminate : {true, false}) {  // the condensed path (default) and the full KKT
    solver::SqpOptions opt;
    opt.kkt.eliminate_controls = eliminate;
    Counts c;
    const solver::SqpResult r = solve_counting(ocp, c, opt);
    EXPECT_EQ(c.eliminates, eliminate);
    EXPECT_EQ(r.status, SolveStatus::Converged);
    EXPECT_GT(r.stats.iterations, 3);
    EXPECT_EQ(c.news, 0) << "eliminate " << eliminate;
    EXPECT_EQ(c.suitesparse, 0) << "eliminate " << eliminate;
  }
}

TEST(SqpNoMalloc, CondensedControlsWithTerminalAndMixedRowsAllocateNothing) {
  test::CoupledOcp ocp(40, 4, 3, 21);
  Counts c;
  const solver::SqpResult r = solve_counting(ocp, c);
  EXPECT_TRUE(c.eliminates);
  EXPECT_EQ(r.status, SolveStatus::Converged);
  EXPECT_EQ(c.news, 0);
  EXPECT_EQ(c.suitesparse, 0);
}

TEST(SqpNoMalloc, IndefiniteControlBlocksAllocateNothing) {
  // the signed factorisation of the blocks (default; the fallback for its singular blocks), the
  // fallback to the full factorisation alone, both analysed at set-up, and the delta_w correction
  test::CoupledOcp ocp(30, 3, 2, 17, 1.5, 0.5);
  for (int policy : {0, 1, 2}) {
    solver::SqpOptions opt;
    if (policy > 0) opt.kkt.signed_block_pivot_tol = -1;
    opt.kkt.analyse_fallback_at_setup = true;
    opt.kkt.full_factorization_fallback = policy < 2;
    Counts c;
    const solver::SqpResult r = solve_counting(ocp, c, opt);
    EXPECT_TRUE(c.eliminates);
    EXPECT_EQ(r.status, SolveStatus::Converged) << "policy " << policy;
    EXPECT_GT(r.stats.inertia_corrections, 0);
    if (policy == 1) {
      EXPECT_GT(r.stats.full_factorizations, 0);
    }
    if (policy == 2) {
      EXPECT_EQ(r.stats.full_factorizations, 0);
    }
    EXPECT_EQ(c.news, 0) << "policy " << policy;
    EXPECT_EQ(c.suitesparse, 0) << "policy " << policy;
  }
}

TEST(SqpNoMalloc, DeferredFallbackAnalysisAllocatesOnlyWhenFirstNeeded) {
  // analyse_fallback_at_setup = false (default): the first solve whose blocks need the fallback
  // allocates (its analysis, once); the same solve again allocates nothing, with the same iterates
  test::CoupledOcp ocp(30, 3, 2, 17, 1.5, 0.5);
  solver::SqpOptions opt;
  opt.kkt.signed_block_pivot_tol = -1;
  solver::SqpSolver solver(ocp, opt);
  EXPECT_EQ(solver.kkt().info().full_flops, 0.0);  // not analysed yet
  const Vec w0 = Vec::Zero(ocp.dims().n);
  const long n0 = test::allocation_counter().load(), s0 = g_ss_allocs.load();
  const solver::SqpResult r1 = solver.solve(w0);
  const long first = test::allocation_counter().load() - n0 + g_ss_allocs.load() - s0;
  ASSERT_EQ(r1.status, SolveStatus::Converged);
  ASSERT_GT(r1.stats.full_factorizations, 0);
  EXPECT_GT(first, 0);
  EXPECT_GT(solver.kkt().info().full_flops, 0.0);
  solver.start(w0, nullptr);
  const long n1 = test::allocation_counter().load(), s1 = g_ss_allocs.load();
  while (solver.iterate()) {
  }
  EXPECT_EQ(test::allocation_counter().load() - n1, 0);
  EXPECT_EQ(g_ss_allocs.load() - s1, 0);
  const solver::SqpResult r2 = solver.result();
  EXPECT_EQ(r2.stats.iterations, r1.stats.iterations);
  EXPECT_EQ((r2.w - r1.w).lpNorm<Eigen::Infinity>(), 0.0);
}

TEST(SqpNoMalloc, NonConvexPendulumWithInertiaCorrectionAllocatesNothing) {
  test::PendulumOcp ocp(150, 15.0, 0.35);
  Counts c;
  const solver::SqpResult r = solve_counting(ocp, c);
  EXPECT_TRUE(c.eliminates);
  EXPECT_EQ(r.status, SolveStatus::Converged);
  EXPECT_GT(r.stats.inertia_corrections, 0);
  EXPECT_EQ(c.news, 0);
  EXPECT_EQ(c.suitesparse, 0);
}

TEST(SqpNoMalloc, OneIterationAfterSetUp) {
  // the acceptance's literal case: set-up and start, then exactly one iteration
  Hs71 nlp;
  solver::SqpSolver solver(nlp);
  Vec w0(4);
  nlp.initial_point(w0);
  ASSERT_TRUE(solver.start(w0, nullptr));
  const long ss0 = g_ss_allocs.load();
  long news = 0;
  {
    test::NoMallocScope guard;
    solver.iterate();
    news = guard.allocations();
  }
  EXPECT_EQ(news, 0);
  EXPECT_EQ(g_ss_allocs.load() - ss0, 0);
  EXPECT_EQ(solver.iteration(), 1);
}

}  // namespace
}  // namespace proxima

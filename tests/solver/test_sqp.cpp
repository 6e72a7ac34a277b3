#include <gtest/gtest.h>

#include <cmath>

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
  if (p.x_star.size()) { EXPECT_LT((r.w - p.x_star).lpNorm<Eigen::Infinity>(), 1e-6) << p.name << "\n" << r.w.transpose(); }
  std::printf("%-5s iterations %3d (restoration %d), f = %.10f\n", p.name.c_str(), r.stats.iterations,
              r.stats.restoration_iterations, r.objective);
}

INSTANTIATE_TEST_SUITE_P(Set, HockSchittkowski, ::testing::Range(0, int(test::hock_schittkowski_set().size())),
                         [](const ::testing::TestParamInfo<int>& info) {
                           return test::hock_schittkowski_set()[std::size_t(info.param)].name;
                         });

}  // namespace
}  // namespace proxima

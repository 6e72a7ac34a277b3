// The density hot paths allocate nothing once their Data / workspace exists: GMM evaluation (near and
// far, every variant), KDE evaluation (both paths), and an EM iteration.
// clang-format off
#include "support/no_malloc.hpp"  // first: replaces operator new, arms Eigen's check
// clang-format on
#include <gtest/gtest.h>

#include <limits>

#include "density_fixtures.hpp"
#include "proxima/density/em.hpp"
#include "proxima/density/gmm.hpp"
#include "proxima/density/kde.hpp"

namespace proxima {
namespace {

TEST(DensityNoMalloc, GmmEvaluation) {
  Rng rng(1);
  for (int K : {3, 7, 14}) {
    const auto m = test::random_gmm<3>(K, rng);
    GmmData3d d(m);
    Eigen::Vector3d g;
    Eigen::Matrix3d H;
    const Eigen::Vector3d near(0.1, 0.0, -0.1), far(1000.0, 0.0, 0.0);
    Eigen::Matrix3Xd X = Eigen::Matrix3Xd::Random(3, 16);
    Eigen::VectorXd out(16);
    double sink = 0;
    test::NoMallocScope guard;
    for (const Eigen::Vector3d& x : {near, far}) {
      sink += log_pdf(m, d, x);
      sink += log_pdf_gradient(m, d, x, g);
      sink += log_pdf_hessian(m, d, x, g, H);
      sink += neg_log_pdf_gradient(m, d, x, g);
      sink += neg_log_pdf_hessian(m, d, x, g, H);
      sink += neg_log_pdf_gauss_newton(m, d, x, g, H);
    }
    log_pdf(m, d, X, out);
    EXPECT_EQ(guard.allocations(), 0) << "K = " << K;
    EXPECT_TRUE(std::isfinite(sink));
  }
}

TEST(DensityNoMalloc, KdeEvaluation) {
  Eigen::Matrix3Xd X = 0.1 * Eigen::Matrix3Xd::Random(3, 1001);
  const KdeModel3d kde(X);
  KdeData3d d(kde);
  Eigen::Vector3d g;
  double sink = 0;
  test::NoMallocScope guard;
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(0.01, 0.02, 0.0), Eigen::Vector3d(1000.0, 0.0, 0.0)}) {
    sink += log_pdf(kde, d, x);
    sink += log_pdf_gradient(kde, d, x, g);
  }
  EXPECT_EQ(guard.allocations(), 0);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(DensityNoMalloc, EmIteration) {
  Rng rng(2);
  const Eigen::Matrix3Xd X = draw(test::random_gmm<3>(5, rng), rng, 2000);
  detail::EmWorkspace<double, 3> w(X, 5);
  detail::em_initialise(w, rng, 5, 1e-6);
  ASSERT_TRUE(detail::em_prepare(w));
  double ll = 0;
  long allocations = 0;
  {
    test::NoMallocScope guard;
    for (int it = 0; it < 3; ++it) {
      ASSERT_TRUE(detail::em_prepare(w));
      ll = detail::em_e_step(w);
      detail::em_m_step(w, 1e-6);
    }
    allocations = guard.allocations();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(std::isfinite(ll));
}

TEST(DensityNoMalloc, EmRunAllocatesTheSameForTwoAndForFortyIterations) {
  // the allocations of a restart are those of its set-up: none per iteration
  Rng rng(3);
  const Eigen::Matrix3Xd X = draw(test::random_gmm<3>(5, rng), rng, 2000);
  detail::EmWorkspace<double, 3> w(X, 5);
  std::vector<double> history;
  auto allocations_for = [&](int iterations) {
    EmOptions o;
    o.max_iterations = iterations;
    o.tolerance = -std::numeric_limits<double>::infinity();  // never converged: run them all
    const long before = test::allocation_counter().load();   // counted, not forbidden: the set-up allocates
    const auto run = detail::em_run(w, o, 0, history);
    const long a = test::allocation_counter().load() - before;
    EXPECT_EQ(run.status, SolveStatus::IterationLimit);
    EXPECT_EQ(run.iterations, iterations);
    return a;
  };
  const long a2 = allocations_for(2), a40 = allocations_for(40);
  EXPECT_EQ(a40, a2);
  EXPECT_EQ(history.size(), 41u);
}

}  // namespace
}  // namespace proxima

// Monte-Carlo KL against the closed form between Gaussians (through a one-component GMM and through a
// one-point KDE), and the choice of K by scan and bisection.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "density_fixtures.hpp"
#include "proxima/density/kl.hpp"

namespace proxima {
namespace {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

Mat3 random_spd(Rng& rng, double s) {
  Mat3 A;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) A(i, j) = s * rng.normal();
  return A * A.transpose() + 0.2 * s * s * Mat3::Identity();
}

TEST(Kl, GaussianClosedFormKnownValues) {
  // 1-D: KL(N(0, 1) || N(1, 4)) = log 2 + (1 + 1) / 8 - 1/2.
  const Eigen::Matrix<double, 1, 1> m0(0.0), m1(1.0), s0(1.0), s1(4.0);
  EXPECT_NEAR((gaussian_kl<double, 1>(m0, s0, m1, s1)), std::log(2.0) + 2.0 / 8.0 - 0.5, 1e-15);
  Rng rng(1);
  const Mat3 S = random_spd(rng, 0.1);
  EXPECT_NEAR((gaussian_kl<double, 3>(Vec3(0.1, 0.2, 0.3), S, Vec3(0.1, 0.2, 0.3), S)), 0.0, 1e-14);
}

TEST(Kl, MonteCarloEstimateWithinThreeStandardErrorsOfTheClosedForm) {
  Rng rng(2);
  for (int t = 0; t < 6; ++t) {
    const Vec3 m0(0.1 * rng.normal(), 0.1 * rng.normal(), 0.1 * rng.normal());
    const Vec3 m1 = m0 + Vec3(0.05 * rng.normal(), 0.05 * rng.normal(), 0.05 * rng.normal());
    const Mat3 S0 = random_spd(rng, 0.1), S1 = random_spd(rng, 0.1);
    const GmmModel3d p({1.0}, {m0}, {S0}), q({1.0}, {m1}, {S1});
    const auto ref = make_kl_reference(p, 20000, 100 + std::uint64_t(t));
    const auto e = kl_divergence(ref, q);
    const double exact = gaussian_kl<double, 3>(m0, S0, m1, S1);
    EXPECT_GT(e.standard_error, 0.0);
    EXPECT_LT(std::abs(e.kl - exact), 3 * e.standard_error)
        << "pair " << t << ": estimate " << e.kl << " +- " << e.standard_error << ", exact " << exact;
    EXPECT_EQ(e.samples, 20000);
  }
}

TEST(Kl, KdeOfOnePointIsAGaussianOfCovarianceHSquared) {
  // KL(KDE || GMM): the estimator as learn_proxy uses it, on a case with a closed form.
  Eigen::Matrix3Xd X(3, 1);
  X << 0.05, -0.02, 0.8;
  const double h = 0.04;
  const KdeModel3d kde(X, h);
  Rng rng(3);
  const Vec3 m1(0.07, 0.0, 0.78);
  const Mat3 S1 = random_spd(rng, 0.05);
  const GmmModel3d q({1.0}, {m1}, {S1});
  for (int threads : {1, 2}) {
    const auto ref = make_kl_reference(kde, 20000, 7, threads);
    const auto e = kl_divergence(ref, q);
    const double exact = gaussian_kl<double, 3>(Vec3(X.col(0)), Mat3(h * h * Mat3::Identity()), m1, S1);
    EXPECT_LT(std::abs(e.kl - exact), 3 * e.standard_error)
        << e.kl << " +- " << e.standard_error << " vs " << exact;
  }
  // The reference does not depend on the thread count.
  const auto a = make_kl_reference(kde, 1000, 7, 1), b = make_kl_reference(kde, 1000, 7, 3);
  EXPECT_EQ(a.draws, b.draws);
  EXPECT_EQ(a.log_p, b.log_p);
}

TEST(Kl, DivergenceOfADensityFromItselfIsZero) {
  Rng rng(4);
  const auto p = test::random_gmm<3>(5, rng);
  const auto ref = make_kl_reference(p, 500, 1);
  const auto e = kl_divergence(ref, p);
  EXPECT_EQ(e.kl, 0.0);
  EXPECT_EQ(e.standard_error, 0.0);
  const Eigen::VectorXd wrong(3);
  EXPECT_THROW(kl_divergence(ref, wrong), DimensionError);
}

Eigen::Matrix3Xd three_clusters(Index n, Rng& rng) {
  const Mat3 S = 0.0025 * Mat3::Identity();  // 5 cm
  const GmmModel3d truth({0.4, 0.35, 0.25}, {Vec3(0, 0, 0), Vec3(0.6, 0, 0), Vec3(0, 0.6, 0.2)}, {S, S, S});
  return draw(truth, rng, n);
}

TEST(Kl, ScanFindsThreeWellSeparatedClustersByTheOneStandardErrorRule) {
  Rng rng(5);
  const Eigen::Matrix3Xd X = three_clusters(4000, rng);
  const KdeModel3d kde(X, 0.02);
  const auto ref = make_kl_reference(kde, 4000, 11);
  KSelectionOptions o;
  o.kmax = 6;
  o.threads = 2;
  const auto sel = select_components(X, ref, o);
  ASSERT_EQ(sel.candidates.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(sel.candidates[i].components, int(i) + 1);
  // The rule, recomputed from the scores.
  std::size_t best = 0;
  for (std::size_t i = 1; i < 6; ++i)
    if (sel.candidates[i].kl.kl < sel.candidates[best].kl.kl) best = i;
  EXPECT_EQ(sel.best_components, int(best) + 1);
  int chosen = 0;
  for (std::size_t i = 0; i < 6 && !chosen; ++i)
    if (sel.candidates[i].kl.kl <= sel.candidates[best].kl.kl + sel.candidates[best].kl.standard_error)
      chosen = int(i) + 1;
  EXPECT_EQ(sel.chosen_components, chosen);
  // Three clusters: one and two Gaussians are far worse; three is what the rule picks.
  EXPECT_GT(sel.candidates[1].kl.kl, sel.candidates[2].kl.kl + 10 * sel.candidates[2].kl.standard_error);
  EXPECT_EQ(sel.chosen_components, 3);
  EXPECT_EQ(sel.chosen().components, 3);
}

TEST(Kl, BisectionAndScanShareTheirFitsAndAgreeOnAMonotoneCurve) {
  Rng rng(6);
  const Eigen::Matrix3Xd X = three_clusters(3000, rng);
  const KdeModel3d kde(X, 0.02);
  const auto ref = make_kl_reference(kde, 3000, 12);
  KSelectionOptions o;
  o.kmax = 8;
  o.threads = 1;
  const auto scan = select_components(X, ref, o);
  o.method = KSelectionMethod::Bisection;
  o.threads = 2;
  const auto bis = select_components(X, ref, o);
  EXPECT_LT(bis.candidates.size(), scan.candidates.size());  // fewer fits
  for (const auto& c : bis.candidates) {
    const auto& s = scan.candidates[std::size_t(c.components - 1)];
    EXPECT_EQ(c.kl.kl, s.kl.kl) << "K = " << c.components;  // same seed per K: the same fit
    EXPECT_EQ(c.fit.model.component(0).mean, s.fit.model.component(0).mean);
  }
  // The bisection's answer satisfies its rule against the best it scored, and K - 1 (if scored) not.
  const auto& chosen = bis.chosen();
  double best = INFINITY, best_se = 0;
  for (const auto& c : bis.candidates)
    if (c.kl.kl < best) {
      best = c.kl.kl;
      best_se = c.kl.standard_error;
    }
  EXPECT_LE(chosen.kl.kl, best + best_se);
  for (const auto& c : bis.candidates) {
    if (c.components == chosen.components - 1) {
      EXPECT_GT(c.kl.kl, best + best_se) << "K - 1 = " << c.components;
    }
  }
  EXPECT_EQ(bis.chosen_components, scan.chosen_components);
}

TEST(Kl, SelectionIsDeterministicWhateverTheThreads) {
  Rng rng(7);
  const Eigen::Matrix3Xd X = three_clusters(1500, rng);
  const KdeModel3d kde(X, 0.03);
  const auto ref = make_kl_reference(kde, 1500, 13);
  KSelectionOptions o;
  o.kmax = 5;
  o.threads = 1;
  const auto a = select_components(X, ref, o);
  o.threads = 3;
  const auto b = select_components(X, ref, o);
  ASSERT_EQ(a.candidates.size(), b.candidates.size());
  for (std::size_t i = 0; i < a.candidates.size(); ++i) {
    EXPECT_EQ(a.candidates[i].kl.kl, b.candidates[i].kl.kl);
    EXPECT_EQ(a.candidates[i].fit.history, b.candidates[i].fit.history);
  }
  EXPECT_EQ(a.chosen_components, b.chosen_components);
}

TEST(Kl, RejectsInvalidOptions) {
  Rng rng(8);
  const Eigen::Matrix3Xd X = three_clusters(10, rng);
  const KdeModel3d kde(X, 0.03);
  const auto ref = make_kl_reference(kde, 100, 1);
  KSelectionOptions o;
  o.kmax = 11;
  try {
    select_components(X, ref, o);
    ADD_FAILURE() << "no exception";
  } catch (const ValueError& e) {
    EXPECT_NE(std::string(e.what()).find("kmax = 11, expected 1 <= kmax <= min(N = 10, 75)"),
              std::string::npos)
        << e.what();
  }
  o.kmax = 0;
  EXPECT_THROW(select_components(X, ref, o), ValueError);
  // the EM streams of K > 75 would be the KL references' ones
  EXPECT_NE(em_seed_for(1, 75), kl_seed_for(1, 0));
  EXPECT_THROW(em_seed_for(1, 76), ValueError);
  EXPECT_THROW(kl_seed_for(1, kNumEndEffectors), ValueError);
  const Eigen::Matrix3Xd Y = three_clusters(120, rng);  // kmax = 76 <= N
  o.kmax = 76;
  EXPECT_THROW(select_components(Y, ref, o), ValueError);
  o.kmax = 0;
  EXPECT_THROW(select_components(X, ref, o), ValueError);
  EXPECT_THROW(make_kl_reference(kde, 1, 1), ValueError);
  EXPECT_EQ(k_selection_method_from_string("bisection"), KSelectionMethod::Bisection);
  EXPECT_THROW(k_selection_method_from_string("golden"), ValueError);
}

}  // namespace
}  // namespace proxima

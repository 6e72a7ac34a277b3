#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Dense>

#include "proxima/core/random.hpp"
#include "proxima/solver/derivative_check.hpp"
#include "proxima/solver/kkt.hpp"
#include "test_problems.hpp"

namespace proxima {
namespace {

using solver::KktOptions;
using solver::KktSystem;
using solver::Ordering;
using solver::SparsityPattern;
using solver::Vec;
using test::Mat;

/// A random KKT instance: patterns, values and the same matrix built densely, independently of kkt.hpp.
struct RandomKkt {
  Eigen::Index n, m, mi;
  SparsityPattern H, Jc, Jg;
  Vec h, jc, jg, w, dx, dy;
  std::vector<Eigen::Index> stages;

  RandomKkt(Eigen::Index n_, Eigen::Index m_, Eigen::Index mi_, Rng& rng, bool convex, bool duplicates)
      : n(n_), m(m_), mi(mi_), H(n_, n_), Jc(m_, n_), Jg(mi_, n_) {
    for (Eigen::Index i = 0; i < n; ++i) H.add(i, i);
    for (Eigen::Index k = 0; k < 2 * n; ++k) {
      Eigen::Index a = Eigen::Index(rng.index(std::uint64_t(n))), b = Eigen::Index(rng.index(std::uint64_t(n)));
      if (a < b) std::swap(a, b);
      if (a != b || duplicates) H.add(a, b);
    }
    for (Eigen::Index r = 0; r < m; ++r) {
      Jc.add(r, r);  // full row rank (with the values below)
      for (int k = 0; k < 3; ++k) Jc.add(r, Eigen::Index(rng.index(std::uint64_t(n))));
    }
    for (Eigen::Index r = 0; r < mi; ++r)
      for (int k = 0; k < 3; ++k) Jg.add(r, Eigen::Index(rng.index(std::uint64_t(n))));
    if (duplicates && mi > 0) Jg.add(0, Jg.cols[0]);  // a repeated column in one row
    h.resize(H.nnz());
    for (Eigen::Index k = 0; k < H.nnz(); ++k) h(k) = rng.normal();
    if (convex)
      for (Eigen::Index i = 0; i < n; ++i) h(i) = 2.0 * double(n) + std::fabs(h(i));  // diagonal dominance
    jc.resize(Jc.nnz());
    for (Eigen::Index k = 0; k < Jc.nnz(); ++k) jc(k) = rng.normal() + (k % 4 == 0 ? 4.0 : 0.0);
    jg.resize(Jg.nnz());
    for (Eigen::Index k = 0; k < Jg.nnz(); ++k) jg(k) = rng.normal();
    w.resize(mi);
    for (Eigen::Index r = 0; r < mi; ++r) w(r) = std::exp(rng.uniform(-3, 3));
    dx.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) dx(i) = std::exp(rng.uniform(-2, 2));
    dy = Vec::Zero(m);
    stages.resize(std::size_t(n));
    for (Eigen::Index i = 0; i < n; ++i) stages[std::size_t(i)] = i / 5;
  }

  Mat dense(double delta_w, double delta_c) const {
    Mat Hd = solver::dense_from_pattern(H, h, true);
    Mat Jcd = solver::dense_from_pattern(Jc, jc, false);
    Mat Jgd = solver::dense_from_pattern(Jg, jg, false);
    Mat K = Mat::Zero(n + m, n + m);
    K.topLeftCorner(n, n) = Hd + Jgd.transpose() * w.asDiagonal() * Jgd;
    K.topLeftCorner(n, n).diagonal() += dx + Vec::Constant(n, delta_w);
    K.topRightCorner(n, m) = Jcd.transpose();
    K.bottomLeftCorner(m, n) = Jcd;
    K.bottomRightCorner(m, m).diagonal() = dy - Vec::Constant(m, delta_c);
    return K;
  }

  void assemble(KktSystem& kkt) const {
    kkt.assemble(h.data(), 1.0, jc.data(), jg.data(), w.data(), dx.data(), dy.data());
  }
};

TEST(Kkt, AssemblyMatchesDenseConstructionAndSolveIsAccurate) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    Rng rng(seed);
    RandomKkt p(60, 20, 25, rng, true, true);
    for (Ordering o : {Ordering::Natural, Ordering::Amd, Ordering::Metis, Ordering::Best}) {
      KktOptions opt;
      opt.ordering = o;
      KktSystem kkt(p.H, p.Jc, p.Jg, seed % 2 ? p.stages : std::vector<Eigen::Index>{}, opt);
      p.assemble(kkt);
      ASSERT_TRUE(kkt.factorize(0.0, 0.0));
      const Mat K = p.dense(0.0, opt.static_reg_dual);  // eps_d is part of K
      EXPECT_LT((kkt.to_dense() - K).cwiseAbs().maxCoeff(), 1e-12) << "seed " << seed;
      EXPECT_TRUE(kkt.inertia_is_correct());
      Vec b(p.n + p.m);
      for (Eigen::Index i = 0; i < b.size(); ++i) b(i) = rng.normal();
      Vec x(b.size());
      const double res = kkt.solve(b, x);
      EXPECT_LE(res, 1e-10) << "seed " << seed << " ordering " << solver::to_string(o);
      const Vec r = b - K * x;  // residual recomputed densely
      EXPECT_LE(r.lpNorm<Eigen::Infinity>() / b.lpNorm<Eigen::Infinity>(), 1e-10);
      const Vec xd = K.fullPivLu().solve(b);
      EXPECT_LT((x - xd).lpNorm<Eigen::Infinity>() / xd.lpNorm<Eigen::Infinity>(), 1e-9);
      Vec y(b.size());
      kkt.multiply(x, y);
      EXPECT_LT((y - K * x).lpNorm<Eigen::Infinity>(), 1e-10 * (1 + y.lpNorm<Eigen::Infinity>()));
    }
  }
}

TEST(Kkt, InertiaMatchesEigenvaluesOfIndefiniteMatrices) {
  int wrong_seen = 0;
  for (std::uint64_t seed = 20; seed < 30; ++seed) {
    Rng rng(seed);
    RandomKkt p(30, 10, 5, rng, false, false);  // indefinite Hessian block
    KktSystem kkt(p.H, p.Jc, p.Jg, {});
    p.assemble(kkt);
    for (double delta_w : {0.0, 1.0, 100.0}) {
      ASSERT_TRUE(kkt.factorize(delta_w, 1e-6));
      const double dc = 1e-6 + KktOptions().static_reg_dual;
      const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Mat>(p.dense(delta_w, dc)).eigenvalues();
      const solver::Inertia in = kkt.inertia();
      EXPECT_EQ(in.zero, 0);
      EXPECT_EQ(in.positive, (ev.array() > 0).count()) << "seed " << seed << " delta_w " << delta_w;
      EXPECT_EQ(in.negative, (ev.array() < 0).count()) << "seed " << seed << " delta_w " << delta_w;
      EXPECT_EQ(kkt.inertia_is_correct(), in.positive == p.n && in.negative == p.m);
      if (!kkt.inertia_is_correct()) ++wrong_seen;
    }
    // a large enough delta_w always restores the inertia (n, m)
    ASSERT_TRUE(kkt.factorize(1e4, 1e-6));
    EXPECT_TRUE(kkt.inertia_is_correct());
  }
  EXPECT_GT(wrong_seen, 0) << "the instances should include wrong inertia";
}

TEST(Kkt, RefinementRemovesThePivotFloorAndThePrimalShift) {
  // K = [0 J^T; J -eps_d I] with J square and invertible: in the natural ordering the first pivots are
  // exactly zero; they are floored (pivot_floor), or shifted (static_reg_primal), and the refinement
  // recovers the solution of K itself.
  Rng rng(5);
  const Eigen::Index n = 15;
  SparsityPattern H(n, n), Jc(n, n), Jg(0, n);
  for (Eigen::Index i = 0; i < n; ++i) H.add(i, i);
  for (Eigen::Index i = 0; i < n; ++i) {
    Jc.add(i, i);
    if (i + 1 < n) Jc.add(i, i + 1);
  }
  Vec h = Vec::Zero(n), jc(Jc.nnz());
  for (Eigen::Index k = 0; k < Jc.nnz(); ++k) jc(k) = (k % 2 == 0 ? 2.0 : 0.0) + rng.normal() * 0.3;
  Vec b(2 * n);
  for (Eigen::Index i = 0; i < b.size(); ++i) b(i) = rng.normal();
  KktOptions natural;
  natural.ordering = Ordering::Natural;
  KktOptions shifted = natural;
  shifted.static_reg_primal = 1e-8;
  shifted.pivot_floor = 0;
  for (const KktOptions& opt : {natural, shifted}) {
    KktSystem kkt(H, Jc, Jg, {}, opt);
    kkt.assemble(h.data(), 1.0, jc.data(), nullptr, nullptr, nullptr, nullptr);
    ASSERT_TRUE(kkt.factorize(0.0, 0.0));
    EXPECT_TRUE(kkt.inertia_is_correct());
    Vec x(2 * n);
    EXPECT_LE(kkt.solve(b, x), 1e-10);
    EXPECT_GT(kkt.last_unrefined_residual(), 1e-10) << "the perturbation should be visible before refinement";
    const Mat K = kkt.to_dense();
    EXPECT_EQ(K.topLeftCorner(n, n).norm(), 0.0);  // the stored matrix has no primal regularisation
    EXPECT_EQ(K(n, n), -opt.static_reg_dual);
    EXPECT_LT((K * x - b).lpNorm<Eigen::Infinity>(), 1e-10 * b.lpNorm<Eigen::Infinity>());
  }
}

TEST(Kkt, StageOrderingIsBandedForMultipleShooting) {
  test::LqOcp ocp(50, 9, 24, 1);
  SparsityPattern H, Jc, Jg;
  ocp.hessian_pattern(H);
  ocp.jacobian_eq_pattern(Jc);
  ocp.jacobian_ineq_pattern(Jg);
  KktOptions nat;
  nat.ordering = Ordering::Natural;
  KktSystem staged(H, Jc, Jg, ocp.variable_stages(), nat);
  KktSystem plain(H, Jc, Jg, {}, nat);  // variables first, then all rows
  const double nnz_band = staged.info().lnz;
  // the factor of a stage-ordered multiple-shooting KKT has O(N (nx + nu)^2) entries
  EXPECT_LT(nnz_band, 50.0 * 60 * 60);
  KktSystem best(H, Jc, Jg, ocp.variable_stages());  // Ordering::Best
  const auto& in = best.info();
  std::printf("lnz: staged natural %.0f, plain natural %.0f, amd %.0f, metis %.0f\n", nnz_band, plain.info().lnz,
              in.amd.lnz, in.metis.lnz);
  // the banded order is as good as the general-purpose orderings on this structure
  EXPECT_LT(nnz_band, 1.5 * in.amd.lnz);
  EXPECT_LT(nnz_band, 1.5 * in.metis.lnz);
  double fl_min = 1e300;
  for (const auto* o : {&in.natural, &in.amd, &in.metis})
    if (o->available) fl_min = std::min(fl_min, o->flops);
  // Best keeps the banded natural ordering when it is within 5% of the fewest flops
  EXPECT_LE(in.natural.flops, 1.05 * fl_min);
  EXPECT_EQ(in.chosen, Ordering::Natural);
  EXPECT_EQ(in.flops, in.natural.flops);
  // without stages (variables first, then rows) the natural order is worse and Best leaves it
  KktSystem plain_best(H, Jc, Jg, {});
  const auto& in2 = plain_best.info();
  EXPECT_GT(in2.natural.flops, 1.05 * std::min(in2.amd.flops, in2.metis.flops));
  EXPECT_NE(in2.chosen, Ordering::Natural);
  EXPECT_EQ(in2.flops, std::min(in2.amd.flops, in2.metis.flops));
}

TEST(Kkt, BadPatternsThrow) {
  SparsityPattern H(3, 3), Jc(1, 3), Jg(0, 3);
  H.add(0, 2);  // upper triangle
  EXPECT_THROW(KktSystem(H, Jc, Jg, {}), ValueError);
  SparsityPattern H2(3, 3);
  H2.add(1, 0);
  EXPECT_THROW(KktSystem(H2, Jc, Jg, {0, 1}), DimensionError);
  SparsityPattern Jbad(1, 4);
  EXPECT_THROW(KktSystem(H2, Jbad, Jg, {}), DimensionError);
}

}  // namespace
}  // namespace proxima

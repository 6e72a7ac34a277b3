#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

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

/// The data of a KKT instance (patterns and values), and the same matrix built densely from them,
/// independently of kkt.hpp.
struct KktInstance {
  Eigen::Index n = 0, m = 0, mi = 0;
  SparsityPattern H, Jc, Jg;
  Vec h, jc, jg, w, dx, dy;
  std::vector<Eigen::Index> stages;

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

/// A random KKT instance.
struct RandomKkt : KktInstance {
  RandomKkt(Eigen::Index n_, Eigen::Index m_, Eigen::Index mi_, Rng& rng, bool convex, bool duplicates) {
    n = n_;
    m = m_;
    mi = mi_;
    H = SparsityPattern(n_, n_);
    Jc = SparsityPattern(m_, n_);
    Jg = SparsityPattern(mi_, n_);
    for (Eigen::Index i = 0; i < n; ++i) H.add(i, i);
    for (Eigen::Index k = 0; k < 2 * n; ++k) {
      Eigen::Index a = Eigen::Index(rng.index(std::uint64_t(n))),
                   b = Eigen::Index(rng.index(std::uint64_t(n)));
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
  KktOptions met;
  met.ordering = Ordering::Metis;
  KktSystem metis(H, Jc, Jg, ocp.variable_stages(), met);
  std::printf("lnz: staged natural %.0f, plain natural %.0f, amd %.0f, metis %.0f\n", nnz_band,
              plain.info().lnz, in.amd.lnz, metis.info().metis.lnz);
  // the banded order is as good as the general-purpose orderings on this structure, which is why Best
  // does not run METIS on a staged NLP
  EXPECT_LT(nnz_band, 1.5 * in.amd.lnz);
  EXPECT_LT(nnz_band, 1.5 * metis.info().metis.lnz);
  EXPECT_LE(in.natural.flops, 1.05 * metis.info().metis.flops);
  EXPECT_FALSE(in.metis.available);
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

// --------------------------------------------------------------------------------------------------
// Control elimination (KktOptions::eliminate_controls)
// --------------------------------------------------------------------------------------------------

/// The KKT of an Nlp at a random point (random multipliers, interior-point weights and bound diagonal),
/// and the same matrix built densely from the patterns, independently of kkt.hpp.
struct NlpKkt : KktInstance {
  std::vector<solver::VariableBlock> blocks;

  NlpKkt(solver::Nlp& nlp, Rng& rng) {
    const solver::NlpDims d = nlp.dims();
    n = d.n;
    m = d.m_eq;
    mi = d.m_ineq;
    solver::NlpPatterns pat = solver::read_patterns(nlp, d, "NlpKkt");
    H = std::move(pat.hessian);
    Jc = std::move(pat.jacobian_eq);
    Jg = std::move(pat.jacobian_ineq);
    stages = nlp.variable_stages();
    blocks = nlp.control_blocks();
    Vec x(n), ye(m), yi(mi);
    for (Eigen::Index i = 0; i < n; ++i) x(i) = rng.uniform(-1, 1);
    for (Eigen::Index i = 0; i < m; ++i) ye(i) = rng.normal();
    for (Eigen::Index i = 0; i < mi; ++i) yi(i) = -std::exp(rng.uniform(-2, 1));
    h.resize(H.nnz());
    jc.resize(Jc.nnz());
    jg.resize(Jg.nnz());
    nlp.hessian(x, 1.0, ye, yi, h);
    nlp.jacobian_eq(x, jc);
    nlp.jacobian_ineq(x, jg);
    w.resize(mi);
    for (Eigen::Index r = 0; r < mi; ++r) w(r) = std::exp(rng.uniform(-3, 3));
    dx.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) dx(i) = rng.uniform(0, 1);
    dy = Vec::Zero(m);
  }

  KktSystem make(bool eliminate, Ordering o = Ordering::Best, bool fallback = true,
                 double signed_tol = KktOptions().signed_block_pivot_tol) const {
    KktOptions opt;
    opt.ordering = o;
    opt.eliminate_controls = eliminate;
    opt.full_factorization_fallback = fallback;
    opt.signed_block_pivot_tol = signed_tol;
    return KktSystem(H, Jc, Jg, stages, blocks, opt);
  }
};

/// Signs of the eigenvalues of a symmetric matrix: (positive, negative).
std::pair<Eigen::Index, Eigen::Index> eigen_signs(const Mat& K) {
  const Vec ev = Eigen::SelfAdjointEigenSolver<Mat>(K).eigenvalues();
  return {(ev.array() > 0).count(), (ev.array() < 0).count()};
}

// Declared row stages (Nlp::equality_row_stages, MultipleShootingRows) order each equality row with its
// stage; without them a row goes with its leftmost variable. A chain x_0 .. x_N (one variable per stage)
// with defects x_{k+1} - x_k and a periodic row x_N - x_0 declared with stage N.
TEST(Kkt, DeclaredRowStagesPlaceEachRowWithItsStage) {
  const Index N = 6, n = N + 1;
  solver::MultipleShootingRows rows(N + 1);
  SparsityPattern jac(N + 1, n);
  for (Index k = 0; k < N; ++k) {
    const Index r = rows.add_equality(k, 1);
    jac.add(r, k);
    jac.add(r, k + 1);
  }
  const Index periodic = rows.add_equality(N, 1);
  jac.add(periodic, N);
  jac.add(periodic, 0);
  std::vector<Index> stages(static_cast<std::size_t>(n));
  for (Index k = 0; k < n; ++k) stages[std::size_t(k)] = k;
  const Index m = rows.num_equality();
  auto position_of = [&](const std::vector<Index>& order, Index unknown) {
    return Index(std::find(order.begin(), order.end(), unknown) - order.begin());
  };
  const std::vector<Index> derived = solver::detail::natural_order(jac, stages, n, m);
  std::vector<Index> with_rows = stages;
  with_rows.insert(with_rows.end(), rows.equality_stages().begin(), rows.equality_stages().end());
  const std::vector<Index> declared = solver::detail::natural_order(jac, with_rows, n, m);
  // derived: the periodic row right after x_0 (its leftmost variable) with defect 0; declared: last
  EXPECT_LT(position_of(derived, n + periodic), position_of(derived, 1));
  EXPECT_EQ(position_of(declared, n + periodic), n + m - 1);
  // every other row keeps its place: right after its stage's variable
  for (Index k = 0; k < N; ++k) EXPECT_EQ(position_of(declared, n + k), position_of(declared, k) + 1) << k;
  // and the KKT system takes the n + m_eq stages
  SparsityPattern hess(n, n);
  hess.add_diagonal(0, 0, n);
  EXPECT_NO_THROW(KktSystem(hess, jac, SparsityPattern(0, n), with_rows));
  with_rows.pop_back();
  EXPECT_THROW(KktSystem(hess, jac, SparsityPattern(0, n), with_rows), DimensionError);
}

TEST(KktCondensed, SolveEqualsFullKktSolveWithTerminalAndMixedRows) {
  // controls coupled with their state (cross cost), their defect rows, an inequality row mixing x_k and
  // u_k, and (last interval) a terminal equality row: q_b = 2 nx, and 2 nx + 1 for the last block
  const int N = 12, nx = 4, nu = 3;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    test::CoupledOcp ocp(N, nx, nu, seed);
    Rng rng(seed + 100);
    const NlpKkt p(ocp, rng);
    KktSystem full = p.make(false);
    p.assemble(full);
    ASSERT_TRUE(full.factorize(0.0, 0.0));
    EXPECT_FALSE(full.eliminates());
    const double dc = KktOptions().static_reg_dual;
    const Mat K = p.dense(0.0, dc);
    const auto signs = eigen_signs(K);
    Vec b(p.n + p.m);
    for (Eigen::Index i = 0; i < b.size(); ++i) b(i) = rng.normal();
    Vec x_full(b.size());
    ASSERT_LE(full.solve(b, x_full), 1e-10);
    for (Ordering o : {Ordering::Natural, Ordering::Amd, Ordering::Best}) {
      KktSystem kkt = p.make(true, o);
      ASSERT_TRUE(kkt.eliminates());
      const solver::KktInfo& in = kkt.info();
      EXPECT_EQ(in.eliminated_blocks, N);
      EXPECT_EQ(in.coupled_blocks, 0);
      EXPECT_EQ(in.eliminated_variables, N * nu);
      EXPECT_EQ(in.reduced_dim, p.n + p.m - N * nu);
      EXPECT_EQ(in.max_neighbours, 2 * nx + 1);
      EXPECT_EQ(in.nnz, full.info().nnz);  // the same K
      p.assemble(kkt);
      ASSERT_TRUE(kkt.factorize(0.0, 0.0)) << "seed " << seed;
      EXPECT_FALSE(kkt.eliminated_block_indefinite());
      EXPECT_LT((kkt.to_dense() - K).cwiseAbs().maxCoeff(), 1e-12);
      // inertia: the blocks' sizes plus the Schur complement's pivots = the eigenvalue signs of K
      const solver::Inertia ic = kkt.inertia();
      EXPECT_EQ(ic.zero, 0);
      EXPECT_EQ(ic.positive, signs.first) << "seed " << seed;
      EXPECT_EQ(ic.negative, signs.second) << "seed " << seed;
      Vec x(b.size());
      const double res = kkt.solve(b, x);
      EXPECT_LE(res, 1e-10) << "seed " << seed << " ordering " << solver::to_string(o);
      const Vec r = b - K * x;  // residual recomputed densely against the original K
      EXPECT_LE(r.lpNorm<Eigen::Infinity>() / b.lpNorm<Eigen::Infinity>(), 1e-10);
      // the same primal step and the same multipliers as the full KKT
      EXPECT_LT((x.head(p.n) - x_full.head(p.n)).lpNorm<Eigen::Infinity>(),
                1e-9 * x_full.head(p.n).lpNorm<Eigen::Infinity>());
      EXPECT_LT((x.tail(p.m) - x_full.tail(p.m)).lpNorm<Eigen::Infinity>(),
                1e-9 * x_full.tail(p.m).lpNorm<Eigen::Infinity>());
      EXPECT_LT(std::fabs(x(p.n + p.m - 1) - x_full(p.n + p.m - 1)), 1e-9 * x_full.lpNorm<Eigen::Infinity>())
          << "the terminal row's multiplier";
      Vec y(b.size());
      kkt.multiply(x, y);
      EXPECT_LT((y - K * x).lpNorm<Eigen::Infinity>(), 1e-10 * (1 + y.lpNorm<Eigen::Infinity>()));
    }
  }
}

/// CoupledOcp's KKT with R - beta I, beta = 3 (R = I): the control blocks are indefinite unless the
/// bound diagonal and the condensed inequality weight make up for it; the bound diagonal is made large
/// on the blocks 0, 3, 6, 9.
struct IndefiniteBlocks {
  static constexpr int N = 10, nx = 3, nu = 2;
  test::CoupledOcp ocp{N, nx, nu, 5, 3.0};
  Rng rng{6};
  NlpKkt p{ocp, rng};
  IndefiniteBlocks() {
    const auto& L = ocp.layout();
    for (int k = 0; k < N; ++k) p.dx.segment(L.u_offset(k), nu).setConstant(k % 3 == 0 ? 5.0 : 0.5);
  }
  /// The first block (in elimination order) that is not positive definite, computed densely; -1 if none.
  Eigen::Index first_indefinite(double delta_w) const {
    const Mat K = p.dense(delta_w, KktOptions().static_reg_dual);
    for (int k = 0; k < N; ++k) {
      const Eigen::Index o = ocp.layout().u_offset(k);
      const Vec ev = Eigen::SelfAdjointEigenSolver<Mat>(K.block(o, o, nu, nu)).eigenvalues();
      if (ev.minCoeff() <= 0) return k;
    }
    return -1;
  }
};

TEST(KktCondensed, IndefiniteControlBlockFallsBackToTheFullFactorisation) {
  IndefiniteBlocks t;
  const NlpKkt& p = t.p;
  ASSERT_EQ(t.first_indefinite(0.0), 1);
  // full_factorization_fallback = true (the default), the signed factorisation of the blocks off
  KktSystem kkt = p.make(true, Ordering::Best, true, -1.0);
  KktSystem full = p.make(false);
  EXPECT_EQ(kkt.info().full_flops, 0.0);  // analysed when first needed
  p.assemble(kkt);
  p.assemble(full);
  Vec b(p.n + p.m), x(p.n + p.m), xf(p.n + p.m);
  for (Eigen::Index i = 0; i < b.size(); ++i) b(i) = t.rng.normal();
  for (double dw : {0.0, 1e-3, 10.0}) {
    const Eigen::Index fb = t.first_indefinite(dw);
    ASSERT_TRUE(kkt.factorize(dw, 0.0));
    ASSERT_TRUE(full.factorize(dw, 0.0));
    EXPECT_EQ(kkt.failed_block(), fb) << "delta_w " << dw;
    EXPECT_EQ(kkt.used_full_factorization(), fb >= 0) << "delta_w " << dw;
    EXPECT_FALSE(kkt.eliminated_block_indefinite());
    // the inertia of K itself (the eigenvalue signs), whether or not the fallback was taken
    const Mat K = p.dense(dw, KktOptions().static_reg_dual);
    const auto signs = eigen_signs(K);
    EXPECT_EQ(kkt.inertia().positive, signs.first) << "delta_w " << dw;
    EXPECT_EQ(kkt.inertia().negative, signs.second) << "delta_w " << dw;
    EXPECT_EQ(kkt.inertia_is_correct(), full.inertia_is_correct());
    EXPECT_LE(kkt.solve(b, x), 1e-10);
    EXPECT_LE(full.solve(b, xf), 1e-10);
    EXPECT_LT((K * x - b).lpNorm<Eigen::Infinity>(), 1e-10 * b.lpNorm<Eigen::Infinity>());
    EXPECT_LT((x - xf).lpNorm<Eigen::Infinity>(), 1e-9 * xf.lpNorm<Eigen::Infinity>());
  }
  EXPECT_EQ(t.first_indefinite(10.0), -1);
  EXPECT_EQ(kkt.num_full_factorizations(), 2);
  EXPECT_GT(kkt.info().full_flops, 0.0);
}

TEST(KktCondensed, IndefiniteControlBlocksAreEliminatedByTheirSignedFactorisation) {
  // the default: an indefinite K_b = L_b Sigma_b L_b^T; Haynsworth counts Sigma_b's -1s, so the
  // inertia is still K's, and the solve is K's, without the full factorisation
  IndefiniteBlocks t;
  const NlpKkt& p = t.p;
  KktSystem kkt = p.make(true);
  KktSystem full = p.make(false);
  p.assemble(kkt);
  p.assemble(full);
  Vec b(p.n + p.m), x(p.n + p.m), xf(p.n + p.m);
  for (Eigen::Index i = 0; i < b.size(); ++i) b(i) = t.rng.normal();
  int indefinite_cases = 0;
  for (double dw : {0.0, 1e-3, 0.3, 10.0}) {
    const bool indefinite = t.first_indefinite(dw) >= 0;
    indefinite_cases += indefinite;
    ASSERT_TRUE(kkt.factorize(dw, 0.0)) << "delta_w " << dw;
    ASSERT_TRUE(full.factorize(dw, 0.0));
    EXPECT_EQ(kkt.failed_block(), -1) << "delta_w " << dw;
    EXPECT_FALSE(kkt.used_full_factorization());
    const Mat K = p.dense(dw, KktOptions().static_reg_dual);
    const auto signs = eigen_signs(K);
    EXPECT_EQ(kkt.inertia().positive, signs.first) << "delta_w " << dw;
    EXPECT_EQ(kkt.inertia().negative, signs.second) << "delta_w " << dw;
    EXPECT_EQ(kkt.inertia().positive, full.inertia().positive);
    EXPECT_LE(kkt.solve(b, x), 1e-10);
    EXPECT_LE(full.solve(b, xf), 1e-10);
    EXPECT_LT((K * x - b).lpNorm<Eigen::Infinity>(), 1e-10 * b.lpNorm<Eigen::Infinity>());
    EXPECT_LT((x - xf).lpNorm<Eigen::Infinity>(), 1e-9 * xf.lpNorm<Eigen::Infinity>());
  }
  EXPECT_GE(indefinite_cases, 2);
  EXPECT_EQ(kkt.num_full_factorizations(), 0);
  EXPECT_EQ(kkt.info().full_flops, 0.0);  // never needed, never analysed
}

TEST(KktCondensed, SingularControlBlockFallsBackToTheFullFactorisation) {
  // a block with a zero pivot cannot be eliminated (Haynsworth needs K_b nonsingular): the fallback
  // factorises K, whose own inertia is then reported
  IndefiniteBlocks t;
  NlpKkt p = t.p;
  const auto& L = t.ocp.layout();
  // make u_1's first control free of curvature: zero its rows and columns in H and the bound diagonal
  const Eigen::Index u = L.u_offset(1);
  for (Eigen::Index k = 0; k < p.H.nnz(); ++k)
    if (p.H.rows[std::size_t(k)] == u || p.H.cols[std::size_t(k)] == u) p.h(k) = 0;
  for (Eigen::Index k = 0; k < p.Jg.nnz(); ++k)
    if (p.Jg.cols[std::size_t(k)] == u) p.jg(k) = 0;
  p.dx(u) = 0;
  KktSystem kkt = p.make(true);
  p.assemble(kkt);
  EXPECT_TRUE(kkt.factorize(0.0, 0.0));
  EXPECT_EQ(kkt.failed_block(), 1);
  EXPECT_TRUE(kkt.used_full_factorization());
  EXPECT_FALSE(kkt.eliminated_block_indefinite());
  EXPECT_EQ(kkt.num_full_factorizations(), 1);
}

TEST(KktCondensed, IndefiniteControlBlockIsDetectedAndCorrectedByDeltaW) {
  // full_factorization_fallback = false: the block is reported, and raising delta_w (the SQP's inertia
  // correction sequence) makes every block definite and then the inertia right
  IndefiniteBlocks t;
  const NlpKkt& p = t.p;
  Rng& rng = t.rng;
  auto first_indefinite = [&](double dw) { return t.first_indefinite(dw); };
  const double dc = KktOptions().static_reg_dual;
  KktSystem kkt = p.make(true, Ordering::Best, false, -1.0);
  KktSystem full = p.make(false);
  EXPECT_EQ(kkt.info().full_flops, 0.0);  // no fallback analysed
  p.assemble(kkt);
  p.assemble(full);
  ASSERT_EQ(first_indefinite(0.0), 1);
  EXPECT_FALSE(kkt.factorize(0.0, 0.0));
  EXPECT_TRUE(kkt.eliminated_block_indefinite());
  EXPECT_EQ(kkt.failed_block(), 1);
  EXPECT_FALSE(kkt.inertia_is_correct());
  EXPECT_EQ(kkt.inertia().zero, p.n + p.m);  // not established
  // the inertia correction's sequence: delta_w = 1e-4, then x 8, until the inertia is (n, m_eq)
  int indefinite_seen = 0, wrong_inertia_seen = 0;
  double dw = 1e-4;
  for (; dw < 1e6; dw *= 8) {
    const bool ok = kkt.factorize(dw, 0.0);
    const Eigen::Index fb = first_indefinite(dw);
    EXPECT_EQ(ok, fb < 0) << "delta_w " << dw;
    EXPECT_EQ(kkt.failed_block(), fb) << "delta_w " << dw;
    if (!ok) {
      ++indefinite_seen;
      continue;
    }
    // every block definite: the Haynsworth inertia equals the eigenvalue signs of K, and the full
    // factorisation's
    const auto signs = eigen_signs(p.dense(dw, dc));
    const solver::Inertia in = kkt.inertia();
    EXPECT_EQ(in.positive, signs.first) << "delta_w " << dw;
    EXPECT_EQ(in.negative, signs.second) << "delta_w " << dw;
    ASSERT_TRUE(full.factorize(dw, 0.0));
    EXPECT_EQ(full.inertia().positive, in.positive);
    EXPECT_EQ(full.inertia().negative, in.negative);
    if (kkt.inertia_is_correct()) break;
    ++wrong_inertia_seen;
  }
  EXPECT_GT(indefinite_seen, 0);
  ASSERT_TRUE(kkt.inertia_is_correct()) << "delta_w reached " << dw;
  const auto signs = eigen_signs(p.dense(dw, dc));
  EXPECT_EQ(signs.first, p.n);
  EXPECT_EQ(signs.second, p.m);
  // and the step is the full system's
  Vec b(p.n + p.m), x(p.n + p.m), xf(p.n + p.m);
  for (Eigen::Index i = 0; i < b.size(); ++i) b(i) = rng.normal();
  EXPECT_LE(kkt.solve(b, x), 1e-10);
  EXPECT_LE(full.solve(b, xf), 1e-10);
  EXPECT_LT((x - xf).lpNorm<Eigen::Infinity>(), 1e-9 * xf.lpNorm<Eigen::Infinity>());
  std::printf("indefinite blocks at %d delta_w values, wrong inertia at %d, correct at delta_w = %.3g\n",
              indefinite_seen, wrong_inertia_seen, dw);
}

TEST(KktCondensed, ReassemblyOverwritesEveryValueOnBothPaths) {
  // assemble() with every term present writes each value's first contribution (no memset); with a
  // term missing it clears and adds. Alternate both, with new values each time, and compare with the
  // dense construction after each assembly.
  test::CoupledOcp ocp(9, 3, 2, 31);
  Rng rng(32);
  NlpKkt p(ocp, rng);
  for (bool eliminate : {false, true}) {
    KktSystem kkt = p.make(eliminate);
    EXPECT_EQ(kkt.eliminates(), eliminate);
    for (int round = 0; round < 6; ++round) {
      for (Eigen::Index k = 0; k < p.h.size(); ++k) p.h(k) = rng.normal();
      for (Eigen::Index k = 0; k < p.jc.size(); ++k) p.jc(k) = rng.normal() + 2.0;
      for (Eigen::Index k = 0; k < p.jg.size(); ++k) p.jg(k) = rng.normal();
      for (Eigen::Index r = 0; r < p.mi; ++r) p.w(r) = std::exp(rng.uniform(-2, 2));
      for (Eigen::Index i = 0; i < p.n; ++i) p.dx(i) = 10.0 + rng.uniform(0, 1);
      for (Eigen::Index r = 0; r < p.m; ++r) p.dy(r) = -rng.uniform(0, 1);
      const bool without_hessian = round % 3 == 2;
      kkt.assemble(without_hessian ? nullptr : p.h.data(), 1.0, p.jc.data(), p.jg.data(), p.w.data(),
                   p.dx.data(), p.dy.data());
      ASSERT_TRUE(kkt.factorize(0.5, 0.0));
      Mat K = p.dense(0.5, KktOptions().static_reg_dual);
      if (without_hessian) K.topLeftCorner(p.n, p.n) -= solver::dense_from_pattern(p.H, p.h, true);
      EXPECT_LT((kkt.to_dense() - K).cwiseAbs().maxCoeff(), 1e-12)
          << "eliminate " << eliminate << " round " << round;
      Vec b(p.n + p.m), x(p.n + p.m);
      for (Eigen::Index i = 0; i < b.size(); ++i) b(i) = rng.normal();
      EXPECT_LE(kkt.solve(b, x), 1e-10);
      EXPECT_LT((K * x - b).lpNorm<Eigen::Infinity>(), 1e-10 * b.lpNorm<Eigen::Infinity>());
    }
  }
}

TEST(KktCondensed, RefinementRemovesThePrimalShift) {
  test::CoupledOcp ocp(8, 3, 2, 9);
  Rng rng(10);
  const NlpKkt p(ocp, rng);
  KktOptions opt;
  opt.static_reg_primal = 1e-5;  // on the blocks' and the Schur complement's primal diagonals
  opt.pivot_floor = 0;
  KktSystem kkt(p.H, p.Jc, p.Jg, p.stages, p.blocks, opt);
  ASSERT_TRUE(kkt.eliminates());
  p.assemble(kkt);
  ASSERT_TRUE(kkt.factorize(0.0, 0.0));
  Vec b(p.n + p.m), x(p.n + p.m);
  for (Eigen::Index i = 0; i < b.size(); ++i) b(i) = rng.normal();
  EXPECT_LE(kkt.solve(b, x), 1e-10);
  EXPECT_GT(kkt.last_unrefined_residual(), 1e-10) << "the shift should be visible before refinement";
  EXPECT_GT(kkt.last_refinement_steps(), 0);
  const Mat K = p.dense(0.0, opt.static_reg_dual);
  EXPECT_LT((K * x - b).lpNorm<Eigen::Infinity>(), 1e-10 * b.lpNorm<Eigen::Infinity>());
  EXPECT_LT((kkt.to_dense() - K).cwiseAbs().maxCoeff(), 1e-12);  // K itself holds no shift
  // the statistics are those of the last solve, also when it returns early
  Vec y(p.n + p.m);
  EXPECT_EQ(kkt.solve(Vec::Zero(p.n + p.m), y), 0.0);
  EXPECT_EQ(kkt.last_refinement_steps(), 0);
  EXPECT_EQ(kkt.last_unrefined_residual(), 0.0);
  ASSERT_GT(kkt.solve(b, x), -1.0);
  ASSERT_GT(kkt.last_refinement_steps(), 0);
  b(0) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(kkt.solve(b, y), std::numeric_limits<double>::infinity());
  EXPECT_EQ(kkt.last_refinement_steps(), 0);
  EXPECT_EQ(kkt.last_unrefined_residual(), std::numeric_limits<double>::infinity());
}

TEST(KktCondensed, BlocksCoupledWithAnEliminatedBlockStayInTheSparseSystem) {
  const int N = 9, nx = 3, nu = 2;
  test::CoupledOcp ocp(N, nx, nu, 12);
  const auto& L = ocp.layout();
  for (int via_inequality = 0; via_inequality < 2; ++via_inequality) {
    Rng rng(13);
    NlpKkt p(ocp, rng);
    // couple u_k and u_{k+1}: a Hessian entry, or an inequality row touching both
    for (int k = 0; k + 1 < N; ++k) {
      if (via_inequality) {
        const Eigen::Index r = p.Jg.nrows++;
        p.Jg.add(r, L.u_offset(k) + 1);
        p.Jg.add(r, L.u_offset(k + 1));
        p.jg.conservativeResize(p.Jg.nnz());
        p.jg.tail(2) << rng.normal(), rng.normal();
        p.w.conservativeResize(p.Jg.nrows);
        p.w(r) = std::exp(rng.uniform(-1, 1));
      } else {
        p.H.add(L.u_offset(k + 1), L.u_offset(k) + 1);
        p.h.conservativeResize(p.H.nnz());
        p.h(p.H.nnz() - 1) = 0.3 * rng.normal();
      }
    }
    p.mi = p.Jg.nrows;
    KktSystem kkt = p.make(true);
    // first come, first eliminated: u_0, u_2, u_4, ... eliminated, u_1, u_3, ... kept
    EXPECT_EQ(kkt.info().eliminated_blocks, (N + 1) / 2);
    EXPECT_EQ(kkt.info().coupled_blocks, N / 2);
    EXPECT_EQ(kkt.info().reduced_dim, p.n + p.m - nu * ((N + 1) / 2));
    p.assemble(kkt);
    ASSERT_TRUE(kkt.factorize(0.0, 0.0));
    const Mat K = p.dense(0.0, KktOptions().static_reg_dual);
    EXPECT_LT((kkt.to_dense() - K).cwiseAbs().maxCoeff(), 1e-12);
    const auto signs = eigen_signs(K);
    EXPECT_EQ(kkt.inertia().positive, signs.first);
    EXPECT_EQ(kkt.inertia().negative, signs.second);
    Vec b(p.n + p.m), x(p.n + p.m);
    for (Eigen::Index i = 0; i < b.size(); ++i) b(i) = rng.normal();
    EXPECT_LE(kkt.solve(b, x), 1e-10);
    EXPECT_LT((K * x - b).lpNorm<Eigen::Infinity>(), 1e-10 * b.lpNorm<Eigen::Infinity>());
  }
}

TEST(KktCondensed, OptionOffOrNoBlocksGivesTheFullPath) {
  test::CoupledOcp ocp(5, 2, 2, 3);
  Rng rng(4);
  const NlpKkt p(ocp, rng);
  KktSystem off = p.make(false);
  EXPECT_FALSE(off.eliminates());
  EXPECT_EQ(off.info().eliminated_blocks, 0);
  EXPECT_EQ(off.info().reduced_dim, p.n + p.m);
  KktSystem none(p.H, p.Jc, p.Jg, p.stages);  // no blocks given
  EXPECT_FALSE(none.eliminates());
  // empty blocks are ignored
  std::vector<solver::VariableBlock> empty{{3, 0}};
  KktSystem e(p.H, p.Jc, p.Jg, p.stages, empty, KktOptions());
  EXPECT_FALSE(e.eliminates());
}

TEST(KktCondensed, BadBlocksThrow) {
  test::CoupledOcp ocp(4, 2, 2, 3);
  Rng rng(4);
  const NlpKkt p(ocp, rng);
  for (bool eliminate : {true, false}) {
    KktOptions opt;
    opt.eliminate_controls = eliminate;
    const std::vector<solver::VariableBlock> outside{{p.n - 1, 2}}, negative{{-1, 2}},
        overlap{{2, 2}, {3, 2}};
    EXPECT_THROW(KktSystem(p.H, p.Jc, p.Jg, p.stages, outside, opt), DimensionError);
    EXPECT_THROW(KktSystem(p.H, p.Jc, p.Jg, p.stages, negative, opt), DimensionError);
    EXPECT_THROW(KktSystem(p.H, p.Jc, p.Jg, p.stages, overlap, opt), ValueError);
  }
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

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>

#include "proxima/core/random.hpp"
#include "proxima/solver/derivative_check.hpp"
#include "proxima/solver/nlp.hpp"
#include "test_problems.hpp"

namespace proxima {
namespace {

using solver::Vec;
using test::Mat;

// Every test problem's hand-written derivatives against central differences, at the standard start
// and at random points, with random multipliers.
TEST(NlpDerivatives, TestProblemsMatchFiniteDifferences) {
  std::vector<test::DenseProblem> all = test::hock_schittkowski_set();
  all.push_back(test::infeasible_circle());
  all.push_back(test::infeasible_linear());
  Rng rng(2024);
  for (const auto& p : all) {
    test::DenseNlp nlp(p);
    for (int trial = 0; trial < 4; ++trial) {
      Vec w = p.x0;
      if (trial > 0)
        for (Eigen::Index i = 0; i < w.size(); ++i) w(i) += rng.uniform(-0.5, 0.5);
      Vec ye(p.me), yi(p.mi);
      for (Eigen::Index i = 0; i < ye.size(); ++i) ye(i) = rng.normal();
      for (Eigen::Index i = 0; i < yi.size(); ++i) yi(i) = rng.normal();
      const double sigma = trial == 0 ? 1.0 : rng.uniform(0.1, 2.0);
      const solver::DerivativeErrors e = solver::check_derivatives(nlp, w, sigma, ye, yi);
      EXPECT_LT(e.gradient, 1e-7) << p.name << " trial " << trial;
      EXPECT_LT(e.jacobian_eq, 1e-7) << p.name << " trial " << trial;
      EXPECT_LT(e.jacobian_ineq, 1e-7) << p.name << " trial " << trial;
      EXPECT_LT(e.hessian, 1e-6) << p.name << " trial " << trial;
    }
  }
}

TEST(NlpDerivatives, SparseOcpMatchesFiniteDifferences) {
  test::LqOcp ocp(6, 3, 2, 5, 1.0, -0.5);
  const solver::NlpDims d = ocp.dims();
  Rng rng(3);
  Vec w(d.n), ye(d.m_eq), yi(d.m_ineq);
  for (Eigen::Index i = 0; i < d.n; ++i) w(i) = rng.normal();
  for (Eigen::Index i = 0; i < d.m_eq; ++i) ye(i) = rng.normal();
  for (Eigen::Index i = 0; i < d.m_ineq; ++i) yi(i) = rng.normal();
  EXPECT_LT(solver::check_derivatives(ocp, w, 0.7, ye, yi).max(), 1e-7);
}

TEST(NlpDerivatives, PendulumOcpMatchesFiniteDifferences) {
  test::PendulumOcp ocp(12, 1.2, 0.5);
  const solver::NlpDims d = ocp.dims();
  Rng rng(8);
  Vec w(d.n), ye(d.m_eq);
  for (Eigen::Index i = 0; i < d.n; ++i) w(i) = rng.uniform(-2, 2);
  for (Eigen::Index i = 0; i < d.m_eq; ++i) ye(i) = rng.normal();
  EXPECT_LT(solver::check_derivatives(ocp, w, 1.3, ye, Vec(0)).max(), 1e-7);
}

TEST(NlpDerivatives, CoupledOcpMatchesFiniteDifferences) {
  for (double beta : {0.0, 3.0}) {
    test::CoupledOcp ocp(7, 3, 2, 11, beta);
    const solver::NlpDims d = ocp.dims();
    Rng rng(9);
    Vec w(d.n), ye(d.m_eq), yi(d.m_ineq);
    for (Eigen::Index i = 0; i < d.n; ++i) w(i) = rng.uniform(-1.5, 1.5);
    for (Eigen::Index i = 0; i < d.m_eq; ++i) ye(i) = rng.normal();
    for (Eigen::Index i = 0; i < d.m_ineq; ++i) yi(i) = rng.normal();
    EXPECT_LT(solver::check_derivatives(ocp, w, 0.8, ye, yi).max(), 1e-7) << "beta " << beta;
  }
}

// The checker itself must catch a wrong derivative.
class WrongHessian : public test::DenseNlp {
 public:
  WrongHessian() : DenseNlp(test::hs071()) {}
  bool hessian(const solver::VecCRef& w, double s, const solver::VecCRef& ye, const solver::VecCRef& yi,
               solver::VecRef v) override {
    DenseNlp::hessian(w, s, ye, yi, v);
    v(1) *= 1.01;  // (1, 0) entry off by 1 %
    return true;
  }
};

TEST(NlpDerivatives, CheckerDetectsAWrongHessianEntry) {
  WrongHessian nlp;
  const auto e = solver::check_derivatives(nlp, test::hs071().x0, 1.0, Vec::Ones(1), Vec::Ones(1));
  EXPECT_LT(e.gradient, 1e-7);
  EXPECT_GT(e.hessian, 1e-3);
}

/// HS71 with a broken pattern or a failing callback.
class BrokenNlp : public test::DenseNlp {
 public:
  enum Fault { HessianAboveDiagonal, JacobianOutOfRange, JacobianWrongSize, GradientFails };
  explicit BrokenNlp(Fault f) : DenseNlp(test::hs071()), fault_(f) {}
  void hessian_pattern(solver::SparsityPattern& s) const override {
    DenseNlp::hessian_pattern(s);
    if (fault_ == HessianAboveDiagonal) std::swap(s.rows[1], s.cols[1]);  // (0, 1) instead of (1, 0)
  }
  void jacobian_eq_pattern(solver::SparsityPattern& s) const override {
    DenseNlp::jacobian_eq_pattern(s);
    if (fault_ == JacobianOutOfRange) s.cols[2] = 4;  // n = 4: column 4 does not exist
    if (fault_ == JacobianWrongSize) s.nrows = 2;     // m_eq = 1
  }
  bool gradient(const solver::VecCRef& w, solver::VecRef g) override {
    DenseNlp::gradient(w, g);
    return fault_ != GradientFails;
  }

 private:
  Fault fault_;
};

TEST(NlpDerivatives, CheckerRefusesBadPatternsAndFailingCallbacks) {
  const Vec w = test::hs071().x0;
  auto message = [&](BrokenNlp::Fault f) -> std::string {
    BrokenNlp nlp(f);
    try {
      solver::check_derivatives(nlp, w, 1.0, Vec::Ones(1), Vec::Ones(1));
    } catch (const Error& e) {
      return e.what();
    }
    return "no exception";
  };
  EXPECT_THROW(
      {
        BrokenNlp nlp(BrokenNlp::HessianAboveDiagonal);
        solver::check_derivatives(nlp, w, 1.0, Vec::Ones(1), Vec::Ones(1));
      },
      ValueError);
  EXPECT_NE(message(BrokenNlp::HessianAboveDiagonal).find("hessian_pattern: entry 1 = (0, 1)"),
            std::string::npos);
  EXPECT_THROW(
      {
        BrokenNlp nlp(BrokenNlp::JacobianOutOfRange);
        solver::check_derivatives(nlp, w, 1.0, Vec::Ones(1), Vec::Ones(1));
      },
      DimensionError);
  EXPECT_NE(message(BrokenNlp::JacobianOutOfRange).find("jacobian_eq_pattern: entry 2 = (0, 4)"),
            std::string::npos);
  EXPECT_THROW(
      {
        BrokenNlp nlp(BrokenNlp::JacobianWrongSize);
        solver::check_derivatives(nlp, w, 1.0, Vec::Ones(1), Vec::Ones(1));
      },
      DimensionError);
  EXPECT_THROW(
      {
        BrokenNlp nlp(BrokenNlp::GradientFails);
        solver::check_derivatives(nlp, w, 1.0, Vec::Ones(1), Vec::Ones(1));
      },
      ValueError);
  EXPECT_NE(message(BrokenNlp::GradientFails).find("Nlp::gradient returned false"), std::string::npos);
}

TEST(SparsityPattern, BlocksHandOutColumnMajorOffsets) {
  solver::SparsityPattern p(5, 6);
  const Eigen::Index a = p.add_block(1, 2, 2, 3);
  const Eigen::Index b = p.add_lower_block(0, 3);
  const Eigen::Index c = p.add_diagonal(3, 4, 2);
  EXPECT_EQ(a, 0);
  EXPECT_EQ(b, 6);
  EXPECT_EQ(c, 12);
  EXPECT_EQ(p.nnz(), 14);
  Vec v = Vec::Zero(p.nnz());
  Mat B(2, 3);
  B << 1, 2, 3, 4, 5, 6;
  solver::write_block(v, a, B);
  Mat S(3, 3);
  S << 10, 11, 12, 11, 13, 14, 12, 14, 15;
  solver::write_lower_block(v, b, S);
  v.segment(c, 2) << 20, 21;
  Mat expect = Mat::Zero(5, 6);
  expect.block(1, 2, 2, 3) += B;
  for (int j = 0; j < 3; ++j)
    for (int i = j; i < 3; ++i) expect(i, j) += S(i, j);
  expect(3, 4) += 20;
  expect(4, 5) += 21;
  EXPECT_EQ((solver::dense_from_pattern(p, v, false) - expect).cwiseAbs().maxCoeff(), 0.0);
}

TEST(SparsityPattern, CheckNamesTheBadEntry) {
  solver::SparsityPattern p(3, 3);
  p.add(0, 1);  // above the diagonal
  try {
    p.check("Hessian", 3, 3, true);
    FAIL();
  } catch (const ValueError& e) {
    EXPECT_NE(std::string(e.what()).find("entry 0 = (0, 1)"), std::string::npos) << e.what();
  }
  solver::SparsityPattern q(3, 3);
  q.add(3, 0);
  EXPECT_THROW(q.check("J", 3, 3, false), DimensionError);
  EXPECT_THROW(p.check("J", 4, 3, false), DimensionError);
}

TEST(MultipleShootingLayout, OffsetsStagesAndDefectBlocks) {
  solver::MultipleShootingLayout L(3, 2, std::vector<Eigen::Index>{1, 3, 2});
  EXPECT_EQ(L.num_variables(), 2 + 1 + 2 + 3 + 2 + 2 + 2);
  EXPECT_EQ(L.x_offset(0), 0);
  EXPECT_EQ(L.u_offset(0), 2);
  EXPECT_EQ(L.x_offset(1), 3);
  EXPECT_EQ(L.u_offset(1), 5);
  EXPECT_EQ(L.x_offset(2), 8);
  EXPECT_EQ(L.u_offset(2), 10);
  EXPECT_EQ(L.x_offset(3), 12);
  const std::vector<Eigen::Index> st = L.variable_stages();
  const std::vector<Eigen::Index> expect_st{0, 0, 0, 1, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3};
  EXPECT_EQ(st, expect_st);
  // defect of interval 1 in rows [4, 6): [-A, -B, I]
  solver::SparsityPattern J(6, L.num_variables());
  const auto d = L.add_defect_pattern(J, 4, 1);
  Vec v = Vec::Zero(J.nnz());
  Mat A(2, 2), B(2, 3);
  A << 1, 2, 3, 4;
  B << 5, 6, 7, 8, 9, 10;
  solver::write_block(v, d.dx, -A);
  solver::write_block(v, d.du, -B);
  v.segment(d.dnext, 2).setOnes();
  const Mat Jd = solver::dense_from_pattern(J, v, false);
  EXPECT_EQ((Jd.block(4, 3, 2, 2) + A).norm(), 0.0);
  EXPECT_EQ((Jd.block(4, 5, 2, 3) + B).norm(), 0.0);
  EXPECT_EQ((Jd.block(4, 8, 2, 2) - Mat::Identity(2, 2)).norm(), 0.0);
  EXPECT_EQ(Jd.topRows(4).norm(), 0.0);
  EXPECT_THROW(L.add_defect_pattern(J, 0, 3), DimensionError);
  EXPECT_THROW(solver::MultipleShootingLayout(2, 3, std::vector<Eigen::Index>{1}), DimensionError);
  // every entry point taking a user k checks it: stages in [0, N], intervals in [0, N)
  solver::SparsityPattern H(L.num_variables(), L.num_variables());
  EXPECT_EQ(L.add_stage_hessian_pattern(H, 3), 0);  // x_N alone
  EXPECT_EQ(H.nnz(), 3);
  EXPECT_THROW(L.add_stage_hessian_pattern(H, 4), DimensionError);
  EXPECT_THROW(L.add_stage_hessian_pattern(H, -1), DimensionError);
  EXPECT_EQ(H.nnz(), 3);
  EXPECT_THROW(L.x_offset(4), DimensionError);
  EXPECT_THROW(L.x_offset(-1), DimensionError);
  EXPECT_THROW(L.u_offset(3), DimensionError);
  EXPECT_THROW(L.u_offset(-1), DimensionError);
  EXPECT_THROW(L.nu(3), DimensionError);
  EXPECT_THROW(L.nu(-1), DimensionError);
  EXPECT_EQ(L.nu(2), 2);
  try {
    L.u_offset(3);
  } catch (const DimensionError& e) {
    EXPECT_NE(std::string(e.what()).find("u_offset: interval 3 outside [0, 3)"), std::string::npos)
        << e.what();
  }
}

TEST(MultipleShootingLayout, ControlBlocksAreTheControlsAndSkipEmptyIntervals) {
  solver::MultipleShootingLayout L(4, 2, std::vector<Eigen::Index>{1, 0, 3, 2});
  const std::vector<solver::VariableBlock> b = L.control_blocks();
  ASSERT_EQ(b.size(), 3u);                        // interval 1 has no control
  const Eigen::Index expect_off[3] = {2, 7, 12};  // x0 u0 | x1 | x2 u2 | x3 u3 | x4
  const Eigen::Index expect_size[3] = {1, 3, 2};
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(b[std::size_t(i)].offset, expect_off[i]);
    EXPECT_EQ(b[std::size_t(i)].size, expect_size[i]);
  }
  EXPECT_EQ(L.u_offset(2), 7);
  EXPECT_EQ(L.u_offset(3), 12);
}

TEST(MultipleShootingRows, BlocksGetConsecutiveRowsAndTheirStages) {
  solver::MultipleShootingRows rows(3);
  EXPECT_EQ(rows.add_equality(0, 2), 0);
  EXPECT_EQ(rows.add_equality(1, 3), 2);
  EXPECT_EQ(rows.add_inequality(2, 2), 0);
  EXPECT_EQ(rows.add_equality(2, 1), 5);
  EXPECT_EQ(rows.add_inequality(0, 1), 2);
  EXPECT_EQ(rows.add_equality(1, 0), 6);  // an empty block: no row
  EXPECT_EQ(rows.num_equality(), 6);
  EXPECT_EQ(rows.num_inequality(), 3);
  EXPECT_EQ(rows.equality_stages(), (std::vector<Index>{0, 0, 1, 1, 1, 2}));
  EXPECT_EQ(rows.inequality_stages(), (std::vector<Index>{2, 2, 0}));
  EXPECT_THROW(rows.add_equality(3, 1), DimensionError);
  EXPECT_THROW(rows.add_inequality(-1, 1), DimensionError);
  EXPECT_THROW(rows.add_equality(0, -1), ValueError);
  EXPECT_THROW(solver::MultipleShootingRows(0), ValueError);
}

}  // namespace
}  // namespace proxima

// Tests of centroidal/dynamics.hpp: values against an independent sum, Jacobians against central
// finite differences and automatic differentiation, structured products against dense ones, no heap.
#include "support/no_malloc.hpp"  // first: counts heap allocations

#include <gtest/gtest.h>

#include <limits>
#include <unsupported/Eigen/AutoDiff>

#include "proxima/centroidal/dynamics.hpp"
#include "proxima/core/numdiff.hpp"
#include "proxima/core/random.hpp"
#include "support/centroidal_random.hpp"

namespace proxima {
namespace {

using Model = CentroidalModeld;

Model random_model(Rng& rng, int n) {
  return test::random_centroidal_model(rng, n, 0.5);
}
Model::State random_state(Rng& rng) {
  return test::random_centroidal_state(rng);
}
Model::Control random_control(Rng& rng, const Model& m) {
  return test::random_centroidal_control(rng, m);
}

TEST(CentroidalDynamics, ValueMatchesTheDefinitionPointByPoint) {
  Rng rng(1);
  for (int n : {0, 1, 4, 8, 16}) {
    const Model m = random_model(rng, n);
    Model::Data d(m);
    const Model::State x = random_state(rng);
    const Model::Control u = random_control(rng, m);
    Model::State xdot;
    m.calc(d, x, u, xdot);
    // independent: m cddot = sum f + m g; Ldot = sum (p_k - c) x f_k, accumulated here in another order
    Vec3d F = Vec3d::Zero(), Ldot = Vec3d::Zero();
    const Vec3d c = x.head<3>();
    for (int k = n - 1; k >= 0; --k) {
      const Vec3d f = u.segment<3>(3 * k);
      const Vec3d r = m.points.col(k) - c;
      F += f;
      Ldot +=
          Vec3d(r.y() * f.z() - r.z() * f.y(), r.z() * f.x() - r.x() * f.z(), r.x() * f.y() - r.y() * f.x());
    }
    EXPECT_LT((xdot.head<3>() - x.segment<3>(3)).norm(), 1e-15);
    EXPECT_LT((m.mass * xdot.segment<3>(3) - (F + m.mass * Vec3d(0, 0, -9.81))).norm(),
              1e-10 * (1 + F.norm()));
    EXPECT_LT((xdot.tail<3>() - Ldot).norm(), 1e-11 * (1 + Ldot.norm())) << "n = " << n;
  }
}

TEST(CentroidalDynamics, JacobiansMatchCentralFiniteDifferences) {
  Rng rng(2);
  for (int n : {1, 4, 8, 12}) {
    const Model m = random_model(rng, n);
    Model::Data d(m);
    const Model::State x = random_state(rng);
    const Model::Control u = random_control(rng, m);
    m.calc_diff(d, x, u);
    auto fx_of = [&](const VecXd& xv) {
      Model::Data dd(m);
      Model::State xdot;
      m.calc(dd, Model::State(xv), u, xdot);
      return VecXd(xdot);
    };
    auto fu_of = [&](const VecXd& uv) {
      Model::Data dd(m);
      Model::State xdot;
      m.calc(dd, x, Model::Control(uv), xdot);
      return VecXd(xdot);
    };
    const MatXd Jx = numdiff::jacobian<double>(fx_of, VecXd(x));
    const MatXd Ju = numdiff::jacobian<double>(fu_of, VecXd(u));
    EXPECT_LT(numdiff::relative_error(MatXd(d.fx), Jx), 1e-6) << "n = " << n;
    EXPECT_LT(numdiff::relative_error(MatXd(d.fu), Ju), 1e-6) << "n = " << n;
    // the sparsity the structured products rely on
    EXPECT_EQ(d.fx.middleRows<3>(3).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(d.fx.rightCols<3>().cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(d.fu.topRows<3>().cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(CentroidalDynamics, JacobiansMatchAutomaticDifferentiation) {
  using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, Eigen::Dynamic, 1>>;
  using ModelAD = CentroidalModel<AD>;
  Rng rng(3);
  const Model m = random_model(rng, 8);
  Model::Data d(m);
  const Model::State x = random_state(rng);
  const Model::Control u = random_control(rng, m);
  m.calc_diff(d, x, u);
  const int nz = 9 + int(m.nu());
  ModelAD::Points P = m.points.cast<AD>();
  const ModelAD mad(AD(m.mass), P);
  ModelAD::Data dad(mad);
  ModelAD::State xa;
  ModelAD::Control ua(m.nu());
  for (int i = 0; i < 9; ++i) xa(i) = AD(x(i), nz, i);
  for (int i = 0; i < m.nu(); ++i) ua(i) = AD(u(i), nz, 9 + i);
  ModelAD::State xdot;
  mad.calc(dad, xa, ua, xdot);
  MatXd J(9, nz);
  for (int r = 0; r < 9; ++r) J.row(r) = xdot(r).derivatives().transpose();
  EXPECT_LT(numdiff::relative_error(MatXd(d.fx), MatXd(J.leftCols(9))), 1e-14);
  EXPECT_LT(numdiff::relative_error(MatXd(d.fu), MatXd(J.rightCols(m.nu()))), 1e-14);
}

TEST(CentroidalDynamics, FloatInstantiationAgreesWithDouble) {
  using Modelf = CentroidalModel<float>;
  Rng rng(4);
  const Model m = random_model(rng, 8);
  const Model::State x = random_state(rng);
  const Model::Control u = random_control(rng, m);
  Model::Data d(m);
  Model::State xdot;
  m.calc(d, x, u, xdot);
  Modelf::Points Pf = m.points.cast<float>();
  const Modelf mf(float(m.mass), Pf);
  Modelf::Data df(mf);
  Modelf::State xdotf;
  mf.calc(df, x.cast<float>(), u.cast<float>(), xdotf);
  EXPECT_LT(numdiff::relative_error(xdotf.cast<double>().eval(), xdot), 1e-5);
}

TEST(CentroidalDynamics, StructuredProductsEqualDenseProducts) {
  Rng rng(5);
  const Model m = random_model(rng, 8);
  Model::Data d(m);
  const Model::State x = random_state(rng);
  const Model::Control u = random_control(rng, m);
  m.calc_diff(d, x, u);
  Model::StateJacobian fx;
  Model::ControlJacobian fu(9, m.nu());
  m.assign_fx(d, fx);
  m.assign_fu(d, fu);
  EXPECT_EQ((fx - d.fx).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((fu - d.fu).cwiseAbs().maxCoeff(), 0.0);
  Model::ControlJacobian A(9, m.nu()), out(9, m.nu());
  for (int i = 0; i < A.size(); ++i) A.data()[i] = rng.uniform(-1, 1);
  for (int i = 0; i < out.size(); ++i) out.data()[i] = rng.uniform(-1, 1);
  const MatXd expected = MatXd(out) + 0.37 * MatXd(d.fx) * MatXd(A);
  m.add_fx_times(d, 0.37, A, out);
  EXPECT_LT(numdiff::relative_error(MatXd(out), expected), 1e-15);
}

TEST(CentroidalDynamics, RejectsBadModels) {
  Model::Points P = Model::Points::Zero(3, 4);
  EXPECT_THROW(Model(0.0, P), ValueError);
  EXPECT_THROW(Model(-1.0, P), ValueError);
  EXPECT_THROW(Model(std::numeric_limits<double>::infinity(), P), ValueError);
  {
    const Model m(1.0, P);
    Model::Data d(m);
    Model::State xdot;
    EXPECT_THROW(m.calc(d, Model::State::Zero(), Model::Control::Zero(9), xdot), DimensionError);
  }
  Eigen::Matrix3Xd too_many = Eigen::Matrix3Xd::Zero(3, kMaxContactPoints + 1);
  EXPECT_THROW(Model(1.0, too_many), DimensionError);
  Eigen::MatrixXd wrong_rows = Eigen::MatrixXd::Zero(2, 4);
  try {
    Model(1.0, wrong_rows);
    FAIL() << "no throw";
  } catch (const DimensionError& e) {
    EXPECT_NE(std::string(e.what()).find("2 rows, expected 3"), std::string::npos) << e.what();
  }
}

TEST(CentroidalDynamics, CalcAndCalcDiffAllocateNothing) {
  Rng rng(6);
  Model m = random_model(rng, 8);
  Model::Data d(m);
  const Model::State x = random_state(rng);
  const Model::Control u = random_control(rng, m);
  Model::Points P4 = m.points.leftCols(4);
  Model::State xdot;
  {
    test::NoMallocScope guard;
    m.calc(d, x, u, xdot);
    m.calc_diff(d, x, u);
    m.set_contact_points(P4);  // fixed capacity: a phase change allocates nothing either
    m.calc_diff(d, x, Model::Control(u.head(12)));
    EXPECT_EQ(guard.allocations(), 0);
  }
  EXPECT_EQ(d.fu.cols(), 12);
}

}  // namespace
}  // namespace proxima

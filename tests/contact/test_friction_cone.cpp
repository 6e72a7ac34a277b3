// Tests of contact/friction_cone.hpp: values against the local-frame definition, Jacobians and the
// Hessian against central finite differences, the pyramid inscribed in the exact cone, no heap.
#include "support/no_malloc.hpp"  // first: counts heap allocations

#include <gtest/gtest.h>

#include <cmath>

#include "proxima/contact/friction_cone.hpp"
#include "proxima/core/config.hpp"
#include "proxima/core/numdiff.hpp"
#include "proxima/core/random.hpp"
#include "proxima/kinematics/se3.hpp"

namespace proxima {
namespace {

// A random orthonormal frame (t1, t2, n) as the columns of a rotation.
Mat3d random_frame(Rng& rng) {
  return exp3(Vec3d(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2)));
}

Vec3d random_force(Rng& rng) {
  return Vec3d(rng.uniform(-60, 60), rng.uniform(-60, 60), rng.uniform(-20, 200));
}

std::vector<FrictionConed> cones(const Mat3d& R) {
  std::vector<FrictionConed> out;
  for (double fmax : {0.0, 150.0}) {
    out.emplace_back(0.3, R.col(2), R.col(0), ConeSpec{ConeModel::Quadratic, 4}, fmax);
    for (int m : {3, 4, 8, 16})
      out.emplace_back(0.3, R.col(2), R.col(0), ConeSpec{ConeModel::Pyramid, m}, fmax);
  }
  return out;
}

TEST(FrictionCone, QuadraticValuesMatchTheLocalDefinition) {
  Rng rng(1);
  for (int trial = 0; trial < 50; ++trial) {
    const Mat3d R = random_frame(rng);
    const FrictionConed cone(0.3, R.col(2), R.col(0), ConeSpec{ConeModel::Quadratic, 4}, 150.0);
    const Vec3d fl = random_force(rng);  // local (ft1, ft2, fn)
    const Vec3d f = R * fl;
    VecXd g(cone.rows());
    cone.calc(f, g);
    ASSERT_EQ(cone.rows(), 3);
    EXPECT_NEAR(g(0), fl(2), 1e-12);
    EXPECT_NEAR(g(1), 0.09 * fl(2) * fl(2) - fl(0) * fl(0) - fl(1) * fl(1), 1e-9);
    EXPECT_NEAR(g(2), 150.0 - fl(2), 1e-12);
    EXPECT_NEAR(cone.soc_margin(f), 0.3 * fl(2) - std::hypot(fl(0), fl(1)), 1e-11);
    // the smooth form and the SOC form agree on membership
    EXPECT_EQ(g(0) >= 0 && g(1) >= 0, cone.soc_margin(f) >= 0);
    const Vec3d tz = cone.soc_map() * f;
    EXPECT_NEAR(tz(0) - tz.tail<2>().norm(), cone.soc_margin(f), 1e-11);
  }
}

TEST(FrictionCone, JacobiansOfBothModelsMatchFiniteDifferences) {
  Rng rng(2);
  for (int trial = 0; trial < 10; ++trial) {
    const Mat3d R = random_frame(rng);
    const Vec3d f = random_force(rng);
    for (const auto& cone : cones(R)) {
      MatXd J(cone.rows(), 3);
      cone.calc_diff(f, J);
      auto g_of = [&](const VecXd& ff) {
        VecXd g(cone.rows());
        cone.calc(Vec3d(ff), g);
        return g;
      };
      const MatXd Jfd = numdiff::jacobian<double>(g_of, VecXd(f));
      EXPECT_LT(numdiff::relative_error(J, Jfd), 1e-6)
          << to_string(cone.spec().model) << " " << cone.spec().facets;
    }
  }
}

TEST(FrictionCone, QuadraticHessianAndSocGradientMatchFiniteDifferences) {
  Rng rng(3);
  const Mat3d R = random_frame(rng);
  const FrictionConed cone(0.3, R.col(2), R.col(0));
  const Vec3d f = random_force(rng);
  auto grad1 = [&](const VecXd& ff) {
    MatXd J(2, 3);
    cone.calc_diff(Vec3d(ff), J);
    return VecXd(J.row(1).transpose());
  };
  Mat3d H = Mat3d::Zero();
  cone.add_hessian(Eigen::Vector2d(0.0, 1.0), H);
  EXPECT_LT(numdiff::relative_error(MatXd(H), numdiff::jacobian<double>(grad1, VecXd(f))), 1e-6);
  auto margin = [&](const VecXd& ff) { return cone.soc_margin(Vec3d(ff)); };
  EXPECT_LT(numdiff::relative_error(VecXd(cone.soc_margin_gradient(f)),
                                    numdiff::gradient<double>(margin, VecXd(f))),
            1e-6);
}

TEST(FrictionCone, PyramidLiesInsideTheExactConeAndTouchesItAtItsEdges) {
  Rng rng(4);
  for (int m : {3, 4, 5, 8, 16}) {
    const Mat3d R = random_frame(rng);
    const FrictionConed pyr(0.3, R.col(2), R.col(0), ConeSpec{ConeModel::Pyramid, m});
    const FrictionConed exact(0.3, R.col(2), R.col(0));
    int inside = 0;
    VecXd g(pyr.rows());
    for (int i = 0; i < 20000; ++i) {
      const double fn = rng.uniform(0, 200);  // tangential parts up to 0.4 fn: inside and outside
      const Vec3d f = R * Vec3d(rng.uniform(-0.4, 0.4) * fn, rng.uniform(-0.4, 0.4) * fn, fn);
      pyr.calc(f, g);
      if (g.minCoeff() >= 0) {
        ++inside;
        EXPECT_GE(exact.soc_margin(f), -1e-9 * f.norm()) << "m = " << m;
      }
    }
    EXPECT_GT(inside, 2000) << "m = " << m;  // the test saw the pyramid's interior
    // the m edges, at angles (2j + 1) pi / m, lie on the exact cone
    for (int j = 0; j < m; ++j) {
      const double th = (2 * j + 1) * kPi / m;
      const Vec3d f = R * Vec3d(0.3 * std::cos(th), 0.3 * std::sin(th), 1.0) * 100.0;
      pyr.calc(f, g);
      EXPECT_GT(g.minCoeff(), -1e-9);
      EXPECT_NEAR(exact.soc_margin(f), 0.0, 1e-9);
    }
    // the cone's axis is strictly inside: every facet at distance mu cos(pi/m) fn
    pyr.calc(R.col(2) * 100.0, g);
    EXPECT_NEAR(g.minCoeff(), 100.0 * 0.3 * std::cos(kPi / m), 1e-9);
  }
}

TEST(FrictionCone, RejectsBadParameters) {
  const Vec3d n = Vec3d::UnitZ(), t = Vec3d::UnitX();
  EXPECT_THROW(FrictionConed(0.0, n, t), ValueError);
  EXPECT_THROW(FrictionConed(0.3, n, t, ConeSpec{ConeModel::Pyramid, 2}), ValueError);
  EXPECT_THROW(FrictionConed(0.3, n, t, ConeSpec{ConeModel::Pyramid, kMaxConeFacets + 1}), ValueError);
  EXPECT_THROW(FrictionConed(0.3, n, Vec3d(1, 0, 1)), ValueError);
  EXPECT_THROW(FrictionConed(0.3, n, t, ConeSpec(), -1.0), ValueError);
  EXPECT_EQ(cone_model_from_string("pyramid"), ConeModel::Pyramid);
  EXPECT_THROW(cone_model_from_string("ice-cream"), ValueError);
  const FrictionConed pyr(0.3, n, t, ConeSpec{ConeModel::Pyramid, 6});
  Eigen::VectorXd g(3);
  EXPECT_THROW(pyr.calc(Vec3d(0, 0, 1), g), DimensionError);
  Eigen::MatrixXd dg(6, 2);
  EXPECT_THROW(pyr.calc_diff(Vec3d(0, 0, 1), dg), DimensionError);
}

TEST(ConeSpec, FacetsOnlyMatterForThePyramid) {
  EXPECT_EQ((ConeSpec{ConeModel::Quadratic, 4}), (ConeSpec{ConeModel::Quadratic, 8}));
  EXPECT_NE((ConeSpec{ConeModel::Pyramid, 4}), (ConeSpec{ConeModel::Pyramid, 8}));
  EXPECT_NE((ConeSpec{ConeModel::Pyramid, 4}), (ConeSpec{ConeModel::Quadratic, 4}));
}

TEST(FrictionCone, ValuesAndJacobiansAllocateNothing) {
  const FrictionConed q(0.3, Vec3d::UnitZ(), Vec3d::UnitX(), ConeSpec(), 100.0);
  const FrictionConed p(0.3, Vec3d::UnitZ(), Vec3d::UnitX(), ConeSpec{ConeModel::Pyramid, 8});
  VecXd g(20);
  MatXd J(20, 3);
  Eigen::Matrix<double, 3, 3> J3;
  const Vec3d f(1, 2, 30);
  {
    test::NoMallocScope guard;
    q.calc(f, g.segment(2, 3));
    q.calc_diff(f, J.middleRows(2, 3));
    q.calc_diff(f, J3);
    p.calc(f, g.segment(5, 8));
    p.calc_diff(f, J.middleRows(5, 8));
    EXPECT_EQ(guard.allocations(), 0);
  }
  EXPECT_EQ(J.row(2), J3.row(0));
}

}  // namespace
}  // namespace proxima

// Tests of ocp/stage.hpp and ocp/cone.hpp: RK4 is the exact flow of the centroidal dynamics under
// constant forces (1 and 4 sub-steps against the closed form written here); the closed-form second-
// order sensitivities against central differences of rk4_step_diff's Jacobians; the stage cost's
// gradient and exact Hessian against central differences (with a GMM term); the concave cone rows:
// the same set as the exact cone, their Jacobian and curvature against central differences.
#include <gtest/gtest.h>

#include "ocp/ocp_fixtures.hpp"
#include "proxima/core/numdiff.hpp"
#include "proxima/core/random.hpp"
#include "proxima/ocp/stage.hpp"
#include "support/centroidal_random.hpp"

namespace proxima {
namespace {

using ocp::Dynamics;
using ocp::Vec9d;

// The exact flow of xdot = (cdot, F/m + g, tau - c x F) over h with constant forces.
Vec9d exact_flow(const Dynamics& m, const Vec9d& x, const Dynamics::Control& u, double h) {
  Vec3d F = Vec3d::Zero(), tau = Vec3d::Zero();
  for (Index j = 0; j < m.num_points(); ++j) {
    F += u.segment<3>(3 * j);
    tau += m.points.col(j).cross(Vec3d(u.segment<3>(3 * j)));
  }
  const Vec3d a = F / m.mass + m.gravity;
  // c(s) = c + s v + s^2/2 a, L' = tau - c(s) x F: integrate c(s) over [0, h] by hand
  const Vec3d c = x.head<3>(), v = x.segment<3>(3), L = x.tail<3>();
  const Vec3d int_c = h * c + h * h / 2 * v + h * h * h / 6 * a;
  Vec9d out;
  out << c + h * v + h * h / 2 * a, v + h * a, L + h * tau - int_c.cross(F);
  return out;
}

ocp::StageModel random_stage(Rng& rng, int n, double h) {
  ocp::StageModel s;
  s.h = h;
  s.dynamics = test::random_centroidal_model(rng, n, 0.3);
  return s;
}

TEST(Stage, Rk4IsTheExactFlow) {
  Rng rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const auto s = random_stage(rng, 1 + trial % 12, rng.uniform(0.01, 0.5));
    const Vec9d x = test::random_centroidal_state(rng);
    const auto u = test::random_centroidal_control(rng, s.dynamics);
    const Vec9d ref = exact_flow(s.dynamics, x, u, s.h);
    for (int M : {1, 4}) {
      Rk4Data<Dynamics> d(s.dynamics);
      rk4_step(s.dynamics, d, x, u, s.h, M);
      EXPECT_LT((d.xnext - ref).cwiseAbs().maxCoeff(), 1e-12 * (1 + ref.cwiseAbs().maxCoeff()))
          << "M = " << M;
    }
  }
}

TEST(Stage, SecondOrderSensitivitiesMatchFiniteDifferences) {
  Rng rng(12);
  for (int trial = 0; trial < 10; ++trial) {
    const int n = 1 + trial % 8;
    const auto s = random_stage(rng, n, rng.uniform(0.02, 0.3));
    const Vec9d x = test::random_centroidal_state(rng);
    const auto u = test::random_centroidal_control(rng, s.dynamics);
    Vec9d y;
    for (int i = 0; i < 9; ++i) y(i) = rng.uniform(-2, 2);
    const Index nz = 9 + 3 * n;
    VecXd z(nz);
    z << x, u;
    // g(z) = -(dPhi/dz)^T y, the gradient of the defect's Lagrangian term -y^T Phi
    auto grad = [&](const VecXd& zz) {
      Rk4Data<Dynamics> d(s.dynamics);
      const Vec9d xx = zz.head<9>();
      const Dynamics::Control uu = zz.tail(3 * n);
      rk4_step_diff(s.dynamics, d, xx, uu, s.h, 2);
      VecXd g(nz);
      g.head<9>() = -d.dxnext_dx.transpose() * y;
      g.tail(3 * n) = -d.dxnext_du.transpose() * y;
      return g;
    };
    const MatXd H_fd = numdiff::jacobian<double>(grad, z);
    MatXd H = MatXd::Zero(nz, nz);
    ocp::stage_defect_hessian(s, y, H);
    EXPECT_LT((H - H_fd).cwiseAbs().maxCoeff(), 1e-6 * (1 + H_fd.cwiseAbs().maxCoeff())) << "trial " << trial;
    EXPECT_LT((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-15);
  }
}

TEST(Stage, CostGradientAndHessianMatchFiniteDifferences) {
  const auto& seq = test::sequence_of(test::kExperiments[0]);
  const ocp::Proxy proxy = test::proxy_of("hrp2", ocp::ProxyKind::Gmm);
  Rng rng(13);
  for (int trial = 0; trial < 6; ++trial) {
    const Phase& ph = seq.phase(trial % seq.size());
    ocp::StageModel s;
    s.h = 0.05;
    s.wx = 10;
    s.wu = trial % 2 ? 1e-6 : 0;
    s.force_scale = trial % 3 ? 550 : 1;
    s.dynamics = Dynamics(56.0, seq.world_points(trial % seq.size()));
    s.wi = trial % 3 == 1 ? 0 : 1e-5;
    s.internal = std::make_shared<const MatXd>(ocp::internal_force_projector(s.dynamics.points));
    for (const auto& c : ph.contacts)
      s.frames.push_back(ocp::ContactFrame{c.ee, c.placement.R, c.placement.p});
    ocp::StageData d(s, proxy);
    const Index nu = s.nu(), nz = 9 + nu;
    VecXd z(nz);
    // a CoM near the support, in the learned density's reach
    const Vec3d p0 = ph.contacts[0].placement.p;
    z.head<9>() << p0.x() + rng.uniform(-0.1, 0.1), rng.uniform(-0.15, 0.15), p0.z() + rng.uniform(0.7, 0.85),
        rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-1, 1),
        rng.uniform(-1, 1), rng.uniform(-1, 1);
    for (Index i = 0; i < nu; ++i) z(9 + i) = (rng.uniform(-20, 20) + (i % 3 == 2 ? 70 : 0)) / s.force_scale;
    auto f = [&](const VecXd& zz) { return ocp::stage_cost(s, d, proxy, zz.head<9>(), zz.tail(nu)); };
    Vec9d gx;
    Dynamics::Control gu(nu);
    ocp::stage_cost(s, d, proxy, z.head<9>(), z.tail(nu), &gx, &gu);
    VecXd g(nz);
    g << gx, gu;
    const VecXd g_fd = numdiff::gradient<double>(f, z);
    EXPECT_LT((g - g_fd).cwiseAbs().maxCoeff(), 1e-6 * (1 + g_fd.cwiseAbs().maxCoeff())) << "trial " << trial;
    auto grad = [&](const VecXd& zz) {
      Vec9d a;
      Dynamics::Control b(nu);
      ocp::stage_cost(s, d, proxy, zz.head<9>(), zz.tail(nu), &a, &b);
      VecXd out(nz);
      out << a, b;
      return out;
    };
    const MatXd H_fd = numdiff::jacobian<double>(grad, z);
    MatXd H = MatXd::Zero(nz, nz);
    ocp::stage_cost_hessian(s, d, proxy, z.head<9>(), z.tail(nu), 1.0, H);
    H.rightCols(nu) *= s.force_scale;  // stage_cost_hessian is in force units
    H.bottomRows(nu) *= s.force_scale;
    EXPECT_LT((H - H_fd).cwiseAbs().maxCoeff(), 1e-5 * (1 + H_fd.cwiseAbs().maxCoeff())) << "trial " << trial;
  }
}

TEST(Stage, InternalForceProjectorKeepsExactlyTheForcesWithNoNetWrench) {
  Rng rng(16);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 1 + trial % 12;
    const auto s = random_stage(rng, n, 0.05);
    const MatXd P = ocp::internal_force_projector(s.dynamics.points);
    ASSERT_EQ(P.rows(), 3 * n);
    // an orthogonal projector
    EXPECT_LT((P - P.transpose()).cwiseAbs().maxCoeff(), 1e-12) << "trial " << trial;
    EXPECT_LT((P * P - P).cwiseAbs().maxCoeff(), 1e-12) << "trial " << trial;
    // of rank 3n - rank(G): one point has no internal force, two have one (along their line), three or
    // more points in general position 3n - 6
    const int expected_rank = n == 1 ? 0 : n == 2 ? 1 : 3 * n - 6;
    EXPECT_NEAR(P.trace(), expected_rank, 1e-9) << "trial " << trial;
    // P f exerts no force and no torque about the origin, so the dynamics cannot see it
    const Vec9d x = test::random_centroidal_state(rng);
    const auto u = test::random_centroidal_control(rng, s.dynamics);
    const VecXd pu = P * u;
    Vec3d F = Vec3d::Zero(), tau = Vec3d::Zero();
    for (int j = 0; j < n; ++j) {
      F += pu.segment<3>(3 * j);
      tau += s.dynamics.points.col(j).cross(Vec3d(pu.segment<3>(3 * j)));
    }
    EXPECT_LT(F.norm() + tau.norm(), 1e-9 * (1 + u.norm())) << "trial " << trial;
    CentroidalData<double> d(s.dynamics);
    Vec9d xdot, xdot_squeezed;
    s.dynamics.calc(d, x, u, xdot);
    const Dynamics::Control squeezed = u + 1e3 * pu;
    s.dynamics.calc(d, x, squeezed, xdot_squeezed);
    EXPECT_LT((xdot - xdot_squeezed).cwiseAbs().maxCoeff(), 1e-9 * (1 + 1e3 * u.norm())) << "trial " << trial;
  }
}

TEST(Cone, ConcaveRowsDescribeTheExactCone) {
  Rng rng(14);
  for (int trial = 0; trial < 2000; ++trial) {
    Vec3d n(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    n.normalize();
    Vec3d t = n.unitOrthogonal();
    const double mu = rng.uniform(0.1, 1.0);
    const FrictionConed exact(mu, n, t);
    const ocp::PointCone cone(exact, ocp::ConeForm::Concave, 0.0);
    const Vec3d f(rng.uniform(-100, 100), rng.uniform(-100, 100), rng.uniform(-100, 100));
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1> g(cone.rows());
    const bool defined = cone.calc(f, g);
    EXPECT_EQ(defined, n.dot(f) > 0);
    if (defined) {
      EXPECT_EQ(g.minCoeff() >= 0, exact.in_exact_cone(f)) << "trial " << trial;
    }
  }
}

TEST(Cone, ConcaveRowDerivativesMatchFiniteDifferences) {
  Rng rng(15);
  for (int trial = 0; trial < 50; ++trial) {
    Vec3d n(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    n.normalize();
    const double fmax = trial % 2 ? 200.0 : 0.0;
    const FrictionConed exact(rng.uniform(0.2, 0.9), n, n.unitOrthogonal(), ConeSpec(), fmax);
    const ocp::PointCone cone(exact, ocp::ConeForm::Concave, 3.0);
    VecXd f(3);
    f << rng.uniform(-30, 30), rng.uniform(-30, 30), rng.uniform(-30, 30);
    f += (std::abs(n.dot(f)) + rng.uniform(5, 50)) * n;  // fn > 5
    const int r = cone.rows();
    auto g = [&](const VecXd& ff) {
      Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1> v(r);
      EXPECT_TRUE(cone.calc(Vec3d(ff), v));
      return VecXd(v);
    };
    Eigen::Matrix<double, Eigen::Dynamic, 3, 0, 3, 3> J(r, 3);
    cone.calc_diff(Vec3d(f), J);
    const MatXd J_fd = numdiff::jacobian<double>(g, f);
    EXPECT_LT((MatXd(J) - J_fd).cwiseAbs().maxCoeff(), 1e-7);
    const VecXd y = -VecXd::Random(r).cwiseAbs();
    auto gy = [&](const VecXd& ff) {
      Eigen::Matrix<double, Eigen::Dynamic, 3, 0, 3, 3> Jf(r, 3);
      cone.calc_diff(Vec3d(ff), Jf);
      return VecXd(Jf.transpose() * y);
    };
    const MatXd H_fd = numdiff::jacobian<double>(gy, f);
    Mat3d H = Mat3d::Zero();
    cone.add_hessian(Vec3d(f), y, H);
    EXPECT_LT((H - H_fd).cwiseAbs().maxCoeff(), 1e-6 * (1 + H_fd.cwiseAbs().maxCoeff()));
    // with y <= 0 the curvature y d2g is positive semidefinite (g concave)
    EXPECT_GE(Eigen::SelfAdjointEigenSolver<Mat3d>(H).eigenvalues().minCoeff(), -1e-12);
  }
}

}  // namespace
}  // namespace proxima

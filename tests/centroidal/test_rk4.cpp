// Tests of centroidal/rk4.hpp: sensitivities against central finite differences for the three tangent
// policies, agreement between them, order 4 on a smooth nonlinear problem with a closed-form solution,
// exactness on the centroidal dynamics (whose flow under constant forces is a polynomial of degree 3),
// the ballistic parabola under zero forces, and no heap allocation.
#include "support/no_malloc.hpp"  // first: counts heap allocations

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "proxima/centroidal/dynamics.hpp"
#include "proxima/centroidal/rk4.hpp"
#include "proxima/core/numdiff.hpp"
#include "proxima/core/random.hpp"
#include "support/centroidal_random.hpp"

namespace proxima {
namespace {

using Model = CentroidalModeld;

// A smooth nonlinear test dynamics with a closed-form flow (dense Jacobians only):
//   y' = u y (1 - y)  (logistic),   z' = y.
// With c = 1/y0 - 1: y(t) = 1 / (1 + c e^{-u t}),  z(t) = z0 + t + ln((1 + c e^{-u t}) / (1 + c)) / u.
struct Logistic {
  using Scalar = double;
  static constexpr int nx = 2;
  using State = Eigen::Vector2d;
  using Control = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 1, 1>;
  using StateJacobian = Eigen::Matrix2d;
  using ControlJacobian = Eigen::Matrix<double, 2, Eigen::Dynamic, 0, 2, 1>;
  struct Data {
    explicit Data(const Logistic&) : fu(2, 1) {}
    StateJacobian fx;
    ControlJacobian fu;
    double y = 0, g = 0;  // y and y (1 - y) at the last calc
  };
  Index nu() const { return 1; }
  void calc(Data& d, const State& x, const Control& u, State& xdot) const {
    d.y = x(0);
    d.g = x(0) * (1 - x(0));
    xdot << u(0) * d.g, x(0);
  }
  // reads only what calc stored (DenseTangent calls it right after calc at the same point): the
  // finite-difference checks below fail if that order is ever broken
  void calc_diff(Data& d, const State&, const Control& u) const {
    d.fx << u(0) * (1 - 2 * d.y), 0, 1, 0;
    d.fu << d.g, 0;
  }
  static State exact(const State& x0, double u, double t) {
    const double c = 1 / x0(0) - 1;
    const double e = c * std::exp(-u * t);
    return State(1 / (1 + e), x0(1) + t + std::log((1 + e) / (1 + c)) / u);
  }
};

Model random_model(Rng& rng, int n) {
  return test::random_centroidal_model(rng, n, 0.3);
}
Model::State random_state(Rng& rng) {
  return test::random_centroidal_state(rng);
}
Model::Control random_control(Rng& rng, const Model& m) {
  return test::random_centroidal_control(rng, m);
}

// Finite-difference Jacobian of (x, u) -> xnext, against the analytic sensitivities of `Policy`.
template <class Policy>
void check_sensitivities(const Model& m, const Model::State& x, const Model::Control& u, double dt, int M) {
  Rk4Data<Model, Policy> data(m);
  rk4_step_diff(m, data, x, u, dt, M);
  Rk4Data<Model, Policy> plain(m);
  rk4_step(m, plain, x, u, dt, M);
  EXPECT_LT((plain.xnext - data.xnext).norm(), 1e-14 * (1 + data.xnext.norm()));
  const Index nu = m.nu();
  VecXd z(9 + nu);
  z << x, u;
  auto flow = [&](const VecXd& zz) {
    Rk4Data<Model, Policy> dd(m);
    rk4_step(m, dd, Model::State(zz.head<9>()), Model::Control(zz.tail(nu)), dt, M);
    return VecXd(dd.xnext);
  };
  const MatXd J = numdiff::jacobian<double>(flow, z);
  EXPECT_LT(numdiff::relative_error(MatXd(data.dxnext_dx), MatXd(J.leftCols(9))), 1e-6)
      << "n = " << m.num_points() << ", M = " << M;
  ASSERT_EQ(data.dxnext_du.cols(), nu);
  if (nu > 0) {  // (relative_error needs a non-empty matrix; a flight phase has no controls)
    EXPECT_LT(numdiff::relative_error(MatXd(data.dxnext_du), MatXd(J.rightCols(nu))), 1e-6)
        << "n = " << m.num_points() << ", M = " << M;
  }
}

TEST(Rk4, CentroidalSensitivitiesMatchFiniteDifferencesForEveryPolicy) {
  Rng rng(10);
  for (int n : {0, 1, 4, 8, 16}) {
    const Model m = random_model(rng, n);
    const Model::State x = random_state(rng);
    const Model::Control u = random_control(rng, m);
    for (int M : {1, 3}) {
      check_sensitivities<CentroidalTangent<double, kMaxContactPoints>>(m, x, u, 0.07, M);
      check_sensitivities<StructuredTangent<Model>>(m, x, u, 0.07, M);
      check_sensitivities<DenseTangent<Model>>(m, x, u, 0.07, M);
    }
  }
}

TEST(Rk4, DefaultPolicyOfTheCentroidalModelIsItsOwn) {
  static_assert(std::is_same<DefaultTangent<Model>, CentroidalTangent<double, kMaxContactPoints>>::value, "");
  static_assert(std::is_same<DefaultTangent<Logistic>, DenseTangent<Logistic>>::value, "");
}

TEST(Rk4, ThePoliciesAgreeToRounding) {
  Rng rng(11);
  const Model m = random_model(rng, 8);
  const Model::State x = random_state(rng);
  const Model::Control u = random_control(rng, m);
  for (int M : {1, 2, 5}) {
    Rk4Data<Model> own(m);
    Rk4Data<Model, StructuredTangent<Model>> structured(m);
    Rk4Data<Model, DenseTangent<Model>> dense(m);
    rk4_step_diff(m, own, x, u, 0.1, M);
    rk4_step_diff(m, structured, x, u, 0.1, M);
    rk4_step_diff(m, dense, x, u, 0.1, M);
    EXPECT_LT(numdiff::relative_error(own.dxnext_dx, dense.dxnext_dx), 1e-13);
    EXPECT_LT(numdiff::relative_error(structured.dxnext_dx, dense.dxnext_dx), 1e-13);
    EXPECT_LT(numdiff::relative_error(MatXd(own.dxnext_du), MatXd(dense.dxnext_du)), 1e-13);
    EXPECT_LT(numdiff::relative_error(MatXd(structured.dxnext_du), MatXd(dense.dxnext_du)), 1e-13);
    EXPECT_EQ(own.xnext, dense.xnext);
  }
}

TEST(Rk4, GenericDenseSensitivitiesMatchFiniteDifferences) {
  const Logistic dyn;
  Rk4Data<Logistic> data(dyn);
  const Logistic::State x(0.2, 0.5);
  Logistic::Control u(1);
  u << 1.7;
  for (int M : {1, 4}) {
    rk4_step_diff(dyn, data, x, u, 0.3, M);
    auto flow = [&](const VecXd& z) {
      Rk4Data<Logistic> d(dyn);
      Logistic::Control uu(1);
      uu << z(2);
      rk4_step(dyn, d, Logistic::State(z.head<2>()), uu, 0.3, M);
      return VecXd(d.xnext);
    };
    const MatXd J = numdiff::jacobian<double>(flow, VecXd(Eigen::Vector3d(x(0), x(1), u(0))));
    EXPECT_LT(numdiff::relative_error(MatXd(data.dxnext_dx), MatXd(J.leftCols(2))), 1e-6);
    EXPECT_LT(numdiff::relative_error(MatXd(data.dxnext_du), MatXd(J.rightCols(1))), 1e-6);
  }
}

TEST(Rk4, GlobalErrorShrinksWithOrderFourOnASmoothProblem) {
  const Logistic dyn;
  Rk4Data<Logistic> data(dyn);
  const Logistic::State x0(0.1, 0.0);
  Logistic::Control u(1);
  u << 3.0;
  const double T = 2.0;
  const Logistic::State ref = Logistic::exact(x0, u(0), T);
  double prev = 0;
  for (int N : {8, 16, 32, 64, 128}) {
    rk4_step(dyn, data, x0, u, T, N);  // N sub-steps of T / N
    const double err = (data.xnext - ref).norm();
    if (prev > 0) {
      const double order = std::log2(prev / err);
      EXPECT_GT(order, 3.8) << "N = " << N << ", error " << err;
      EXPECT_LT(order, 4.3) << "N = " << N << ", error " << err;
    }
    prev = err;
  }
  EXPECT_LT(prev, 1e-7);
}

TEST(Rk4, IsExactOnTheCentroidalFlowUnderConstantForces) {
  // c(t) = c0 + v0 t + a t^2 / 2 with a = F/m + g;  L(t) = L0 + tau t - (c0 t + v0 t^2/2 + a t^3/6) x F:
  // a polynomial of degree 3 in t, which RK4 integrates without truncation error.
  Rng rng(12);
  const Model m = random_model(rng, 8);
  const Model::State x = random_state(rng);
  const Model::Control u = random_control(rng, m);
  Vec3d F = Vec3d::Zero(), tau = Vec3d::Zero();
  for (int k = 0; k < 8; ++k) {
    F += u.segment<3>(3 * k);
    tau += m.points.col(k).cross(Vec3d(u.segment<3>(3 * k)));
  }
  const double t = 0.4;
  const Vec3d c0 = x.head<3>(), v0 = x.segment<3>(3), L0 = x.tail<3>();
  const Vec3d a = F / m.mass + Vec3d(0, 0, -9.81);
  Model::State exact;
  exact << c0 + v0 * t + a * t * t / 2, v0 + a * t,
      L0 + tau * t - (c0 * t + v0 * t * t / 2 + a * t * t * t / 6).cross(F);
  Rk4Data<Model> data(m);
  rk4_step(m, data, x, u, t, 1);
  EXPECT_LT((data.xnext - exact).norm(), 1e-12 * (1 + exact.norm()));
}

TEST(Rk4, ZeroForcesGiveTheBallisticParabolaAndConstantMomentum) {
  Rng rng(13);
  for (int n : {0, 4, 8}) {
    const Model m = random_model(rng, n);
    Model::State x = random_state(rng);
    const Model::State x0 = x;
    const Model::Control u = Model::Control::Zero(m.nu());
    Rk4Data<Model> data(m);
    const double dt = 0.05;
    for (int step = 1; step <= 20; ++step) {
      rk4_step_diff(m, data, x, u, dt, 2);
      x = data.xnext;
      const double t = step * dt;
      const Vec3d c = x0.head<3>() + x0.segment<3>(3) * t + 0.5 * Vec3d(0, 0, -9.81) * t * t;
      EXPECT_LT((x.head<3>() - c).norm(), 1e-13);
      EXPECT_LT((x.segment<3>(3) - (x0.segment<3>(3) + Vec3d(0, 0, -9.81) * t)).norm(), 1e-13);
      EXPECT_EQ(x.tail<3>(), x0.tail<3>());
    }
  }
}

TEST(Rk4, RejectsBadArguments) {
  Rng rng(14);
  const Model m = random_model(rng, 4);
  Rk4Data<Model> data(m);
  const Model::State x = random_state(rng);
  const Model::Control wrong = Model::Control::Zero(9);
  try {
    rk4_step_diff(m, data, x, wrong, 0.1);
    FAIL() << "no throw";
  } catch (const DimensionError& e) {
    EXPECT_NE(std::string(e.what()).find("u has size 9, expected model.nu() = 12"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(rk4_step(m, data, x, Model::Control::Zero(12), 0.1, 0), ValueError);
  for (double dt :
       {0.0, -0.1, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    EXPECT_THROW(rk4_step(m, data, x, Model::Control::Zero(12), dt), ValueError) << dt;
    EXPECT_THROW(rk4_step_diff(m, data, x, Model::Control::Zero(12), dt), ValueError) << dt;
  }
}

TEST(Rk4, StepsAllocateNothingEvenWhenThePhaseChanges) {
  Rng rng(15);
  Model m = random_model(rng, 8);
  const Model::State x = random_state(rng);
  const Model::Control u8 = random_control(rng, m);
  Rk4Data<Model> own(m);
  Rk4Data<Model, StructuredTangent<Model>> structured(m);
  Rk4Data<Model, DenseTangent<Model>> dense(m);
  Model::Points P12(3, 12);
  P12.leftCols(8) = m.points;
  P12.rightCols(4) = m.points.leftCols(4);
  Model::Control u12(36);
  u12 << u8, u8.head(12);
  {
    test::NoMallocScope guard;
    rk4_step(m, own, x, u8, 0.05, 1);
    rk4_step_diff(m, own, x, u8, 0.05, 1);
    rk4_step_diff(m, own, x, u8, 0.05, 3);
    rk4_step_diff(m, structured, x, u8, 0.05, 2);
    rk4_step_diff(m, dense, x, u8, 0.05, 2);
    m.set_contact_points(P12);
    rk4_step_diff(m, own, x, u12, 0.05, 1);
    rk4_step_diff(m, structured, x, u12, 0.05, 1);
    rk4_step_diff(m, dense, x, u12, 0.05, 1);
    EXPECT_EQ(guard.allocations(), 0);
  }
  EXPECT_EQ(own.dxnext_du.cols(), 36);
}

}  // namespace
}  // namespace proxima

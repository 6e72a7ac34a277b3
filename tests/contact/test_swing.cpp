// Tests of contact/swing.hpp: boundary conditions, derivatives against finite differences, continuity
// at the blend junctions, and plan_swings' nose check.
#include <gtest/gtest.h>

#include <cmath>

#include "proxima/contact/sequence.hpp"
#include "proxima/contact/swing.hpp"
#include "proxima/core/random.hpp"

namespace proxima {
namespace {

SwingSpline example() {
  const SE3d from(rotation_from_rpy<double>(0.0, 0.0, 0.1), Vec3d(0.1, -0.1, 0.0));
  const SE3d to(rotation_from_rpy<double>(0.05, -0.1, 0.4), Vec3d(0.5, -0.12, 0.15));
  return SwingSpline(2.0, 3.4, from, to, Vec3d::UnitZ(), 0.25, 0.25);
}

TEST(Swing, MeetsItsBoundaryConditions) {
  const SwingSpline sw = example();
  for (double t : {2.0, 3.4}) {
    const EndEffectorMotion m = sw.at(t);
    const SE3d& target = t == 2.0 ? sw.from() : sw.to();
    EXPECT_LT((m.placement.p - target.p).norm(), 1e-14);
    EXPECT_LT((m.placement.R - target.R).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_EQ(m.velocity.norm(), 0.0);
    EXPECT_EQ(m.acceleration.norm(), 0.0);
    EXPECT_EQ(m.angular_velocity.norm(), 0.0);
    EXPECT_EQ(m.angular_acceleration.norm(), 0.0);
  }
  // near the ends, velocity and acceleration vanish like t^2 and t (C2 with zero end derivatives)
  const double e = 1e-3;
  for (double sign : {1.0, -1.0}) {
    const double t = sign > 0 ? 2.0 : 3.4;
    EXPECT_NEAR(sw.at(t + sign * 2 * e).velocity.norm() / sw.at(t + sign * e).velocity.norm(), 4.0, 0.05);
    EXPECT_NEAR(sw.at(t + sign * 2 * e).acceleration.norm() / sw.at(t + sign * e).acceleration.norm(), 2.0,
                0.05);
  }
  EXPECT_NEAR(sw.at(2.7).placement.p.z(), 0.25, 1e-15);  // at the apex mid-swing
}

TEST(Swing, DerivativesMatchFiniteDifferencesAndAreContinuous) {
  const SwingSpline sw = example();
  const double h = 1e-5;
  // at the blend junctions, position, velocity and acceleration have equal left and right limits
  for (double t : {2.0 + 0.25 * 1.4, 3.4 - 0.25 * 1.4}) {
    const EndEffectorMotion l = sw.at(t - 1e-10), r = sw.at(t + 1e-10);
    EXPECT_LT((l.placement.p - r.placement.p).norm(), 1e-9);
    EXPECT_LT((l.velocity - r.velocity).norm(), 1e-7);
    EXPECT_LT((l.acceleration - r.acceleration).norm(), 1e-6);
    EXPECT_LT((l.angular_acceleration - r.angular_acceleration).norm(), 1e-6);
  }
  Rng rng(1);
  std::vector<double> times;
  for (int i = 0; i < 40; ++i) {
    const double t = rng.uniform(2.0 + 2 * h, 3.4 - 2 * h);
    if (std::abs(t - 2.35) > 1e-3 && std::abs(t - 3.05) > 1e-3) times.push_back(t);  // not on a junction
  }
  for (double t : times) {
    const EndEffectorMotion m = sw.at(t), mp = sw.at(t + h), mm = sw.at(t - h);
    EXPECT_LT((m.velocity - (mp.placement.p - mm.placement.p) / (2 * h)).norm(), 1e-7) << "t = " << t;
    EXPECT_LT((m.acceleration - (mp.velocity - mm.velocity) / (2 * h)).norm(), 1e-5) << "t = " << t;
    // world angular velocity: R(t+h) R(t-h)^T = exp(2h w)
    const Vec3d w = log3<double>(Mat3d(mp.placement.R * mm.placement.R.transpose())) / (2 * h);
    EXPECT_LT((m.angular_velocity - w).norm(), 1e-7) << "t = " << t;
    EXPECT_LT((m.angular_acceleration - (mp.angular_velocity - mm.angular_velocity) / (2 * h)).norm(), 1e-5);
  }
}

TEST(Swing, RejectsBadParameters) {
  const SE3d a, b(Mat3d::Identity(), Vec3d(0.3, 0, 0.1));
  EXPECT_THROW(SwingSpline(1.0, 1.0, a, b, Vec3d::UnitZ(), 0.2, 0.25), ValueError);
  EXPECT_THROW(SwingSpline(0.0, 1.0, a, b, Vec3d::UnitZ(), 0.2, 0.5), ValueError);
  EXPECT_THROW(SwingSpline(0.0, 1.0, a, b, Vec3d::UnitZ(), 0.05, 0.25), ValueError);  // below the landing
}

Contact sole_at(EndEffector e, const Vec3d& p) {
  Contact c;
  c.ee = e;
  c.placement.p = p;
  for (const Vec3d& v :
       {Vec3d(0.11, 0.07, 0), Vec3d(0.11, -0.07, 0), Vec3d(-0.11, -0.07, 0), Vec3d(-0.11, 0.07, 0)})
    c.points.push_back(ContactPoint{v, Vec3d::UnitZ()});
  return c;
}

TEST(Swing, PlanSwingsRaisesTheFootAboveTheNoseAndRefusesFeetOnAnEdge) {
  // one step: riser at x = 0.3, tread at z = 0.15
  const std::vector<Nose> noses = {Nose{0.3, 0.15}};
  auto sequence = [&](double landing_x) {
    const Contact rf0 = sole_at(EndEffector::RF, Vec3d(0, -0.1, 0)),
                  lf = sole_at(EndEffector::LF, Vec3d(0, 0.1, 0));
    const Contact rf1 = sole_at(EndEffector::RF, Vec3d(landing_x, -0.1, 0.15));
    return ContactSequence({Phase{1.0, {rf0, lf}}, Phase{1.4, {lf}}, Phase{1.0, {rf1, lf}}});
  };
  SwingOptions opt;
  const auto swings = plan_swings(sequence(0.45), opt, noses);
  ASSERT_EQ(swings.size(), 1u);
  EXPECT_EQ(swings[0].ee, EndEffector::RF);
  EXPECT_EQ(swings[0].from_phase, 0);
  EXPECT_EQ(swings[0].to_phase, 2);
  EXPECT_NEAR(swings[0].spline.q_top(), 0.15 + opt.apex_height, 1e-15);
  EXPECT_DOUBLE_EQ(swings[0].spline.t0(), 1.0);
  EXPECT_DOUBLE_EQ(swings[0].spline.t1(), 2.4);
  // heel 0.01 m past the nose: closer than the 0.02 m margin
  try {
    plan_swings(sequence(0.3 + 0.11 + 0.01), opt, noses);
    FAIL() << "no throw";
  } catch (const ValueError& e) {
    EXPECT_NE(std::string(e.what()).find("swing of rf from phases[0] to phases[2]"), std::string::npos)
        << e.what();
  }
  opt.apex_height = 0.01;  // below the margin
  EXPECT_THROW(plan_swings(sequence(0.45), opt, noses), ValueError);
}

}  // namespace
}  // namespace proxima

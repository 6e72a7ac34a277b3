// Tests of contact/contact.hpp and contact/sequence.hpp: validation messages naming the phase, timing
// queries, world points and cones, the rail grasp model.
#include <gtest/gtest.h>

#include <cmath>

#include "proxima/contact/contact.hpp"
#include "proxima/contact/sequence.hpp"
#include "proxima/core/config.hpp"

namespace proxima {
namespace {

ContactGeometry talos_like() {
  ContactGeometry g;
  g.robot = "talos";
  g.mass = 90.272;
  for (EndEffector f : {EndEffector::RF, EndEffector::LF})
    g.points[index(f)] = {Vec3d(0.1046, 0.0672, 0), Vec3d(0.1046, -0.0672, 0), Vec3d(-0.1163, -0.0672, 0),
                          Vec3d(-0.1163, 0.0672, 0)};
  return g;
}

Contact foot(EndEffector e, const Vec3d& p) {
  Contact c;
  c.ee = e;
  c.placement.p = p;
  c.points = foot_contact_points(talos_like(), e);
  return c;
}

std::vector<Phase> walk() {
  const Contact rf0 = foot(EndEffector::RF, Vec3d(0, -0.1, 0)), lf0 = foot(EndEffector::LF, Vec3d(0, 0.1, 0));
  const Contact rf1 = foot(EndEffector::RF, Vec3d(0.3, -0.1, 0.1));
  return {Phase{1.0, {rf0, lf0}}, Phase{0.5, {lf0}}, Phase{0.25, {rf1, lf0}}, Phase{2.0, {rf1}}};
}

std::string message_of(const std::vector<Phase>& phases) {
  try {
    ContactSequence seq(phases);
  } catch (const ValueError& e) {
    return e.what();
  }
  return "";
}

TEST(ContactSequence, TimesAndPhaseLookup) {
  const ContactSequence seq(walk());
  EXPECT_EQ(seq.size(), 4);
  EXPECT_DOUBLE_EQ(seq.duration(), 3.75);
  EXPECT_DOUBLE_EQ(seq.start_time(2), 1.5);
  EXPECT_DOUBLE_EQ(seq.end_time(2), 1.75);
  EXPECT_EQ(seq.phase_index(0.0), 0);
  EXPECT_EQ(seq.phase_index(0.999), 0);
  EXPECT_EQ(seq.phase_index(1.0), 1);  // a boundary belongs to the phase starting there
  EXPECT_EQ(seq.phase_index(1.6), 2);
  EXPECT_EQ(seq.phase_index(3.75), 3);  // the final instant belongs to the last phase
  EXPECT_THROW(seq.phase_index(3.76), ValueError);
  EXPECT_THROW(seq.phase_index(-0.1), ValueError);
}

TEST(ContactSequence, WorldPointsAndConesFollowTheContactOrder) {
  std::vector<Phase> ph = walk();
  // rotate the right foot of phase 2 and 3 by 30 degrees about z and tilt it
  const Mat3d R = rotation_from_rpy<double>(0.1, -0.2, 0.5);
  ph[2].contacts[0].placement.R = R;
  ph[3].contacts[0].placement.R = R;
  const ContactSequence seq(ph);
  const Mat3X<double> P = seq.world_points(2);
  ASSERT_EQ(P.cols(), 8);
  const auto cones = seq.cones(2);
  ASSERT_EQ(cones.size(), 8u);
  const ContactGeometry geom = talos_like();
  const auto& rf = geom.points[0];
  for (int k = 0; k < 4; ++k) {
    EXPECT_LT((P.col(k) - (R * rf[size_t(k)] + Vec3d(0.3, -0.1, 0.1))).norm(), 1e-15);
    EXPECT_LT((cones[size_t(k)].normal() - R.col(2)).norm(), 1e-12);  // the sole normal
    EXPECT_LT((cones[size_t(k)].tangent1() - R.col(0)).norm(), 1e-12);
    EXPECT_LT((cones[size_t(4 + k)].normal() - Vec3d::UnitZ()).norm(), 1e-12);
  }
}

TEST(ContactSequence, RejectsBrokenSequencesNamingThePhase) {
  std::vector<Phase> ph = walk();
  ph[1].duration = -1;
  EXPECT_NE(message_of(ph).find("phases[1].duration: expected > 0, got -1"), std::string::npos)
      << message_of(ph);
  ph = walk();
  ph[3].duration = 0;
  EXPECT_NE(message_of(ph).find("phases[3].duration: expected > 0, got 0"), std::string::npos);
  ph = walk();
  ph[2].contacts.clear();
  EXPECT_NE(message_of(ph).find("phases[2].contacts: expected at least one contact"), std::string::npos);
  ph = walk();
  ph[3].contacts[0].placement.p.x() += 0.01;  // rf moves while active in phases 2 and 3
  EXPECT_NE(message_of(ph).find("phases[3].contacts[0] (rf): rf is active in phases[2] and phases[3]"),
            std::string::npos)
      << message_of(ph);
  ph = walk();
  ph[2].contacts[1].mu = 0.5;  // a change of mu while active is a change of contact too
  EXPECT_NE(message_of(ph).find("phases[2].contacts[1] (lf)"), std::string::npos) << message_of(ph);
  ph = walk();
  ph[0].contacts[1].ee = EndEffector::RF;
  EXPECT_NE(message_of(ph).find("phases[0].contacts[1] (rf): end-effector rf appears twice"),
            std::string::npos);
  ph = walk();
  ph[0].contacts[0].placement.R(0, 0) = 2;
  EXPECT_NE(message_of(ph).find("phases[0].contacts[0] (rf).placement"), std::string::npos);
  EXPECT_NE(message_of({}).find("expected at least one phase"), std::string::npos);
  EXPECT_EQ(message_of(walk()), "");
}

TEST(Contact, RailGraspPointsLieOnTheRailAndSpanEveryPushAcrossIt) {
  for (int n : {3, 4, 6}) {
    for (int rings : {1, 2}) {
      GraspModel g;
      g.rail_radius = 0.025;
      g.points_per_ring = n;
      g.rings = rings;
      const auto pts = grasp_contact_points(g);
      ASSERT_EQ(int(pts.size()), n * rings);
      for (const auto& p : pts) {
        EXPECT_NEAR(std::hypot(p.position.y(), p.position.z()), 0.025, 1e-15);  // on the rail's surface
        EXPECT_NEAR(p.normal.norm(), 1.0, 1e-15);
        EXPECT_EQ(p.normal.x(), 0.0);  // across the rail
        EXPECT_NEAR((p.position.tail<2>() / 0.025 - p.normal.tail<2>()).norm(), 0.0, 1e-15);  // outward
      }
      // positive spanning of the plane across the rail: no direction d with n_k . d <= 0 for all k
      for (int i = 0; i < 360; ++i) {
        const Vec3d d(0, std::cos(i * kPi / 180), std::sin(i * kPi / 180));
        double best = -1;
        for (const auto& p : pts) best = std::max(best, p.normal.dot(d));
        EXPECT_GT(best, 0.4) << "direction " << i << " deg";
      }
    }
  }
  GraspModel bad;
  bad.points_per_ring = 2;
  EXPECT_THROW(grasp_contact_points(bad), ValueError);
}

}  // namespace
}  // namespace proxima

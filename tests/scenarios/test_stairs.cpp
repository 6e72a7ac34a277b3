// Tests of scenarios/stairs.hpp: the paper's sequences (counts, durations, placements), the handrail
// grasp geometry, nose clearance of every swing (checked by an independent geometric computation), and
// the errors for stairs that cannot hold the feet.
#include <gtest/gtest.h>

#include <cmath>

#include "proxima/scenarios/stairs.hpp"

namespace proxima {
namespace {

ContactGeometry hrp2() {
  ContactGeometry g;
  g.robot = "hrp2";
  g.mass = 56.037;
  g.points[index(EndEffector::RF)] = {Vec3d(0.1356, 0.059, 0), Vec3d(0.1356, -0.079, 0),
                                      Vec3d(-0.1056, -0.079, 0), Vec3d(-0.1056, 0.059, 0)};
  g.points[index(EndEffector::LF)] = {Vec3d(0.1356, 0.079, 0), Vec3d(0.1356, -0.059, 0),
                                      Vec3d(-0.1056, -0.059, 0), Vec3d(-0.1056, 0.079, 0)};
  return g;
}

ContactSequence experiment1() {
  StairsGeometry g;  // six 10-cm steps, 30 cm deep
  StairsTiming t;    // 1.4 s single, 0.2 s double, 3 s rests
  StairsPlan p;
  p.foot_spacing = 0.19;
  return build_stairs_sequence(g, t, p, hrp2());
}

StairsGeometry handrail_stairs() {
  StairsGeometry g;
  g.steps = 4;
  g.riser = 0.15;
  g.has_handrail = true;
  g.handrail.height = 0.8;
  g.handrail.lateral_offset = 0.4;
  return g;
}

ContactSequence experiment2(FootPattern pattern = FootPattern::Both) {
  StairsTiming t;
  t.double_support = 1.8;
  t.triple_support = 0.4;
  t.initial_rest = t.final_rest = 1.8;
  StairsPlan p;
  p.gait = StairsGait::Handrail;
  p.pattern = pattern;
  p.lead_foot = EndEffector::LF;
  p.foot_spacing = 0.19;
  return build_stairs_sequence(handrail_stairs(), t, p, hrp2());
}

TEST(Stairs, TwoFeetClimbHasTwelveSingleSupportsInTwentyFiveSeconds) {
  const ContactSequence seq = experiment1();
  int single = 0, dbl = 0;
  for (Index s = 0; s < seq.size(); ++s) {
    const Phase& ph = seq.phase(s);
    if (ph.contacts.size() == 1) {
      ++single;
      EXPECT_DOUBLE_EQ(ph.duration, 1.4);
      // single supports alternate: rf swings first (lead), stance on lf
      EXPECT_EQ(ph.contacts[0].ee, single % 2 == 1 ? EndEffector::LF : EndEffector::RF);
    } else {
      ASSERT_EQ(ph.contacts.size(), 2u);
      ++dbl;
      if (s > 0 && s + 1 < seq.size()) {
        EXPECT_DOUBLE_EQ(ph.duration, 0.2);
      }
    }
  }
  EXPECT_EQ(single, 12);
  EXPECT_EQ(dbl, 13);
  EXPECT_NEAR(seq.duration(), 25.0, 1e-9);
  // every tread receives both feet, centred, at its height; both end on the top step
  std::vector<int> landings(7, 0);
  for (const Swing& sw : seq.swings()) {
    const Vec3d p = sw.spline.to().p;
    const int k = int(std::lround(p.z() / 0.1));
    ++landings[size_t(k)];
    const double centre = p.x() + 0.5 * (0.1356 - 0.1056);  // sole centre
    EXPECT_NEAR(centre, 0.3 + (k - 1) * 0.3 + 0.15, 1e-12);
  }
  for (int k = 1; k <= 6; ++k) EXPECT_EQ(landings[size_t(k)], 2) << "step " << k;
  EXPECT_NEAR(seq.phase(seq.size() - 1).find(EndEffector::RF)->placement.p.z(), 0.6, 1e-12);
  EXPECT_NEAR(seq.phase(seq.size() - 1).find(EndEffector::LF)->placement.p.z(), 0.6, 1e-12);
}

TEST(Stairs, HandrailClimbAlternatesDoubleSupportsWithTripleSupports) {
  const ContactSequence seq = experiment2();
  const StairsGeometry g = handrail_stairs();
  int triple = 0, foot_hand = 0, two_feet = 0;
  for (Index s = 0; s < seq.size(); ++s) {
    const Phase& ph = seq.phase(s);
    if (ph.contacts.size() == 3) {
      ++triple;
      EXPECT_DOUBLE_EQ(ph.duration, 0.4);
      EXPECT_TRUE(ph.active(EndEffector::RH));
      // triple supports sit between double supports
      EXPECT_EQ(seq.phase(s - 1).contacts.size(), 2u);
      if (s + 1 < seq.size()) {
        EXPECT_EQ(seq.phase(s + 1).contacts.size(), 2u);
      }
    } else {
      ASSERT_EQ(ph.contacts.size(), 2u) << "phase " << s;
      EXPECT_DOUBLE_EQ(ph.duration, 1.8);
      if (ph.active(EndEffector::RH))
        ++foot_hand;
      else
        ++two_feet;
    }
    // a grasp lies on the rail: its frame origin on the axis, x along the rail, points on the surface
    if (const Contact* h = ph.find(EndEffector::RH)) {
      const Vec3d o = h->placement.p;
      EXPECT_LT((o - g.rail_point(o.x())).norm(), 1e-12);
      EXPECT_LT((h->placement.R.col(0) - g.rail_direction()).norm(), 1e-12);
      EXPECT_LT((h->placement.R.transpose() * h->placement.R - Mat3d::Identity()).norm(), 1e-12);
      EXPECT_NEAR(h->placement.R.determinant(), 1.0, 1e-12);
      for (Index k = 0; k < h->num_points(); ++k) {
        const Vec3d w = h->world_point(k) - o;
        EXPECT_NEAR((w - w.dot(g.rail_direction()) * g.rail_direction()).norm(), 0.02, 1e-12);
      }
    }
  }
  EXPECT_EQ(foot_hand, 8);  // one per foot move
  EXPECT_EQ(two_feet, 5);   // the two rests and the three hand moves
  EXPECT_EQ(triple, 12);
  int hand_swings = 0, foot_swings = 0;
  for (const Swing& sw : seq.swings()) (sw.ee == EndEffector::RH ? hand_swings : foot_swings)++;
  EXPECT_EQ(hand_swings, 3);
  EXPECT_EQ(foot_swings, 8);
  // the hand is free before its first grasp and after its last
  EXPECT_FALSE(seq.end_effector_motion(EndEffector::RH, 0.5).has_value());
  EXPECT_FALSE(seq.end_effector_motion(EndEffector::RH, seq.duration()).has_value());
  EXPECT_FALSE(seq.end_effector_motion(EndEffector::LH, 10.0).has_value());
}

// Independent clearance check: in the sagittal (x, z) plane, the distance from each nose to the sole
// segment, and no sole vertex inside a step, at 2000 instants of every foot swing.
void expect_swings_clear_noses(const ContactSequence& seq, const StairsGeometry& g, double margin) {
  for (const Swing& sw : seq.swings()) {
    if (!is_foot(sw.ee)) continue;
    const Contact& c = *seq.phase(sw.from_phase).find(sw.ee);
    for (int i = 0; i <= 2000; ++i) {
      const double t = sw.spline.t0() + (sw.spline.t1() - sw.spline.t0()) * i / 2000;
      const SE3d M = sw.spline.at(t).placement;
      double xmin = 1e9, xmax = -1e9, z = 1e9;
      for (const auto& p : c.points) {
        const Vec3d w = M.act(p.position);
        xmin = std::min(xmin, w.x());
        xmax = std::max(xmax, w.x());
        z = std::min(z, w.z());
        for (int k = 1; k <= g.steps; ++k)  // inside step k's solid?
          if (w.x() > g.nose_x(k) + 1e-9 && w.x() < g.nose_x(k) + g.tread * (g.steps - k + 1)) {
            EXPECT_GE(w.z(), g.tread_z(k) - 1e-9);
          }
      }
      for (int k = 1; k <= g.steps; ++k) {
        const double xn = g.nose_x(k), zn = g.tread_z(k);
        const double dx = xn < xmin ? xmin - xn : (xn > xmax ? xn - xmax : 0.0);
        EXPECT_GE(std::hypot(dx, z - zn), margin - 1e-9) << to_string(sw.ee) << " t = " << t << " nose " << k;
      }
    }
  }
}

TEST(Stairs, EverySwingClearsEveryNoseByTheMargin) {
  StairsGeometry g1;
  expect_swings_clear_noses(experiment1(), g1, 0.02);
  expect_swings_clear_noses(experiment2(), handrail_stairs(), 0.02);
  expect_swings_clear_noses(experiment2(FootPattern::Alternate), handrail_stairs(), 0.02);
}

TEST(Stairs, AlternatePatternPutsOneFootPerStep) {
  const ContactSequence seq = experiment2(FootPattern::Alternate);
  std::vector<double> heights;
  for (const Swing& sw : seq.swings())
    if (is_foot(sw.ee)) heights.push_back(sw.spline.to().p.z());
  ASSERT_EQ(heights.size(), 5u);  // 4 steps, then the trail foot joins on the top one
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(heights[size_t(k)], 0.15 * (k + 1), 1e-12);
  EXPECT_NEAR(heights[4], 0.6, 1e-12);
}

TEST(Stairs, ErrorsNameTheField) {
  auto message = [](StairsGeometry g, StairsTiming t, StairsPlan p) {
    try {
      build_stairs_sequence(g, t, p, hrp2());
    } catch (const ValueError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  StairsGeometry g;
  StairsTiming t;
  StairsPlan p;
  g.tread = 0.25;  // the 0.2412 m sole and two 0.02 m margins do not fit
  EXPECT_NE(message(g, t, p).find("stairs.tread: 0.25 m cannot hold the 0.2412 m sole"), std::string::npos)
      << message(g, t, p);
  g = StairsGeometry();
  g.steps = 0;
  EXPECT_NE(message(g, t, p).find("stairs.steps: expected >= 1, got 0"), std::string::npos);
  g = StairsGeometry();
  t.single_support = -1;
  EXPECT_NE(message(g, t, p).find("timing.single_support: expected > 0, got -1"), std::string::npos);
  t = StairsTiming();
  p.gait = StairsGait::Handrail;
  EXPECT_NE(message(g, t, p).find("stairs.handrail: the handrail gait needs a handrail"), std::string::npos);
  p = StairsPlan();
  g.width = 0.3;
  EXPECT_NE(message(g, t, p).find("stairs.width: 0.3 m"), std::string::npos);
  g = StairsGeometry();
  g.start_distance = 0.1;
  EXPECT_NE(message(g, t, p).find("stairs.start_distance"), std::string::npos);
}

}  // namespace
}  // namespace proxima

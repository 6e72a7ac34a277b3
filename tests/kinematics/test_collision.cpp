// Capsule distances against an independent minimisation, and the robots' self-collision test.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include "proxima/kinematics/collision.hpp"
#include "proxima/kinematics/com.hpp"
#include "proxima/kinematics/configuration.hpp"
#include "robots_fixture.hpp"

namespace proxima {
namespace {

// Distance from a point to a segment, then a ternary search over the first segment's parameter (the
// distance from a point moving on a line to a convex set is convex).
double point_segment(const Vec3d& x, const Vec3d& a, const Vec3d& b) {
  const Vec3d d = b - a;
  const double L2 = d.squaredNorm();
  const double t = L2 > 0 ? std::min(1.0, std::max(0.0, (x - a).dot(d) / L2)) : 0.0;
  return (a + t * d - x).norm();
}
double segment_distance_by_search(const Vec3d& p1, const Vec3d& q1, const Vec3d& p2, const Vec3d& q2) {
  double lo = 0, hi = 1;
  auto f = [&](double s) { return point_segment(p1 + s * (q1 - p1), p2, q2); };
  for (int it = 0; it < 200; ++it) {
    const double m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
    if (f(m1) < f(m2))
      hi = m2;
    else
      lo = m1;
  }
  return std::min({f(0.5 * (lo + hi)), f(0.0), f(1.0)});
}

TEST(Capsule, SegmentDistanceMatchesIndependentMinimisation) {
  Rng rng(3);
  auto rv = [&] { return Vec3d(rng.normal(), rng.normal(), rng.normal()); };
  for (int trial = 0; trial < 2000; ++trial) {
    Vec3d p1 = rv(), q1 = rv(), p2 = rv(), q2 = rv();
    if (trial % 5 == 1) q2 = p2 + 0.7 * (q1 - p1);  // parallel
    if (trial % 5 == 2) q1 = p1;                    // a point and a segment
    if (trial % 5 == 3) {
      q1 = p1;
      q2 = p2;
    }  // two points
    if (trial % 5 == 4) {
      p2 = p1 + 0.3 * (q1 - p1);
      q2 = p1 + 1.4 * (q1 - p1);
    }  // collinear overlap
    const double d = std::sqrt(segment_segment_distance_squared(p1, q1, p2, q2));
    EXPECT_NEAR(d, segment_distance_by_search(p1, q1, p2, q2), 1e-9) << "trial " << trial;
  }
}

TEST(Capsule, DistanceIsSegmentDistanceMinusRadii) {
  const Vec3d a1(0, 0, 0), b1(1, 0, 0), a2(0.5, 0.3, -1), b2(0.5, 0.3, 1);
  EXPECT_NEAR(capsule_distance(a1, b1, 0.1, a2, b2, 0.05), 0.3 - 0.15, 1e-15);
  EXPECT_LT(capsule_distance(a1, b1, 0.2, a2, b2, 0.15), 0.0);
}

template <class R>
class SelfCollision : public ::testing::Test {};
TYPED_TEST_SUITE(SelfCollision, test::Robots, test::RobotNames);

// For HRP-2 this holds partly by construction: urdf2hpp drops the pairs that overlap in the reference
// posture (docs/kinematics.md); the test then checks that the generator's and the runtime FK agree.
TYPED_TEST(SelfCollision, HalfSittingIsFree) {
  const auto& model = TypeParam::model();
  TreeData<double, typename TypeParam::Structure> data(model);
  forward_kinematics(model, data, model.reference);
  EXPECT_FALSE(self_collision(model, data));
  EXPECT_GT(min_capsule_distance(model, data), 0.0);
}

TYPED_TEST(SelfCollision, NegativeMarginDeeperThanTheRadiiNeverCollides) {
  // distance < r_i + r_j + margin cannot hold when the right side is negative
  const auto& model = TypeParam::model();
  TreeData<double, typename TypeParam::Structure> data(model);
  Rng rng(21);
  int colliding = 0;
  for (int trial = 0; trial < 200; ++trial) {
    forward_kinematics(model, data, random_configuration(model, rng));
    colliding += self_collision(model, data);
    EXPECT_FALSE(self_collision(model, data, -10.0)) << "trial " << trial;
  }
  EXPECT_GT(colliding, 0);  // the configurations do collide with margin 0
}

TYPED_TEST(SelfCollision, PrimitivesMakeTheWholeTest) {
  // place_capsule on its own = update_capsules; the pairs overlapping_pairs reports start at
  // first_collision's; capsule_pair's thresholds are those of the capsules' radii.
  const auto& model = TypeParam::model();
  TreeData<double, typename TypeParam::Structure> data(model), one_by_one(model);
  Rng rng(23);
  std::vector<char> hits;
  int colliding = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const auto q = random_configuration(model, rng);
    forward_kinematics(model, data, q);
    forward_kinematics(model, one_by_one, q);
    update_capsules(model, data);
    for (std::size_t k = model.capsules.size(); k-- > 0;) place_capsule(model, one_by_one, k);
    EXPECT_EQ(one_by_one.capsule_a, data.capsule_a);
    EXPECT_EQ(one_by_one.capsule_b, data.capsule_b);
    EXPECT_EQ(one_by_one.capsule_center, data.capsule_center);
    for (double margin : {0.0, 0.03, -0.01}) {
      overlapping_pairs(model, data, hits, margin);
      ASSERT_EQ(hits.size(), model.collision_pairs.size());
      int first = -1;
      for (std::size_t k = 0; k < hits.size() && first < 0; ++k)
        if (hits[k]) first = int(k);
      EXPECT_EQ(first, first_collision(model, data, margin)) << "trial " << trial << ", margin " << margin;
      for (std::size_t k = 0; k < hits.size(); ++k) {
        const auto& pr = model.collision_pairs[k];
        const double d =
            capsule_distance(data.capsule_a[pr[0]], data.capsule_b[pr[0]], model.capsules[pr[0]].radius,
                             data.capsule_a[pr[1]], data.capsule_b[pr[1]], model.capsules[pr[1]].radius);
        if (std::abs(d - margin) > 1e-12) {
          EXPECT_EQ(hits[k] != 0, d < margin) << "pair " << k;
        }
      }
    }
    colliding += first_collision(model, data) >= 0;
  }
  EXPECT_GT(colliding, 0);
  const CapsulePair<double> p = capsule_pair(model, 0, 0.01);
  const auto& ci = model.capsules[std::size_t(p.i)];
  const auto& cj = model.capsules[std::size_t(p.j)];
  EXPECT_EQ(p.i, model.collision_pairs[0][0]);
  EXPECT_EQ(p.j, model.collision_pairs[0][1]);
  EXPECT_NEAR(p.contact2, std::pow(ci.radius + cj.radius + 0.01, 2), 1e-15);
  EXPECT_NEAR(p.reach2, std::pow(ci.bounding_radius() + cj.bounding_radius() + 0.01, 2), 1e-15);
  EXPECT_EQ(capsule_pair(model, 0, -10.0).contact2, 0.0);  // deeper than both radii: never closer
}

TYPED_TEST(SelfCollision, PairsSkipAdjacentBodiesAndAreValid) {
  const auto& model = TypeParam::model();
  ASSERT_FALSE(model.collision_pairs.empty());
  using Model = std::decay_t<decltype(model)>;
  for (const auto& pr : model.collision_pairs) {
    for (int k : {0, 1}) {
      ASSERT_GE(pr[k], 0);
      ASSERT_LT(pr[k], int(model.capsules.size()));
    }
    const int a = model.capsules[pr[0]].body, b = model.capsules[pr[1]].body;
    EXPECT_NE(a, b);
    EXPECT_NE(Model::parents[a], b) << model.body_names[a] << " - " << model.body_names[b];
    EXPECT_NE(Model::parents[b], a) << model.body_names[a] << " - " << model.body_names[b];
  }
}

/// The bounding box of a link's collision geometry, from
/// data/robots/<robot>/derived/collision_aabb_link_frames.csv.
bool read_aabb(const std::string& file, const std::string& link, Vec3d& lo, Vec3d& hi) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string name, geom, cell;
    std::getline(ss, name, ',');
    std::getline(ss, geom, ',');
    if (name != link) continue;
    double v[6];
    for (double& x : v) {
      std::getline(ss, cell, ',');
      x = std::stod(cell);
    }
    lo = Vec3d(v[0], v[1], v[2]);
    hi = Vec3d(v[3], v[4], v[5]);
    return true;
  }
  return false;
}

struct Fold {
  const char* robot;
  const char* torso;
  const char* aabb;
  std::array<const char*, 4> joints;
  std::array<double, 4> values;
};

template <class Model, class Data>
void expect_hand_in_torso_collides(const Model& model, Data& data, const Fold& f) {
  auto q = model.reference;
  for (int k = 0; k < 4; ++k) {
    const int j = model.joint_index(f.joints[k]);
    ASSERT_GE(f.values[k], model.joints[j].lower);
    ASSERT_LE(f.values[k], model.joints[j].upper);
    q(7 + j) = f.values[k];
  }
  forward_kinematics(model, data, q);
  // The left gripper frame is inside the torso's collision geometry box (independent data).
  Vec3d lo, hi;
  ASSERT_TRUE(read_aabb(std::string(PROXIMA_ROBOTS_DIR) + "/" + f.aabb, f.torso, lo, hi));
  const SE3<double> Mt = frame_placement(model, data, model.frame_index(f.torso));
  const SE3<double> Mh = frame_placement(model, data, model.end_effector_frames[index(ee::LH)]);
  const Vec3d g = Mt.act_inv(Mh.p);
  ASSERT_TRUE((g.array() > lo.array()).all() && (g.array() < hi.array()).all()) << g.transpose();
  EXPECT_TRUE(self_collision(model, data));
  // ... and the pair torso / hand body is among the colliding ones.
  const int torso_body = model.frames[model.frame_index(f.torso)].body;
  const int hand_body = model.frames[model.end_effector_frames[index(ee::LH)]].body;
  bool found = false;
  for (const auto& pr : model.collision_pairs) {
    const int a = model.capsules[pr[0]].body, b = model.capsules[pr[1]].body;
    if (!((a == torso_body && b == hand_body) || (a == hand_body && b == torso_body))) continue;
    found = capsule_distance(data.capsule_a[pr[0]], data.capsule_b[pr[0]], model.capsules[pr[0]].radius,
                             data.capsule_a[pr[1]], data.capsule_b[pr[1]], model.capsules[pr[1]].radius) < 0;
  }
  EXPECT_TRUE(found) << "the torso / hand pair is not reported";
}

TEST(SelfCollisionFold, TalosHandFoldedIntoTorsoCollides) {
  const auto& model = robots::talos();
  robots::TalosData<double> data(model);
  expect_hand_in_torso_collides(
      model, data,
      Fold{"talos",
           "torso_2_link",
           "talos/derived/collision_aabb_link_frames.csv",
           {"arm_left_1_joint", "arm_left_2_joint", "arm_left_3_joint", "arm_left_4_joint"},
           {-1.5, 0.0, -0.75, -2.0}});
}

TEST(SelfCollisionFold, Hrp2HandFoldedIntoTorsoCollides) {
  const auto& model = robots::hrp2();
  robots::Hrp2Data<double> data(model);
  expect_hand_in_torso_collides(model, data,
                                Fold{"hrp2",
                                     "CHEST_LINK1",
                                     "hrp2/derived/collision_aabb_link_frames.csv",
                                     {"LARM_JOINT0", "LARM_JOINT1", "LARM_JOINT2", "LARM_JOINT3"},
                                     {-1.0, 0.0, -1.5, -2.0}});
}

}  // namespace
}  // namespace proxima

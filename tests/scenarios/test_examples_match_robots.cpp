// The robot data embedded in the example scenarios (mass, sole vertices) is that of the robot headers.
#include <gtest/gtest.h>

#include <algorithm>

#include "proxima/robots/hrp2.hpp"
#include "proxima/robots/talos.hpp"
#include "proxima/scenarios/scenario_io.hpp"

namespace proxima {
namespace {

void expect_same_robot(const std::string& file, const ContactGeometry& g) {
  const Scenario s = read_scenario(std::string(PROXIMA_SOURCE_DIR) + "/examples/scenarios/" + file);
  EXPECT_EQ(s.robot, g.robot) << file;
  ASSERT_TRUE(s.robot_mass.has_value()) << file;
  EXPECT_NEAR(*s.robot_mass, g.mass, 1e-3) << file;
  ASSERT_TRUE(s.robot_feet.has_value()) << file;
  for (int foot = 0; foot < 2; ++foot) {
    const auto& a = (*s.robot_feet)[foot];
    const auto& b = g.points[foot];  // RF = 0, LF = 1
    ASSERT_EQ(a.size(), b.size()) << file;
    for (const Vec3d& v : a) {  // the same vertices, in any order
      const bool found =
          std::any_of(b.begin(), b.end(), [&](const Vec3d& w) { return (v - w).norm() < 1e-9; });
      EXPECT_TRUE(found) << file << ": " << to_string(ee::all[foot]) << " vertex " << v.transpose();
    }
  }
}

TEST(ExampleScenarios, EmbedTheRobotHeadersContactGeometry) {
  expect_same_robot("hrp2_stairs_10cm.json", robots::hrp2_contact_geometry());
  expect_same_robot("hrp2_handrail_15cm.json", robots::hrp2_contact_geometry());
  expect_same_robot("talos_handrail_15cm.json", robots::talos_contact_geometry());
}

}  // namespace
}  // namespace proxima

// tests/kinematics/robots_fixture.hpp: the two shipped robots as GoogleTest type parameters.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "proxima/robots/hrp2.hpp"
#include "proxima/robots/talos.hpp"

namespace proxima {
namespace test {

struct Talos {
  using Structure = robots::TalosStructure;
  static const robots::TalosModel<double>& model() { return robots::talos<double>(); }
  static const RobotDescription& description() { return robots::talos_description(); }
  static std::string urdf() { return std::string(PROXIMA_ROBOTS_DIR) + "/talos/urdf/talos_reduced.urdf"; }
};
struct Hrp2 {
  using Structure = robots::Hrp2Structure;
  static const robots::Hrp2Model<double>& model() { return robots::hrp2<double>(); }
  static const RobotDescription& description() { return robots::hrp2_description(); }
  static std::string urdf() {
    return std::string(PROXIMA_ROBOTS_DIR) + "/hrp2/derived/hrp2_klampt_derived.urdf";
  }
};
using Robots = ::testing::Types<Talos, Hrp2>;

class RobotNames {
 public:
  template <class T>
  static std::string GetName(int) {
    return std::is_same<T, Talos>::value ? "talos" : "hrp2";
  }
};

}  // namespace test
}  // namespace proxima

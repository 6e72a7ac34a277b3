// The sampler's per-candidate path allocates nothing: the draw, forward kinematics, the reordered lazy
// collision test, the CoM and the 4 frames.
// clang-format off
#include "support/no_malloc.hpp"  // first: replaces operator new, arms Eigen's check
// clang-format on
#include <gtest/gtest.h>

#include "proxima/robots/hrp2.hpp"
#include "proxima/robots/talos.hpp"
#include "proxima/sampling/config_sampler.hpp"

namespace proxima {
namespace {

template <class Model>
long allocations_of_candidates(const Model& model) {
  TreeData<double, typename Model::Structure> data(model);
  SelfCollisionChecker<Model> checker(model, detail::pilot_pair_order(model, 1, 100, 0.0), 0.0);
  typename Model::ConfigVector q = neutral_configuration(model);
  int free_count = 0;
  test::NoMallocScope guard;
  for (std::uint64_t i = 0; i < 200; ++i) {
    detail::draw_candidate(model, 1, i, q);
    forward_kinematics(model, data, q);
    if (checker.collides(model, data)) continue;
    center_of_mass(model, data);
    com_in_end_effectors(model, data);
    ++free_count;
  }
  const long n = guard.allocations();
  EXPECT_GT(free_count, 0);
  return n;
}

TEST(SamplingNoMalloc, Talos) {
  EXPECT_EQ(allocations_of_candidates(robots::talos()), 0);
}
TEST(SamplingNoMalloc, Hrp2) {
  EXPECT_EQ(allocations_of_candidates(robots::hrp2()), 0);
}

}  // namespace
}  // namespace proxima

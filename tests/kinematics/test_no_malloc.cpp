// The kinematics hot paths allocate nothing once the Data is built.
// clang-format off
#include "support/no_malloc.hpp"  // first: replaces operator new, arms Eigen's check
// clang-format on

#include <gtest/gtest.h>

#include "proxima/kinematics/collision.hpp"
#include "proxima/kinematics/com.hpp"
#include "proxima/kinematics/configuration.hpp"
#include "proxima/robots/hrp2.hpp"
#include "proxima/robots/talos.hpp"

namespace proxima {
namespace {

template <class Model, class Data>
long allocations_of_kinematics(const Model& model, Data& data, const typename Model::ConfigVector& q) {
  Eigen::Matrix<double, 6, Model::nv> J;
  test::NoMallocScope guard;
  forward_kinematics(model, data, q);
  center_of_mass(model, data);
  com_in_end_effectors(model, data);
  com_jacobian(model, data);
  frame_jacobian(model, data, model.end_effector_frames[0], J);
  com_in_end_effector_jacobians(model, data);
  update_frame_placements(model, data);
  update_capsules(model, data);
  place_capsule(model, data, 0);
  capsules_overlap(data, capsule_pair(model, 0, 0.01));
  first_collision(model, data);
  min_capsule_distance(model, data);
  Eigen::Matrix<double, 1, Model::nv> g;
  capsule_pair_distance(model, data, 0, &g);
  Eigen::Matrix<double, 3, Model::nv> Jp;
  point_jacobian(model, data, Model::nb - 1, data.p[Model::nb - 1], Jp);
  return guard.allocations();
}

TEST(KinematicsNoMalloc, Talos) {
  const auto& model = robots::talos();
  robots::TalosData<double> data(model);
  Rng rng(1);
  EXPECT_EQ(allocations_of_kinematics(model, data, random_configuration(model, rng)), 0);
}

TEST(KinematicsNoMalloc, Hrp2) {
  const auto& model = robots::hrp2();
  robots::Hrp2Data<double> data(model);
  Rng rng(1);
  EXPECT_EQ(allocations_of_kinematics(model, data, random_configuration(model, rng)), 0);
}

TEST(KinematicsNoMalloc, TheGuardDetectsAllocations) {
  test::NoMallocScope guard;
  EXPECT_THROW(Eigen::VectorXd v(100), test::EigenAssertion);
  std::vector<int>* p = new std::vector<int>(10);
  delete p;
  EXPECT_GE(guard.allocations(), 2);
}

}  // namespace
}  // namespace proxima

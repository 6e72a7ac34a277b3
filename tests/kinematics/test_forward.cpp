// Forward kinematics and CoM of the compile-time models against an independent recursive FK over the
// URDF parsed at test time.
#include <gtest/gtest.h>

#include <cstdio>
#include <limits>
#include <map>

#include "proxima/kinematics/collision.hpp"
#include "proxima/kinematics/com.hpp"
#include "proxima/kinematics/configuration.hpp"
#include "robots_fixture.hpp"
#include "urdf_reference.hpp"

namespace proxima {
namespace {

template <class R>
class Forward : public ::testing::Test {};
TYPED_TEST_SUITE(Forward, test::Robots, test::RobotNames);

template <class Model>
std::map<std::string, double> joint_map(const Model& m, const typename Model::ConfigVector& q) {
  std::map<std::string, double> out;
  for (int j = 0; j < Model::nj; ++j) out[m.joint_names[j]] = q(7 + j);
  return out;
}

TYPED_TEST(Forward, PlacementsAndComMatchUrdfOver1000RandomConfigurations) {
  const auto& model = TypeParam::model();
  const reference::Robot ref(TypeParam::urdf());
  TreeData<double, typename TypeParam::Structure> data(model);
  Rng rng(2026);
  double max_p = 0, max_R = 0, max_com = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    auto q = random_configuration(model, rng);
    // A random base placement as well.
    Eigen::Quaterniond quat(rng.normal(), rng.normal(), rng.normal(), rng.normal());
    quat.normalize();
    q.template head<3>() = Eigen::Vector3d(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2));
    q(3) = quat.x();
    q(4) = quat.y();
    q(5) = quat.z();
    q(6) = quat.w();
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    base.linear() = quat.toRotationMatrix();
    base.translation() = q.template head<3>();

    center_of_mass(model, data, q);
    update_frame_placements(model, data);
    auto T = ref.placements(base, joint_map(model, q));
    // Frames beside the URDF links: their placement in their parent link.
    const auto& added = TypeParam::description().added_frames;
    for (const auto& fd : added) {
      Eigen::Isometry3d O = Eigen::Isometry3d::Identity();
      O.translation() << fd.xyz[0], fd.xyz[1], fd.xyz[2];
      O.linear() = (Eigen::AngleAxisd(fd.rpy[2], Eigen::Vector3d::UnitZ()) *
                    Eigen::AngleAxisd(fd.rpy[1], Eigen::Vector3d::UnitY()) *
                    Eigen::AngleAxisd(fd.rpy[0], Eigen::Vector3d::UnitX()))
                       .toRotationMatrix();
      T[fd.name] = T.at(fd.parent_link) * O;
    }
    ASSERT_EQ(T.size(), model.frames.size());
    for (std::size_t f = 0; f < model.frames.size(); ++f) {
      const auto& Tf = T.at(model.frames[f].name);
      max_p = std::max(max_p, (data.frame_placement[f].p - Tf.translation()).cwiseAbs().maxCoeff());
      max_R = std::max(max_R, (data.frame_placement[f].R - Tf.linear()).cwiseAbs().maxCoeff());
    }
    max_com = std::max(max_com, (data.com - ref.com(T)).cwiseAbs().maxCoeff());
  }
  std::printf("[ info     ] max |dp| = %.3g m, max |dR| = %.3g, max |dc| = %.3g m over %zu frames x 1000\n",
              max_p, max_R, max_com, model.frames.size());
  EXPECT_LE(max_p, 1e-12) << "link positions";
  EXPECT_LE(max_R, 1e-12) << "link orientations";
  EXPECT_LE(max_com, 1e-12) << "whole-body CoM";
}

TYPED_TEST(Forward, TotalMassEqualsUrdfSum) {
  const reference::Robot ref(TypeParam::urdf());
  EXPECT_NEAR(TypeParam::model().mass, ref.total_mass, 1e-12);
  double sum = 0;
  for (double m : TypeParam::model().body_mass) sum += m;
  EXPECT_NEAR(sum, ref.total_mass, 1e-12);
}

TYPED_TEST(Forward, ComInEndEffectorFrameIsInvariantToTheBase) {
  const auto& model = TypeParam::model();
  TreeData<double, typename TypeParam::Structure> data(model);
  Rng rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    auto q = random_configuration(model, rng);
    com_in_end_effectors(model, data, q);
    const auto c0 = data.com_in_end_effector;
    Eigen::Quaterniond quat(rng.normal(), rng.normal(), rng.normal(), rng.normal());
    quat.normalize();
    q.template head<3>() << rng.normal(), rng.normal(), rng.normal();
    q.template segment<4>(3) << quat.x(), quat.y(), quat.z(), quat.w();
    com_in_end_effectors(model, data, q);
    for (int i = 0; i < kNumEndEffectors; ++i) {
      EXPECT_LE((data.com_in_end_effector[i] - c0[i]).norm(), 1e-12);
      // and c_i = R_i^T (c - p_i) by its definition
      const auto& M = data.end_effector_placement[i];
      EXPECT_LE((M.R * data.com_in_end_effector[i] + M.p - data.com).norm(), 1e-12);
    }
  }
}

TYPED_TEST(Forward, HalfSittingHasSolesOnTheGround) {
  const auto& model = TypeParam::model();
  TreeData<double, typename TypeParam::Structure> data(model);
  com_in_end_effectors(model, data, model.reference);
  for (EndEffector e : {ee::RF, ee::LF}) {
    const auto& M = data.end_effector_placement[index(e)];
    EXPECT_NEAR(M.p.z(), 0.0, 1e-4) << to_string(e);    // soles on the ground plane
    EXPECT_NEAR(M.R(2, 2), 1.0, 1e-4) << to_string(e);  // and flat
  }
  // Above the soles and between them.
  EXPECT_GT(data.com.z(), 0.6);
  EXPECT_LT(std::abs(data.com.y()), 0.02);
}

TEST(ForwardTalos, HalfSittingComHeightIs0877) {
  const auto& model = robots::talos();
  TreeData<double, robots::TalosStructure> data(model);
  com_in_end_effectors(model, data, model.reference);
  const double h =
      data.com.z() - 0.5 * (data.end_effector_placement[0].p.z() + data.end_effector_placement[1].p.z());
  EXPECT_NEAR(h, 0.877, 1e-3);
}

TYPED_TEST(Forward, FloatModelAgreesWithDouble) {
  const auto& model = TypeParam::model();
  const auto modelf = model.template cast<float>();
  TreeData<double, typename TypeParam::Structure> data(model);
  TreeData<float, typename TypeParam::Structure> dataf(modelf);
  Rng rng(9);
  for (int trial = 0; trial < 50; ++trial) {
    const auto q = random_configuration(model, rng);
    const Eigen::Matrix<float, TypeParam::Structure::nq, 1> qf = q.template cast<float>();
    com_in_end_effectors(model, data, q);
    com_in_end_effectors(modelf, dataf, qf);
    for (int i = 0; i < kNumEndEffectors; ++i)
      EXPECT_LE((dataf.com_in_end_effector[i].template cast<double>() - data.com_in_end_effector[i]).norm(),
                2e-5);
  }
}

TYPED_TEST(Forward, WrongConfigurationSizeThrowsWithSizes) {
  const auto& model = TypeParam::model();
  TreeData<double, typename TypeParam::Structure> data(model);
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(TypeParam::Structure::nq - 1);
  try {
    forward_kinematics(model, data, q);
    FAIL() << "no throw";
  } catch (const DimensionError& e) {
    EXPECT_NE(std::string(e.what()).find("expected model.nq = " + std::to_string(TypeParam::Structure::nq)),
              std::string::npos)
        << e.what();
  }
}

TYPED_TEST(Forward, NonFiniteOrZeroQuaternionConfigurationThrowsNamingTheEntry) {
  const auto& model = TypeParam::model();
  TreeData<double, typename TypeParam::Structure> data(model);
  auto expect_throw = [&](const auto& q, const std::string& needle) {
    try {
      forward_kinematics(model, data, q);
      ADD_FAILURE() << "no throw for " << needle;
    } catch (const ValueError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  auto q = model.reference;
  q(7 + 3) = std::numeric_limits<double>::quiet_NaN();
  expect_throw(q, "q(10) = nan (" + model.joint_names[3] + ")");
  q = model.reference;
  q(1) = std::numeric_limits<double>::infinity();
  expect_throw(q, "q(1) = inf (base position)");
  q = model.reference;
  q.template segment<4>(3).setZero();
  expect_throw(q, "quaternion q(3..6) = (0, 0, 0, 0) is zero");
  // the valid configurations it was made from still pass, and a non-unit quaternion is normalised
  q = model.reference;
  q.template segment<4>(3) *= 3.0;
  EXPECT_NO_THROW(forward_kinematics(model, data, q));
}

TYPED_TEST(Forward, DataOfAnotherModelIsRefused) {
  // a data sized for one model, used with an edited copy of it (more frames, more capsules)
  const auto& model = TypeParam::model();
  TreeData<double, typename TypeParam::Structure> data(model);
  forward_kinematics(model, data, model.reference);
  auto more = model;
  more.frames.push_back(more.frames.front());
  more.capsules.push_back(more.capsules.front());
  EXPECT_THROW(update_frame_placements(more, data), DimensionError);
  EXPECT_THROW(update_capsules(more, data), DimensionError);
  EXPECT_NO_THROW(update_frame_placements(model, data));
  EXPECT_NO_THROW(update_capsules(model, data));
}

TYPED_TEST(Forward, FrameIndexOutOfRangeThrows) {
  const auto& model = TypeParam::model();
  TreeData<double, typename TypeParam::Structure> data(model);
  com_in_end_effectors(model, data, model.reference);
  const int nf = int(model.frames.size());
  for (int f : {-1, nf}) {
    EXPECT_THROW(frame_placement(model, data, f), ValueError) << f;
    EXPECT_THROW(com_in_frame(model, data, f), ValueError) << f;
    Eigen::Matrix<double, 3, TypeParam::Structure::nj> J;
    EXPECT_THROW(com_in_frame_jacobian(model, data, f, J), ValueError) << f;
  }
}

}  // namespace
}  // namespace proxima

// Jacobians of the CoM, of frames and of the CoM in end-effector frames against central finite
// differences (core/numdiff.hpp step), and the CoM Jacobian against automatic differentiation.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include "proxima/core/numdiff.hpp"
#include "proxima/kinematics/collision.hpp"
#include "proxima/kinematics/com.hpp"
#include "proxima/kinematics/configuration.hpp"
#include "robots_fixture.hpp"

namespace proxima {
namespace {

template <class R>
class Jacobians : public ::testing::Test {};
TYPED_TEST_SUITE(Jacobians, test::Robots, test::RobotNames);

template <class Model>
typename Model::ConfigVector random_pose(const Model& model, Rng& rng) {
  auto q = random_configuration(model, rng);
  Eigen::Quaterniond quat(rng.normal(), rng.normal(), rng.normal(), rng.normal());
  quat.normalize();
  q.template head<3>() << rng.normal(), rng.normal(), rng.normal();
  q.template segment<4>(3) << quat.x(), quat.y(), quat.z(), quat.w();
  return q;
}

TYPED_TEST(Jacobians, ComJacobianMatchesFiniteDifferences) {
  const auto& model = TypeParam::model();
  using St = typename TypeParam::Structure;
  TreeData<double, St> data(model);
  Rng rng(1);
  for (int trial = 0; trial < 10; ++trial) {
    const auto q = random_pose(model, rng);
    center_of_mass(model, data, q);
    const Eigen::MatrixXd J = com_jacobian(model, data);
    auto f = [&](const VecXd& v) -> VecXd {
      TreeData<double, St> d(model);
      return center_of_mass(model, d, integrate(model, q, v));
    };
    const Eigen::MatrixXd Jfd = numdiff::jacobian<double>(f, VecXd::Zero(St::nv));
    EXPECT_LE(numdiff::relative_error(J, Jfd), 1e-6) << "trial " << trial;
  }
}

TYPED_TEST(Jacobians, FrameJacobiansMatchFiniteDifferences) {
  const auto& model = TypeParam::model();
  using St = typename TypeParam::Structure;
  TreeData<double, St> data(model);
  Rng rng(2);
  const auto q = random_pose(model, rng);
  forward_kinematics(model, data, q);
  const double h = 1e-6;
  for (int f = 0; f < int(model.frames.size()); ++f) {
    Eigen::Matrix<double, 6, St::nv> J, Jl;
    frame_jacobian(model, data, f, J, ReferenceFrame::LocalWorldAligned);
    frame_jacobian(model, data, f, Jl, ReferenceFrame::Local);
    const SE3<double> M = frame_placement(model, data, f);
    Eigen::MatrixXd Jfd(6, St::nv), Jlfd(6, St::nv);
    TreeData<double, St> d(model);
    for (int k = 0; k < St::nv; ++k) {
      VecXd v = VecXd::Zero(St::nv);
      v(k) = h;
      forward_kinematics(model, d, integrate(model, q, v));
      const SE3<double> Mp = frame_placement(model, d, f);
      forward_kinematics(model, d, integrate(model, q, (-v).eval()));
      const SE3<double> Mm = frame_placement(model, d, f);
      Jfd.block<3, 1>(0, k) = (Mp.p - Mm.p) / (2 * h);
      Jfd.block<3, 1>(3, k) = log3<double>(Mp.R * Mm.R.transpose()) / (2 * h);
      Jlfd.block<3, 1>(0, k) = M.R.transpose() * Jfd.block<3, 1>(0, k);
      Jlfd.block<3, 1>(3, k) = log3<double>(Mm.R.transpose() * Mp.R) / (2 * h);
    }
    EXPECT_LE(numdiff::relative_error(J, Jfd), 1e-6) << "frame " << model.frames[f].name;
    EXPECT_LE(numdiff::relative_error(Jl, Jlfd), 1e-6) << "frame " << model.frames[f].name << " (local)";
  }
}

TYPED_TEST(Jacobians, ComInEndEffectorJacobiansMatchFiniteDifferences) {
  const auto& model = TypeParam::model();
  using St = typename TypeParam::Structure;
  TreeData<double, St> data(model);
  Rng rng(3);
  for (int trial = 0; trial < 10; ++trial) {
    const auto q = random_pose(model, rng);
    com_in_end_effectors(model, data, q);
    com_in_end_effector_jacobians(model, data);
    for (int i = 0; i < kNumEndEffectors; ++i) {
      auto f = [&](const VecXd& qa) -> VecXd {
        TreeData<double, St> d(model);
        auto qq = q;
        qq.template tail<St::nj>() = qa;
        com_in_end_effectors(model, d, qq);
        return d.com_in_end_effector[i];
      };
      const Eigen::MatrixXd Jfd = numdiff::jacobian<double>(f, VecXd(q.template tail<St::nj>()));
      EXPECT_LE(numdiff::relative_error(data.com_in_end_effector_jacobian[i], Jfd), 1e-6)
          << "end-effector " << to_string(ee::all[i]) << ", trial " << trial;
    }
  }
}

TYPED_TEST(Jacobians, ComInAnyFrameAndItsJacobianMatchFiniteDifferences) {
  const auto& model = TypeParam::model();
  using St = typename TypeParam::Structure;
  TreeData<double, St> data(model);
  Rng rng(6);
  const auto q = random_pose(model, rng);
  center_of_mass(model, data, q);
  com_jacobian(model, data);
  for (int f = 0; f < int(model.frames.size()); f += 3) {
    Eigen::Matrix<double, 3, St::nj> J;
    com_in_frame_jacobian(model, data, f, J);
    auto cf = [&](const VecXd& qa) -> VecXd {
      TreeData<double, St> d(model);
      auto qq = q;
      qq.template tail<St::nj>() = qa;
      center_of_mass(model, d, qq);
      return com_in_frame(model, d, f);
    };
    // Definition: R_f^T (c - p_f).
    const SE3<double> M = frame_placement(model, data, f);
    EXPECT_LE((M.R * com_in_frame(model, data, f) + M.p - data.com).norm(), 1e-12);
    EXPECT_LE(numdiff::relative_error(J, numdiff::jacobian<double>(cf, VecXd(q.template tail<St::nj>()))),
              1e-6)
        << "frame " << model.frames[f].name;
  }
}

TYPED_TEST(Jacobians, PointJacobiansMatchFiniteDifferences) {
  const auto& model = TypeParam::model();
  using St = typename TypeParam::Structure;
  TreeData<double, St> data(model), d(model);
  Rng rng(7);
  const auto q = random_pose(model, rng);
  forward_kinematics(model, data, q);
  for (int b = 0; b < St::nb; ++b) {
    const Vec3d local(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2));
    Eigen::Matrix<double, 3, St::nv> J;
    point_jacobian(model, data, b, Vec3d(data.p[b] + data.R[b] * local), J);
    auto x = [&](const VecXd& v) -> VecXd {
      forward_kinematics(model, d, integrate(model, q, v));
      return d.p[b] + d.R[b] * local;
    };
    EXPECT_LE(numdiff::relative_error(J, numdiff::jacobian<double>(x, VecXd::Zero(St::nv))), 1e-6)
        << "body " << b;
  }
  Eigen::Matrix<double, 3, St::nv> J;
  EXPECT_THROW(point_jacobian(model, data, St::nb, Vec3d(Vec3d::Zero()), J), DimensionError);
}

// The distance of every tested capsule pair and its gradient, at random poses, against central
// differences through integrate(q, v); pairs closer than 1 mm are skipped (the distance has a kink
// where the segments meet).
TYPED_TEST(Jacobians, CapsulePairDistanceGradientsMatchFiniteDifferences) {
  const auto& model = TypeParam::model();
  using St = typename TypeParam::Structure;
  TreeData<double, St> data(model), d(model);
  Rng rng(8);
  int checked = 0;
  for (int trial = 0; trial < 3; ++trial) {
    const auto q = random_pose(model, rng);
    forward_kinematics(model, data, q);
    update_capsules(model, data);
    for (std::size_t k = 0; k < model.collision_pairs.size(); ++k) {
      Eigen::Matrix<double, 1, St::nv> g;
      const double dist = capsule_pair_distance(model, data, k, &g);
      const int i = model.collision_pairs[k][0], j = model.collision_pairs[k][1];
      EXPECT_NEAR(dist,
                  capsule_distance(data.capsule_a[i], data.capsule_b[i], model.capsules[i].radius,
                                   data.capsule_a[j], data.capsule_b[j], model.capsules[j].radius),
                  1e-14);
      if (dist + model.capsules[i].radius + model.capsules[j].radius < 1e-3) continue;
      auto f = [&](const VecXd& v) -> VecXd {
        forward_kinematics(model, d, integrate(model, q, v));
        update_capsules(model, d);
        return VecXd::Constant(1, capsule_pair_distance(model, d, k));
      };
      EXPECT_LE(
          numdiff::relative_error(Eigen::MatrixXd(g), numdiff::jacobian<double>(f, VecXd::Zero(St::nv))),
          1e-5)
          << "pair " << k << ", trial " << trial;
      ++checked;
    }
  }
  EXPECT_GT(checked, 3 * int(model.collision_pairs.size()) / 2);
  EXPECT_THROW(capsule_pair_distance(model, data, model.collision_pairs.size()), DimensionError);
}

// The right Jacobian of SO(3) and its inverse: exp3(w + dw) = exp3(w) exp3(Jr(w) dw), by central
// differences of log3(exp3(w - h e_k)^T exp3(w + h e_k)) / 2h, at angles from 1e-5 to 3 rad.
TEST(So3, RightJacobianAndItsInverseMatchFiniteDifferences) {
  Rng rng(9);
  for (double angle : {1e-5, 1e-3, 0.3, 1.0, 2.0, 3.0}) {
    Vec3d axis(rng.normal(), rng.normal(), rng.normal());
    const Vec3d w = angle * axis.normalized();
    const Mat3d Jr = right_jacobian3(w);
    Mat3d Jfd;
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
      const Vec3d e = h * Vec3d::Unit(k);
      Jfd.col(k) = log3<double>(Mat3d(exp3(Vec3d(w - e)).transpose() * exp3(Vec3d(w + e)))) / (2 * h);
    }
    EXPECT_LE((Jr - Jfd).cwiseAbs().maxCoeff(), 1e-8) << "angle " << angle;
    EXPECT_LE((right_jacobian3_inverse(w) * Jr - Mat3d::Identity()).cwiseAbs().maxCoeff(), 1e-12)
        << "angle " << angle;
  }
}

TYPED_TEST(Jacobians, ComJacobianMatchesAutomaticDifferentiation) {
  using AD = Eigen::AutoDiffScalar<Eigen::VectorXd>;
  using St = typename TypeParam::Structure;
  const auto& model = TypeParam::model();
  const auto model_ad = model.template cast<AD>();
  TreeData<double, St> data(model);
  TreeData<AD, St> data_ad(model_ad);
  Rng rng(4);
  auto q = random_configuration(model, rng);
  center_of_mass(model, data, q);
  const Eigen::MatrixXd J = com_jacobian(model, data);
  Eigen::Matrix<AD, St::nq, 1> qad;
  for (int k = 0; k < St::nq; ++k) qad(k) = AD(q(k), Eigen::VectorXd::Zero(St::nj));
  for (int j = 0; j < St::nj; ++j) qad(7 + j).derivatives()(j) = 1.0;
  const Vec3<AD> c = center_of_mass(model_ad, data_ad, qad);
  for (int r = 0; r < 3; ++r) {
    EXPECT_NEAR(c(r).value(), data.com(r), 1e-14);
    EXPECT_LE((c(r).derivatives().transpose() - J.row(r).tail(St::nj)).cwiseAbs().maxCoeff(), 1e-12);
  }
}

}  // namespace
}  // namespace proxima

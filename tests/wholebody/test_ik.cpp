// Inverse kinematics of one instant (wholebody/ik.hpp): the equality rows' Jacobian against central
// differences through the retraction, targets made by forward kinematics solved back, and an
// unreachable CoM reported as such within a bounded number of evaluations.
#include <gtest/gtest.h>

#include "proxima/robots/hrp2.hpp"
#include "proxima/robots/talos.hpp"
#include "proxima/wholebody/ik.hpp"

namespace proxima {
namespace {

using wholebody::IkOptions;
using wholebody::IkReport;
using wholebody::IkTarget;
using wholebody::InverseKinematics;

/// The reference posture with every joint moved uniformly by up to +-0.4 rad (inside its limits), the
/// base placed and turned at random: postures a plan asks for, seldom self-colliding.
template <class Model>
typename Model::ConfigVector random_placed_configuration(const Model& model, Rng& rng) {
  auto q = model.reference;
  for (int j = 0; j < Model::nj; ++j)
    q(7 + j) = std::min(std::max(q(7 + j) + 0.8 * (rng.uniform() - 0.5), model.joints[std::size_t(j)].lower),
                        model.joints[std::size_t(j)].upper);
  q.template head<3>() = Vec3d(rng.uniform() - 0.5, rng.uniform() - 0.5, 0.5 + rng.uniform());
  Eigen::Quaterniond quat(exp3(Vec3d(rng.uniform() - 0.5, rng.uniform() - 0.5, 2 * rng.uniform() - 1)));
  q.template segment<4>(3) << quat.x(), quat.y(), quat.z(), quat.w();
  return q;
}

/// Every end-effector and the CoM where configuration q puts them.
template <class Model>
IkTarget target_of(const Model& model, const typename Model::ConfigVector& q) {
  TreeData<double, typename Model::Structure> data(model);
  com_in_end_effectors(model, data, q);
  IkTarget t;
  t.com = data.com;
  for (EndEffector e : ee::all)
    t.placement[std::size_t(index(e))] = data.end_effector_placement[std::size_t(index(e))];
  return t;
}

TEST(InverseKinematics, TaskJacobianMatchesCentralDifferencesThroughTheRetraction) {
  const auto& model = robots::hrp2();
  using Ik = InverseKinematics<robots::Hrp2Structure>;
  Ik ik(model);
  Rng rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    const auto warm = random_placed_configuration(model, rng);
    // targets away from the warm start: every residual, the orientation errors included, is nonzero
    IkTarget target = target_of(model, random_placed_configuration(model, rng));
    if (trial == 4) target.placement[std::size_t(index(ee::LH))].reset();  // a free end-effector
    Ik::TangentVector z;
    for (int i = 0; i < z.size(); ++i) z(i) = 0.2 * (rng.uniform() - 0.5);
    Ik::TaskVector r;
    Ik::TaskMatrix J;
    ik.task_residuals(target, warm, z, r, J);
    ASSERT_EQ(r.size(), trial == 4 ? 21 : 27);
    const double h = 1e-6;
    Ik::TaskMatrix Jfd(r.size(), Ik::nv);
    for (int i = 0; i < Ik::nv; ++i) {
      Ik::TangentVector zp = z, zm = z;
      zp(i) += h;
      zm(i) -= h;
      Ik::TaskVector rp, rm;
      Ik::TaskMatrix unused;
      ik.task_residuals(target, warm, zp, rp, unused);
      ik.task_residuals(target, warm, zm, rm, unused);
      Jfd.col(i) = (rp - rm) / (2 * h);
    }
    Index ri, ci;
    const double worst = (J - Jfd).cwiseAbs().maxCoeff(&ri, &ci);
    EXPECT_LT(worst, 1e-6 * std::max(1.0, J.cwiseAbs().maxCoeff()))
        << "trial " << trial << ": row " << ri << ", column " << ci << ": " << J(ri, ci) << " vs "
        << Jfd(ri, ci);
  }
}

template <class Model, class St>
void solve_forward_kinematics_targets_back(const Model& model, std::uint64_t seed) {
  InverseKinematics<St> ik(model);
  TreeData<double, St> data(model);
  Rng rng(seed);
  int solved = 0;
  for (int trial = 0; solved < 8 && trial < 200; ++trial) {
    const auto q_true = random_placed_configuration(model, rng);
    forward_kinematics(model, data, q_true);
    update_capsules(model, data);
    if (min_capsule_distance(model, data) < 0.01) continue;  // the IK keeps every pair apart
    const IkTarget target = target_of(model, q_true);
    // the warm start: every joint and the base moved by a few centimetres or degrees
    auto q = q_true;
    for (int j = 0; j < St::nj; ++j)
      q(7 + j) = std::min(std::max(q(7 + j) + 0.1 * (rng.uniform() - 0.5), model.joints[j].lower),
                          model.joints[j].upper);
    typename Model::TangentVector dv = Model::TangentVector::Zero();
    for (int i = 0; i < 6; ++i) dv(i) = 0.05 * (rng.uniform() - 0.5);
    q = integrate(model, q, dv);
    IkReport r = ik.solve(target, q);
    for (int again = 0; again < 3 && !r.reachable; ++again) r = ik.solve(target, q);
    ++solved;
    EXPECT_TRUE(r.reachable) << "trial " << trial;
    EXPECT_FALSE(r.com_relaxed) << "trial " << trial;
    EXPECT_LT(r.com_error, 1e-6) << "trial " << trial;
    EXPECT_LT(r.position_error, 1e-6) << "trial " << trial;
    EXPECT_LT(r.orientation_error, 1e-6) << "trial " << trial;
    EXPECT_GE(r.joint_limit_margin, 0.0) << "trial " << trial;
    // the measures are those of an independent forward kinematics at the returned q
    const IkTarget reached = target_of(model, q);
    EXPECT_NEAR((reached.com - target.com).norm(), r.com_error, 1e-12);
    const double norm = q.template segment<4>(3).norm();
    EXPECT_NEAR(norm, 1.0, 1e-12);  // the base orientation stays a unit quaternion
  }
  EXPECT_EQ(solved, 8);
}

TEST(InverseKinematics, SolvesTargetsMadeByForwardKinematicsBackHrp2) {
  solve_forward_kinematics_targets_back<robots::Hrp2Model<double>, robots::Hrp2Structure>(robots::hrp2(), 21);
}

TEST(InverseKinematics, SolvesTargetsMadeByForwardKinematicsBackTalos) {
  solve_forward_kinematics_targets_back<robots::TalosModel<double>, robots::TalosStructure>(robots::talos(),
                                                                                            22);
}

TEST(InverseKinematics, ReportsAnUnreachableCoMWithinBoundedEvaluations) {
  const auto& model = robots::hrp2();
  IkOptions o;
  InverseKinematics<robots::Hrp2Structure> ik(model, o);
  auto q = wholebody::reference_on(model, ee::RF, SE3d(Mat3d::Identity(), Vec3d(0, -0.1, 0)));
  IkTarget target = target_of(model, q);
  target.placement[std::size_t(index(ee::RH))].reset();
  target.placement[std::size_t(index(ee::LH))].reset();
  const Vec3d standing = target.com;
  target.com.z() += 0.5;  // half a metre above the standing CoM, with both feet on the ground
  const IkReport r = ik.solve(target, q);
  EXPECT_FALSE(r.reachable);
  EXPECT_TRUE(r.com_relaxed);
  EXPECT_GT(r.com_error, 0.2);
  EXPECT_LT(r.com_error, 0.5);        // the closest reachable CoM is higher than the standing one
  EXPECT_LT(r.position_error, 1e-6);  // the feet stay on their placements
  EXPECT_LE(r.evaluations, 6 * o.max_evaluations);  // one constrained run, at most five relaxed ones
  EXPECT_GT(r.joint_limit_margin, -1e-12);
  EXPECT_GT(target_of(model, q).com.z(), standing.z() + 0.01);  // the legs stretched toward the target
}

TEST(InverseKinematics, RejectsBadInputWithAClearError) {
  const auto& model = robots::hrp2();
  InverseKinematics<robots::Hrp2Structure> ik(model);
  auto q = model.reference;
  IkTarget target = target_of(model, q);
  target.com.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(ik.solve(target, q), ValueError);
  target = target_of(model, q);
  q(10) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(ik.solve(target, q), ValueError);
  IkOptions bad;
  bad.max_evaluations = 0;
  EXPECT_THROW(InverseKinematics<robots::Hrp2Structure>(model, bad), ValueError);
}

}  // namespace
}  // namespace proxima

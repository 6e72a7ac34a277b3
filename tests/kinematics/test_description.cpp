// The model builder on a small robot exercising every joint kind (rotated origins, fixed joints folded
// into the next origin, an arbitrary axis, a negative axis), against the independent URDF reference,
// and its errors on structures that do not match the description.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "proxima/core/numdiff.hpp"
#include "proxima/kinematics/com.hpp"
#include "proxima/kinematics/configuration.hpp"
#include "proxima/kinematics/description.hpp"
#include "urdf_reference.hpp"

namespace proxima {
namespace {

const char* kUrdf = R"(<robot name="toy">
  <link name="base"><inertial><origin xyz="0.01 0 0.02"/><mass value="3"/></inertial></link>
  <link name="l1"><inertial><origin xyz="0 0.1 0"/><mass value="1.5"/></inertial></link>
  <link name="fl"><inertial><origin xyz="0.03 0 -0.01"/><mass value="0.25"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.2 0.05 0"/><mass value="0.75"/></inertial></link>
  <link name="l3"><inertial><origin xyz="0 0 -0.2"/><mass value="1.0"/></inertial></link>
  <link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0.1 0 0.2" rpy="0.3 -0.2 0.5"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="f1" type="fixed"><parent link="l1"/><child link="fl"/><origin xyz="0 0.05 0" rpy="0 0 0.7"/></joint>
  <joint name="j2" type="revolute"><parent link="fl"/><child link="l2"/>
    <origin xyz="0.2 0 0"/><axis xyz="0.6 0 0.8"/><limit lower="-1" upper="1.5" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="base"/><child link="l3"/>
    <origin xyz="0 -0.1 0"/><axis xyz="0 -1 0"/><limit lower="-3" upper="0.5" effort="1" velocity="1"/></joint>
  <joint name="ft" type="fixed"><parent link="l3"/><child link="tip"/><origin xyz="0 0 -0.4" rpy="0.1 0 0"/></joint>
</robot>)";

RobotDescription toy_description() {
  RobotDescription d;
  d.name = "toy";
  d.root_link = "base";
  d.links = {{"base", 3, {0.01, 0, 0.02}, {0, 0, 0}, {}},   {"l1", 1.5, {0, 0.1, 0}, {0, 0, 0}, {}},
             {"fl", 0.25, {0.03, 0, -0.01}, {0, 0, 0}, {}}, {"l2", 0.75, {0.2, 0.05, 0}, {0, 0, 0}, {}},
             {"l3", 1.0, {0, 0, -0.2}, {0, 0, 0}, {}},      {"tip", 0, {0, 0, 0}, {0, 0, 0}, {}}};
  d.joints = {
      {"j1", JointKind::Revolute, "base", "l1", {0.1, 0, 0.2}, {0.3, -0.2, 0.5}, {0, 0, 1}, -2, 2, 1, 1},
      {"f1", JointKind::Fixed, "l1", "fl", {0, 0.05, 0}, {0, 0, 0.7}, {1, 0, 0}, 0, 0, 0, 0},
      {"j2", JointKind::Revolute, "fl", "l2", {0.2, 0, 0}, {0, 0, 0}, {0.6, 0, 0.8}, -1, 1.5, 1, 1},
      {"j3", JointKind::Revolute, "base", "l3", {0, -0.1, 0}, {0, 0, 0}, {0, -1, 0}, -3, 0.5, 1, 1},
      {"ft", JointKind::Fixed, "l3", "tip", {0, 0, -0.4}, {0.1, 0, 0}, {1, 0, 0}, 0, 0, 0, 0}};
  d.joint_order = {"j1", "j2", "j3"};
  d.end_effectors = {"tip", "l2", "fl", "l1"};
  d.reference_joints = {0, 0, 0};
  return d;
}

using ToyStructure =
    TreeStructure<Chain<0, Revolute<AxisZ, OriginPlacement>, Revolute<AxisAny, OriginPlacement>>,
                  Chain<0, Revolute<AxisAny>>>;

TEST(Description, StructureConstantsAreRight) {
  static_assert(ToyStructure::nj == 3 && ToyStructure::nq == 10 && ToyStructure::nv == 9, "sizes");
  constexpr auto par = ToyStructure::parents();
  static_assert(par[0] == -1 && par[1] == 0 && par[2] == 1 && par[3] == 0, "parents");
  constexpr auto ax = ToyStructure::axis_indices();
  static_assert(ax[0] == 2 && ax[1] == -1 && ax[2] == -1, "axes");
  constexpr auto rot = ToyStructure::origin_rotations();
  static_assert(rot[0] && rot[1] && !rot[2], "origins");
  SUCCEED();
}

TEST(Description, ToyRobotMatchesReference) {
  const std::string file = testing::TempDir() + "/proxima_toy.urdf";
  {
    std::ofstream out(file);
    out << kUrdf;
  }
  const reference::Robot ref(file);
  const auto model = build_tree_model<double, ToyStructure>(toy_description());
  TreeData<double, ToyStructure> data(model);
  EXPECT_NEAR(model.mass, 6.5, 1e-15);
  EXPECT_EQ(model.frames[model.frame_index("fl")].body, 1);  // the fixed child belongs to l1's body
  Rng rng(8);
  for (int trial = 0; trial < 200; ++trial) {
    auto q = random_configuration(model, rng);
    Eigen::Quaterniond quat(rng.normal(), rng.normal(), rng.normal(), rng.normal());
    quat.normalize();
    q.head<3>() << rng.normal(), rng.normal(), rng.normal();
    q.segment<4>(3) << quat.x(), quat.y(), quat.z(), quat.w();
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    base.linear() = quat.toRotationMatrix();
    base.translation() = q.head<3>();
    center_of_mass(model, data, q);
    update_frame_placements(model, data);
    const auto T = ref.placements(base, {{"j1", q(7)}, {"j2", q(8)}, {"j3", q(9)}});
    for (std::size_t f = 0; f < model.frames.size(); ++f) {
      EXPECT_LE((data.frame_placement[f].p - T.at(model.frames[f].name).translation()).norm(), 1e-13);
      EXPECT_LE((data.frame_placement[f].R - T.at(model.frames[f].name).linear()).norm(), 1e-13);
    }
    EXPECT_LE((data.com - ref.com(T)).norm(), 1e-13);
    // CoM Jacobian through the arbitrary-axis joints.
    const Eigen::MatrixXd J = com_jacobian(model, data);
    auto fc = [&](const VecXd& v) -> VecXd {
      TreeData<double, ToyStructure> d(model);
      return center_of_mass(model, d, integrate(model, q, v));
    };
    EXPECT_LE(numdiff::relative_error(J, numdiff::jacobian<double>(fc, VecXd::Zero(9))), 1e-6);
  }
  std::remove(file.c_str());
}

template <class Structure>
std::string build_error() {
  try {
    build_tree_model<double, Structure>(toy_description());
  } catch (const ValueError& e) {
    return e.what();
  }
  return "";
}

TEST(Description, MismatchedStructuresAreRejectedNamingTheJoint) {
  using WrongAxis =
      TreeStructure<Chain<0, Revolute<AxisX, OriginPlacement>, Revolute<AxisAny, OriginPlacement>>,
                    Chain<0, Revolute<AxisAny>>>;
  using WrongOrigin = TreeStructure<Chain<0, Revolute<AxisZ>, Revolute<AxisAny, OriginPlacement>>,
                                    Chain<0, Revolute<AxisAny>>>;
  using WrongParent = TreeStructure<Chain<0, Revolute<AxisZ, OriginPlacement>>,
                                    Chain<0, Revolute<AxisAny, OriginPlacement>, Revolute<AxisAny>>>;
  using WrongSize =
      TreeStructure<Chain<0, Revolute<AxisZ, OriginPlacement>, Revolute<AxisAny, OriginPlacement>>>;
  std::string e = build_error<WrongAxis>();
  EXPECT_NE(e.find("joint 'j1'"), std::string::npos) << e;
  EXPECT_NE(e.find("e_0"), std::string::npos) << e;
  e = build_error<WrongOrigin>();
  EXPECT_NE(e.find("joint 'j1' has a rotated origin"), std::string::npos) << e;
  e = build_error<WrongParent>();
  EXPECT_NE(e.find("joint 'j2'"), std::string::npos) << e;
  e = build_error<WrongSize>();
  EXPECT_NE(e.find("3 actuated joints, the structure has 2"), std::string::npos) << e;
}

TEST(Description, BadDescriptionsAreRejected) {
  auto d = toy_description();
  d.joint_order[1] = "nope";
  EXPECT_THROW((build_tree_model<double, ToyStructure>(d)), ValueError);
  d = toy_description();
  d.links[2].mass = -1;
  EXPECT_THROW((build_tree_model<double, ToyStructure>(d)), ValueError);
  d = toy_description();
  d.joints[1].parent = "ghost";
  EXPECT_THROW((build_tree_model<double, ToyStructure>(d)), ValueError);
  d = toy_description();
  d.end_effectors[0] = "ghost";
  EXPECT_THROW((build_tree_model<double, ToyStructure>(d)), ValueError);
  d = toy_description();
  d.joints[3].lower = 1;
  d.joints[3].upper = 0;
  EXPECT_THROW((build_tree_model<double, ToyStructure>(d)), ValueError);
}

}  // namespace
}  // namespace proxima

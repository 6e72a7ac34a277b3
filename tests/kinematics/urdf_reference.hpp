// tests/kinematics/urdf_reference.hpp: an independent reference for the compile-time models.
//
// Reads a URDF at test time with urdfdom (the parser Pinocchio builds on, so URDF's defaults are
// urdfdom's) and computes, by plain recursion over every joint (fixed ones included) from the root,
// the world placement of every link and the whole-body CoM from the links' own <inertial> data.
// Origins are urdfdom's (a quaternion), not the rpy angles the robot headers transcribe. It shares no
// code with proxima's kinematics or with urdf2hpp.
#pragma once

#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace reference {

struct Link {
  double mass = 0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
};
struct Joint {
  std::string name, parent, child;
  bool fixed = false;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
};

inline Eigen::Isometry3d to_isometry(const urdf::Pose& pose) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << pose.position.x, pose.position.y, pose.position.z;
  T.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
                   .toRotationMatrix();
  return T;
}

struct Robot {
  std::map<std::string, Link> links;
  std::vector<Joint> joints;
  std::string root;
  double total_mass = 0;

  explicit Robot(const std::string& file) {
    const urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(file);
    if (!model) throw std::runtime_error("urdfdom cannot read '" + file + "' (its messages are above)");
    for (const auto& kv : model->links_) {
      Link k;
      if (const urdf::InertialSharedPtr& in = kv.second->inertial) {
        k.mass = in->mass;
        k.com = to_isometry(in->origin).translation();
      }
      total_mass += k.mass;
      links[kv.first] = k;
    }
    for (const auto& kv : model->joints_) {
      const urdf::Joint& j = *kv.second;
      if (j.type != urdf::Joint::REVOLUTE && j.type != urdf::Joint::CONTINUOUS &&
          j.type != urdf::Joint::FIXED)
        throw std::runtime_error("'" + file + "': joint '" + j.name +
                                 "' is neither revolute, continuous nor fixed");
      Joint J;
      J.name = j.name;
      J.parent = j.parent_link_name;
      J.child = j.child_link_name;
      J.fixed = j.type == urdf::Joint::FIXED;
      J.origin = to_isometry(j.parent_to_joint_origin_transform);
      J.axis = Eigen::Vector3d(j.axis.x, j.axis.y, j.axis.z).normalized();
      joints.push_back(J);
    }
    root = model->getRoot()->name;
  }

  /// World placement of every link for the root placement and joint values (by joint name;
  /// missing joints at 0, fixed joints ignore theirs).
  std::map<std::string, Eigen::Isometry3d> placements(const Eigen::Isometry3d& root_pose,
                                                      const std::map<std::string, double>& q) const {
    std::map<std::string, Eigen::Isometry3d> T;
    T[root] = root_pose;
    visit(root, T, q);
    return T;
  }
  Eigen::Vector3d com(const std::map<std::string, Eigen::Isometry3d>& T) const {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& kv : links) c += kv.second.mass * (T.at(kv.first) * kv.second.com);
    return c / total_mass;
  }

 private:
  void visit(const std::string& link, std::map<std::string, Eigen::Isometry3d>& T,
             const std::map<std::string, double>& q) const {
    for (const Joint& j : joints) {
      if (j.parent != link) continue;
      Eigen::Isometry3d M = T.at(link) * j.origin;
      if (!j.fixed) {
        auto it = q.find(j.name);
        const double a = it == q.end() ? 0.0 : it->second;
        M = M * Eigen::AngleAxisd(a, j.axis);
      }
      T[j.child] = M;
      visit(j.child, T, q);
    }
  }
};

}  // namespace reference

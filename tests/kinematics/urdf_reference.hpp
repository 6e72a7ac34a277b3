// tests/kinematics/urdf_reference.hpp: an independent reference for the compile-time models.
//
// Parses a URDF at test time (tinyxml2) and computes, by plain recursion over every joint (fixed
// ones included) from the root, the world placement of every link and the whole-body CoM from the
// links' own <inertial> data. It shares no code with proxima's kinematics or with urdf2hpp.
#pragma once

#include <tinyxml2.h>

#include <Eigen/Geometry>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace reference {

struct Link {
  double mass = 0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
};
struct Joint {
  std::string name, type, parent, child;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
};

inline Eigen::Vector3d read3(const tinyxml2::XMLElement* e, const char* attr, const Eigen::Vector3d& def) {
  if (!e || !e->Attribute(attr)) return def;
  std::istringstream is(e->Attribute(attr));
  Eigen::Vector3d v;
  is >> v.x() >> v.y() >> v.z();
  return v;
}

inline Eigen::Isometry3d read_origin(const tinyxml2::XMLElement* o) {
  const Eigen::Vector3d xyz = read3(o, "xyz", Eigen::Vector3d::Zero());
  const Eigen::Vector3d rpy = read3(o, "rpy", Eigen::Vector3d::Zero());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = xyz;
  // URDF: fixed-axis roll, pitch, yaw = Rz(yaw) * Ry(pitch) * Rx(roll)
  T.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return T;
}

struct Robot {
  std::map<std::string, Link> links;
  std::vector<Joint> joints;
  std::string root;
  double total_mass = 0;

  explicit Robot(const std::string& file) {
    tinyxml2::XMLDocument doc;
    if (doc.LoadFile(file.c_str()) != tinyxml2::XML_SUCCESS) throw std::runtime_error("cannot read " + file);
    auto* robot = doc.FirstChildElement("robot");
    for (auto* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) {
      Link k;
      if (auto* in = l->FirstChildElement("inertial")) {
        k.mass = in->FirstChildElement("mass")->DoubleAttribute("value");
        k.com = read3(in->FirstChildElement("origin"), "xyz", Eigen::Vector3d::Zero());
      }
      total_mass += k.mass;
      links[l->Attribute("name")] = k;
    }
    std::map<std::string, bool> is_child;
    for (auto* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
      Joint J;
      J.name = j->Attribute("name");
      J.type = j->Attribute("type");
      J.parent = j->FirstChildElement("parent")->Attribute("link");
      J.child = j->FirstChildElement("child")->Attribute("link");
      J.origin = read_origin(j->FirstChildElement("origin"));
      J.axis = read3(j->FirstChildElement("axis"), "xyz", Eigen::Vector3d::UnitX()).normalized();
      is_child[J.child] = true;
      joints.push_back(J);
    }
    for (const auto& kv : links)
      if (!is_child.count(kv.first)) root = kv.first;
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
      if (j.type != "fixed") {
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

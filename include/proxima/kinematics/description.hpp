// proxima/kinematics/description.hpp: a robot as transcribed from its URDF/SRDF, and the builder that
// turns it into a TreeModel of a given compile-time structure.
//
// A RobotDescription holds the URDF numbers verbatim (links with mass and CoM origin, joints with
// origin xyz/rpy, axis and limits, in file order), the model order of the actuated joints, the
// reference posture (SRDF group_state), the end-effector frames, the collision capsules (one per
// body, in the body frame) and the capsule pairs to test. Robot headers (robots/talos.hpp,
// robots/hrp2.hpp, written by the urdf2hpp converter) define one description each.
//
// build_tree_model<S, Structure>(description):
//  * assigns every URDF link to a body: the root link is body 0, the child of the j-th actuated joint
//    is body j + 1, a link behind fixed joints belongs to the body those fixed joints hang from, at the
//    composed fixed placement (it becomes a Frame of that body);
//  * folds the fixed joints between a body and an actuated joint into that joint's origin;
//  * merges the masses and CoMs of fixed links into their body;
//  * checks the description against the structure (parent bodies, axis kinds, origin kinds) and throws
//    ValueError naming the joint or link on any mismatch.
#pragma once

#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "proxima/core/config.hpp"
#include "proxima/core/exception.hpp"
#include "proxima/kinematics/se3.hpp"
#include "proxima/kinematics/tree.hpp"

namespace proxima {

struct LinkDescription {
  std::string name;
  double mass = 0.0;                ///< kg (0 for a link without <inertial>)
  std::array<double, 3> com_xyz{};  ///< <inertial><origin xyz>
  std::array<double, 3> com_rpy{};  ///< <inertial><origin rpy> (does not move the CoM)
  std::array<double, 6> inertia{};  ///< ixx ixy ixz iyy iyz izz (kept for completeness)
};

enum class JointKind { Revolute, Continuous, Fixed };

struct JointDescription {
  std::string name;
  JointKind kind = JointKind::Fixed;
  std::string parent, child;                                      ///< link names
  std::array<double, 3> xyz{};                                    ///< <origin xyz>
  std::array<double, 3> rpy{};                                    ///< <origin rpy>
  std::array<double, 3> axis{{1.0, 0.0, 0.0}};                    ///< <axis xyz> (URDF default: 1 0 0)
  double lower = 0.0, upper = 0.0, effort = 0.0, velocity = 0.0;  ///< <limit>

  /// The limits the model uses: <limit> for revolute joints, [-pi, pi] for continuous ones.
  std::array<double, 2> effective_limits() const {
    if (kind == JointKind::Continuous) return {{-kPi, kPi}};
    return {{lower, upper}};
  }
};

/// A collision capsule attached to the body whose URDF link is `body_link`, in that body's frame.
struct CapsuleDescription {
  std::string body_link;
  std::array<double, 3> a{}, b{};
  double radius = 0.0;
  std::string covers;  ///< the URDF links whose collision geometry it was fitted to
};

/// A frame that is not a URDF link: a fixed placement (origin xyz, rpy) in the frame of a URDF link,
/// e.g. a grasp frame on a gripper. It becomes a Frame of that link's body.
struct FrameDescription {
  std::string name;
  std::string parent_link;
  std::array<double, 3> xyz{}, rpy{};
  std::string note;  ///< why it was added
};

struct RobotDescription {
  std::string name;
  std::string source;     ///< files and provenance of the numbers
  std::string root_link;  ///< the floating base
  std::vector<LinkDescription> links;
  std::vector<JointDescription> joints;
  std::vector<std::string> joint_order;        ///< actuated joints, model order
  std::vector<FrameDescription> added_frames;  ///< frames beside the URDF links
  std::array<std::string, kNumEndEffectors>
      end_effectors;  ///< frames (links or added frames) of RF, LF, RH, LH
  std::array<double, 7> reference_base{{0, 0, 0, 0, 0, 0, 1}};  ///< x y z qx qy qz qw
  std::vector<double> reference_joints;                         ///< reference posture, model order
  std::vector<CapsuleDescription> capsules;
  std::vector<std::array<std::string, 2>> collision_pairs;  ///< body links of each tested capsule pair
};

// The tables a robot header holds (robots/*.hpp, written by urdf2hpp): aggregates of literals only, one
// row per link, joint, frame, capsule or pair, turned into a RobotDescription once by describe_robot().
// A header that brace-initialised the std::string-holding descriptions themselves cost g++ -O3 about
// 9 s per robot in every translation unit using it (the constructors and their unwinding paths, row by
// row); static constexpr tables are data, and describe_robot() is a few loops.

struct LinkRow {
  const char* name;
  double mass;
  std::array<double, 3> com_xyz, com_rpy;
  std::array<double, 6> inertia;
};

struct JointRow {
  const char* name;
  JointKind kind;
  const char* parent;
  const char* child;
  std::array<double, 3> xyz, rpy, axis;
  double lower, upper, effort, velocity;
};

struct FrameRow {
  const char* name;
  const char* parent_link;
  std::array<double, 3> xyz, rpy;
  const char* note;
};

struct CapsuleRow {
  const char* body_link;
  std::array<double, 3> a, b;
  double radius;
  const char* covers;
};

/// A view of a table: `size` rows from `data` (empty: {nullptr, 0}).
template <class T>
struct TableView {
  const T* data = nullptr;
  std::size_t size = 0;
  const T* begin() const { return data; }
  const T* end() const { return data + size; }
};

template <class T, std::size_t N>
constexpr TableView<T> table(const T (&rows)[N]) {
  return TableView<T>{rows, N};
}

struct RobotTables {
  const char* name;
  const char* source;
  const char* root_link;
  TableView<LinkRow> links;
  TableView<JointRow> joints;
  TableView<const char*> joint_order;
  TableView<FrameRow> added_frames;
  std::array<const char*, kNumEndEffectors> end_effectors;
  std::array<double, 7> reference_base;
  TableView<double> reference_joints;
  TableView<CapsuleRow> capsules;
  TableView<std::array<const char*, 2>> collision_pairs;
};

/// The RobotDescription the tables of a robot header hold, field by field.
inline RobotDescription describe_robot(const RobotTables& t) {
  RobotDescription d;
  d.name = t.name;
  d.source = t.source;
  d.root_link = t.root_link;
  for (const LinkRow& r : t.links)
    d.links.push_back(LinkDescription{r.name, r.mass, r.com_xyz, r.com_rpy, r.inertia});
  for (const JointRow& r : t.joints)
    d.joints.push_back(JointDescription{r.name, r.kind, r.parent, r.child, r.xyz, r.rpy, r.axis, r.lower,
                                        r.upper, r.effort, r.velocity});
  for (const char* name : t.joint_order) d.joint_order.emplace_back(name);
  for (const FrameRow& r : t.added_frames)
    d.added_frames.push_back(FrameDescription{r.name, r.parent_link, r.xyz, r.rpy, r.note});
  for (std::size_t e = 0; e < d.end_effectors.size(); ++e) d.end_effectors[e] = t.end_effectors[e];
  d.reference_base = t.reference_base;
  d.reference_joints.assign(t.reference_joints.begin(), t.reference_joints.end());
  for (const CapsuleRow& r : t.capsules)
    d.capsules.push_back(CapsuleDescription{r.body_link, r.a, r.b, r.radius, r.covers});
  for (const auto& p : t.collision_pairs) d.collision_pairs.push_back({{p[0], p[1]}});
  return d;
}

namespace detail {

inline SE3<double> origin_placement(const std::array<double, 3>& xyz, const std::array<double, 3>& rpy) {
  return SE3<double>(rotation_from_rpy<double>(rpy[0], rpy[1], rpy[2]), Vec3<double>(xyz[0], xyz[1], xyz[2]));
}

}  // namespace detail

template <class S, class Structure>
TreeModel<S, Structure> build_tree_model(const RobotDescription& d) {
  using Model = TreeModel<S, Structure>;
  constexpr int nj = Structure::nj;
  Model m;
  m.name = d.name;
  m.source = d.source;
  const std::string who = "build_tree_model('" + d.name + "')";

  PROXIMA_CHECK(int(d.joint_order.size()) == nj, ValueError,
                who << ": the description orders " << d.joint_order.size()
                    << " actuated joints, the structure has " << nj);
  std::map<std::string, const LinkDescription*> links;
  for (const auto& l : d.links) {
    PROXIMA_CHECK(links.emplace(l.name, &l).second, ValueError,
                  who << ": link '" << l.name << "' defined twice");
    PROXIMA_CHECK(std::isfinite(l.mass) && l.mass >= 0.0, ValueError,
                  who << ": link '" << l.name << "' has mass " << l.mass << ", expected a finite value >= 0");
  }
  PROXIMA_CHECK(links.count(d.root_link), ValueError,
                who << ": root link '" << d.root_link << "' is not a link");
  std::map<std::string, const JointDescription*> parent_joint;  // child link -> joint
  for (const auto& j : d.joints) {
    PROXIMA_CHECK(links.count(j.parent) && links.count(j.child), ValueError,
                  who << ": joint '" << j.name << "' connects unknown links '" << j.parent << "' -> '"
                      << j.child << "'");
    PROXIMA_CHECK(parent_joint.emplace(j.child, &j).second, ValueError,
                  who << ": link '" << j.child << "' has two parent joints");
  }
  std::map<std::string, int> actuated;  // joint name -> model index
  for (int j = 0; j < nj; ++j) {
    PROXIMA_CHECK(actuated.emplace(d.joint_order[j], j).second, ValueError,
                  who << ": joint '" << d.joint_order[j] << "' appears twice in joint_order");
  }

  // Body and placement of every link: walk up through fixed joints to a body link.
  struct Where {
    int body;
    SE3<double> M;  // link frame in the body frame
  };
  std::map<std::string, Where> where;
  std::function<Where(const std::string&, int)> locate = [&](const std::string& link, int depth) -> Where {
    auto it = where.find(link);
    if (it != where.end()) return it->second;
    PROXIMA_CHECK(depth < 10000, ValueError,
                  who << ": the URDF tree has a cycle through link '" << link << "'");
    Where w{0, SE3<double>()};
    if (link == d.root_link) {
      w = Where{0, SE3<double>()};
    } else {
      auto pj = parent_joint.find(link);
      PROXIMA_CHECK(pj != parent_joint.end(), ValueError,
                    who << ": link '" << link << "' is not connected to the root '" << d.root_link << "'");
      const JointDescription& jd = *pj->second;
      auto a = actuated.find(jd.name);
      if (a != actuated.end()) {
        w = Where{a->second + 1, SE3<double>()};
      } else {
        PROXIMA_CHECK(jd.kind == JointKind::Fixed, ValueError,
                      who << ": joint '" << jd.name << "' moves but is not in joint_order");
        const Where up = locate(jd.parent, depth + 1);
        w = Where{up.body, up.M * detail::origin_placement(jd.xyz, jd.rpy)};
      }
    }
    where.emplace(link, w);
    return w;
  };

  constexpr auto parents = Structure::parents();
  constexpr auto axis_idx = Structure::axis_indices();
  constexpr auto rotated = Structure::origin_rotations();
  std::vector<const JointDescription*> jdesc(nj, nullptr);
  for (const auto& jd : d.joints) {
    auto a = actuated.find(jd.name);
    if (a != actuated.end()) jdesc[a->second] = &jd;
  }
  for (int j = 0; j < nj; ++j) {
    PROXIMA_CHECK(
        jdesc[j] != nullptr, ValueError,
        who << ": joint_order names '" << d.joint_order[j] << "', which is not a joint of the description");
    const JointDescription& jd = *jdesc[j];
    PROXIMA_CHECK(jd.kind != JointKind::Fixed, ValueError,
                  who << ": joint '" << jd.name << "' is fixed but listed as actuated");
    const Where up = locate(jd.parent, 0);
    PROXIMA_CHECK(up.body == parents[j + 1], ValueError,
                  who << ": joint '" << jd.name << "' (model index " << j << ") hangs from body " << up.body
                      << " in the description but from body " << parents[j + 1] << " in the structure");
    const SE3<double> O = up.M * detail::origin_placement(jd.xyz, jd.rpy);
    Vec3<double> axis(jd.axis[0], jd.axis[1], jd.axis[2]);
    PROXIMA_CHECK(axis.norm() > 0.0, ValueError, who << ": joint '" << jd.name << "' has a zero axis");
    axis.normalize();
    if (axis_idx[j] >= 0) {
      PROXIMA_CHECK((axis - Vec3<double>::Unit(axis_idx[j])).cwiseAbs().maxCoeff() <= 1e-12, ValueError,
                    who << ": joint '" << jd.name << "' has axis (" << axis.transpose()
                        << ") but its structure type rotates about e_" << axis_idx[j]);
      axis = Vec3<double>::Unit(axis_idx[j]);
    }
    if (!rotated[j]) {
      PROXIMA_CHECK((O.R - Mat3<double>::Identity()).cwiseAbs().maxCoeff() == 0.0, ValueError,
                    who << ": joint '" << jd.name
                        << "' has a rotated origin but its structure type is "
                           "OriginTranslation (use OriginPlacement)");
    }
    JointParams<S>& p = m.joints[j];
    p.origin_R = O.R.template cast<S>();
    p.origin_p = O.p.template cast<S>();
    p.axis = axis.template cast<S>();
    const auto [lo, hi] = jd.effective_limits();
    PROXIMA_CHECK(std::isfinite(lo) && std::isfinite(hi) && lo <= hi, ValueError,
                  who << ": joint '" << jd.name << "' has limits [" << lo << ", " << hi << "]");
    p.lower = S(lo);
    p.upper = S(hi);
    p.effort = S(jd.effort);
    p.velocity = S(jd.velocity);
    m.joint_names[j] = jd.name;
    m.body_names[j + 1] = jd.child;
  }
  m.body_names[0] = d.root_link;

  // Frames and merged inertias.
  std::array<double, Model::nb> mass{};
  std::array<Vec3<double>, Model::nb> moment;
  for (auto& v : moment) v.setZero();
  for (const auto& l : d.links) {
    const Where w = locate(l.name, 0);
    m.frames.push_back(Frame<S>{l.name, w.body, w.M.template cast<S>()});
    mass[w.body] += l.mass;
    moment[w.body] += l.mass * w.M.act(Vec3<double>(l.com_xyz[0], l.com_xyz[1], l.com_xyz[2]));
  }
  for (int b = 0; b < Model::nb; ++b) {
    m.body_mass[b] = S(mass[b]);
    m.body_com[b] =
        mass[b] > 0.0 ? Vec3<S>((moment[b] / mass[b]).template cast<S>()) : Vec3<S>(Vec3<S>::Zero());
  }
  m.update_derived();
  PROXIMA_CHECK(m.mass > S(0), ValueError, who << ": the total mass is " << m.mass << ", expected > 0");

  for (const auto& fd : d.added_frames) {
    PROXIMA_CHECK(
        links.count(fd.parent_link), ValueError,
        who << ": added frame '" << fd.name << "' hangs from unknown link '" << fd.parent_link << "'");
    PROXIMA_CHECK(!links.count(fd.name), ValueError,
                  who << ": added frame '" << fd.name << "' is also a link");
    const Where w = locate(fd.parent_link, 0);
    m.frames.push_back(
        Frame<S>{fd.name, w.body, (w.M * detail::origin_placement(fd.xyz, fd.rpy)).template cast<S>()});
  }
  for (int i = 0; i < kNumEndEffectors; ++i) m.end_effector_frames[i] = m.frame_index(d.end_effectors[i]);

  PROXIMA_CHECK(int(d.reference_joints.size()) == nj, ValueError,
                who << ": reference_joints has " << d.reference_joints.size() << " values, expected " << nj);
  for (int k = 0; k < 7; ++k) m.reference(k) = S(d.reference_base[k]);
  for (int j = 0; j < nj; ++j) m.reference(7 + j) = S(d.reference_joints[j]);

  std::map<std::string, int> capsule_of_body_link;
  for (const auto& c : d.capsules) {
    const Where w = locate(c.body_link, 0);
    PROXIMA_CHECK(w.body == 0 ? c.body_link == d.root_link : m.body_names[w.body] == c.body_link, ValueError,
                  who << ": capsule on link '" << c.body_link << "', which is not a body link");
    PROXIMA_CHECK(c.radius >= 0.0 && std::isfinite(c.radius), ValueError,
                  who << ": capsule on '" << c.body_link << "' has radius " << c.radius);
    PROXIMA_CHECK(capsule_of_body_link.emplace(c.body_link, int(m.capsules.size())).second, ValueError,
                  who << ": two capsules on body '" << c.body_link << "'");
    m.capsules.push_back(Capsule<S>{c.covers, w.body, Vec3<double>(c.a[0], c.a[1], c.a[2]).template cast<S>(),
                                    Vec3<double>(c.b[0], c.b[1], c.b[2]).template cast<S>(), S(c.radius)});
  }
  for (const auto& pr : d.collision_pairs) {
    auto i = capsule_of_body_link.find(pr[0]);
    auto k = capsule_of_body_link.find(pr[1]);
    PROXIMA_CHECK(
        i != capsule_of_body_link.end() && k != capsule_of_body_link.end(), ValueError,
        who << ": collision pair ('" << pr[0] << "', '" << pr[1] << "') names a body without capsule");
    m.collision_pairs.push_back({i->second, k->second});
  }
  return m;
}

}  // namespace proxima

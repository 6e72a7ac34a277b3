// urdf2hpp/urdf.hpp: the converter's inputs. The URDF is read by urdfdom (the parser Pinocchio builds
// on), which decides what the file means: the tree and its root, joint types, axis and limit
// defaults, inertials, collision geometry. Read from the XML itself (tinyxml2) are only what urdfdom
// does not keep and the header transcribes (UrdfText), and the SRDF. Also here: where mesh file names
// point (MeshPaths, the one place that resolves package://) and collision geometry as triangle meshes
// in the link frame (boxes, cylinders, spheres, STL and OFF meshes).
#pragma once

#include <console_bridge/console.h>
#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "proxima/core/config.hpp"
#include "proxima/core/exception.hpp"
#include "proxima/kinematics/description.hpp"
#include "text.hpp"

namespace urdf2hpp {

using proxima::IoError;
using proxima::JointDescription;
using proxima::JointKind;
using proxima::kPi;
using proxima::LinkDescription;
using proxima::ParseError;
using proxima::ValueError;
using Vec3 = Eigen::Vector3d;

struct Urdf {
  std::string name;
  std::string file;
  std::string root;
  urdf::ModelInterfaceSharedPtr model;   // urdfdom's model (collision geometry: model->getLink(name))
  std::vector<LinkDescription> links;    // file order
  std::vector<JointDescription> joints;  // file order
};

struct Srdf {
  std::map<std::string, std::vector<double>> posture;  // joint -> values (root_joint: 7)
  std::vector<std::array<std::string, 3>> disabled;    // link1, link2, reason
};

/// Parses "a b c" into exactly n doubles; throws ParseError naming the file, element and attribute.
inline std::vector<double> parse_numbers(const std::string& text, std::size_t n, const std::string& where) {
  std::istringstream is(text);
  std::vector<double> v;
  double x;
  while (is >> x) v.push_back(x);
  PROXIMA_CHECK(is.eof() && (n == 0 || v.size() == n), ParseError,
                where << ": expected " << n << " numbers, got '" << text << "'");
  return v;
}

inline std::string where_of(const std::string& file, const tinyxml2::XMLElement* e, const std::string& what) {
  std::ostringstream os;
  os << file << ':' << e->GetLineNum() << ": " << what;
  return os.str();
}

/// While alive, keeps the errors urdfdom logs through console_bridge (it reports a failure there, then
/// returns a null model) for the caller's exception instead of printing them; other messages go to
/// the previous handler as before.
class UrdfdomLog : public console_bridge::OutputHandler {
 public:
  UrdfdomLog() : previous_(console_bridge::getOutputHandler()) { console_bridge::useOutputHandler(this); }
  ~UrdfdomLog() override { console_bridge::useOutputHandler(previous_); }
  UrdfdomLog(const UrdfdomLog&) = delete;
  UrdfdomLog& operator=(const UrdfdomLog&) = delete;
  void log(const std::string& text, console_bridge::LogLevel level, const char* file, int line) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR)
      errors_ += (errors_.empty() ? "" : "; ") + text;
    else if (previous_)
      previous_->log(text, level, file, line);
  }
  const std::string& errors() const { return errors_; }

 private:
  console_bridge::OutputHandler* previous_;
  std::string errors_;
};

/// What urdfdom does not keep of a URDF, but the header transcribes: the file order of the links and
/// joints (urdfdom holds them in maps sorted by name); the rpy of joint and inertial origins as
/// written (urdfdom keeps a quaternion, whose roll-pitch-yaw is not the written triple: yaw
/// -4.71238898038 comes back as 1.5707963268); the <axis> of fixed joints, which urdfdom ignores (the
/// model does too). Numbers are read by urdfdom's own reader (urdf::Vector3::init).
struct UrdfText {
  struct Element {
    std::string name;
    std::array<double, 3> rpy{};            // joint: <origin rpy>; link: <inertial><origin rpy>
    std::array<double, 3> axis{{1, 0, 0}};  // joint: <axis xyz>
  };
  std::vector<Element> links, joints;
};

/// `xml` is the text of the URDF `file` (which names it in the errors; it is not read).
inline UrdfText urdf_text_from_xml(const std::string& xml, const std::string& file) {
  tinyxml2::XMLDocument doc;
  PROXIMA_CHECK(doc.Parse(xml.data(), xml.size()) == tinyxml2::XML_SUCCESS, ParseError,
                "cannot read URDF '" << file << "': " << doc.ErrorStr());
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  PROXIMA_CHECK(robot, ParseError, "URDF '" << file << "' has no <robot> element");
  auto vec3 = [&](const tinyxml2::XMLElement* e, const char* attr, std::array<double, 3> v) {
    if (!e || !e->Attribute(attr)) return v;
    urdf::Vector3 x;
    try {
      x.init(e->Attribute(attr));
    } catch (const std::exception& err) {
      PROXIMA_THROW(ParseError, where_of(file, e, std::string("attribute '") + attr + "': " + err.what()));
    }
    return std::array<double, 3>{{x.x, x.y, x.z}};
  };
  // urdfdom accepts a link or joint without a name (as ""), which no model can refer to
  auto name_of = [&](const tinyxml2::XMLElement* e) {
    const char* name = e->Attribute("name");
    PROXIMA_CHECK(name && *name, ParseError,
                  where_of(file, e, std::string("<") + e->Name() + "> without a name attribute"));
    return std::string(name);
  };
  UrdfText t;
  for (auto* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) {
    const tinyxml2::XMLElement* in = l->FirstChildElement("inertial");
    t.links.push_back(
        {name_of(l), vec3(in ? in->FirstChildElement("origin") : nullptr, "rpy", {}), {{1, 0, 0}}});
  }
  for (auto* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint"))
    t.joints.push_back({name_of(j), vec3(j->FirstChildElement("origin"), "rpy", {}),
                        vec3(j->FirstChildElement("axis"), "xyz", {{1, 0, 0}})});
  return t;
}

/// Reads a URDF with urdfdom; the links and joints come out in file order, with their numbers as
/// urdfdom read them (rpy as written, see UrdfText). Throws ParseError naming the file and saying
/// what urdfdom, or proxima (joint types other than revolute, continuous and fixed; mimic joints;
/// unnamed links and joints; text that is not UTF-8), found wrong. `xml` is the URDF's text; `file`
/// names it in the errors (parse_urdf does not read it; read_urdf does).
inline Urdf parse_urdf(const std::string& xml, const std::string& file) {
  Urdf u;
  u.file = file;
  // valid UTF-8 and well-formed XML (tinyxml2) before urdfdom's own parser sees the text
  check_utf8(xml, "URDF", file);
  const UrdfText text = urdf_text_from_xml(xml, file);
  {
    UrdfdomLog log;
    try {
      u.model = urdf::parseURDF(xml);
    } catch (const std::exception& e) {
      PROXIMA_THROW(ParseError, "cannot read URDF '" << file << "': urdfdom: " << e.what());
    }
    PROXIMA_CHECK(
        u.model, ParseError,
        "cannot read URDF '" << file << "': urdfdom: " << (log.errors().empty() ? "failed" : log.errors()));
  }
  PROXIMA_CHECK(text.links.size() == u.model->links_.size() && text.joints.size() == u.model->joints_.size(),
                ParseError,
                "URDF '" << file << "': urdfdom read " << u.model->links_.size() << " links and "
                         << u.model->joints_.size() << " joints, the file has " << text.links.size()
                         << " and " << text.joints.size());
  u.name = u.model->getName();
  u.root = u.model->getRoot()->name;
  for (const UrdfText::Element& e : text.links) {
    const urdf::LinkConstSharedPtr l = u.model->getLink(e.name);
    PROXIMA_CHECK(l, ParseError, "URDF '" << file << "': urdfdom has no link '" << e.name << "'");
    LinkDescription ld;
    ld.name = e.name;
    if (const urdf::InertialSharedPtr& in = l->inertial) {
      ld.mass = in->mass;
      ld.com_xyz = {in->origin.position.x, in->origin.position.y, in->origin.position.z};
      ld.com_rpy = e.rpy;
      ld.inertia = {in->ixx, in->ixy, in->ixz, in->iyy, in->iyz, in->izz};
    }
    u.links.push_back(ld);
  }
  for (const UrdfText::Element& e : text.joints) {
    const urdf::JointConstSharedPtr j = u.model->getJoint(e.name);
    PROXIMA_CHECK(j, ParseError, "URDF '" << file << "': urdfdom has no joint '" << e.name << "'");
    const std::string w = "URDF '" + file + "': joint '" + e.name + "'";
    JointDescription jd;
    jd.name = e.name;
    switch (j->type) {
      case urdf::Joint::REVOLUTE:
        jd.kind = JointKind::Revolute;
        break;
      case urdf::Joint::CONTINUOUS:
        jd.kind = JointKind::Continuous;
        break;
      case urdf::Joint::FIXED:
        jd.kind = JointKind::Fixed;
        break;
      default: {
        const char* names[] = {"unknown",  "revolute", "continuous", "prismatic",
                               "floating", "planar",   "fixed"};
        PROXIMA_THROW(ParseError, w << ": joint type '" << names[j->type]
                                    << "' is not supported (revolute, continuous, fixed)");
      }
    }
    PROXIMA_CHECK(!j->mimic || jd.kind == JointKind::Fixed, ParseError,
                  w << ": mimic joints are not supported");
    jd.parent = j->parent_link_name;
    jd.child = j->child_link_name;
    const urdf::Pose& o = j->parent_to_joint_origin_transform;
    jd.xyz = {o.position.x, o.position.y, o.position.z};
    jd.rpy = e.rpy;
    jd.axis = jd.kind == JointKind::Fixed ? e.axis : std::array<double, 3>{{j->axis.x, j->axis.y, j->axis.z}};
    if (j->limits) {
      jd.lower = j->limits->lower;
      jd.upper = j->limits->upper;
      jd.effort = j->limits->effort;
      jd.velocity = j->limits->velocity;
    }
    u.joints.push_back(jd);
  }
  return u;
}

inline Urdf read_urdf(const std::string& file) {
  return parse_urdf(read_file_text(file, "URDF"), file);
}

/// From the SRDF's text `xml`; `file` names it in the errors (it is not read).
inline Srdf parse_srdf(const std::string& xml, const std::string& file, const std::string& posture) {
  check_utf8(xml, "SRDF", file);
  tinyxml2::XMLDocument doc;
  PROXIMA_CHECK(doc.Parse(xml.data(), xml.size()) == tinyxml2::XML_SUCCESS, ParseError,
                "cannot read SRDF '" << file << "': " << doc.ErrorStr());
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  PROXIMA_CHECK(robot, ParseError, "SRDF '" << file << "' has no <robot> element");
  Srdf s;
  bool found = false;
  for (auto* g = robot->FirstChildElement("group_state"); g; g = g->NextSiblingElement("group_state")) {
    if (!g->Attribute("name") || posture != g->Attribute("name")) continue;
    found = true;
    for (auto* j = g->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
      PROXIMA_CHECK(j->Attribute("name") && j->Attribute("value"), ParseError,
                    where_of(file, j, "group_state joint without name or value"));
      s.posture[j->Attribute("name")] = parse_numbers(
          j->Attribute("value"), 0, where_of(file, j, std::string("joint '") + j->Attribute("name") + "'"));
    }
  }
  PROXIMA_CHECK(found, ParseError, "SRDF '" << file << "' has no group_state named '" << posture << "'");
  for (auto* d = robot->FirstChildElement("disable_collisions"); d;
       d = d->NextSiblingElement("disable_collisions")) {
    PROXIMA_CHECK(d->Attribute("link1") && d->Attribute("link2"), ParseError,
                  where_of(file, d, "disable_collisions without link1/link2"));
    s.disabled.push_back(
        {d->Attribute("link1"), d->Attribute("link2"), d->Attribute("reason") ? d->Attribute("reason") : ""});
  }
  return s;
}

inline Srdf read_srdf(const std::string& file, const std::string& posture) {
  return parse_srdf(read_file_text(file, "SRDF"), file, posture);
}

// --- Meshes -----------------------------------------------------------------------------------------

/// A triangle mesh: vertices and triangles (indices into v).
struct Mesh {
  std::vector<Vec3> v;
  std::vector<std::array<int, 3>> f;
};

inline Mesh read_stl(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  PROXIMA_CHECK(in, IoError, "cannot open mesh '" << file << "'");
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Mesh m;
  if (data.size() >= 84) {
    std::uint32_t n;
    std::memcpy(&n, data.data() + 80, 4);
    if (data.size() == 84 + 50 * std::size_t(n)) {  // binary STL
      for (std::uint32_t t = 0; t < n; ++t) {
        const char* f = data.data() + 84 + 50 * std::size_t(t) + 12;
        for (int k = 0; k < 3; ++k) {
          float xyz[3];
          std::memcpy(xyz, f + 12 * k, 12);
          m.v.emplace_back(xyz[0], xyz[1], xyz[2]);
        }
        m.f.push_back({int(3 * t), int(3 * t + 1), int(3 * t + 2)});
      }
      return m;
    }
  }
  std::istringstream is(data);  // ASCII STL
  std::string tok;
  while (is >> tok) {
    if (tok == "vertex") {
      double x, y, z;
      PROXIMA_CHECK(bool(is >> x >> y >> z), ParseError, "mesh '" << file << "': bad vertex");
      m.v.emplace_back(x, y, z);
      if (m.v.size() % 3 == 0) {
        const int k = int(m.v.size()) - 3;
        m.f.push_back({k, k + 1, k + 2});
      }
    }
  }
  PROXIMA_CHECK(!m.f.empty(), ParseError,
                "mesh '" << file << "' has no triangle (neither binary nor ASCII STL)");
  return m;
}

inline Mesh read_off(const std::string& file) {
  std::ifstream in(file);
  PROXIMA_CHECK(in, IoError, "cannot open mesh '" << file << "'");
  std::string head;
  in >> head;
  PROXIMA_CHECK(head == "OFF", ParseError, "mesh '" << file << "': expected 'OFF', got '" << head << "'");
  long nv = 0, nf = 0, ne = 0;
  PROXIMA_CHECK(bool(in >> nv >> nf >> ne) && nv > 0, ParseError, "mesh '" << file << "': bad counts");
  Mesh m;
  m.v.resize(nv);
  for (long i = 0; i < nv; ++i)
    PROXIMA_CHECK(bool(in >> m.v[i].x() >> m.v[i].y() >> m.v[i].z()), ParseError,
                  "mesh '" << file << "': vertex " << i << " unreadable");
  for (long i = 0; i < nf; ++i) {
    int n = 0;
    PROXIMA_CHECK(bool(in >> n) && n >= 3, ParseError, "mesh '" << file << "': face " << i << " unreadable");
    std::vector<int> idx(n);
    for (int& k : idx) {
      PROXIMA_CHECK(bool(in >> k) && k >= 0 && k < nv, ParseError,
                    "mesh '" << file << "': face " << i << " index");
    }
    for (int k = 1; k + 1 < n; ++k) m.f.push_back({idx[0], idx[k], idx[k + 1]});  // fan
  }
  return m;
}

/// `p` relative to `root`, unless it is empty or absolute (the converter's --data-root rule).
inline std::string under(const std::string& root, const std::string& p) {
  return p.empty() || p[0] == '/' ? p : root + "/" + p;
}

/// Where the mesh file names of a URDF point: package://PREFIX/rest to FOLDER/rest through the
/// --package PREFIX=FOLDER mappings (the longest matching prefix; FOLDER relative to the data root),
/// file:// and absolute names as they are, other relative names against the URDF's folder.
class MeshPaths {
 public:
  MeshPaths(const std::string& urdf_file, const std::vector<std::string>& package_specs,
            const std::string& data_root) {
    const auto k = urdf_file.find_last_of('/');
    urdf_dir_ = k == std::string::npos ? std::string(".") : urdf_file.substr(0, k);
    for (const auto& p : package_specs) {
      const auto e = p.find('=');
      PROXIMA_CHECK(e != std::string::npos, ValueError,
                    "--package '" << p << "': expected <prefix>=<folder>");
      packages_[p.substr(0, e)] = under(data_root, p.substr(e + 1));
    }
  }

  /// The file `name` points to; `where` (the URDF and link) prefixes the error of an unmapped package.
  std::string resolve(const std::string& name, const std::string& where) const {
    const std::string pkg = "package://";
    if (name.compare(0, pkg.size(), pkg) == 0) {
      const std::string rest = name.substr(pkg.size());
      std::string best;
      for (const auto& kv : packages_)
        if (rest.compare(0, kv.first.size(), kv.first) == 0 && kv.first.size() > best.size()) best = kv.first;
      PROXIMA_CHECK(
          !best.empty(), ParseError,
          where << ": mesh '" << name << "': no --package mapping for it (give --package <prefix>=<folder>)");
      return packages_.at(best) + rest.substr(best.size());
    }
    if (!name.empty() && name[0] == '/') return name;
    const std::string file = "file://";
    if (name.compare(0, file.size(), file) == 0) return name.substr(file.size());
    return urdf_dir_ + "/" + name;
  }

 private:
  std::string urdf_dir_;
  std::map<std::string, std::string> packages_;  // package:// prefix -> folder
};

/// The collision geometry as a triangle mesh in the link frame (primitives are tessellated).
inline Mesh geometry_mesh(const urdf::Collision& collision, const MeshPaths& paths,
                          const std::string& where) {
  PROXIMA_CHECK(collision.geometry, ParseError, where << ": <collision> without geometry");
  const urdf::Geometry& g = *collision.geometry;
  Mesh m;
  switch (g.type) {
    case urdf::Geometry::BOX: {
      const urdf::Vector3& size = static_cast<const urdf::Box&>(g).dim;
      for (int k = 0; k < 8; ++k)
        m.v.emplace_back((k & 1 ? 0.5 : -0.5) * size.x, (k & 2 ? 0.5 : -0.5) * size.y,
                         (k & 4 ? 0.5 : -0.5) * size.z);
      // 6 faces, 2 triangles each (corner k has bit 0: x, bit 1: y, bit 2: z)
      const int quads[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1},
                               {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
      for (const auto& q : quads) {
        m.f.push_back({q[0], q[1], q[2]});
        m.f.push_back({q[0], q[2], q[3]});
      }
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const double radius = static_cast<const urdf::Cylinder&>(g).radius;
      const double length = static_cast<const urdf::Cylinder&>(g).length;
      const int n = 64;
      for (int k = 0; k < n; ++k) {
        const double a = 2 * kPi * k / n;
        m.v.emplace_back(radius * std::cos(a), radius * std::sin(a), 0.5 * length);
        m.v.emplace_back(radius * std::cos(a), radius * std::sin(a), -0.5 * length);
      }
      m.v.emplace_back(0, 0, 0.5 * length);
      m.v.emplace_back(0, 0, -0.5 * length);
      for (int k = 0; k < n; ++k) {
        const int a0 = 2 * k, b0 = 2 * k + 1, a1 = 2 * ((k + 1) % n), b1 = 2 * ((k + 1) % n) + 1;
        m.f.push_back({a0, b0, b1});
        m.f.push_back({a0, b1, a1});
        m.f.push_back({2 * n, a0, a1});
        m.f.push_back({2 * n + 1, b1, b0});
      }
      break;
    }
    case urdf::Geometry::SPHERE: {
      const double radius = static_cast<const urdf::Sphere&>(g).radius;
      const int nt = 16, np = 32;
      for (int i = 0; i <= nt; ++i)
        for (int k = 0; k < np; ++k) {
          const double th = kPi * i / nt, ph = 2 * kPi * k / np;
          m.v.emplace_back(radius * std::sin(th) * std::cos(ph), radius * std::sin(th) * std::sin(ph),
                           radius * std::cos(th));
        }
      for (int i = 0; i < nt; ++i)
        for (int k = 0; k < np; ++k) {
          const int a = i * np + k, b = i * np + (k + 1) % np, c = (i + 1) * np + k,
                    d = (i + 1) * np + (k + 1) % np;
          m.f.push_back({a, c, d});
          m.f.push_back({a, d, b});
        }
      break;
    }
    case urdf::Geometry::MESH: {
      const urdf::Mesh& mesh = static_cast<const urdf::Mesh&>(g);
      const std::string path = paths.resolve(mesh.filename, where);
      std::string ext = path.size() >= 4 ? path.substr(path.size() - 4) : "";
      for (auto& ch : ext) ch = char(std::tolower(static_cast<unsigned char>(ch)));
      m = ext == ".off" ? read_off(path) : read_stl(path);
      for (auto& v : m.v) v = v.cwiseProduct(Vec3(mesh.scale.x, mesh.scale.y, mesh.scale.z));
      break;
    }
  }
  // <collision><origin>, as urdfdom holds it (a quaternion)
  const urdf::Pose& o = collision.origin;
  const proxima::SE3<double> M(
      proxima::rotation_from_quaternion(o.rotation.x, o.rotation.y, o.rotation.z, o.rotation.w),
      Vec3(o.position.x, o.position.y, o.position.z));
  for (auto& v : m.v) v = M.act(v);
  return m;
}

}  // namespace urdf2hpp

// urdf2hpp/urdf.hpp: the URDF and SRDF reader of the converter (tinyxml2), and collision geometry
// loading (boxes, cylinders, spheres, STL and OFF meshes) as point sets in the link frame.
#pragma once

#include <tinyxml2.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "proxima/core/exception.hpp"
#include "proxima/kinematics/description.hpp"

namespace urdf2hpp {

using proxima::IoError;
using proxima::JointDescription;
using proxima::JointKind;
using proxima::LinkDescription;
using proxima::ParseError;
using Vec3 = Eigen::Vector3d;

struct Geometry {
  enum Kind { Box, Cylinder, Sphere, Mesh } kind = Box;
  std::array<double, 3> xyz{}, rpy{};  // <collision><origin>
  std::array<double, 3> size{};        // box
  double radius = 0, length = 0;       // cylinder, sphere
  std::string filename;                // mesh, as written in the URDF
  std::array<double, 3> scale{{1, 1, 1}};
};

struct Urdf {
  std::string name;
  std::string file;
  std::vector<LinkDescription> links;
  std::vector<JointDescription> joints;
  std::map<std::string, std::vector<Geometry>> collisions;  // link -> geometries
  std::string root;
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

inline std::array<double, 3> attr3(const tinyxml2::XMLElement* e, const char* name, std::array<double, 3> def,
                                   const std::string& where) {
  if (!e) return def;
  const char* a = e->Attribute(name);
  if (!a) return def;
  const auto v = parse_numbers(a, 3, where + " attribute '" + name + "'");
  return {v[0], v[1], v[2]};
}

inline double attr1(const tinyxml2::XMLElement* e, const char* name, double def, const std::string& where) {
  if (!e) return def;
  const char* a = e->Attribute(name);
  if (!a) return def;
  return parse_numbers(a, 1, where + " attribute '" + name + "'")[0];
}

inline std::string where_of(const std::string& file, const tinyxml2::XMLElement* e, const std::string& what) {
  std::ostringstream os;
  os << file << ':' << e->GetLineNum() << ": " << what;
  return os.str();
}

inline Urdf read_urdf(const std::string& file) {
  tinyxml2::XMLDocument doc;
  PROXIMA_CHECK(doc.LoadFile(file.c_str()) == tinyxml2::XML_SUCCESS, ParseError,
                "cannot read URDF '" << file << "': " << doc.ErrorStr());
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  PROXIMA_CHECK(robot, ParseError, "URDF '" << file << "' has no <robot> element");
  Urdf u;
  u.file = file;
  u.name = robot->Attribute("name") ? robot->Attribute("name") : "";
  for (auto* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) {
    LinkDescription ld;
    PROXIMA_CHECK(l->Attribute("name"), ParseError, where_of(file, l, "<link> without a name"));
    ld.name = l->Attribute("name");
    const std::string w = where_of(file, l, "link '" + ld.name + "'");
    if (auto* in = l->FirstChildElement("inertial")) {
      auto* mass = in->FirstChildElement("mass");
      PROXIMA_CHECK(mass, ParseError, w << ": <inertial> without <mass>");
      ld.mass = attr1(mass, "value", 0.0, w + " <mass>");
      auto* o = in->FirstChildElement("origin");
      ld.com_xyz = attr3(o, "xyz", {0, 0, 0}, w + " <inertial><origin>");
      ld.com_rpy = attr3(o, "rpy", {0, 0, 0}, w + " <inertial><origin>");
      if (auto* I = in->FirstChildElement("inertia")) {
        const char* names[6] = {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"};
        for (int k = 0; k < 6; ++k) ld.inertia[k] = attr1(I, names[k], 0.0, w + " <inertia>");
      }
    }
    for (auto* c = l->FirstChildElement("collision"); c; c = c->NextSiblingElement("collision")) {
      Geometry g;
      auto* o = c->FirstChildElement("origin");
      g.xyz = attr3(o, "xyz", {0, 0, 0}, w + " <collision><origin>");
      g.rpy = attr3(o, "rpy", {0, 0, 0}, w + " <collision><origin>");
      auto* geo = c->FirstChildElement("geometry");
      PROXIMA_CHECK(geo, ParseError, w << ": <collision> without <geometry>");
      if (auto* b = geo->FirstChildElement("box")) {
        g.kind = Geometry::Box;
        g.size = attr3(b, "size", {0, 0, 0}, w + " <box>");
      } else if (auto* cy = geo->FirstChildElement("cylinder")) {
        g.kind = Geometry::Cylinder;
        g.radius = attr1(cy, "radius", 0.0, w + " <cylinder>");
        g.length = attr1(cy, "length", 0.0, w + " <cylinder>");
      } else if (auto* s = geo->FirstChildElement("sphere")) {
        g.kind = Geometry::Sphere;
        g.radius = attr1(s, "radius", 0.0, w + " <sphere>");
      } else if (auto* m = geo->FirstChildElement("mesh")) {
        g.kind = Geometry::Mesh;
        PROXIMA_CHECK(m->Attribute("filename"), ParseError, w << ": <mesh> without filename");
        g.filename = m->Attribute("filename");
        g.scale = attr3(m, "scale", {1, 1, 1}, w + " <mesh>");
      } else {
        PROXIMA_THROW(ParseError, w << ": unsupported collision geometry");
      }
      u.collisions[ld.name].push_back(g);
    }
    u.links.push_back(ld);
  }
  std::set<std::string> children;
  for (auto* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    JointDescription jd;
    PROXIMA_CHECK(j->Attribute("name") && j->Attribute("type"), ParseError,
                  where_of(file, j, "<joint> without name or type"));
    jd.name = j->Attribute("name");
    const std::string w = where_of(file, j, "joint '" + jd.name + "'");
    const std::string type = j->Attribute("type");
    if (type == "revolute") {
      jd.kind = JointKind::Revolute;
    } else if (type == "continuous") {
      jd.kind = JointKind::Continuous;
    } else if (type == "fixed") {
      jd.kind = JointKind::Fixed;
    } else {
      PROXIMA_THROW(ParseError,
                    w << ": joint type '" << type << "' is not supported (revolute, continuous, fixed)");
    }
    if (j->FirstChildElement("mimic") && jd.kind != JointKind::Fixed) {
      PROXIMA_THROW(ParseError, w << ": mimic joints are not supported");
    }
    auto* p = j->FirstChildElement("parent");
    auto* c = j->FirstChildElement("child");
    PROXIMA_CHECK(p && c && p->Attribute("link") && c->Attribute("link"), ParseError,
                  w << ": missing <parent link> or <child link>");
    jd.parent = p->Attribute("link");
    jd.child = c->Attribute("link");
    children.insert(jd.child);
    auto* o = j->FirstChildElement("origin");
    jd.xyz = attr3(o, "xyz", {0, 0, 0}, w + " <origin>");
    jd.rpy = attr3(o, "rpy", {0, 0, 0}, w + " <origin>");
    jd.axis = attr3(j->FirstChildElement("axis"), "xyz", {1, 0, 0}, w + " <axis>");
    if (auto* lim = j->FirstChildElement("limit")) {
      jd.lower = attr1(lim, "lower", 0.0, w + " <limit>");
      jd.upper = attr1(lim, "upper", 0.0, w + " <limit>");
      jd.effort = attr1(lim, "effort", 0.0, w + " <limit>");
      jd.velocity = attr1(lim, "velocity", 0.0, w + " <limit>");
    } else {
      PROXIMA_CHECK(jd.kind != JointKind::Revolute, ParseError, w << ": revolute joint without <limit>");
    }
    u.joints.push_back(jd);
  }
  for (const auto& l : u.links) {
    if (!children.count(l.name)) {
      PROXIMA_CHECK(u.root.empty(), ParseError,
                    "URDF '" << file << "' has two root links: '" << u.root << "' and '" << l.name << "'");
      u.root = l.name;
    }
  }
  PROXIMA_CHECK(!u.root.empty(), ParseError, "URDF '" << file << "' has no root link");
  return u;
}

inline Srdf read_srdf(const std::string& file, const std::string& posture) {
  tinyxml2::XMLDocument doc;
  PROXIMA_CHECK(doc.LoadFile(file.c_str()) == tinyxml2::XML_SUCCESS, ParseError,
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

/// Resolves a mesh file name: package:// prefixes through `packages` (prefix -> folder), other
/// relative paths against the URDF's folder.
inline std::string resolve_mesh(const std::string& name, const std::string& urdf_dir,
                                const std::map<std::string, std::string>& packages) {
  const std::string pkg = "package://";
  if (name.compare(0, pkg.size(), pkg) == 0) {
    const std::string rest = name.substr(pkg.size());
    std::string best;
    for (const auto& kv : packages)
      if (rest.compare(0, kv.first.size(), kv.first) == 0 && kv.first.size() > best.size()) best = kv.first;
    PROXIMA_CHECK(!best.empty(), ParseError,
                  "mesh '" << name << "': no --package mapping for it (give --package <prefix>=<folder>)");
    return packages.at(best) + rest.substr(best.size());
  }
  if (!name.empty() && name[0] == '/') return name;
  const std::string file = "file://";
  if (name.compare(0, file.size(), file) == 0) return name.substr(file.size());
  return urdf_dir + "/" + name;
}

/// The collision geometry as a triangle mesh in the link frame (primitives are tessellated).
inline Mesh geometry_mesh(const Geometry& g, const std::string& urdf_dir,
                          const std::map<std::string, std::string>& packages) {
  const double pi = 3.14159265358979323846;
  Mesh m;
  switch (g.kind) {
    case Geometry::Box: {
      for (int k = 0; k < 8; ++k)
        m.v.emplace_back((k & 1 ? 0.5 : -0.5) * g.size[0], (k & 2 ? 0.5 : -0.5) * g.size[1],
                         (k & 4 ? 0.5 : -0.5) * g.size[2]);
      // 6 faces, 2 triangles each (corner k has bit 0: x, bit 1: y, bit 2: z)
      const int quads[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1},
                               {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
      for (const auto& q : quads) {
        m.f.push_back({q[0], q[1], q[2]});
        m.f.push_back({q[0], q[2], q[3]});
      }
      break;
    }
    case Geometry::Cylinder: {
      const int n = 64;
      for (int k = 0; k < n; ++k) {
        const double a = 2 * pi * k / n;
        m.v.emplace_back(g.radius * std::cos(a), g.radius * std::sin(a), 0.5 * g.length);
        m.v.emplace_back(g.radius * std::cos(a), g.radius * std::sin(a), -0.5 * g.length);
      }
      m.v.emplace_back(0, 0, 0.5 * g.length);
      m.v.emplace_back(0, 0, -0.5 * g.length);
      for (int k = 0; k < n; ++k) {
        const int a0 = 2 * k, b0 = 2 * k + 1, a1 = 2 * ((k + 1) % n), b1 = 2 * ((k + 1) % n) + 1;
        m.f.push_back({a0, b0, b1});
        m.f.push_back({a0, b1, a1});
        m.f.push_back({2 * n, a0, a1});
        m.f.push_back({2 * n + 1, b1, b0});
      }
      break;
    }
    case Geometry::Sphere: {
      const int nt = 16, np = 32;
      for (int i = 0; i <= nt; ++i)
        for (int k = 0; k < np; ++k) {
          const double th = pi * i / nt, ph = 2 * pi * k / np;
          m.v.emplace_back(g.radius * std::sin(th) * std::cos(ph), g.radius * std::sin(th) * std::sin(ph),
                           g.radius * std::cos(th));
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
    case Geometry::Mesh: {
      const std::string path = resolve_mesh(g.filename, urdf_dir, packages);
      std::string ext = path.size() >= 4 ? path.substr(path.size() - 4) : "";
      for (auto& ch : ext) ch = char(std::tolower(static_cast<unsigned char>(ch)));
      m = ext == ".off" ? read_off(path) : read_stl(path);
      for (auto& v : m.v) v = v.cwiseProduct(Vec3(g.scale[0], g.scale[1], g.scale[2]));
      break;
    }
  }
  const proxima::SE3<double> M(proxima::rotation_from_rpy(g.rpy[0], g.rpy[1], g.rpy[2]),
                               Vec3(g.xyz[0], g.xyz[1], g.xyz[2]));
  for (auto& v : m.v) v = M.act(v);
  return m;
}

}  // namespace urdf2hpp

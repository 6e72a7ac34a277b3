// urdf2hpp: writes a proxima robot header (compile-time structure + transcribed numbers) from a URDF
// and an SRDF. See docs/adding_a_robot.md.
//
//   urdf2hpp --data-root data/robots --urdf talos/urdf/talos_reduced.urdf
//            --srdf talos/srdf/talos.srdf --name talos --rf right_sole_link --lf left_sole_link
//            --rh gripper_right_base_link --lh gripper_left_base_link
//            --package example-robot-data/robots/talos_data=talos --out include/proxima/robots/talos.hpp
//
// The output depends only on the arguments and the files: regenerating gives the same header.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "capsule_fit.hpp"
#include "proxima/core/config.hpp"
#include "proxima/core/random.hpp"
#include "proxima/kinematics/capsule.hpp"
#include "urdf.hpp"

namespace urdf2hpp {

using proxima::kPi;
using proxima::SE3;
using proxima::ValueError;

/// Shortest decimal that reads back as the same double (std::to_chars), so that transcribed URDF
/// numbers appear as they were written.
std::string num(double x) {
  if (x == 0.0) return "0";
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, res.ptr);
}
/// A derived length rounded to 0.1 mm (up if `up`, to keep bounding shapes bounding).
double round_len(double x, bool up = false) {
  const double s = 1e4;
  return (up ? std::ceil(x * s - 1e-6) : std::round(x * s)) / s;
}
std::string arr3(const std::array<double, 3>& a) {
  return "{" + num(a[0]) + ", " + num(a[1]) + ", " + num(a[2]) + "}";
}
std::string vec3(const Vec3& v) {
  return "{" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "}";
}
std::string quoted(const std::string& s) {
  return "\"" + s + "\"";
}

struct Options {
  std::string data_root = ".";
  std::string urdf, srdf, name, posture = "half_sitting", out, source;
  std::string rf, lf, rh, lh;
  std::vector<std::string> packages;
  std::vector<std::string> frames;  // NAME=PARENT:x,y,z,roll,pitch,yaw
  std::vector<double> grasp_point{0.0, 0.0, 0.0};
  std::string capsule_fit = "surface";  // or "bounding"
  long never_samples = 0;
  std::uint64_t seed = 1;
  std::string command;  // the arguments, for the header's "regenerate with" line
};

/// A number, or pi with an optional sign and /n or *x: "pi", "-pi/2", "0.5*pi" is not accepted.
double parse_angle(std::string t, const std::string& where) {
  double sign = 1;
  if (!t.empty() && (t[0] == '-' || t[0] == '+')) {
    if (t[0] == '-') sign = -1;
    t = t.substr(1);
  }
  if (t.compare(0, 2, "pi") == 0) {
    if (t.size() == 2) return sign * kPi;
    PROXIMA_CHECK(t[2] == '/' && t.size() > 3, ValueError, where << ": cannot read '" << t << "'");
    return sign * kPi / std::stod(t.substr(3));
  }
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(t, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  PROXIMA_CHECK(used == t.size() && !t.empty(), ValueError,
                where << ": cannot read '" << t << "' as a number");
  return sign * v;
}

/// NAME=PARENT:x,y,z,roll,pitch,yaw
proxima::FrameDescription parse_frame(const std::string& spec) {
  const auto eq = spec.find('='), colon = spec.find(':');
  PROXIMA_CHECK(eq != std::string::npos && colon != std::string::npos && eq < colon, ValueError,
                "--frame '" << spec << "': expected NAME=PARENT:x,y,z,roll,pitch,yaw");
  proxima::FrameDescription f;
  f.name = spec.substr(0, eq);
  f.parent_link = spec.substr(eq + 1, colon - eq - 1);
  std::vector<double> v;
  std::stringstream ss(spec.substr(colon + 1));
  std::string tok;
  while (std::getline(ss, tok, ',')) v.push_back(parse_angle(tok, "--frame '" + spec + "'"));
  PROXIMA_CHECK(v.size() == 6, ValueError, "--frame '" << spec << "': expected 6 numbers, got " << v.size());
  f.xyz = {v[0], v[1], v[2]};
  f.rpy = {v[3], v[4], v[5]};
  return f;
}

struct Converter {
  Options opt;
  Urdf urdf;
  Srdf srdf;
  std::map<std::string, const JointDescription*> parent_joint;  // child link -> joint
  std::map<std::string, std::vector<const JointDescription*>> child_joints;
  std::vector<const JointDescription*> order;  // actuated joints, model order
  std::map<std::string, int> body_of_link;
  std::map<std::string, SE3<double>> link_in_body;
  std::vector<int> parent;  // per body
  std::vector<std::string> body_link;
  std::vector<SE3<double>> origin;  // per actuated joint: origin in its parent body
  std::vector<Vec3> axis;
  std::vector<std::vector<Vec3>> body_points;               // collision mesh vertices per body, body frame
  std::vector<std::vector<std::array<int, 3>>> body_faces;  // their triangles
  std::vector<std::vector<std::string>> body_geometry_links;
  std::vector<int> capsule_body;
  std::vector<FittedCapsule> capsules;
  std::map<int, int> capsule_of_body;
  std::vector<std::array<int, 2>> pairs;  // tested capsule pairs
  std::vector<std::string> notes;
  std::vector<double> reference_joints;
  std::array<double, 7> reference_base{{0, 0, 0, 0, 0, 0, 1}};
  std::vector<proxima::FrameDescription> added;

  std::string path(const std::string& p) const { return under(opt.data_root, p); }

  void load() {
    urdf = read_urdf(path(opt.urdf));
    srdf = read_srdf(path(opt.srdf), opt.posture);
    for (const auto& j : urdf.joints) {
      parent_joint[j.child] = &j;
      child_joints[j.parent].push_back(&j);
    }
    // Model order: depth first from the root, the child joints of a link sorted by name (the order of
    // urdfdom's joint map, hence of Pinocchio's URDF parser).
    for (auto& kv : child_joints)
      std::sort(kv.second.begin(), kv.second.end(),
                [](const JointDescription* a, const JointDescription* b) { return a->name < b->name; });
    body_link.push_back(urdf.root);
    parent.push_back(-1);
    body_of_link[urdf.root] = 0;
    link_in_body[urdf.root] = SE3<double>();
    std::function<void(const std::string&)> visit = [&](const std::string& link) {
      for (const JointDescription* j : child_joints[link]) {
        const int pb = body_of_link.at(link);
        const SE3<double> O = link_in_body.at(link) * proxima::detail::origin_placement(j->xyz, j->rpy);
        if (j->kind == JointKind::Fixed) {
          body_of_link[j->child] = pb;
          link_in_body[j->child] = O;
        } else {
          order.push_back(j);
          origin.push_back(O);
          Vec3 a(j->axis[0], j->axis[1], j->axis[2]);
          PROXIMA_CHECK(a.norm() > 0, ValueError, "joint '" << j->name << "' has a zero axis");
          axis.push_back(a.normalized());
          parent.push_back(pb);
          body_link.push_back(j->child);
          body_of_link[j->child] = int(body_link.size()) - 1;
          link_in_body[j->child] = SE3<double>();
        }
        visit(j->child);
      }
    };
    visit(urdf.root);
    for (const auto& l : urdf.links)
      PROXIMA_CHECK(body_of_link.count(l.name), ValueError,
                    "link '" << l.name << "' of '" << urdf.file << "' is not connected to the root '"
                             << urdf.root << "'");
    for (const auto& spec : opt.frames) {
      proxima::FrameDescription f = parse_frame(spec);
      PROXIMA_CHECK(body_of_link.count(f.parent_link), ValueError,
                    "--frame '" << spec << "': '" << f.parent_link << "' is not a link");
      PROXIMA_CHECK(!body_of_link.count(f.name), ValueError,
                    "--frame '" << spec << "': '" << f.name << "' is a link");
      body_of_link[f.name] = body_of_link.at(f.parent_link);
      link_in_body[f.name] = link_in_body.at(f.parent_link) * proxima::detail::origin_placement(f.xyz, f.rpy);
      f.note = "added by urdf2hpp --frame";
      added.push_back(f);
    }
    for (const std::string* ee : {&opt.rf, &opt.lf, &opt.rh, &opt.lh})
      PROXIMA_CHECK(body_of_link.count(*ee), ValueError,
                    "end-effector frame '" << *ee << "' is neither a link nor a --frame");
    // Reference posture.
    auto rj = srdf.posture.find("root_joint");
    if (rj != srdf.posture.end()) {
      PROXIMA_CHECK(rj->second.size() == 7, ValueError,
                    "SRDF root_joint has " << rj->second.size() << " values, expected 7");
      std::copy(rj->second.begin(), rj->second.end(), reference_base.begin());
    } else {
      notes.push_back("The SRDF posture has no root_joint: the base is at the origin.");
    }
    for (const JointDescription* j : order) {
      auto it = srdf.posture.find(j->name);
      double v = 0.0;
      if (it == srdf.posture.end()) {
        notes.push_back("Joint " + j->name + " is not in the SRDF posture '" + opt.posture + "': set to 0.");
      } else {
        PROXIMA_CHECK(it->second.size() == 1, ValueError,
                      "SRDF joint '" << j->name << "' has several values");
        v = it->second[0];
      }
      const auto lim = j->effective_limits();
      PROXIMA_CHECK(v >= lim[0] - 1e-12 && v <= lim[1] + 1e-12, ValueError,
                    "reference posture: joint '" << j->name << "' = " << v << " is outside its limits ["
                                                 << lim[0] << ", " << lim[1] << "]");
      reference_joints.push_back(v);
    }
  }

  // --- Placement of every body for joint angles qa (base at the identity) ---------------------------
  std::vector<SE3<double>> placements(const std::vector<double>& qa) const {
    std::vector<SE3<double>> M(body_link.size());
    for (std::size_t j = 0; j < order.size(); ++j) {
      const SE3<double> Mq(Eigen::AngleAxisd(qa[j], axis[j]).toRotationMatrix(), Vec3::Zero());
      M[j + 1] = M[parent[j + 1]] * origin[j] * Mq;
    }
    return M;
  }

  void fit_capsules() {
    const MeshPaths paths(path(opt.urdf), opt.packages, opt.data_root);
    body_points.assign(body_link.size(), {});
    body_faces.assign(body_link.size(), {});
    body_geometry_links.assign(body_link.size(), {});
    for (const auto& l : urdf.links) {
      const auto& collisions = urdf.model->getLink(l.name)->collision_array;
      if (collisions.empty()) continue;
      const int b = body_of_link.at(l.name);
      const SE3<double>& M = link_in_body.at(l.name);
      for (const urdf::CollisionSharedPtr& c : collisions) {
        const Mesh mesh = geometry_mesh(*c, paths, "URDF '" + urdf.file + "': link '" + l.name + "'");
        const int offset = int(body_points[b].size());
        for (const Vec3& p : mesh.v) body_points[b].push_back(M.act(p));
        for (const auto& f : mesh.f) body_faces[b].push_back({f[0] + offset, f[1] + offset, f[2] + offset});
      }
      body_geometry_links[b].push_back(l.name);
    }
    for (std::size_t b = 0; b < body_link.size(); ++b) {
      if (body_points[b].empty()) continue;
      FittedCapsule c;
      if (opt.capsule_fit == "bounding") {
        std::vector<Vec3> pts = body_points[b];
        std::sort(pts.begin(), pts.end(), [](const Vec3& a, const Vec3& e) {
          return std::lexicographical_compare(a.data(), a.data() + 3, e.data(), e.data() + 3);
        });
        pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
        c = fit_bounding_capsule(pts);
      } else {
        const auto samples = sample_surface(body_points[b], body_faces[b], 0.003);
        PROXIMA_CHECK(
            !samples.empty(), ValueError,
            "body '"
                << body_link[b]
                << "': its collision geometry has no surface (zero-area triangles "
                   "only); no capsule can be fitted to it (--capsule-fit bounding fits one to the vertices)");
        c = fit_surface_capsule(samples);
      }
      // Round to 0.1 mm; the radius is rounded up and grown by the rounding of the end points (a
      // bounding capsule stays bounding).
      const Vec3 a0 = c.a, b0 = c.b;
      for (int k = 0; k < 3; ++k) {
        c.a(k) = round_len(c.a(k));
        c.b(k) = round_len(c.b(k));
      }
      c.radius = round_len(c.radius + std::max((c.a - a0).norm(), (c.b - b0).norm()), true);
      capsule_of_body[int(b)] = int(capsules.size());
      capsule_body.push_back(int(b));
      capsules.push_back(c);
    }
  }

  // Tested pairs: every pair of bodies with capsules, except (1) parent and child, (2) pairs whose
  // every link pair the SRDF disables, (3) pairs overlapping in the reference posture, (4) pairs that
  // never overlap in opt.never_samples random configurations.
  std::vector<std::array<int, 2>> adjacent, srdf_disabled, at_reference, never;
  void select_pairs() {
    std::set<std::pair<std::string, std::string>> disabled;
    for (const auto& d : srdf.disabled) {
      disabled.insert({d[0], d[1]});
      disabled.insert({d[1], d[0]});
    }
    std::vector<std::array<int, 2>> candidates;
    for (std::size_t i = 0; i < capsules.size(); ++i) {
      for (std::size_t k = i + 1; k < capsules.size(); ++k) {
        const int bi = capsule_body[i], bk = capsule_body[k];
        if (parent[bk] == bi || parent[bi] == bk) {
          adjacent.push_back({int(i), int(k)});
          continue;
        }
        bool all_disabled = !srdf.disabled.empty();
        for (const auto& li : body_geometry_links[bi])
          for (const auto& lk : body_geometry_links[bk])
            if (!disabled.count({li, lk})) all_disabled = false;
        if (all_disabled) {
          srdf_disabled.push_back({int(i), int(k)});
          continue;
        }
        candidates.push_back({int(i), int(k)});
      }
    }
    auto overlap = [&](const std::vector<SE3<double>>& M, const std::array<int, 2>& pr) {
      const auto& ci = capsules[pr[0]];
      const auto& ck = capsules[pr[1]];
      const auto& Mi = M[capsule_body[pr[0]]];
      const auto& Mk = M[capsule_body[pr[1]]];
      return proxima::capsule_distance<double>(Mi.act(ci.a), Mi.act(ci.b), ci.radius, Mk.act(ck.a),
                                               Mk.act(ck.b), ck.radius) < 0.0;
    };
    const auto Mref = placements(reference_joints);
    std::vector<std::array<int, 2>> kept;
    for (const auto& pr : candidates) (overlap(Mref, pr) ? at_reference : kept).push_back(pr);
    if (opt.never_samples > 0) {
      std::vector<char> seen(kept.size(), 0);
      proxima::Rng rng(opt.seed);
      std::vector<double> qa(order.size());
      for (long s = 0; s < opt.never_samples; ++s) {
        for (std::size_t j = 0; j < order.size(); ++j)
          qa[j] = rng.uniform(order[j]->effective_limits()[0], order[j]->effective_limits()[1]);
        const auto M = placements(qa);
        for (std::size_t k = 0; k < kept.size(); ++k)
          if (!seen[k] && overlap(M, kept[k])) seen[k] = 1;
      }
      std::vector<std::array<int, 2>> k2;
      for (std::size_t k = 0; k < kept.size(); ++k) (seen[k] ? k2 : never).push_back(kept[k]);
      kept = k2;
    }
    pairs = kept;
  }

  // --- Contact geometry -------------------------------------------------------------------------
  std::vector<Vec3> sole_vertices(const std::string& frame, double& zmin_out) const {
    const int b = body_of_link.at(frame);
    const SE3<double> Mi = link_in_body.at(frame).inverse();
    PROXIMA_CHECK(
        !body_points[b].empty(), ValueError,
        "sole frame '" << frame << "': its body has no collision geometry to take the footprint from");
    double zmin = 1e300;
    for (const auto& p : body_points[b]) zmin = std::min(zmin, Mi.act(p).z());
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (const auto& p : body_points[b]) {
      const Vec3 s = Mi.act(p);
      if (s.z() > zmin + 0.002) continue;
      x0 = std::min(x0, s.x());
      x1 = std::max(x1, s.x());
      y0 = std::min(y0, s.y());
      y1 = std::max(y1, s.y());
    }
    zmin_out = zmin;
    x0 = round_len(x0);
    x1 = round_len(x1);
    y0 = round_len(y0);
    y1 = round_len(y1);
    // Counter-clockwise seen from above, starting front-left.
    return {Vec3(x1, y1, 0), Vec3(x0, y1, 0), Vec3(x0, y0, 0), Vec3(x1, y0, 0)};
  }

  // --- Output ------------------------------------------------------------------------------------
  static std::string camel(const std::string& n) {
    std::string s;
    bool up = true;
    for (char ch : n) {
      if (!std::isalnum(static_cast<unsigned char>(ch))) {
        up = true;
        continue;
      }
      s += up ? char(std::toupper(static_cast<unsigned char>(ch))) : ch;
      up = false;
    }
    return s;
  }
  static const char* kind(JointKind k) {
    switch (k) {
      case JointKind::Revolute:
        return "JointKind::Revolute";
      case JointKind::Continuous:
        return "JointKind::Continuous";
      case JointKind::Fixed:
        return "JointKind::Fixed";
    }
    return "?";
  }
  std::string joint_type(std::size_t j) const {
    const Vec3& a = axis[j];
    std::string ax = "AxisAny";
    for (int k = 0; k < 3; ++k)
      if (a == Vec3::Unit(k)) ax = k == 0 ? "AxisX" : k == 1 ? "AxisY" : "AxisZ";
    const bool rotated = (origin[j].R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() != 0.0;
    return rotated ? "Revolute<" + ax + ", OriginPlacement>" : "Revolute<" + ax + ">";
  }

  void write(std::ostream& os) const {
    const std::string S = camel(opt.name);  // TalosStructure
    const std::string fn = opt.name;
    double total_mass = 0;
    for (const auto& l : urdf.links) total_mass += l.mass;
    os << "// proxima/robots/" << fn << ".hpp: the " << opt.name << " model, transcribed from " << opt.urdf
       << " and " << opt.srdf << ".\n//\n";
    os << "// GENERATED by urdf2hpp (examples/urdf2hpp); do not edit by hand. Regenerate from the repository "
          "root:\n";
    os << "//   build/examples/urdf2hpp --data-root <robots> --out include/proxima/robots/" << fn
       << ".hpp\n//      " << opt.command << "\n";
    os << "// where <robots> is the robot data folder (data/robots; CMake: PROXIMA_ROBOTS_DIR), or "
          "run\n"
          "// `cmake --build build --target regenerate_robots`.\n//\n";
    if (!opt.source.empty()) {
      std::istringstream is(opt.source);
      std::string line;
      while (std::getline(is, line, '|')) os << "// " << line << "\n";
      os << "//\n";
    }
    os << "// " << order.size() << " actuated joints, " << body_link.size() << " bodies, "
       << urdf.links.size() + added.size() << " frames (one per URDF link"
       << (added.empty() ? "" : ", plus " + std::to_string(added.size()) + " added")
       << "), nq = " << order.size() + 7 << ", nv = " << order.size() + 6 << ", total mass "
       << num(total_mass) << " kg.\n";
    os << "// Joint order: depth first from the root link, the children of a link by joint name (the order "
          "of\n"
          "// Pinocchio's URDF parser, so configuration vectors can be exchanged with it).\n";
    os << "// Fixed joints are folded: their child links are frames of the body they hang from, their masses "
          "are\n"
          "// merged into it, and fixed joints before an actuated joint are composed into its origin.\n//\n";
    if (opt.capsule_fit == "bounding")
      os << "// Collision capsules: one per body, the bounding capsule of the collision geometry of every "
            "URDF link\n"
            "// of that body (meshes, boxes, cylinders, spheres), of least volume over the axes x, y, z and "
            "the\n"
            "// principal axes of the points; rounded outwards to 0.1 mm "
            "(examples/urdf2hpp/capsule_fit.hpp).\n";
    else
      os << "// Collision capsules: one per body, fitted in the least-squares sense to the surface of the "
            "collision\n"
            "// geometry of every URDF link of that body (meshes, boxes, cylinders, spheres; sampled "
            "uniformly by area,\n"
            "// 3 mm spacing), best of the axes x, y, z and the principal axes; an approximation, not a "
            "bound; rounded\n"
            "// to 0.1 mm, radius up (examples/urdf2hpp/capsule_fit.hpp).\n";
    os << "// Self-collision pairs: " << pairs.size() << " tested out of "
       << capsules.size() * (capsules.size() - 1) / 2 << " capsule pairs; skipped: " << adjacent.size()
       << " adjacent (parent and child), " << srdf_disabled.size()
       << " disabled by the SRDF for all their links, " << at_reference.size()
       << " overlapping in the reference posture '" << opt.posture << "'";
    if (opt.never_samples > 0)
      os << ", " << never.size() << " never overlapping in " << opt.never_samples
         << " random configurations (seed " << opt.seed << ")";
    os << ".\n";
    if (!at_reference.empty()) {
      os << "// Overlapping in the reference posture (not tested):";
      for (const auto& pr : at_reference)
        os << "\n//   " << body_link[capsule_body[pr[0]]] << " - " << body_link[capsule_body[pr[1]]];
      os << "\n";
    }
    for (const auto& n : notes) os << "// Note: " << n << "\n";
    os << "#pragma once\n\n#include \"proxima/kinematics/description.hpp\"\n#include "
          "\"proxima/robots/end_effectors.hpp\"\n\n";
    os << "namespace proxima {\nnamespace robots {\n\n";
    os << "/// The compile-time structure of " << opt.name
       << ": chains of joint types (see kinematics/tree.hpp).\n";
    os << "struct " << S << "Structure\n    : TreeStructure<\n";
    // Chains: consecutive joints whose parent is the previous joint's body.
    std::size_t j = 0;
    while (j < order.size()) {
      std::size_t e = j + 1;
      while (e < order.size() && parent[e + 1] == int(e)) ++e;
      os << "          // " << order[j]->name << " .. " << order[e - 1]->name << "\n";
      os << "          Chain<" << parent[j + 1];
      for (std::size_t k = j; k < e; ++k) os << ", " << joint_type(k);
      os << ">" << (e < order.size() ? "," : "") << "\n";
      j = e;
    }
    os << "          > {};\n\n";
    os << "template <class S>\nusing " << S << "Model = TreeModel<S, " << S << "Structure>;\n";
    os << "template <class S>\nusing " << S << "Data = TreeData<S, " << S << "Structure>;\n\n";
    os << "/// The URDF/SRDF numbers of " << opt.name << ", verbatim, with the capsules and tested pairs.\n";
    os << "inline const RobotDescription& " << fn << "_description() {\n";
    os << "  // name, mass (kg), CoM xyz (m) and rpy, inertia ixx ixy ixz iyy iyz izz (kg m^2)\n"
          "  static constexpr LinkRow links[] = {\n";
    for (const auto& l : urdf.links) {
      os << "      {" << quoted(l.name) << ", " << num(l.mass) << ", " << arr3(l.com_xyz) << ", "
         << arr3(l.com_rpy) << ", {" << num(l.inertia[0]);
      for (int k = 1; k < 6; ++k) os << ", " << num(l.inertia[k]);
      os << "}},\n";
    }
    os << "  };\n";
    os << "  // name, kind, parent, child, origin xyz (m) and rpy (rad), axis, lower, upper (rad), effort, "
          "velocity\n";
    os << "  static constexpr JointRow joints[] = {\n";
    for (const auto& jd : urdf.joints) {
      os << "      {" << quoted(jd.name) << ", " << kind(jd.kind) << ", " << quoted(jd.parent) << ", "
         << quoted(jd.child) << ", " << arr3(jd.xyz) << ", " << arr3(jd.rpy) << ", " << arr3(jd.axis) << ", "
         << num(jd.lower) << ", " << num(jd.upper) << ", " << num(jd.effort) << ", " << num(jd.velocity)
         << "},\n";
    }
    os << "  };\n  static constexpr const char* joint_order[] = {";
    for (std::size_t k = 0; k < order.size(); ++k)
      os << (k % 4 == 0 ? "\n      " : " ") << quoted(order[k]->name) << ",";
    os << "\n  };\n";
    // A table with no rows is an empty view (C++ has no zero-length arrays).
    if (!added.empty()) {
      os << "  // name, parent link, origin xyz (m) and rpy (rad), note\n"
            "  static constexpr FrameRow added_frames[] = {\n";
      for (const auto& f : added)
        os << "      {" << quoted(f.name) << ", " << quoted(f.parent_link) << ", " << arr3(f.xyz) << ", "
           << arr3(f.rpy) << ", " << quoted(f.note) << "},\n";
      os << "  };\n";
    }
    os << "  static constexpr double reference_joints[] = {  // SRDF group_state '" << opt.posture << "'";
    for (std::size_t k = 0; k < reference_joints.size(); ++k)
      os << (k % 8 == 0 ? "\n      " : " ") << num(reference_joints[k]) << ",";
    os << "\n  };\n";
    if (!capsules.empty()) {
      os << "  // body link, end points a and b in the body frame (m), radius (m), links covered\n"
            "  static constexpr CapsuleRow capsules[] = {\n";
      for (std::size_t c = 0; c < capsules.size(); ++c) {
        std::string covers;
        for (const auto& l : body_geometry_links[capsule_body[c]]) covers += (covers.empty() ? "" : " ") + l;
        os << "      {" << quoted(body_link[capsule_body[c]]) << ", " << vec3(capsules[c].a) << ", "
           << vec3(capsules[c].b) << ", " << num(capsules[c].radius) << ", " << quoted(covers) << "},\n";
      }
      os << "  };\n";
    }
    if (!pairs.empty()) {
      os << "  static constexpr std::array<const char*, 2> collision_pairs[] = {\n";
      for (const auto& pr : pairs)
        os << "      {{" << quoted(body_link[capsule_body[pr[0]]]) << ", "
           << quoted(body_link[capsule_body[pr[1]]]) << "}},\n";
      os << "  };\n";
    }
    os << "  static const RobotDescription d = describe_robot(RobotTables{\n";
    os << "      " << quoted(opt.name) << ",\n";
    os << "      " << quoted(opt.urdf + " + " + opt.srdf) << ",\n";
    os << "      " << quoted(urdf.root) << ",\n";
    os << "      table(links),\n      table(joints),\n      table(joint_order),\n";
    os << "      " << (added.empty() ? "{}" : "table(added_frames)") << ",\n";
    os << "      {" << quoted(opt.rf) << ", " << quoted(opt.lf) << ", " << quoted(opt.rh) << ", "
       << quoted(opt.lh) << "},\n";
    os << "      {" << num(reference_base[0]);
    for (int k = 1; k < 7; ++k) os << ", " << num(reference_base[k]);
    os << "},  // SRDF group_state '" << opt.posture << "': x y z qx qy qz qw\n";
    os << "      table(reference_joints),\n";
    os << "      " << (capsules.empty() ? "{}" : "table(capsules)") << ",\n";
    os << "      " << (pairs.empty() ? "{}" : "table(collision_pairs)") << "});\n";
    os << "  return d;\n}\n\n";
    os << "/// The " << opt.name << " model for scalar S, built once from " << fn << "_description().\n";
    os << "template <class S = double>\nconst " << S << "Model<S>& " << fn << "() {\n";
    os << "  static const " << S << "Model<S> model = build_tree_model<S, " << S << "Structure>(" << fn
       << "_description());\n  return model;\n}\n\n";
    // Contact geometry.
    double zr = 0, zl = 0;
    const auto vr = sole_vertices(opt.rf, zr);
    const auto vl = sole_vertices(opt.lf, zl);
    os << "/// Contact points of " << opt.name
       << " in its end-effector frames. Feet: the footprint of the collision\n"
          "/// geometry at the sole plane (its lowest 2 mm; lowest point at z = "
       << num(round_len(zr)) << " m under " << opt.rf
       << "), as the 4 vertices\n"
          "/// of its bounding rectangle, front-left first, counter-clockwise from above. Grippers: the "
          "grasp point.\n";
    os << "inline const ContactGeometry& " << fn << "_contact_geometry() {\n";
    os << "  static const ContactGeometry g = [] {\n    ContactGeometry g;\n";
    os << "    g.robot = " << quoted(opt.name) << ";\n    g.mass = " << fn << "<double>().mass;\n";
    os << "    g.frame_names = {" << quoted(opt.rf) << ", " << quoted(opt.lf) << ", " << quoted(opt.rh)
       << ", " << quoted(opt.lh) << "};\n";
    auto pts = [&](const std::vector<Vec3>& v) {
      std::string s = "{";
      for (std::size_t k = 0; k < v.size(); ++k) s += (k ? ", " : "") + std::string("Vec3d") + vec3(v[k]);
      return s + "}";
    };
    const Vec3 gp(opt.grasp_point[0], opt.grasp_point[1], opt.grasp_point[2]);
    os << "    g.points[index(EndEffector::RF)] = " << pts(vr) << ";\n";
    os << "    g.points[index(EndEffector::LF)] = " << pts(vl) << ";\n";
    os << "    g.points[index(EndEffector::RH)] = " << pts({gp}) << ";\n";
    os << "    g.points[index(EndEffector::LH)] = " << pts({gp}) << ";\n";
    os << "    return g;\n  }();\n  return g;\n}\n\n";
    os << "}  // namespace robots\n}  // namespace proxima\n";
  }
};

}  // namespace urdf2hpp

int main(int argc, char** argv) {
  urdf2hpp::Options o;
  CLI::App app{"urdf2hpp: writes a proxima robot header from a URDF and an SRDF"};
  app.add_option("--data-root", o.data_root, "folder the other paths are relative to")->capture_default_str();
  app.add_option("--urdf", o.urdf, "URDF file")->required();
  app.add_option("--srdf", o.srdf, "SRDF file (reference posture, disabled collision pairs)")->required();
  app.add_option("--name", o.name, "robot name: the header defines <name>(), <Name>Structure, ...")
      ->required();
  app.add_option("--posture", o.posture, "SRDF group_state used as reference posture")->capture_default_str();
  app.add_option("--rf", o.rf, "right foot sole frame (URDF link or --frame)")->required();
  app.add_option("--lf", o.lf, "left foot sole frame (URDF link or --frame)")->required();
  app.add_option("--rh", o.rh, "right gripper frame (URDF link or --frame)")->required();
  app.add_option("--lh", o.lh, "left gripper frame (URDF link or --frame)")->required();
  app.add_option("--frame", o.frames,
                 "extra frame NAME=PARENT:x,y,z,roll,pitch,yaw (angles may be pi, -pi/2, ...; repeatable)");
  app.add_option("--package", o.packages, "package:// prefix mapping <prefix>=<folder> (repeatable)");
  app.add_option("--grasp-point", o.grasp_point, "grasp point in the gripper frames (3 numbers, m)")
      ->expected(3);
  app.add_option(
         "--capsule-fit", o.capsule_fit,
         "surface: least-squares fit to the collision surface; bounding: least-volume bounding capsule")
      ->check(CLI::IsMember({"surface", "bounding"}))
      ->capture_default_str();
  app.add_option("--never-samples", o.never_samples,
                 "random configurations used to drop pairs that never overlap (0: keep them)")
      ->capture_default_str();
  app.add_option("--seed", o.seed, "seed of those configurations")->capture_default_str();
  app.add_option("--source", o.source,
                 "provenance text copied into the header comment ('|' starts a new line)");
  app.add_option("--out", o.out, "output header (default: standard output)");
  CLI11_PARSE(app, argc, argv);
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool is_opt = a.rfind("--", 0) == 0;
    if (a == "--out" || a == "--data-root") {
      ++i;  // not part of the header: the output path, and the data folder (machine-specific)
      continue;
    }
    if (is_opt && !o.command.empty()) o.command += "\n//      ";
    o.command += " " + (a.find_first_of(" \t;") != std::string::npos ? "'" + a + "'" : a);
  }
  try {
    urdf2hpp::Converter c;
    c.opt = o;
    c.load();
    c.fit_capsules();
    c.select_pairs();
    std::ostringstream os;
    c.write(os);
    if (o.out.empty()) {
      std::cout << os.str();
    } else {
      std::ofstream f(o.out);
      PROXIMA_CHECK(bool(f), IoError, "cannot write '" << o.out << "'");
      f << os.str();
      PROXIMA_CHECK(bool(f), IoError, "error writing '" << o.out << "'");
    }
    std::cerr << "urdf2hpp: " << c.order.size() << " joints, " << c.capsules.size() << " capsules, "
              << c.pairs.size() << " collision pairs" << (o.out.empty() ? "" : " -> " + o.out) << "\n";
  } catch (const std::exception& e) {
    std::cerr << "urdf2hpp: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

// proxima/ocp/trajectory.hpp: the solution of the centroidal OCP as what other tools read: the state at
// every node and, on each interval, the contacts and their forces, all in the world frame.
//
// Node k (time t_k, k = 0..N) holds x_k = (c, cdot, L) and the contacts of the phase of interval k (of
// the last phase for node N); its forces act on [t_k, t_{k+1}), and the last node has none. This is
// the layout of solution.json (solution_json_text), whose field names are an interface:
//   {"robot", "scenario", "proxy", "mass", "gravity": [0, 0, -9.81], "rk4_substeps", "status",
//    "iterations", "solve_time_s", "setup_time_s", "objective",
//    "nodes": [{"t", "x": [cx, cy, cz, vx, vy, vz, Lx, Ly, Lz],
//               "contacts": [{"end_effector": "rf" | "lf" | "rh" | "lh",
//                             "placement": {"translation": [3], "rotation": [[3], [3], [3]]},
//                             "mu", "points": [[x, y, z], ...], "normals": [[nx, ny, nz], ...],
//                             "forces": [[fx, fy, fz], ...]}]}]}
// (the last node's contacts have empty "forces").
//
// This header is data and files only (it does not include the OCP): extract_trajectory, which reads
// the nodes out of the OCP's primal point, is in ocp/planner.hpp, so that readers of plans (the
// whole-body check) compile without the OCP and the solver.
#pragma once

#include <charconv>
#include <cmath>
#include <string>
#include <vector>

#include "proxima/core/file.hpp"
#include "proxima/core/json.hpp"
#include "proxima/kinematics/se3.hpp"
#include "proxima/robots/end_effectors.hpp"

namespace proxima {
namespace ocp {

struct ContactState {
  EndEffector ee = EndEffector::RF;
  SE3d placement;
  double mu = 0;
  double max_normal_force = 0;                 ///< N per point, 0 = unbounded
  std::vector<Vec3d> points, normals, forces;  ///< world frame; forces empty at the last node
};

struct TrajectoryNode {
  double t = 0;
  Eigen::Matrix<double, 9, 1> x = Eigen::Matrix<double, 9, 1>::Zero();
  std::vector<ContactState> contacts;
};

struct Trajectory {
  double mass = 0;
  Vec3d gravity = Vec3d(0, 0, -9.81);
  int rk4_substeps = 1;
  std::vector<TrajectoryNode> nodes;
};

/// Solve-level facts written beside the trajectory.
struct SolutionInfo {
  std::string robot, scenario, proxy, status;
  int iterations = 0;
  double solve_time_s = 0, setup_time_s = 0, objective = 0;
};

namespace detail {
/// Appends v as JSON: the shortest text that reads back as the same double (std::to_chars), null
/// when it is not finite (JSON has no NaN).
inline void append_number(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  out.append(buf, r.ptr);
}
/// Appends [e(0),e(1),...,e(count-1)], e(i) appending element i.
template <class Element>
void append_array(std::string& out, std::size_t count, Element e) {
  out += '[';
  for (std::size_t i = 0; i < count; ++i) {
    if (i) out += ',';
    e(i);
  }
  out += ']';
}
template <class Derived>
void append_vector(std::string& out, const Eigen::MatrixBase<Derived>& v) {
  append_array(out, std::size_t(v.size()), [&](std::size_t i) { append_number(out, v(Index(i))); });
}
inline void append_vec3s(std::string& out, const std::vector<Vec3d>& vs) {
  append_array(out, vs.size(), [&](std::size_t i) { append_vector(out, vs[i]); });
}
inline void append_string(std::string& out, const std::string& str) {
  out += nlohmann::json(str).dump();  // quoted and escaped
}
}  // namespace detail

/// solution.json's text: the fields above, in that order, one node per line. Written directly (the
/// same numbers as through a JSON tree, shortest round-trip form): building an ordered_json tree of
/// the 500 nodes and dumping it took 40-100 ms of a 0.65 s plan.
inline std::string solution_json_text(const Trajectory& tr, const SolutionInfo& info) {
  std::string out;
  out.reserve(600 * tr.nodes.size() + 1024);
  auto key = [&](const char* k) {
    out += '"';
    out += k;
    out += "\":";
  };
  out += '{';
  key("robot");
  detail::append_string(out, info.robot);
  out += ',';
  key("scenario");
  detail::append_string(out, info.scenario);
  out += ',';
  key("proxy");
  detail::append_string(out, info.proxy);
  out += ',';
  key("mass");
  detail::append_number(out, tr.mass);
  out += ',';
  key("gravity");
  detail::append_vector(out, tr.gravity);
  out += ',';
  key("rk4_substeps");
  out += std::to_string(tr.rk4_substeps);
  out += ',';
  key("status");
  detail::append_string(out, info.status);
  out += ',';
  key("iterations");
  out += std::to_string(info.iterations);
  out += ',';
  key("solve_time_s");
  detail::append_number(out, info.solve_time_s);
  out += ',';
  key("setup_time_s");
  detail::append_number(out, info.setup_time_s);
  out += ',';
  key("objective");
  detail::append_number(out, info.objective);
  out += ",\n";
  key("nodes");
  out += '[';
  for (std::size_t k = 0; k < tr.nodes.size(); ++k) {
    const TrajectoryNode& n = tr.nodes[k];
    out += k ? ",\n{" : "\n{";
    key("t");
    detail::append_number(out, n.t);
    out += ',';
    key("x");
    detail::append_vector(out, n.x);
    out += ',';
    key("contacts");
    out += '[';
    for (std::size_t i = 0; i < n.contacts.size(); ++i) {
      const ContactState& c = n.contacts[i];
      if (i) out += ',';
      out += '{';
      key("end_effector");
      out += '"';
      out += to_string(c.ee);
      out += "\",";
      key("placement");
      out += '{';
      key("translation");
      detail::append_vector(out, c.placement.p);
      out += ',';
      key("rotation");
      detail::append_array(out, 3,
                           [&](std::size_t r) { detail::append_vector(out, c.placement.R.row(Index(r))); });
      out += "},";
      key("mu");
      detail::append_number(out, c.mu);
      out += ',';
      if (c.max_normal_force > 0) {
        key("max_normal_force");
        detail::append_number(out, c.max_normal_force);
        out += ',';
      }
      key("points");
      detail::append_vec3s(out, c.points);
      out += ',';
      key("normals");
      detail::append_vec3s(out, c.normals);
      out += ',';
      key("forces");
      detail::append_vec3s(out, c.forces);
      out += '}';
    }
    out += "]}";
  }
  out += "\n]}\n";
  return out;
}

/// A trajectory and its solve-level facts as solution.json holds them (read_solution_json).
struct SolutionFile {
  Trajectory trajectory;
  SolutionInfo info;
};

/// Parses solution.json's text (the layout above). ParseError naming `source` and the field
/// ("nodes[3].contacts[0].forces: ...") when a field is missing, of the wrong type or inconsistent:
/// node times must increase, every contact must have as many normals as points, and every node but
/// the last as many forces as points (the last none).
inline SolutionFile parse_solution_json(const std::string& text, const std::string& source) {
  const Json doc = JsonCursor::parse(text, source);
  const JsonCursor root(doc, source);
  SolutionFile out;
  SolutionInfo& info = out.info;
  Trajectory& tr = out.trajectory;
  info.robot = root["robot"].string();
  info.scenario = root["scenario"].string();
  info.proxy = root["proxy"].string();
  info.status = root["status"].string();
  info.iterations = root["iterations"].get<int>();
  info.solve_time_s = root["solve_time_s"].number();
  info.setup_time_s = root["setup_time_s"].number();
  root.read("objective", info.objective);
  tr.mass = root["mass"].number();
  if (!(tr.mass > 0)) root["mass"].fail("expected a mass > 0, got " + std::to_string(tr.mass));
  tr.gravity = root["gravity"].get<Vec3d>();
  tr.rk4_substeps = root["rk4_substeps"].get<int>();
  const JsonCursor nodes = root["nodes"];
  const std::size_t n = nodes.array_size();
  if (n < 2) nodes.fail("expected at least 2 nodes, got " + std::to_string(n));
  for (std::size_t k = 0; k < n; ++k) {
    const JsonCursor nc = nodes.at(k);
    TrajectoryNode node;
    node.t = nc["t"].number();
    if (k > 0 && !(node.t > tr.nodes.back().t))
      nc["t"].fail("expected a time after the previous node's (" + std::to_string(tr.nodes.back().t) + ")");
    node.x = nc["x"].get<Eigen::Matrix<double, 9, 1>>();
    const JsonCursor cs = nc["contacts"];
    for (std::size_t i = 0; i < cs.array_size(); ++i) {
      const JsonCursor cc = cs.at(i);
      ContactState c;
      c.ee = cc["end_effector"].enumeration(end_effector_from_string);
      const JsonCursor pl = cc["placement"];
      c.placement.p = pl["translation"].get<Vec3d>();
      c.placement.R = matrix_from_json<3, 3>(pl["rotation"]);
      c.mu = cc["mu"].number();
      cc.read("max_normal_force", c.max_normal_force);
      c.points = cc["points"].get<std::vector<Vec3d>>();
      c.normals = cc["normals"].get<std::vector<Vec3d>>();
      c.forces = cc["forces"].get<std::vector<Vec3d>>();
      if (c.normals.size() != c.points.size())
        cc["normals"].fail("expected " + std::to_string(c.points.size()) + " normals (one per point), got " +
                           std::to_string(c.normals.size()));
      const std::size_t forces = k + 1 < n ? c.points.size() : 0;
      if (c.forces.size() != forces)
        cc["forces"].fail("expected " + std::to_string(forces) + " forces" +
                          (k + 1 < n ? " (one per point)" : " (the last node has none)") + ", got " +
                          std::to_string(c.forces.size()));
      node.contacts.push_back(std::move(c));
    }
    tr.nodes.push_back(std::move(node));
  }
  return out;
}

/// Reads solution.json; IoError if it cannot be read, ParseError naming the file and the field.
inline SolutionFile read_solution_json(const std::string& path) {
  const auto text = read_file(path);
  PROXIMA_CHECK(text, IoError, "read_solution_json: cannot open '" << path << "'");
  return parse_solution_json(*text, path);
}

/// max over the intervals of |x_{k+1} - Phi(x_k, f_k)|_inf, Phi the exact flow of the centroidal
/// dynamics with constant forces (the closed form of ocp/stage.hpp), computed from the trajectory alone.
inline double max_dynamics_defect(const Trajectory& tr) {
  double worst = 0;
  for (std::size_t k = 0; k + 1 < tr.nodes.size(); ++k) {
    const auto& a = tr.nodes[k];
    const double h = tr.nodes[k + 1].t - a.t;
    Vec3d F = Vec3d::Zero(), tau = Vec3d::Zero();
    for (const auto& c : a.contacts)
      for (std::size_t p = 0; p < c.forces.size(); ++p) {
        F += c.forces[p];
        tau += c.points[p].cross(c.forces[p]);
      }
    const Vec3d c0 = a.x.head<3>(), v0 = a.x.segment<3>(3), L0 = a.x.tail<3>();
    const Vec3d acc = F / tr.mass + tr.gravity;
    Eigen::Matrix<double, 9, 1> next;
    next.head<3>() = c0 + h * v0 + 0.5 * h * h * acc;
    next.segment<3>(3) = v0 + h * acc;
    next.tail<3>() =
        L0 + h * tau - (h * c0 + 0.5 * h * h * v0).cross(F) - (h * h * h / 6) * tr.gravity.cross(F);
    worst = std::max(worst, (tr.nodes[k + 1].x - next).cwiseAbs().maxCoeff());
  }
  return worst;
}

/// The largest violation (N) of the exact friction cones and normal-force bounds over every force:
/// max(|f_t| - mu f_n, -f_n, f_n - f_max, 0).
inline double max_cone_violation(const Trajectory& tr) {
  double worst = 0;
  for (const auto& n : tr.nodes)
    for (const auto& c : n.contacts)
      for (std::size_t p = 0; p < c.forces.size(); ++p) {
        const Vec3d& f = c.forces[p];
        const double fn = c.normals[p].dot(f);
        const double ft = (f - fn * c.normals[p]).norm();
        worst = std::max({worst, ft - c.mu * fn, -fn});
        if (c.max_normal_force > 0) worst = std::max(worst, fn - c.max_normal_force);
      }
  return worst;
}

/// How large the contact forces are, against the body weight m |g|: what the dynamics and the cones do
/// not bound (two contacts may squeeze against each other, their internal forces cancelling).
struct ContactForceSummary {
  double max_contact_force = 0;    ///< N, the largest resultant of one contact's point forces at a node
  double max_contact_force_t = 0;  ///< s, where it is
  EndEffector max_contact_force_ee = EndEffector::RF;
  double max_force_sum = 0;          ///< N, the largest sum over a node's contacts of their resultants' norms
  int nodes_over_three_weights = 0;  ///< nodes whose sum of |resultants| exceeds 3 m |g|
  int nodes = 0;                     ///< nodes with forces
};

inline ContactForceSummary contact_force_summary(const Trajectory& tr) {
  ContactForceSummary s;
  const double weight = tr.mass * tr.gravity.norm();
  for (const auto& n : tr.nodes) {
    double sum = 0;
    bool any = false;
    for (const auto& c : n.contacts) {
      if (c.forces.empty()) continue;
      any = true;
      Vec3d r = Vec3d::Zero();
      for (const Vec3d& f : c.forces) r += f;
      const double fr = r.norm();
      sum += fr;
      if (fr > s.max_contact_force) {
        s.max_contact_force = fr;
        s.max_contact_force_t = n.t;
        s.max_contact_force_ee = c.ee;
      }
    }
    if (!any) continue;
    ++s.nodes;
    s.max_force_sum = std::max(s.max_force_sum, sum);
    if (sum > 3 * weight) ++s.nodes_over_three_weights;
  }
  return s;
}

}  // namespace ocp
}  // namespace proxima

// proxima/ocp/trajectory.hpp: the solution of the centroidal OCP as what other tools read: the state at
// every node and, on each interval, the contacts and their forces, all in the world frame.
//
// Node k (time t_k, k = 0..N) holds x_k = (c, cdot, L) and the contacts of the phase of interval k (of
// the last phase for node N); its forces act on [t_k, t_{k+1}), and the last node has none. This is
// the layout of solution.json (write_solution_json), whose field names are an interface:
//   {"robot", "scenario", "proxy", "mass", "gravity": [0, 0, -9.81], "rk4_substeps", "status",
//    "iterations", "solve_time_s", "setup_time_s", "objective",
//    "nodes": [{"t", "x": [cx, cy, cz, vx, vy, vz, Lx, Ly, Lz],
//               "contacts": [{"end_effector": "rf" | "lf" | "rh" | "lh",
//                             "placement": {"translation": [3], "rotation": [[3], [3], [3]]},
//                             "mu", "points": [[x, y, z], ...], "normals": [[nx, ny, nz], ...],
//                             "forces": [[fx, fy, fz], ...]}]}]}
// (the last node's contacts have empty "forces").
#pragma once

#include <string>
#include <vector>

#include "proxima/core/json.hpp"
#include "proxima/ocp/problem.hpp"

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
  Vec9d x = Vec9d::Zero();
  std::vector<ContactState> contacts;
};

struct Trajectory {
  double mass = 0;
  Vec3d gravity = Vec3d(0, 0, -9.81);
  int rk4_substeps = 1;
  std::vector<TrajectoryNode> nodes;
};

/// The nodes of the OCP's primal point w (forces in newtons: s_f u).
inline Trajectory extract_trajectory(const CentroidalOcp& ocp, const solver::Vec& w) {
  PROXIMA_CHECK(w.size() == ocp.dims().n, DimensionError,
                "extract_trajectory: w has size " << w.size() << ", expected " << ocp.dims().n);
  Trajectory tr;
  tr.mass = ocp.mass();
  tr.gravity = ocp.options().gravity;
  tr.rk4_substeps = ocp.options().rk4_substeps;
  const Index N = ocp.num_intervals();
  const auto& L = ocp.layout();
  for (Index k = 0; k <= N; ++k) {
    TrajectoryNode node;
    node.t = ocp.grid().node_time(k);
    node.x = w.segment<9>(L.x_offset(k));
    const Index phase = ocp.grid().interval(std::min(k, N - 1)).phase;
    Index j = 0;
    for (const Contact& c : ocp.sequence().phase(phase).contacts) {
      ContactState cs;
      cs.ee = c.ee;
      cs.placement = c.placement;
      cs.mu = c.mu;
      cs.max_normal_force = c.max_normal_force;
      for (Index p = 0; p < c.num_points(); ++p, ++j) {
        cs.points.push_back(c.world_point(p));
        cs.normals.push_back(c.world_normal(p).normalized());
        if (k < N) cs.forces.push_back(ocp.force_scale() * w.segment<3>(L.u_offset(k) + 3 * j));
      }
      node.contacts.push_back(std::move(cs));
    }
    tr.nodes.push_back(std::move(node));
  }
  return tr;
}

/// Solve-level facts written beside the trajectory.
struct SolutionInfo {
  std::string robot, scenario, proxy, status;
  int iterations = 0;
  double solve_time_s = 0, setup_time_s = 0, objective = 0;
};

inline nlohmann::ordered_json solution_to_json(const Trajectory& tr, const SolutionInfo& info) {
  using J = nlohmann::ordered_json;
  J j;
  j["robot"] = info.robot;
  j["scenario"] = info.scenario;
  j["proxy"] = info.proxy;
  j["mass"] = tr.mass;
  j["gravity"] = json_array<J>(tr.gravity);
  j["rk4_substeps"] = tr.rk4_substeps;
  j["status"] = info.status;
  j["iterations"] = info.iterations;
  j["solve_time_s"] = info.solve_time_s;
  j["setup_time_s"] = info.setup_time_s;
  j["objective"] = info.objective;
  J nodes = J::array();
  for (const auto& n : tr.nodes) {
    J jn;
    jn["t"] = n.t;
    jn["x"] = json_array<J>(n.x);
    J contacts = J::array();
    for (const auto& c : n.contacts) {
      J jc;
      jc["end_effector"] = to_string(c.ee);
      J pl;
      pl["translation"] = json_array<J>(c.placement.p);
      pl["rotation"] = json_rows<J>(c.placement.R);
      jc["placement"] = pl;
      jc["mu"] = c.mu;
      if (c.max_normal_force > 0) jc["max_normal_force"] = c.max_normal_force;
      jc["points"] = json_array<J>(c.points);
      jc["normals"] = json_array<J>(c.normals);
      jc["forces"] = json_array<J>(c.forces);
      contacts.push_back(jc);
    }
    jn["contacts"] = contacts;
    nodes.push_back(jn);
  }
  j["nodes"] = nodes;
  return j;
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
    Vec9d next;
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

}  // namespace ocp
}  // namespace proxima

// proxima/ocp/planner.hpp: a plan from a scenario file to a solution, as the stairs examples run it.
//
//   read the scenario -> its robot (hrp2, talos) and contact sequence -> the proxies of data/<robot>/
//   -> the boundary states from the reference posture -> CentroidalOcp -> SqpSolver -> Trajectory
//   -> DIR/solution.json (ocp/trajectory.hpp) and DIR/report.json (ocp/report.hpp)
//
// The learned GMMs are always read (the report judges every proxy by the GMM's log-density); the box
// and hull files only for those proxies. Each file must be the robot's and the end-effector's: its
// "robot" and "end_effector" fields are checked (ValueError naming the file otherwise); a missing file
// is an IoError naming it. Times: read (scenario and proxy files), set-up (CentroidalOcp and the
// solver's constructor: patterns, KKT analysis), solve (the iterations), write (the two files).
#pragma once

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include "proxima/density/io.hpp"
#include "proxima/density/proxy_io.hpp"
#include "proxima/ocp/boundary.hpp"
#include "proxima/ocp/floor.hpp"
#include "proxima/ocp/trajectory.hpp"
#include "proxima/robots/hrp2.hpp"
#include "proxima/robots/talos.hpp"
#include "proxima/scenarios/scenario_io.hpp"
#include "proxima/solver/sqp.hpp"

namespace proxima {
namespace ocp {

inline solver::SqpOptions plan_sqp_options() {
  solver::SqpOptions o;
  o.bound_relax = 0;
  return o;
}

struct PlanRequest {
  std::string scenario_path;
  std::string data_dir;  ///< holds <robot>/gmm_<ee>.json, box_<ee>.json, hull_<ee>.json
  ProxyKind proxy = ProxyKind::Gmm;
  std::optional<ConeSpec> cone;  ///< replaces every contact's cone model (the scenario's otherwise)
  OcpOptions ocp;
  /// With the gmm proxy: log p_i(c_i) >= tau_i at every contact node, tau_i the log-density at this
  /// percentile (0 to 100) of end-effector i's training samples (its file's log_density_percentiles),
  /// as floor rows placed by `floor` (ocp/floor.hpp); NaN: no floor, the paper's cost alone
  /// (docs/ocp.md#log-density-floor). The other proxies have no log-density: they ignore it.
  double log_density_floor = 5;
  FloorSettings floor;
  /// The SQP's options; bound_relax 0 by default here: with the internal forces regularised, the grasps'
  /// friction is used to its cone, and the solver's default relaxation (1e-8 of the scaled forces)
  /// left the handrail plans' cones violated by up to 1.9e-6 N (0 with none; same iterations).
  solver::SqpOptions sqp = plan_sqp_options();
};

struct PlanTimes {
  double read = 0, setup = 0, solve = 0, write = 0;  ///< s, wall clock
  double total() const { return read + setup + solve + write; }
};

struct Plan {
  /// The floors' percentile with the gmm proxy (NaN: none, and with the other proxies).
  double log_density_floor = std::numeric_limits<double>::quiet_NaN();
  FloorSettings floor;  ///< the request's
  solver::SqpOptions
      sqp;             ///< the request's (the adaptive floor's warm starts get what is left of its limits)
  FloorLog floor_log;  ///< where solve_plan added floor rows (FloorPlacement::Adaptive)
  Scenario scenario;
  std::string robot;
  ContactSequence sequence;
  PerEndEffector<GmmFile<3>> gmm;  ///< the learned densities (for the report, whatever the proxy)
  std::unique_ptr<CentroidalOcp> problem;
  std::unique_ptr<solver::SqpSolver> solver;
  solver::SqpResult result;
  Trajectory trajectory;
  PlanTimes times;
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

namespace detail {

inline double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

inline void check_provenance(const GmmFileInfo& info, const std::string& path, const std::string& robot,
                             EndEffector e) {
  PROXIMA_CHECK(info.robot == robot && info.end_effector == to_string(e), ValueError,
                "'" << path << "' is the proxy of robot '" << info.robot << "', end-effector '"
                    << info.end_effector << "'; expected robot '" << robot << "', end-effector '"
                    << to_string(e) << "'");
}

}  // namespace detail

/// The end-effectors in contact somewhere in the sequence.
inline std::array<bool, kNumEndEffectors> end_effectors_in_contact(const ContactSequence& seq) {
  std::array<bool, kNumEndEffectors> used{};
  for (const Phase& ph : seq.phases())
    for (const Contact& c : ph.contacts) used[std::size_t(index(c.ee))] = true;
  return used;
}

/// For a scenario already in memory (`req.scenario_path` is not read; it names the scenario in the
/// errors when set): reads the proxies, builds the OCP and its solver (not solved yet: solve_plan).
/// `read_seconds` is added to the plan's read time (the scenario's, when the caller read it).
inline Plan prepare_plan(Scenario scenario, const PlanRequest& req, double read_seconds = 0) {
  using clock = std::chrono::steady_clock;
  Plan plan;
  auto t = clock::now();
  plan.scenario = std::move(scenario);
  plan.robot = plan.scenario.robot;
  const std::string& source = req.scenario_path.empty() ? plan.scenario.name : req.scenario_path;
  PROXIMA_CHECK(plan.robot == "hrp2" || plan.robot == "talos", ValueError,
                "scenario '" << source << "': robot.name: '" << plan.robot
                             << "' has no model in proxima (expected hrp2 or talos)");
  const bool hrp2 = plan.robot == "hrp2";
  const ContactGeometry& geometry = hrp2 ? robots::hrp2_contact_geometry() : robots::talos_contact_geometry();
  plan.sequence = to_contact_sequence(plan.scenario, geometry);
  if (req.cone) {
    std::vector<Phase> phases = plan.sequence.phases();
    for (Phase& ph : phases)
      for (Contact& c : ph.contacts) c.cone = *req.cone;
    const auto swings = plan.sequence.swings();
    plan.sequence = ContactSequence(std::move(phases));
    plan.sequence.set_swings(swings);
  }
  PROXIMA_CHECK(
      std::isnan(req.log_density_floor) || (req.log_density_floor >= 0 && req.log_density_floor <= 100),
      ValueError, "log_density_floor: " << req.log_density_floor << " is not a percentile (0 to 100)");
  const auto used = end_effectors_in_contact(plan.sequence);
  const std::string dir = req.data_dir + "/" + plan.robot + "/";
  Proxy proxy;
  GmmProxy gp;
  BoxProxy bp;
  HullProxy hp;
  for (EndEffector e : ee::all) {
    if (!used[std::size_t(index(e))]) continue;
    const std::string ee = to_string(e);
    const std::string gpath = dir + "gmm_" + ee + ".json";
    plan.gmm[std::size_t(index(e))] = read_gmm_json<3>(gpath);
    detail::check_provenance(plan.gmm[std::size_t(index(e))]->info, gpath, plan.robot, e);
    gp.models[std::size_t(index(e))] = plan.gmm[std::size_t(index(e))]->model;
    if (!std::isnan(req.log_density_floor) && req.proxy == ProxyKind::Gmm) {
      const double tau =
          log_density_at_percentile(plan.gmm[std::size_t(index(e))]->info, req.log_density_floor);
      PROXIMA_CHECK(std::isfinite(tau), ValueError,
                    "'" << gpath << "' has no log_density_percentiles: the log-density floor needs them");
      gp.floors[std::size_t(index(e))] = tau;
    }
    if (req.proxy == ProxyKind::Box) {
      const std::string path = dir + "box_" + ee + ".json";
      const BoxFile f = read_box_json(path);
      detail::check_provenance(f.info, path, plan.robot, e);
      bp.models[std::size_t(index(e))] = f.model;
    } else if (req.proxy == ProxyKind::Hull) {
      const std::string path = dir + "hull_" + ee + ".json";
      const HullFile f = read_hull_json(path);
      detail::check_provenance(f.info, path, plan.robot, e);
      hp.models[std::size_t(index(e))] = f.model;
    }
  }
  switch (req.proxy) {
    case ProxyKind::None:
      proxy = Proxy(NoProxy{});
      break;
    case ProxyKind::Gmm:
      if (!std::isnan(req.log_density_floor) && req.floor.placement == FloorPlacement::Adaptive)
        gp.floor_phases.assign(std::size_t(plan.sequence.size()), std::array<bool, kNumEndEffectors>{});
      plan.floor = req.floor;
      plan.log_density_floor = req.log_density_floor;
      proxy = Proxy(gp);
      break;
    case ProxyKind::Box:
      proxy = Proxy(bp);
      break;
    case ProxyKind::Hull:
      proxy = Proxy(hp);
      break;
  }
  plan.times.read = read_seconds + detail::seconds_since(t);

  t = clock::now();
  const BoundaryConditions bc = hrp2 ? reference_boundary(robots::hrp2(), plan.sequence)
                                     : reference_boundary(robots::talos(), plan.sequence);
  plan.problem = std::make_unique<CentroidalOcp>(plan.sequence, geometry.mass, std::move(proxy), bc, req.ocp);
  plan.sqp = req.sqp;
  plan.solver = std::make_unique<solver::SqpSolver>(*plan.problem, req.sqp);
  plan.times.setup = detail::seconds_since(t);
  return plan;
}

/// Reads the scenario `req.scenario_path` and the proxies, builds the OCP and its solver (not solved
/// yet: solve_plan).
inline Plan prepare_plan(const PlanRequest& req) {
  const auto t = std::chrono::steady_clock::now();
  Scenario scenario = read_scenario(req.scenario_path);
  return prepare_plan(std::move(scenario), req, detail::seconds_since(t));
}

/// Solves a prepared plan from the OCP's initial guess and extracts the trajectory.
inline void solve_plan(Plan& plan) {
  const auto t = std::chrono::steady_clock::now();
  if (plan.problem->proxy().floors_by_phase()) {
    double rebuild = 0;
    plan.floor_log = FloorLog();
    plan.result =
        solve_with_adaptive_floor(plan.problem, plan.solver, plan.sqp, plan.floor, plan.floor_log, rebuild);
    plan.times.setup += rebuild;
    plan.times.solve = detail::seconds_since(t) - rebuild;
  } else {
    plan.result = plan.solver->solve();
    plan.times.solve = detail::seconds_since(t);
  }
  plan.trajectory = extract_trajectory(*plan.problem, plan.result.w);
}

inline SolutionInfo solution_info(const Plan& plan) {
  SolutionInfo s;
  s.robot = plan.robot;
  s.scenario = plan.scenario.name;
  s.proxy = to_string(plan.problem->proxy().kind());
  s.status = to_string(plan.result.status);
  s.iterations = plan.result.stats.iterations;
  s.solve_time_s = plan.times.solve;
  s.setup_time_s = plan.times.setup;
  s.objective = plan.result.objective;
  return s;
}

}  // namespace ocp
}  // namespace proxima

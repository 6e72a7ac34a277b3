// proxima/ocp/report.hpp: what a plan measured, judged the same way for every proxy, and the two
// output files of the stairs examples.
//
// DIR/report.json: status, iterations, objective; the read, set-up, solve and write times and the time
// per iteration with its split (NLP evaluations, KKT assembly, factorisation, solves, the rest); the
// NLP's size; the largest dynamics defect and cone violation recomputed from the trajectory
// (trajectory.hpp); and per end-effector, over the nodes where it is in contact, the minimum of
// log p_i(c_i) under the learned GMM with its percentile among the training samples' log-densities
// (density/io.hpp), and how many nodes lie below the 5th percentile; the largest contact forces against
// the body weight (trajectory.hpp's contact_force_summary).
#pragma once

#include <filesystem>
#include <fstream>
#include <limits>

#include "proxima/ocp/planner.hpp"

namespace proxima {
namespace ocp {

struct EndEffectorReport {
  int contact_nodes = 0;
  double min_log_density = std::numeric_limits<double>::infinity();
  double min_log_density_percentile = std::numeric_limits<double>::quiet_NaN();
  double log_density_p5 = std::numeric_limits<double>::quiet_NaN();  ///< the training samples' 5th percentile
  int nodes_below_p5 = 0;
};

struct PlanReport {
  double max_dynamics_defect = 0;  ///< max-norm, state units
  double max_cone_violation = 0;   ///< N
  ContactForceSummary forces;
  std::array<EndEffectorReport, kNumEndEffectors> end_effectors;
};

/// A node within this of the 5th percentile's log-density counts as on it, not below: the floor rows
/// (docs/ocp.md#log-density-floor) hold to the solver's tolerance.
constexpr double kOnTheFloor = 1e-7;

inline PlanReport make_report(const Plan& plan) {
  PlanReport r;
  r.max_dynamics_defect = max_dynamics_defect(plan.trajectory);
  r.max_cone_violation = max_cone_violation(plan.trajectory);
  r.forces = contact_force_summary(plan.trajectory);
  for (EndEffector e : ee::all) {
    const auto& file = plan.gmm[std::size_t(index(e))];
    if (!file) continue;
    EndEffectorReport& er = r.end_effectors[std::size_t(index(e))];
    GmmData<double, 3> data(file->model);
    const auto& P = file->info.log_density_percentiles;
    if (P.size() == 101) er.log_density_p5 = P[5];
    for (const auto& node : plan.trajectory.nodes)
      for (const auto& c : node.contacts)
        if (c.ee == e) {
          const Vec3d ci = c.placement.R.transpose() * (node.x.head<3>() - c.placement.p);
          const double lp = log_pdf(file->model, data, ci);
          ++er.contact_nodes;
          er.min_log_density = std::min(er.min_log_density, lp);
          if (P.size() == 101 && !(lp >= P[5] - kOnTheFloor)) ++er.nodes_below_p5;
        }
    if (er.contact_nodes > 0)
      er.min_log_density_percentile = log_density_percentile(file->info, er.min_log_density);
  }
  return r;
}

namespace detail {
/// A number, or null if it is not finite (JSON has no NaN).
inline nlohmann::ordered_json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}
}  // namespace detail

inline nlohmann::ordered_json report_to_json(const Plan& plan, const PlanReport& r) {
  using J = nlohmann::ordered_json;
  const auto& st = plan.result.stats;
  const auto& p = *plan.problem;
  J j;
  j["robot"] = plan.robot;
  j["scenario"] = plan.scenario.name;
  j["proxy"] = to_string(p.proxy().kind());
  j["status"] = to_string(plan.result.status);
  j["iterations"] = st.iterations;
  j["restoration_iterations"] = st.restoration_iterations;
  j["objective"] = plan.result.objective;
  J t;
  t["read_s"] = plan.times.read;
  t["setup_s"] = plan.times.setup;
  t["solve_s"] = plan.times.solve;
  t["write_s"] = plan.times.write;
  t["total_s"] = plan.times.total();
  const double it = st.iterations > 0 ? double(st.iterations) : 1.0;
  t["per_iteration_s"] = plan.times.solve / it;
  J split;
  const double la_rest = st.time_linear_algebra - st.time_assembly - st.time_factorization - st.time_solve;
  split["evaluations_s"] = st.time_evaluations / it;
  split["kkt_assembly_s"] = st.time_assembly / it;
  split["factorization_s"] = st.time_factorization / it;
  split["solves_s"] = st.time_solve / it;
  split["other_linear_algebra_s"] = std::max(0.0, la_rest) / it;
  split["rest_s"] = std::max(0.0, plan.times.solve - st.time_evaluations - st.time_linear_algebra) / it;
  t["per_iteration_split"] = split;
  j["times"] = t;
  J size;
  size["intervals"] = p.num_intervals();
  size["variables"] = p.dims().n;
  size["equality_rows"] = p.dims().m_eq;
  size["inequality_rows"] = p.dims().m_ineq;
  j["size"] = size;
  J o;
  o["dt"] = p.options().dt;
  o["wx"] = p.options().wx;
  o["wu"] = p.options().wu;
  o["wi"] = p.options().wi;
  o["wh"] = p.options().wh;
  o["rk4_substeps"] = p.options().rk4_substeps;
  o["hessian"] = p.options().hessian == HessianMode::Exact      ? "exact"
                 : p.options().hessian == HessianMode::CostOnly ? "cost_only"
                                                                : "gauss_newton";
  o["min_normal_force"] = p.options().min_normal_force;
  o["force_scale"] = p.force_scale();
  j["options"] = o;
  if (std::isnan(plan.log_density_floor)) {
    j["log_density_floor"] = nullptr;
  } else {  // docs/ocp.md#log-density-floor
    J fl;
    const bool adaptive = p.proxy().floors_by_phase();
    fl["percentile"] = plan.log_density_floor;
    fl["placement"] = to_string(adaptive ? FloorPlacement::Adaptive : FloorPlacement::Everywhere);
    if (adaptive) {
      fl["check_mu"] = plan.floor.check_mu;
      fl["check_iteration"] = plan.floor_log.check_iteration;
      fl["restarts"] = plan.floor_log.restarts;
      fl["nodes_below"] = plan.floor_log.nodes_below;  // left below a floor where it has no rows
      J added = J::array();
      for (const AddedFloor& a : plan.floor_log.added)
        added.push_back(J{{"phase", a.phase},
                          {"end_effector", to_string(a.ee)},
                          {"nodes_below", a.nodes_below},
                          {"iteration", a.iteration}});
      fl["added"] = added;
    }
    j["log_density_floor"] = fl;
  }
  j["max_dynamics_defect"] = r.max_dynamics_defect;
  j["max_cone_violation"] = r.max_cone_violation;
  j["primal_infeasibility"] = plan.result.primal_infeasibility;
  J cf;
  const double weight = plan.trajectory.mass * plan.trajectory.gravity.norm();
  cf["max_contact_force"] = r.forces.max_contact_force;
  cf["max_contact_force_t"] = r.forces.max_contact_force_t;
  cf["max_contact_force_end_effector"] = to_string(r.forces.max_contact_force_ee);
  cf["max_contact_force_weights"] = r.forces.max_contact_force / weight;
  cf["max_force_sum_weights"] = r.forces.max_force_sum / weight;
  cf["nodes_over_three_weights"] = r.forces.nodes_over_three_weights;
  cf["nodes"] = r.forces.nodes;
  j["contact_forces"] = cf;
  J ees = J::object();
  for (EndEffector e : ee::all) {
    const auto& er = r.end_effectors[std::size_t(index(e))];
    if (er.contact_nodes == 0) continue;
    J je;
    je["contact_nodes"] = er.contact_nodes;
    je["min_log_density"] = er.min_log_density;
    je["min_log_density_percentile"] = detail::number_or_null(er.min_log_density_percentile);
    je["training_log_density_p5"] = detail::number_or_null(er.log_density_p5);
    je["nodes_below_p5"] = er.nodes_below_p5;
    if (const double* floor = p.proxy().gmm_floor(e))
      je["log_density_floor"] = *floor;  // its floor row's tau
    ees[to_string(e)] = je;
  }
  j["end_effectors"] = ees;
  return j;
}

/// Writes DIR/solution.json and DIR/report.json (creating DIR); sets plan.times.write (the report's
/// write time is that of the solution file). `extra`'s members (e.g. the whole-body check's "ik") are
/// appended to report.json's.
inline PlanReport write_plan(Plan& plan, const std::string& dir,
                             const nlohmann::ordered_json* extra = nullptr) {
  const auto t = std::chrono::steady_clock::now();
  std::filesystem::create_directories(dir);
  {
    const std::string path = dir + "/solution.json";
    std::ofstream f(path, std::ios::binary);
    PROXIMA_CHECK(f.good(), IoError, "write_plan: cannot open '" << path << "' for writing");
    f << solution_json_text(plan.trajectory, solution_info(plan));
    PROXIMA_CHECK(f.good(), IoError, "write_plan: writing '" << path << "' failed");
  }
  plan.times.write = detail::seconds_since(t);
  const PlanReport r = make_report(plan);
  const std::string path = dir + "/report.json";
  std::ofstream f(path, std::ios::binary);
  PROXIMA_CHECK(f.good(), IoError, "write_plan: cannot open '" << path << "' for writing");
  nlohmann::ordered_json j = report_to_json(plan, r);
  if (extra)
    for (auto it = extra->begin(); it != extra->end(); ++it) j[it.key()] = it.value();
  f << j.dump(2) << "\n";
  PROXIMA_CHECK(f.good(), IoError, "write_plan: writing '" << path << "' failed");
  return r;
}

}  // namespace ocp
}  // namespace proxima

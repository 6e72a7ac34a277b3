// examples/stairs/stairs_main.cpp: the command line shared by the stairs examples (stairs_hrp2,
// stairs_hrp2_handrail, stairs_talos_handrail): parse, plan (ocp/planner.hpp), print, write. Compiled
// once, into the stairs_cli library the three mains link (stairs_main.hpp declares it); the whole-body
// check's per-robot parts are stairs_check_{hrp2,talos}.cpp.
//
//   build/examples/<example> [--scenario FILE] [--proxy gmm|none|box|hull] [--dt S] [--wx W]
//       [--min-normal-force N]
//       [--out DIR] [--data DIR] [--cone scenario|quadratic|pyramid] [--hessian exact|cost_only]
//       [--log-density-floor PERCENTILE | --no-log-density-floor] [--floor-placement adaptive|everywhere]
//       [--no-ik] [--ik-rate HZ] [--ik-scheme position|acceleration]
//       [--default-heap] [--quiet]
//
// Unless --default-heap, the process's heap is first prepared for the plan (core/heap.hpp: no
// unmapping of freed blocks, transparent huge pages where the kernel allows them): on the 2-core KVM
// host of docs/benchmarks.md#ocp-heap it takes experiment 1's process from 13 000 page faults to ~1 000.
//
// Writes DIR/solution.json and DIR/report.json (default DIR: out/<example>), then, unless --no-ik, runs
// the whole-body check (wholebody/check.hpp) and writes DIR/wholebody.csv and DIR/reachability.csv, with
// report.json's "ik" object. The exit code is 0 when the solver converged (or stopped at an acceptable
// point), 1 for any other status, 2 for bad input; the check's outcome is reported, not an exit code.
#include "stairs/stairs_main.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>

#include "proxima/core/heap.hpp"
#include "proxima/ocp/report.hpp"
#include "stairs/stairs_check.hpp"

namespace proxima {
namespace examples {

int stairs_main(int argc, char** argv, const std::string& name, const std::string& default_scenario) {
  ocp::PlanRequest req;
  req.scenario_path = std::string(PROXIMA_SOURCE_DIR) + "/examples/scenarios/" + default_scenario;
  req.data_dir = std::string(PROXIMA_SOURCE_DIR) + "/data";
  std::string proxy = "gmm", out = "out/" + name, cone = "scenario", hessian = "exact";
  bool quiet = false, no_ik = false, default_heap = false;
  wholebody::TrackOptions ik;
  std::string ik_scheme = "position";
  CLI::App app{name + ": plans the centroidal motion of " + default_scenario +
               " with the learned feasibility proxy (docs/ocp.md)"};
  app.add_option("--scenario", req.scenario_path, "scenario file (docs/scenarios.md)")->capture_default_str();
  app.add_option("--proxy", proxy, "feasibility proxy: gmm (-log p cost), none, box or hull")
      ->check(CLI::IsMember({"gmm", "none", "box", "hull"}))
      ->capture_default_str();
  app.add_option("--dt", req.ocp.dt, "longest shooting interval, s")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--wx", req.ocp.wx, "weight of |xdot|^2")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--wu", req.ocp.wu, "weight of the force regularisation sum |f / (m g)|^2")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--wi", req.ocp.wi, "weight of the internal-force regularisation |P f / (m g)|^2")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--wh", req.ocp.wh,
                 "weight of a gripper's -log p(c) in the cost (a foot's: 1; 1 is the paper's cost)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--min-normal-force", req.ocp.min_normal_force, "lower bound on every normal force, N")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--out", out, "output directory")->capture_default_str();
  app.add_option("--data", req.data_dir, "folder of the learned proxies (<robot>/gmm_<ee>.json, ...)")
      ->capture_default_str();
  app.add_option("--cone", cone, "friction cones: the scenario's, or all quadratic (exact) or pyramid")
      ->check(CLI::IsMember({"scenario", "quadratic", "pyramid"}))
      ->capture_default_str();
  app.add_option("--hessian", hessian, "exact (with the constraints' curvature) or cost_only")
      ->check(CLI::IsMember({"exact", "cost_only"}))
      ->capture_default_str();
  double floor = req.log_density_floor;
  bool no_floor = false;
  std::string placement = ocp::to_string(req.floor.placement);
  auto* floor_opt =
      app.add_option("--log-density-floor", floor,
                     "with gmm: keep log p_i(c_i) at or above this percentile (0-100) of the training "
                     "samples' log-densities at every contact node")
          ->check(CLI::Range(0.0, 100.0))
          ->capture_default_str();
  auto* no_floor_opt =
      app.add_flag("--no-log-density-floor", no_floor, "no floor: the cost alone (the paper's formulation)")
          ->excludes(floor_opt);
  app.add_option("--floor-placement", placement,
                 "floor rows where the plan needs them (adaptive) or at every contact node (everywhere)")
      ->check(CLI::IsMember({"adaptive", "everywhere"}))
      ->capture_default_str()
      ->excludes(no_floor_opt);
  app.add_flag("--no-ik", no_ik, "skip the whole-body check (inverse kinematics along the plan)");
  app.add_option("--ik-rate", ik.rate_hz, "instants per second of the whole-body check")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--ik-scheme", ik_scheme,
                 "whole-body tracking: position (IK at every instant) or acceleration (second order)")
      ->check(CLI::IsMember({"position", "acceleration"}))
      ->capture_default_str();
  app.add_flag("--default-heap", default_heap,
               "leave glibc's heap as it is (no huge pages, freed blocks unmapped): for comparisons");
  app.add_flag("--quiet", quiet, "no iteration log");
  CLI11_PARSE(app, argc, argv);
  if (!default_heap) {
    const HeapPreparation h = prepare_heap();
    if (!quiet && !h.note.empty()) std::printf("%s: heap left as it is: %s\n", name.c_str(), h.note.c_str());
  }
  req.proxy = ocp::proxy_kind_from_string(proxy);
  if ((app.count("--log-density-floor") || app.count("--floor-placement")) &&
      req.proxy != ocp::ProxyKind::Gmm) {
    std::fprintf(stderr,
                 "%s: --log-density-floor, --floor-placement: the floor is on the gmm proxy's log-density; "
                 "the %s proxy has none\n",
                 name.c_str(), proxy.c_str());
    return 2;
  }
  req.log_density_floor = no_floor ? std::numeric_limits<double>::quiet_NaN() : floor;
  req.floor.placement = ocp::floor_placement_from_string(placement);
  if (cone != "scenario")
    req.cone = ConeSpec{cone == "quadratic" ? ConeModel::Quadratic : ConeModel::Pyramid, 4};
  req.ocp.hessian = hessian == "exact" ? ocp::HessianMode::Exact : ocp::HessianMode::CostOnly;
  req.sqp.print_level = quiet ? 0 : 1;
  try {
    ocp::Plan plan = ocp::prepare_plan(req);
    const auto& p = *plan.problem;
    if (!quiet)
      std::printf(
          "%s: %s, %ld phases, %.2f s, %ld intervals; %ld variables, %ld equality and %ld inequality rows; "
          "proxy %s\n",
          name.c_str(), plan.scenario.name.c_str(), long(plan.sequence.size()), plan.sequence.duration(),
          long(p.num_intervals()), long(p.dims().n), long(p.dims().m_eq), long(p.dims().m_ineq),
          proxy.c_str());
    ocp::solve_plan(plan);
    std::optional<wholebody::PlanCheck> check;
    nlohmann::ordered_json extra;
    if (!no_ik) {
      const auto scheme = ik_scheme == "position" ? wholebody::TrackingScheme::Position
                                                  : wholebody::TrackingScheme::Acceleration;
      if (plan.robot == "hrp2")
        check = check_hrp2(plan.trajectory, plan.sequence, ik, scheme);
      else
        check = check_talos(plan.trajectory, plan.sequence, ik, scheme);
      extra["ik"] = wholebody::ik_summary_json(check->summary);
      extra["ik"]["scheme"] = ik_scheme;
      wholebody::write_check(*check, out);
    }
    const ocp::PlanReport r = ocp::write_plan(plan, out, no_ik ? nullptr : &extra);
    const auto& st = plan.result.stats;
    std::printf("%s: %s after %d iterations, objective %.10g\n", name.c_str(), to_string(plan.result.status),
                st.iterations, plan.result.objective);
    std::printf(
        "  time: %.1f ms in all = read %.1f + set-up %.1f + solve %.1f (%.2f ms per iteration) + write "
        "%.1f\n",
        1e3 * plan.times.total(), 1e3 * plan.times.read, 1e3 * plan.times.setup, 1e3 * plan.times.solve,
        1e3 * plan.times.solve / std::max(1, st.iterations), 1e3 * plan.times.write);
    std::printf("  largest dynamics defect %.2e, largest cone violation %.2e N\n", r.max_dynamics_defect,
                r.max_cone_violation);
    for (const ocp::AddedFloor& a : plan.floor_log.added)
      std::printf("  floor: %s's rows added in phase %ld (%d nodes below its floor at iteration %d)\n",
                  to_string(a.ee), long(a.phase), a.nodes_below, a.iteration);
    for (EndEffector e : ee::all) {
      const auto& er = r.end_effectors[std::size_t(index(e))];
      if (er.contact_nodes == 0) continue;
      std::printf(
          "  %s: min log p(c_%s) = %.3f over %d contact nodes (percentile %.1f of the training samples; "
          "%d nodes below the 5th)\n",
          to_string(e), to_string(e), er.min_log_density, er.contact_nodes, er.min_log_density_percentile,
          er.nodes_below_p5);
    }
    if (check) {
      const auto& s = check->summary;
      std::printf(
          "  whole body: %d of %d instants reachable (%.1f %%, %d recovered from a fresh posture, %d by "
          "the backward pass) at "
          "%.0f Hz; largest CoM error %.2e m, "
          "end-effector "
          "errors %.2e m and %.2e rad; smallest joint-limit margin %.2e rad, capsule distance %.2e m; %.2f "
          "s\n",
          s.reachable, s.instants, 100.0 * s.reachable_fraction, s.recovered, s.back_filled, s.rate_hz,
          s.max_com_error, s.max_position_error, s.max_orientation_error, s.min_joint_limit_margin,
          s.min_capsule_distance, s.time_s);
      std::printf("  wrote %s/{solution,report}.json and %s/{wholebody,reachability}.csv\n", out.c_str(),
                  out.c_str());
    } else {
      std::printf("  wrote %s/solution.json and %s/report.json\n", out.c_str(), out.c_str());
    }
    const bool ok =
        plan.result.status == SolveStatus::Converged || plan.result.status == SolveStatus::Acceptable;
    return ok ? 0 : 1;
  } catch (const Error& e) {
    std::fprintf(stderr, "%s: %s\n", name.c_str(), e.what());
    return 2;
  }
}

}  // namespace examples
}  // namespace proxima

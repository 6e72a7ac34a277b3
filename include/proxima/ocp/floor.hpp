// proxima/ocp/floor.hpp: the log-density floor placed where the plan needs it (the planner's default).
//
// The floor rows log p_i(c_i) - tau_i >= 0 (proxy.hpp, GmmProxy::floors) at every contact node take the
// solver 66-86 iterations on experiment 2 instead of 36 without them, although at the solution they
// are active at nine nodes of one phase only: in the other phases, inactive at the solution, they cut
// the intermediate Newton steps short (the fraction to the boundary of their slacks; measured in
// docs/ocp.md#adaptive-floor). Placed in that one phase, they cost nothing. So:
//
//   1. the OCP is solved without floor rows (GmmProxy::floor_phases all false);
//   2. at the first iterate whose barrier parameter is <= check_mu, every node of stages 0..N-1 is
//      checked: where the CoM lies below end-effector i's floor, i's rows are added in that node's
//      whole phase; the OCP is rebuilt with them and the solver warm-started from the iterate at the
//      same mu (the new rows without multipliers);
//   3. at convergence the check is made again; while a node lies below a floor (at most max_rounds
//      times) the rows are added there and the solver warm-started at restart_mu.
//
// Where it ends converged within max_rounds, every node of stages 0..N-1 is at or above its floors
// (node N is the final state (c*, 0, 0), the reference posture's CoM), and the point is a KKT point of
// the OCP with the rows in every phase (the rows it lacks are satisfied there, with zero multipliers);
// otherwise FloorLog::nodes_below counts the nodes left below. The iterations and times of all the
// solves are summed.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "proxima/core/exception.hpp"
#include "proxima/ocp/problem.hpp"
#include "proxima/ocp/proxy.hpp"
#include "proxima/solver/sqp.hpp"

namespace proxima {
namespace ocp {

enum class FloorPlacement {
  Adaptive,   ///< the rows where the plan needs them (the header comment)
  Everywhere  ///< the rows at every contact node from the start
};

inline const char* to_string(FloorPlacement p) {
  return p == FloorPlacement::Adaptive ? "adaptive" : "everywhere";
}

inline FloorPlacement floor_placement_from_string(const std::string& s) {
  if (s == "adaptive") return FloorPlacement::Adaptive;
  if (s == "everywhere") return FloorPlacement::Everywhere;
  PROXIMA_THROW(ValueError, "unknown floor placement '" << s << "', expected adaptive or everywhere");
}

struct FloorSettings {
  FloorPlacement placement = FloorPlacement::Adaptive;
  /// The check is made at the first iterate with mu <= check_mu: with the default barrier schedule
  /// (0.1, 0.02, 2.8e-3, 1.5e-4, 1.8e-6, ...) the first of the fourth barrier problem. Earlier, the
  /// iterates are still far from the solution and the check adds rows the plan does not need
  /// (experiment 2: 5e-2 adds 8 phases' rows and takes 84 iterations, 5e-3 5 phases and 38, 1e-3 the
  /// one phase and 38; later checks add that phase only, in more iterations: 39 at 1e-5, 47 at 1e-8).
  double check_mu = 1e-3;
  double restart_mu = 1e-4;  ///< mu of a warm start from a converged point (step 3)
  int max_rounds = 3;        ///< warm starts after convergence, at most
};

/// An end-effector's floor rows added in a phase: how many of its nodes were below, at which
/// iteration (counted over all the solves).
struct AddedFloor {
  Index phase = 0;
  EndEffector ee = EndEffector::RF;
  int nodes_below = 0;
  int iteration = 0;
};

struct FloorLog {
  std::vector<AddedFloor> added;
  int check_iteration = -1;  ///< the iteration of the check at check_mu (-1: not reached)
  int restarts = 0;          ///< warm starts with added rows
  /// Nodes left below a floor, in phases without its rows, at the end (0 when the solve converged
  /// within max_rounds).
  int nodes_below = 0;
};

/// Per phase, per end-effector: whether its floor rows are there (GmmProxy::floor_phases).
using FloorPhases = std::vector<std::array<bool, kNumEndEffectors>>;

/// Marks in `where` the (phase, end-effector) pairs without rows whose floor some node of stages
/// 0..N-1 lies below at w, appending them to `added`; returns how many it marked.
inline int mark_floor_violations(const CentroidalOcp& ocp, const solver::VecCRef& w, FloorPhases& where,
                                 std::vector<AddedFloor>& added, int iteration) {
  PROXIMA_CHECK(Index(where.size()) == ocp.sequence().size() && w.size() == ocp.dims().n, DimensionError,
                "mark_floor_violations: " << where.size() << " phases and w of size " << w.size()
                                          << " for an OCP of " << ocp.sequence().size() << " phases and "
                                          << ocp.dims().n << " variables");
  const Proxy& proxy = ocp.proxy();
  const std::size_t first = added.size();
  std::array<std::optional<GmmData<double, 3>>, kNumEndEffectors> data;
  for (Index k = 0; k < ocp.num_intervals(); ++k) {
    const StageModel& m = ocp.stage(k);
    const Vec3d c = w.segment<3>(ocp.layout().x_offset(k));
    for (const ContactFrame& f : m.frames) {
      const double* tau = proxy.gmm_floor(f.ee);
      const auto e = std::size_t(index(f.ee));
      if (!tau || where[std::size_t(m.phase)][e]) continue;
      if (!data[e]) data[e].emplace(*proxy.gmm(f.ee));
      if (!(-neg_log_density(*proxy.gmm(f.ee), *data[e], f, c) >= *tau)) {
        auto it = std::find_if(added.begin() + std::ptrdiff_t(first), added.end(),
                               [&](const AddedFloor& a) { return a.phase == m.phase && a.ee == f.ee; });
        if (it == added.end()) {
          added.push_back(AddedFloor{m.phase, f.ee, 0, iteration});
          it = added.end() - 1;
        }
        ++it->nodes_below;
      }
    }
  }
  for (std::size_t i = first; i < added.size(); ++i)
    where[std::size_t(added[i].phase)][std::size_t(index(added[i].ee))] = true;
  return int(added.size() - first);
}

/// The OCP of `ocp` with its gmm floor rows in the phases of `where`.
inline std::unique_ptr<CentroidalOcp> with_floor_phases(const CentroidalOcp& ocp, const FloorPhases& where) {
  const auto* g = std::get_if<GmmProxy>(&ocp.proxy().variant());
  PROXIMA_CHECK(g, ValueError,
                "with_floor_phases: the " << to_string(ocp.proxy().kind()) << " proxy has no floor");
  GmmProxy gp = *g;
  gp.floor_phases = where;
  return std::make_unique<CentroidalOcp>(ocp.sequence(), ocp.mass(), Proxy(std::move(gp)), ocp.boundary(),
                                         ocp.options());
}

/// The primal-dual point r of `from` as a warm start of `to`, the same OCP with floor rows added: the
/// same variables and equality rows; each stage's cone rows and the rows `from` has are copied, the
/// added rows get no multiplier (y = 0).
inline solver::WarmStart map_warm_start(const CentroidalOcp& from, const CentroidalOcp& to,
                                        const solver::SqpResult& r, double mu) {
  PROXIMA_CHECK(from.dims().n == to.dims().n && from.dims().m_eq == to.dims().m_eq &&
                    from.num_intervals() == to.num_intervals() && r.y_ineq.size() == from.dims().m_ineq,
                DimensionError, "map_warm_start: the two OCPs differ in more than their floor rows");
  solver::WarmStart ws{r.w, r.y_eq, solver::Vec::Zero(to.dims().m_ineq), r.z_lower, r.z_upper, mu};
  for (Index k = 0; k < to.num_intervals(); ++k) {
    const StageModel& a = from.stage(k);
    const StageModel& b = to.stage(k);
    PROXIMA_CHECK(a.num_cone_rows == b.num_cone_rows && a.frames.size() == b.frames.size(), DimensionError,
                  "map_warm_start: stage " << k << " differs in more than its floor rows");
    Index ra = from.ineq_row(k), rb = to.ineq_row(k);
    ws.y_ineq.segment(rb, b.num_cone_rows) = r.y_ineq.segment(ra, a.num_cone_rows);
    ra += a.num_cone_rows;
    rb += b.num_cone_rows;
    for (std::size_t i = 0; i < b.frames.size(); ++i) {
      if (a.proxy_rows[i] == b.proxy_rows[i])
        ws.y_ineq.segment(rb, b.proxy_rows[i]) = r.y_ineq.segment(ra, a.proxy_rows[i]);
      ra += a.proxy_rows[i];
      rb += b.proxy_rows[i];
    }
  }
  return ws;
}

namespace detail {
inline void add_statistics(solver::SqpStatistics& total, const solver::SqpStatistics& s) {
  total.iterations += s.iterations;
  total.restoration_iterations += s.restoration_iterations;
  total.objective_evaluations += s.objective_evaluations;
  total.constraint_evaluations += s.constraint_evaluations;
  total.derivative_evaluations += s.derivative_evaluations;
  total.hessian_evaluations += s.hessian_evaluations;
  total.factorizations += s.factorizations;
  total.inertia_corrections += s.inertia_corrections;
  total.full_factorizations += s.full_factorizations;
  total.soc_steps += s.soc_steps;
  total.refinement_steps += s.refinement_steps;
  total.time_total += s.time_total;
  total.time_evaluations += s.time_evaluations;
  total.time_linear_algebra += s.time_linear_algebra;
  total.time_factorization += s.time_factorization;
  total.time_assembly += s.time_assembly;
  total.time_solve += s.time_solve;
  total.final_mu = s.final_mu;
  total.final_delta_w = s.final_delta_w;
}
}  // namespace detail

/// Solves `problem` from its initial guess with `solver` (built on it with `opt`; rebuilt with `opt`
/// if its limits differ, as a solver left by an earlier call's warm starts does), adding floor rows
/// where the iterates need them (the header comment): `problem` and `solver` are replaced by the
/// rebuilt ones.
/// `problem` must have the gmm proxy with its floors and floor_phases of one entry per phase. The
/// result carries the statistics of all the solves; `rebuild_seconds` gets the wall time of the
/// rebuilds (OCP and solver set-up), which the statistics do not count. The solver's iteration and
/// time limits bound the whole: a warm start gets what the solves before it left.
inline solver::SqpResult solve_with_adaptive_floor(std::unique_ptr<CentroidalOcp>& problem,
                                                   std::unique_ptr<solver::SqpSolver>& solver,
                                                   const solver::SqpOptions& opt, const FloorSettings& fs,
                                                   FloorLog& log, double& rebuild_seconds) {
  const auto* g = std::get_if<GmmProxy>(&problem->proxy().variant());
  PROXIMA_CHECK(g && Index(g->floor_phases.size()) == problem->sequence().size(), ValueError,
                "solve_with_adaptive_floor: expected the gmm proxy with floor_phases of one entry per phase");
  PROXIMA_CHECK(fs.check_mu > 0 && fs.restart_mu > 0 && fs.max_rounds >= 0, ValueError,
                "FloorSettings: check_mu = " << fs.check_mu << ", restart_mu = " << fs.restart_mu
                                             << ", max_rounds = " << fs.max_rounds
                                             << "; expected > 0, > 0 and >= 0");
  FloorPhases where = g->floor_phases;
  const auto start = std::chrono::steady_clock::now();
  std::FILE* out = opt.log ? opt.log : stdout;
  solver::SqpStatistics total;
  const solver::detail::StatisticsClock clock{opt.cpu_time_statistics};
  double segment_start = clock.now();  // a solve cut by a restart has no time_total of its own
  rebuild_seconds = 0;
  if (solver->options().max_iterations != opt.max_iterations ||
      solver->options().max_wall_time != opt.max_wall_time) {  // a solver left by an earlier solve
    solver.reset();
    solver = std::make_unique<solver::SqpSolver>(*problem, opt);
  }
  auto restart = [&](const solver::SqpResult& r, double mu, std::size_t first_added) {
    if (opt.print_level >= 1)
      for (std::size_t i = first_added; i < log.added.size(); ++i)
        std::fprintf(
            out,
            "floor: %s below its floor at %d nodes of phase %ld: its rows added; warm start at mu %.1e\n",
            to_string(log.added[i].ee), log.added[i].nodes_below, long(log.added[i].phase), mu);
    const bool finished = solver->finished();  // a finished solve's statistics have its time_total
    detail::add_statistics(total, solver->statistics());
    if (!finished) total.time_total += clock.now() - segment_start;
    const auto t = std::chrono::steady_clock::now();
    solver.reset();  // first: the new OCP and solver reuse its memory
    std::unique_ptr<CentroidalOcp> next = with_floor_phases(*problem, where);
    const solver::WarmStart ws = map_warm_start(*problem, *next, r, mu);
    problem = std::move(next);
    solver::SqpOptions left = opt;  // the limits are the whole solve's
    left.max_iterations = std::max(0, opt.max_iterations - total.iterations);
    left.max_wall_time =
        std::max(0.0, opt.max_wall_time -
                          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    solver = std::make_unique<solver::SqpSolver>(*problem, left);
    rebuild_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    ++log.restarts;
    segment_start = clock.now();
    return solver->start(ws.w, &ws);
  };
  solver::Vec w0(problem->dims().n);
  problem->initial_guess(w0);
  bool running = solver->start(w0, nullptr);
  bool checked = false;
  for (int round = 0;; ++round) {
    while (running) {
      running = solver->iterate();
      if (running && !checked && solver->barrier_parameter() <= fs.check_mu) {
        checked = true;
        log.check_iteration = total.iterations + solver->iteration();
        const std::size_t first = log.added.size();
        const solver::SqpResult r = solver->result();
        if (mark_floor_violations(*problem, r.w, where, log.added, log.check_iteration) > 0)
          running = restart(r, solver->barrier_parameter(), first);
      }
    }
    const SolveStatus st = solver->status();
    if (round >= fs.max_rounds || (st != SolveStatus::Converged && st != SolveStatus::Acceptable)) break;
    const std::size_t first = log.added.size();
    const solver::SqpResult r = solver->result();
    if (mark_floor_violations(*problem, r.w, where, log.added, total.iterations + solver->iteration()) == 0)
      break;
    running = restart(r, fs.restart_mu, first);
  }
  solver::SqpResult r = solver->result();
  detail::add_statistics(total, r.stats);  // finished: its time_total is its own
  r.stats = total;
  // what is left below a floor (after max_rounds, or a solve that did not converge)
  FloorPhases probe = where;
  std::vector<AddedFloor> left_below;
  mark_floor_violations(*problem, r.w, probe, left_below, r.stats.iterations);
  log.nodes_below = 0;
  for (const AddedFloor& a : left_below) log.nodes_below += a.nodes_below;
  return r;
}

}  // namespace ocp
}  // namespace proxima

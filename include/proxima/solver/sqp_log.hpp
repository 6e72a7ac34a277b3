// proxima/solver/sqp_log.hpp: the SQP's log (SqpOptions::print_level, to SqpOptions::log or stdout):
// the set-up (2), one line per iteration in IPOPT's columns (1)
//
//   iter objective inf_pr inf_du lg(mu) ||d|| lg(rg) alpha_du alpha_pr ls time[ms]
//
// (r marks restoration iterations, lg(rg) is log10 delta_w), and the outcome of the solve (1).
#pragma once

#include <cmath>
#include <cstdio>

#include "proxima/core/status.hpp"
#include "proxima/solver/sqp_options.hpp"
#include "proxima/solver/sqp_workspace.hpp"

namespace proxima {
namespace solver {
namespace detail {

inline std::FILE* log_file(const SqpOptions& opt) {
  return opt.log ? opt.log : stdout;
}

inline void print_setup(const SqpOptions& opt, const SqpWorkspace& ws) {
  std::FILE* out = log_file(opt);
  const KktInfo& k = ws.kkt->info();
  std::fprintf(out,
               "SqpSolver: n = %ld, m_eq = %ld, m_ineq = %ld; KKT %ld x %ld, nnz %ld, ordering %s "
               "(predicted flops: natural %.3g, amd %.3g, metis %.3g), nnz(L) %.0f\n",
               long(ws.n), long(ws.m_eq), long(ws.m_ineq), long(k.dim), long(k.dim), long(k.nnz),
               to_string(k.chosen), k.natural.available ? k.natural.flops : -1.0,
               k.amd.available ? k.amd.flops : -1.0, k.metis.available ? k.metis.flops : -1.0, k.lnz);
  if (k.eliminated_blocks > 0)
    std::fprintf(
        out,
        "SqpSolver: %ld control blocks (%ld variables) eliminated by dense Cholesky (%.3g flops, at "
        "most %ld neighbours each), %ld coupled blocks kept; CHOLMOD factorises %ld x %ld, nnz %ld\n",
        long(k.eliminated_blocks), long(k.eliminated_variables), k.dense_flops, long(k.max_neighbours),
        long(k.coupled_blocks), long(k.reduced_dim), long(k.reduced_dim), long(k.reduced_nnz));
}

inline void print_iteration(const SqpOptions& opt, SqpWorkspace& ws, char tag) {
  std::FILE* out = log_file(opt);
  if (ws.log_lines % 10 == 0)
    std::fprintf(
        out, "iter    objective    inf_pr   inf_du lg(mu)  ||d||  lg(rg) alpha_du alpha_pr  ls   time[ms]\n");
  ++ws.log_lines;
  char rg[8];
  if (ws.inertia.delta_w > 0)
    std::snprintf(rg, sizeof(rg), "%5.1f", std::log10(ws.inertia.delta_w));
  else
    std::snprintf(rg, sizeof(rg), "    -");
  std::fprintf(out, "%4d%c %13.7e %8.2e %8.2e %5.1f %8.2e %s %8.2e %8.2e %3d %10.3f\n", ws.iteration, tag,
               ws.values.f / ws.problem.objective_scale(), ws.errors.primal_user, ws.errors.dual_scaled,
               std::log10(ws.mu), ws.step_norm, rg, ws.alpha_dual, ws.alpha_primal, ws.line_search.trials,
               1e3 * seconds_since(ws.start_time));
}

inline void print_finish(const SqpOptions& opt, const SqpWorkspace& ws, SolveStatus s) {
  const SqpStatistics& st = ws.stats;
  std::fprintf(log_file(opt),
               "\nSqpSolver: %s after %d iterations (%d in restoration), f = %.10e, %.3f ms "
               "(%.3f ms in evaluations, %.3f ms in linear algebra)\n",
               to_string(s), ws.iteration, st.restoration_iterations,
               ws.values.f / ws.problem.objective_scale(), 1e3 * st.time_total, 1e3 * st.time_evaluations,
               1e3 * st.time_linear_algebra);
}

}  // namespace detail
}  // namespace solver
}  // namespace proxima

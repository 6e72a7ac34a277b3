// solver_convergence: the iteration histories of SqpSolver and (when proxima was built with IPOPT) of
// IPOPT + MUMPS on MsOcp (ms_ocp.hpp), the benchmark NLP of bench_solver, as CSV on standard output:
//
//   solver,iteration,time_s,objective,inf_pr,inf_du,mu
//
// time_s is wall-clock time since the solver was started, its set-up included (for the SQP the
// construction of SqpSolver, which analyses the KKT pattern; for IPOPT, Initialize and its own
// set-up). inf_pr and inf_du are each solver's own measures: for the SQP the primal infeasibility in the
// user's units and the scaled dual infeasibility of its termination test, for IPOPT those of its
// intermediate callback. examples/plot/solver_figures.py draws
// docs/figures/solver_convergence.png from this output.
//
//   build/benchmarks/solver_convergence [--stages N] > convergence.csv
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "ms_ocp.hpp"
#include "proxima/solver/sqp.hpp"
#ifdef PROXIMA_HAVE_IPOPT
#include "proxima/solver/ipopt_adapter.hpp"
#endif

namespace {

int parse_stages(int argc, char** argv) {
  int stages = 500;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--stages" && i + 1 < argc) {
      char* end = nullptr;
      const long v = std::strtol(argv[++i], &end, 10);
      if (*end != '\0' || v < 1 || v > 100000) {
        std::fprintf(stderr, "solver_convergence: --stages '%s': expected an integer in [1, 100000]\n",
                     argv[i]);
        std::exit(2);
      }
      stages = int(v);
    } else {
      std::fprintf(stderr,
                   "solver_convergence: unknown argument '%s'\nusage: solver_convergence [--stages N]\n",
                   a.c_str());
      std::exit(2);
    }
  }
  return stages;
}

void row(const char* solver, int iter, double t, double f, double pr, double du, double mu) {
  std::printf("%s,%d,%.6e,%.12e,%.6e,%.6e,%.6e\n", solver, iter, t, f, pr, du, mu);
}

}  // namespace

int main(int argc, char** argv) {
  using Clock = std::chrono::steady_clock;
  const int stages = parse_stages(argc, argv);
  proxima::bench::MsOcp ocp(stages);
  proxima::solver::Vec w0(ocp.dims().n);
  ocp.initial_point(w0);
  std::printf("solver,iteration,time_s,objective,inf_pr,inf_du,mu\n");

  // the solver's own time, set-up included as in IPOPT's: result() copies the iterate and is left out
  double elapsed = 0;
  auto t0 = Clock::now();
  proxima::solver::SqpSolver sqp(ocp);
  bool running = sqp.start(w0, nullptr);
  elapsed += std::chrono::duration<double>(Clock::now() - t0).count();
  for (;;) {
    const proxima::solver::SqpResult r = sqp.result();
    row("proxima-sqp", sqp.iteration(), elapsed, r.objective, r.primal_infeasibility, r.dual_infeasibility,
        r.stats.final_mu);
    if (!running) break;
    t0 = Clock::now();
    running = sqp.iterate();
    elapsed += std::chrono::duration<double>(Clock::now() - t0).count();
  }
  std::fprintf(stderr, "proxima-sqp: %s after %d iterations, %.1f ms\n", proxima::to_string(sqp.status()),
               sqp.iteration(), 1e3 * elapsed);

#ifdef PROXIMA_HAVE_IPOPT
  const proxima::solver::IpoptResult ip = proxima::solver::solve_with_ipopt(ocp, {}, w0);
  for (const proxima::solver::IpoptIteration& it : ip.history)
    row(it.restoration ? "ipopt-restoration" : "ipopt-mumps", it.iter, it.time, it.objective, it.inf_pr,
        it.inf_du, it.mu);
  std::fprintf(stderr, "ipopt-mumps: %s after %d iterations, %.1f ms\n", proxima::to_string(ip.status),
               ip.iterations, 1e3 * ip.time_total);
#else
  std::fprintf(stderr, "solver_convergence: built without IPOPT, its history is not written\n");
#endif
  return 0;
}

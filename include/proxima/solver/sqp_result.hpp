// proxima/solver/sqp_result.hpp: what a solve of the SQP (sqp.hpp) returns: the status, the primal-dual
// point in the user's units and convention, the residuals of the termination test, and the counts and
// times of the solve (SqpStatistics, as HPIPM's stat), with the clock they are measured in.
#pragma once

#include <chrono>
#include <ctime>

#include "proxima/core/status.hpp"
#include "proxima/solver/nlp.hpp"

namespace proxima {
namespace solver {

struct SqpStatistics {
  int iterations = 0;
  int restoration_iterations = 0;
  int objective_evaluations = 0;
  int constraint_evaluations = 0;
  int derivative_evaluations = 0;  ///< gradient + Jacobians
  int hessian_evaluations = 0;
  int factorizations = 0;
  int inertia_corrections = 0;  ///< factorisations beyond the first of an iteration
  /// factorisations of all of K because an eliminated control block was not positive definite
  /// (KktOptions::full_factorization_fallback)
  int full_factorizations = 0;
  int soc_steps = 0;
  int refinement_steps = 0;  ///< iterative-refinement steps of the Newton-step solves
  // seconds: wall time, or this thread's CPU time with SqpOptions::cpu_time_statistics
  double time_total = 0;           ///< seconds
  double time_evaluations = 0;     ///< seconds in the NLP callbacks
  double time_linear_algebra = 0;  ///< seconds in KKT assembly, factorisation and solves
  double time_factorization = 0;   ///< seconds in the numeric factorisation alone
  double time_assembly = 0;        ///< seconds in the KKT assembly (part of time_linear_algebra)
  double time_solve = 0;  ///< seconds in the KKT solves with refinement (part of time_linear_algebra)
  double final_mu = 0;
  double final_delta_w = 0;
};

struct SqpResult {
  SolveStatus status = SolveStatus::InvalidProblem;
  Vec w, y_eq, y_ineq, z_lower, z_upper;  ///< y: multipliers of L = f + y_eq^T c + y_ineq^T g (y_ineq <= 0)
  double objective = 0;
  double primal_infeasibility = 0;  ///< max(|c|_inf, |g - s|_inf), user units
  double dual_infeasibility = 0;    ///< scaled, as in the termination test
  double complementarity = 0;       ///< scaled, as in the termination test
  SqpStatistics stats;
};

namespace detail {

using SteadyClock = std::chrono::steady_clock;

/// Seconds of wall time since t.
inline double seconds_since(SteadyClock::time_point t) {
  return std::chrono::duration<double>(SteadyClock::now() - t).count();
}

/// The clock of the statistics: wall (steady) time, or this thread's CPU time
/// (SqpOptions::cpu_time_statistics).
struct StatisticsClock {
  bool cpu_time = false;

  /// Seconds on this clock.
  double now() const {
    if (cpu_time) {
      timespec ts;
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
      return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
    }
    return std::chrono::duration<double>(SteadyClock::now().time_since_epoch()).count();
  }
};

}  // namespace detail
}  // namespace solver
}  // namespace proxima

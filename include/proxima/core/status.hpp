// proxima/core/status.hpp: the outcome of an iterative numerical algorithm (solvers, EM, IK).
#pragma once

#include <ostream>

namespace proxima {

enum class SolveStatus {
  Converged,         ///< all termination tolerances met
  Acceptable,        ///< looser "acceptable" tolerances met for several iterations, strict ones not
  IterationLimit,    ///< stopped at the iteration cap
  TimeLimit,         ///< stopped at the wall-clock cap
  Infeasible,        ///< converged to a stationary point of the infeasibility: no feasible point found
  NumericalFailure,  ///< a factorisation, a line search or a restoration failed
  NonFiniteValue,    ///< a callback returned NaN or inf
  InvalidProblem,    ///< the problem is inconsistent (sizes, patterns); found before iterating
};

inline const char* to_string(SolveStatus s) {
  switch (s) {
    case SolveStatus::Converged:
      return "converged";
    case SolveStatus::Acceptable:
      return "acceptable";
    case SolveStatus::IterationLimit:
      return "iteration limit";
    case SolveStatus::TimeLimit:
      return "time limit";
    case SolveStatus::Infeasible:
      return "infeasible";
    case SolveStatus::NumericalFailure:
      return "numerical failure";
    case SolveStatus::NonFiniteValue:
      return "NaN or inf from a callback";
    case SolveStatus::InvalidProblem:
      return "invalid problem";
  }
  return "unknown";
}

inline std::ostream& operator<<(std::ostream& os, SolveStatus s) {
  return os << to_string(s);
}

}  // namespace proxima

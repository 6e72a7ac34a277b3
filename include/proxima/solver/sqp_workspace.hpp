// proxima/solver/sqp_workspace.hpp: every buffer and every piece of state the SQP (sqp.hpp) writes,
// sized once from the NLP (HPIPM's workspace; the Data of Model/Data, SqpOptions being the model).
//
// Built by SqpSolver's constructor: it queries the NLP's dims, patterns, stages, bounds and control
// blocks, checks them (DimensionError/ValueError), relaxes the bounds, builds and analyses the KKT
// system (kkt.hpp) and sizes every vector, so that an iteration allocates nothing. The algorithms
// (newton_step.hpp, filter_line_search.hpp, restoration.hpp, optimality.hpp, initial_point.hpp) are free
// functions of (const SqpOptions&, SqpWorkspace&); the comment of each says what it reads and writes.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <memory>
#include <vector>

#include "proxima/core/exception.hpp"
#include "proxima/core/fwd.hpp"
#include "proxima/solver/filter.hpp"
#include "proxima/solver/iterate.hpp"
#include "proxima/solver/kkt.hpp"
#include "proxima/solver/nlp.hpp"
#include "proxima/solver/scaling.hpp"
#include "proxima/solver/sqp_options.hpp"
#include "proxima/solver/sqp_result.hpp"

namespace proxima {
namespace solver {
namespace detail {

/// The right-hand side, solution and diagonals of the KKT systems the SQP solves (kkt.hpp's notation).
struct KktVectors {
  Vec rhs, solution;           ///< n + m_eq
  Vec primal_diag;             ///< d_x: Sigma_x in the Newton step, the restoration's diagonal
  Vec dual_diag;               ///< d_y: 0 in the Newton step and the least-squares system, -1 in restoration
  Vec ineq_weight;             ///< w: Sigma_s in the Newton step, the restoration's weights
  Vec ones_x, ones_ineq;       ///< d_x and w of the least-squares system (all ones)
  Vec residual_x, residual_s;  ///< r_x^mu, r_s^mu (barrier_residuals): the Newton step's right-hand side
};

/// The second-order correction's step and its accumulated constraint residuals.
struct SecondOrderCorrection {
  Vec dx, ds;
  Vec residual_eq, residual_ineq;  ///< c_soc = alpha c(x) + c(x_trial), and likewise for g - s
  Vec dy_eq, dy_ineq;              ///< the multiplier steps a solve returns (not used by the correction)
};

/// The residuals of the termination test (docs/solver.md#termination-and-status).
struct OptimalityErrors {
  double dual = 0;                    ///< max(|grad L - z_L + z_U|_inf, |y_ineq + z_s|_inf), scaled problem
  double primal = 0;                  ///< max(|c|_inf, |g - s|_inf), scaled problem
  double primal_user = 0;             ///< the same in the user's units
  double complementarity = 0;         ///< max |slack * multiplier| (complementarity_error with mu = 0)
  double s_d = 1, s_c = 1;            ///< IPOPT's multiplier scalings of the dual and complementarity errors
  double dual_scaled = 0;             ///< dual / s_d
  double complementarity_scaled = 0;  ///< complementarity / s_c
  Vec stationarity_x;                 ///< grad L - z_L + z_U
  Vec stationarity_s;                 ///< -y_ineq - z_s
};

/// The inertia correction's memory.
struct InertiaCorrection {
  double delta_w_last = 0;     ///< the last nonzero delta_w of a Newton step
  double delta_w = 0;          ///< the delta_w of the last step (the log's lg(rg))
  int perturbed_in_a_row = 0;  ///< consecutive Newton steps with delta_w > 0
};

/// The restoration's proximal term zeta/2 |D (x - x_R)|^2 and its convexification.
struct RestorationState {
  Vec reference;       ///< x_R
  Vec weight;          ///< D = min(1, 1 / |x_R|)
  double delta_w = 0;  ///< the last delta_w of its Newton steps
};

struct SqpWorkspace {
  /// Queries and checks nlp (which must outlive the workspace) and sizes everything.
  SqpWorkspace(Nlp& nlp, const SqpOptions& opt) : SqpWorkspace(nlp, opt, checked_dims(nlp)) {}

  Index n = 0, m_eq = 0, m_ineq = 0;
  ScaledNlp problem;
  Bounds bounds;
  std::unique_ptr<KktSystem> kkt;

  // --- the iterate ---
  PrimalDual iterate;
  PointValues values;       ///< f, c, g at the iterate
  Derivatives derivatives;  ///< at the iterate
  Vec grad_lagrangian;      ///< grad f + J_c^T y_eq + J_g^T y_ineq (compute_errors, then assemble_newton)
  double mu = 0.1;          ///< barrier parameter
  double tau = 0.99;        ///< fraction to the boundary, max(tau_min, 1 - mu)
  double theta = 0;         ///< constraint violation |c|_1 + |g - s|_1
  double phi = 0;           ///< barrier objective phi_mu
  OptimalityErrors errors;
  int acceptable_count = 0;  ///< consecutive iterates meeting the acceptable tolerances
  /// The point returned (SqpSolver::finish): the iterate projected onto the user's bounds (the iterate
  /// may lie up to bound_relax max(1, |bound|) outside them), and the objective there, user's units.
  Vec result_x;
  double result_objective = 0;

  // --- the step, the line search and the restoration ---
  PrimalDual step;
  KktVectors kkt_vectors;
  InertiaCorrection inertia;
  TrialPoint trial;
  SecondOrderCorrection soc;
  LineSearchState line_search;
  RestorationState restoration;
  double alpha_max = 0;     ///< the fraction-to-the-boundary step of x and s
  double alpha_primal = 0;  ///< the accepted step of x, s, y_eq, y_ineq
  double alpha_dual = 0;    ///< the step of the bound multipliers
  double step_norm = 0;     ///< max(|dx|_inf, |ds|_inf) (the log's ||d||)
  // scratch: no value survives the function that writes it
  Vec scratch_x;      ///< n
  Vec ineq_residual;  ///< g - s
  Vec ineq_rhs;       ///< the b of a right-hand side's term J_g^T b

  // --- bookkeeping ---
  int iteration = 0;
  SqpStatistics stats;
  StatisticsClock clock;
  SteadyClock::time_point start_time;  ///< of the solve (wall clock: time limit and log)
  double stat_start_time = 0;          ///< the same on the statistics' clock
  long log_lines = 0;                  ///< lines of the iteration log printed (a header every 10)

 private:
  static NlpDims checked_dims(Nlp& nlp) {
    const NlpDims d = nlp.dims();
    PROXIMA_CHECK(d.n > 0 && d.m_eq >= 0 && d.m_ineq >= 0, DimensionError,
                  "SqpSolver: dims n = " << d.n << ", m_eq = " << d.m_eq << ", m_ineq = " << d.m_ineq
                                         << "; expected n > 0 and m_eq, m_ineq >= 0");
    return d;
  }

  SqpWorkspace(Nlp& nlp, const SqpOptions& opt, const NlpDims& d)
      : n(d.n),
        m_eq(d.m_eq),
        m_ineq(d.m_ineq),
        problem(nlp, d, read_patterns(nlp, d, "SqpSolver"), StatisticsClock{opt.cpu_time_statistics}),
        clock{opt.cpu_time_statistics} {
    std::vector<Index> stages = nlp.variable_stages();
    PROXIMA_CHECK(
        stages.empty() || Index(stages.size()) == n, DimensionError,
        "SqpSolver: Nlp::variable_stages has " << stages.size() << " entries, expected 0 or n = " << n);
    const std::vector<Index> row_stages = nlp.equality_row_stages();
    PROXIMA_CHECK(row_stages.empty() || (!stages.empty() && Index(row_stages.size()) == m_eq), DimensionError,
                  "SqpSolver: Nlp::equality_row_stages has "
                      << row_stages.size() << " entries, expected 0, or m_eq = " << m_eq
                      << " with variable stages (variable_stages has " << stages.size() << ")");
    stages.insert(stages.end(), row_stages.begin(), row_stages.end());
    Vec lower(n), upper(n);
    nlp.bounds(lower, upper);
    for (Index i = 0; i < n; ++i) {
      PROXIMA_CHECK(!std::isnan(lower(i)) && !std::isnan(upper(i)) && lower(i) <= upper(i), ValueError,
                    "SqpSolver: bounds of variable " << i << " are [" << lower(i) << ", " << upper(i)
                                                     << "]; expected lower <= upper");
      PROXIMA_CHECK(lower(i) < kInf && upper(i) > -kInf, ValueError,
                    "SqpSolver: bounds of variable " << i << " are [" << lower(i) << ", " << upper(i) << "]");
    }
    bounds = Bounds(lower, upper, opt.bound_relax);
    const std::vector<VariableBlock> blocks = nlp.control_blocks();
    kkt.reset(new KktSystem(problem.hessian_pattern(), problem.jac_eq_pattern(), problem.jac_ineq_pattern(),
                            stages, blocks, opt.kkt));
    allocate(opt);
  }

  void allocate(const SqpOptions& opt) {
    KktVectors& k = kkt_vectors;
    iterate.set_zero(n, m_eq, m_ineq);
    step.set_zero(n, m_eq, m_ineq);
    values.set_zero(m_eq, m_ineq);
    trial.values.set_zero(m_eq, m_ineq);
    set_zero(n, {&result_x, &derivatives.gradient, &grad_lagrangian, &errors.stationarity_x, &k.primal_diag,
                 &k.residual_x, &trial.x, &soc.dx, &restoration.reference, &restoration.weight, &scratch_x});
    set_zero(m_eq, {&k.dual_diag, &soc.residual_eq, &soc.dy_eq});
    set_zero(m_ineq, {&errors.stationarity_s, &k.ineq_weight, &k.residual_s, &trial.s, &soc.ds,
                      &soc.residual_ineq, &soc.dy_ineq, &ineq_residual, &ineq_rhs});
    set_zero(n + m_eq, {&k.rhs, &k.solution});
    derivatives.jac_eq.setZero(problem.jac_eq_pattern().nnz());
    derivatives.jac_ineq.setZero(problem.jac_ineq_pattern().nnz());
    derivatives.hessian.setZero(problem.hessian_pattern().nnz());
    k.ones_x.setOnes(n);
    k.ones_ineq.setOnes(m_ineq);
    // a filter holds at most one entry per iteration since the last barrier update; its storage is
    // capped (Filter::add() replaces the oldest entry of a full filter)
    line_search.filter.reserve(
        std::min(Filter::kMaxEntries,
                 std::size_t(opt.max_iterations) + std::size_t(opt.max_restoration_iterations) + 16));
  }
};

}  // namespace detail
}  // namespace solver
}  // namespace proxima

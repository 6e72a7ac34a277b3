// proxima/solver/kkt.hpp: the sparse symmetric KKT matrix of an interior-point SQP step, assembled
// through value maps computed once (kkt_pattern.hpp), factorised by CHOLMOD's simplicial LDL^T (after an
// optional dense elimination of control blocks, control_elimination.hpp) and solved with iterative
// refinement.
//
//   K = [ s_H H + J_g^T diag(w) J_g + diag(d_x) + delta_w I      J_c^T               ]   (n rows)
//       [ J_c                                                     diag(d_y) - delta_c I ]   (m_eq rows)
//
// H is the (lower-triangle) Lagrangian Hessian, J_c the equality Jacobian, J_g the inequality Jacobian
// whose rows are condensed into the primal block with weights w (the slack block Sigma_s of the
// interior point, eliminated), d_x the bound barrier diagonal Sigma_x, d_y a dual diagonal (0 in the
// SQP step, -1 in the restoration's least-squares step). delta_w and delta_c are the inertia
// correction. The dual diagonal always carries at least -eps_d (a floor on delta_c, default 1e-9): with
// H + Sigma positive definite, K is then quasi-definite and an LDL^T without pivoting exists in every
// ordering (Vanderbei 1995). Zero or tiny primal pivots (a variable without curvature eliminated before
// its constraints) are floored at +-pivot_floor by CHOLMOD, and an optional primal shift eps_p can be
// added to the factorised matrix; iterative refinement against K itself removes both.
//
// With control blocks eliminated (KktOptions::eliminate_controls, on by default; applies when blocks
// are given, Nlp::control_blocks()), CHOLMOD factorises the Schur complement S of the blocks, and
// inertia(K) = (sum p_b + n_+(S), n_-(S), n_0(S)) when every eliminated block is positive definite
// (Haynsworth). K then has the SQP's required inertia (n, m_eq) iff S has (n - sum p_b, m_eq). A block
// that is not is factorised as L_b Sigma_b L_b^T (KktOptions::signed_block_pivot_tol) and its negative
// pivots count in inertia(K); one that cannot be (a tiny negative pivot) is reported
// (eliminated_block_indefinite()): the SQP then raises delta_w, as for a wrong inertia (sufficient, not
// necessary, for the inertia of K), unless KktOptions::full_factorization_fallback factorises all of K
// instead (analysed the first time it is needed, or at set-up: KktOptions::analyse_fallback_at_setup).
// Iterative refinement uses the
// residual of K itself (all blocks), so the solution and multipliers are those of the full system.
//
// Internal order of the unknowns: the factorised matrix (S, or K when nothing is eliminated) in its
// chosen ordering, then the eliminated blocks' unknowns.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "proxima/core/exception.hpp"
#include "proxima/core/fwd.hpp"
#include "proxima/solver/cholmod_ldlt.hpp"
#include "proxima/solver/control_elimination.hpp"
#include "proxima/solver/kkt_pattern.hpp"
#include "proxima/solver/nlp.hpp"

namespace proxima {
namespace solver {

struct KktOptions {
  Ordering ordering = Ordering::Best;
  /// eps_p added to the primal diagonal of the factorised matrix only (removed by the refinement).
  double static_reg_primal = 0;
  /// eps_d subtracted from the dual diagonal: a floor on delta_c, part of K (the Newton matrix).
  double static_reg_dual = 1e-9;
  /// Pivots |D_j| below this are replaced by +-pivot_floor (CHOLMOD's dbound; a zero pivot becomes
  /// +pivot_floor); the refinement against K then removes the perturbation. 0 disables it.
  double pivot_floor = 1e-10;
  int max_refinement_steps = 10;
  double refinement_tol = 1e-11;  ///< stop refining when ||b - K x||_inf <= tol * ||b||_inf
  /// Eliminate the control blocks passed to the constructor (Nlp::control_blocks()) by dense Cholesky
  /// factors before CHOLMOD factorises the Schur complement; false: CHOLMOD factorises all of K.
  bool eliminate_controls = true;
  /// An eliminated block that is not positive definite is factorised as L_b Sigma_b L_b^T (pivot signs
  /// Sigma_b = diag(+-1), no pivoting) when its negative pivots are at least this times its largest
  /// |diagonal entry|; Haynsworth's additivity then still gives inertia(K) from the blocks' and S's.
  /// A negative value disables it (a block must be positive definite). The SQP's iterates are those of
  /// the full path up to rounding: the same K is factorised, and the refinement is against K itself.
  double signed_block_pivot_tol = 1e-10;
  /// When an eliminated block cannot be factorised (not positive definite with
  /// signed_block_pivot_tol < 0, or a negative pivot below it), factorise all of K with CHOLMOD instead: the
  /// inertia and the step are then those of the full path. false: factorize() fails and
  /// eliminated_block_indefinite() is set (the SQP raises delta_w).
  bool full_factorization_fallback = true;
  /// When the fallback's symbolic analysis (and its factor's allocation) is done: false (default) at
  /// the first factorize() that needs it, once, so that problems whose control blocks stay definite
  /// never pay for it (it was half of the set-up of a 500-stage OCP); true: in the constructor, so
  /// that nothing after the set-up allocates even when the fallback is taken.
  bool analyse_fallback_at_setup = false;
};

/// What the set-up measured: the analysed orderings and the chosen one.
struct KktInfo {
  Index dim = 0;         ///< n + m_eq
  Index nnz = 0;         ///< stored entries of the upper triangle of K
  Index pair_terms = 0;  ///< products J_g(i,a) J_g(i,b) accumulated per assembly
  /// Orderings of the matrix CHOLMOD factorises: K, or the Schur complement S when blocks are eliminated.
  OrderingInfo natural, amd, metis;
  Ordering chosen = Ordering::Natural;
  double lnz = 0;    ///< nonzeros of CHOLMOD's L with the chosen ordering
  double flops = 0;  ///< CHOLMOD's predicted flops with the chosen ordering
  // --- control elimination ---
  Index eliminated_blocks = 0;     ///< blocks eliminated by dense Cholesky factors
  Index coupled_blocks = 0;        ///< blocks given but kept (coupled with an eliminated block)
  Index eliminated_variables = 0;  ///< sum of their sizes
  Index reduced_dim = 0;           ///< order of the matrix CHOLMOD factorises (dim when none is eliminated)
  Index reduced_nnz = 0;           ///< its stored upper-triangle entries
  Index max_neighbours = 0;        ///< largest q_b = |N_b|
  double dense_flops = 0;          ///< sum_b p_b^3/3 + p_b^2 q_b + p_b q_b^2 per factorisation
  double full_flops = 0;           ///< CHOLMOD's predicted flops for all of K (the fallback), once analysed
  double full_lnz = 0;             ///< nonzeros of that factor
};

class KktSystem {
 public:
  /// hess: lower triangle, n x n; jac_eq: m_eq x n; jac_ineq: m_ineq x n; stages: empty, one per
  /// variable, or one per variable then one per equality row (detail::natural_order). Builds the
  /// natural ordering, analyses the requested ordering(s), builds the permuted upper CSC pattern and all
  /// value maps, and runs the symbolic analysis. Nothing is eliminated.
  KktSystem(const SparsityPattern& hess, const SparsityPattern& jac_eq, const SparsityPattern& jac_ineq,
            const std::vector<Index>& stages, const KktOptions& options = KktOptions())
      : KktSystem(hess, jac_eq, jac_ineq, stages, std::vector<VariableBlock>{}, options) {}

  /// As above, with control blocks to eliminate (when options.eliminate_controls): blocks must lie in
  /// [0, n) and not overlap (DimensionError/ValueError otherwise); empty blocks are ignored.
  KktSystem(const SparsityPattern& hess, const SparsityPattern& jac_eq, const SparsityPattern& jac_ineq,
            const std::vector<Index>& stages, const std::vector<VariableBlock>& blocks,
            const KktOptions& options);

  Index num_primal() const { return n_; }
  Index num_dual() const { return m_; }
  Index dim() const { return dim_; }
  const KktInfo& info() const { return info_; }
  const KktOptions& options() const { return opt_; }
  /// True when control blocks are eliminated (CHOLMOD factorises the Schur complement).
  bool eliminates() const { return !elimination_.empty(); }
  /// CHOLMOD's factorisation of K, or of the Schur complement S when eliminating.
  CholmodLdlt& ldlt() { return *ldlt_; }

  /// K_base = [hess_scale H + J_g^T diag(ineq_weight) J_g + diag(primal_diag), J_c^T; J_c, diag(dual_diag)].
  /// Any pointer may be null (that term is zero). No allocation.
  void assemble(const double* hess_values, double hess_scale, const double* jac_eq_values,
                const double* jac_ineq_values, const double* ineq_weight, const double* primal_diag,
                const double* dual_diag);

  /// Factorises K = K_base + diag(delta_w I, -(delta_c + eps_d) I) (plus eps_p on the primal diagonal,
  /// and pivots floored at pivot_floor, both removed again by the refinement of solve()): the dense
  /// Cholesky factors of the eliminated blocks, the Schur complement and its LDL^T. Returns false if
  /// CHOLMOD failed or an eliminated block is not positive definite; the inertia is then reported with
  /// every pivot zero (and eliminated_block_indefinite() tells the second case). No allocation.
  bool factorize(double delta_w, double delta_c);

  /// Inertia of K (Haynsworth: the eliminated blocks' sizes are added to the positive pivots of S).
  Inertia inertia() const;
  /// True when the factorised matrix has n positive and m_eq negative pivots.
  bool inertia_is_correct() const {
    const Inertia in = inertia();
    return factorized_ && in.zero == 0 && in.positive == n_ && in.negative == m_;
  }
  /// True when the last factorize() stopped at an eliminated block that is not positive definite
  /// (without the fallback): the inertia of K is then not established.
  bool eliminated_block_indefinite() const { return failed_block_ >= 0 && !using_full_; }
  /// Index (among the eliminated blocks) of the first block that was not positive definite in the last
  /// factorize(), -1 if none.
  Index failed_block() const { return failed_block_; }
  /// True when the last factorize() factorised all of K (full_factorization_fallback).
  bool used_full_factorization() const { return using_full_; }
  long num_full_factorizations() const { return num_full_factorizations_; }
  long num_factorizations() const { return num_factorizations_; }
  /// Refinement steps taken by the last solve, and its relative residual before refinement.
  int last_refinement_steps() const { return refinement_steps_; }
  double last_unrefined_residual() const { return first_residual_; }

  /// Solves K sol = rhs (unknowns ordered primal, then equality rows) with iterative refinement against
  /// K (with eps_d, without eps_p and the pivot floor). Returns ||rhs - K sol||_inf / ||rhs||_inf (0 for
  /// rhs = 0), or +inf when the solve failed. sol may not alias rhs. No allocation.
  double solve(const VecCRef& rhs, VecRef sol);

  /// y = K x (unknowns ordered primal, then equality rows), K as last factorised (with eps_d, without
  /// eps_p). No allocation.
  void multiply(const VecCRef& x, VecRef y);

  /// Dense copy of K (as last factorised, with eps_d, without eps_p), unknown order. For tests.
  Eigen::MatrixXd to_dense() const;

 private:
  void check_input(const SparsityPattern& hess, const SparsityPattern& jac_eq,
                   const SparsityPattern& jac_ineq, const std::vector<Index>& stages) const;
  /// The value index of each term of the assembly (maps_).
  void map_values(const SparsityPattern& hess, const SparsityPattern& jac_eq,
                  const std::vector<detail::UnknownPair>& pair_cols, const detail::OrderedPattern& pattern,
                  const std::vector<int>& block_of, const std::vector<std::vector<Index>>& neighbours);
  /// What the fallback's analysis reads, kept from the constructor until it is done.
  struct FallbackInputs {
    std::vector<int> colptr, rowind;  ///< K's upper pattern in unknown order (its entries once each)
    std::vector<Index> natural;
    detail::OrderedPattern pattern;
    std::vector<int> block_of;
    std::vector<std::vector<Index>> neighbours;
    bool staged = false;
  };
  /// The fallback's analysis of all of K, in the ordering the full path would use; releases
  /// fallback_inputs_.
  void set_up_full_factorization();
  /// Value index (in kvalues()) of the entry (a, b) of K.
  int value_index(Index a, Index b, const detail::OrderedPattern& pattern, const std::vector<int>& block_of,
                  const std::vector<std::vector<Index>>& neighbours) const;

  static double finite_norm(const Vec& r) {
    const double n = r.lpNorm<Eigen::Infinity>();
    return std::isfinite(n) ? n : std::numeric_limits<double>::infinity();
  }

  /// K's values: those CHOLMOD factorises when nothing is eliminated, else values_.
  const double* kvalues() const { return eliminates() ? values_.data() : ldlt_->values(); }
  double* kvalues() { return eliminates() ? values_.data() : ldlt_->values(); }
  std::size_t num_values() const {
    return eliminates() ? std::size_t(values_.size()) : std::size_t(ldlt_->nnz());
  }

  /// x = K^{-1} b in the internal order with the current factors; b and x must not alias.
  bool internal_solve(const double* b, double* x);

  // r = b - K x in the internal order.
  void residual(const Vec& b, const Vec& x, Vec& r) const {
    matvec(x, r);
    r = b - r;
  }

  /// y = K x in the internal order: the upper-triangular CSC part (diagonal last in each column: rows
  /// are sorted and every diagonal entry is stored), then the eliminated blocks.
  void matvec(const Vec& x, Vec& y) const;

  KktOptions opt_;
  Index n_, m_, mi_, dim_ = 0;
  Index factorized_dim_ = 0;  ///< order of the matrix CHOLMOD factorises (S, or K)
  Index factorized_nnz_ = 0;  ///< its stored upper-triangle entries
  std::unique_ptr<CholmodLdlt> ldlt_;
  KktInfo info_;
  std::vector<int> internal_position_;  ///< unknown -> internal position
  detail::ValueMaps maps_;
  Vec base_diag_;  ///< diagonal of K as assembled (without delta_w, delta_c, eps_d)
  // iterative refinement, internal order
  Vec refine_rhs_, refine_solution_, refine_residual_, refine_candidate_;
  // control elimination
  detail::ControlElimination elimination_;
  Vec values_;  ///< [K restricted to the kept unknowns (CSC of S's pattern) | packed [K_b; C_b^T] per block]
  detail::FullFactorization full_;                   ///< the fallback (full_.ldlt null until it is analysed)
  std::unique_ptr<FallbackInputs> fallback_inputs_;  ///< until the fallback is analysed
  bool using_full_ = false;
  long num_full_factorizations_ = 0;
  Index failed_block_ = -1;
  bool factorized_ = false;
  long num_factorizations_ = 0;
  double last_refinement_residual_ = 0, first_residual_ = 0;
  int refinement_steps_ = 0;
};

}  // namespace solver
}  // namespace proxima

#include "proxima/solver/kkt.hxx"  // member function bodies

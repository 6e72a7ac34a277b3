// proxima/solver/kkt.hpp: the sparse symmetric KKT matrix of an interior-point SQP step, assembled
// through value maps computed once, factorised by CHOLMOD's simplicial LDL^T (after an optional dense
// elimination of control blocks) and solved with iterative refinement.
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
// Control elimination (KktOptions::eliminate_controls, on by default; applies when blocks are given,
// Nlp::control_blocks()). Order the unknowns as (u, r), u the union of the eliminated blocks u_1..u_B,
// r the rest (kept variables and all equality rows):
//
//   K = [ K_uu  K_ur ]      K_uu = blockdiag(K_1, ..., K_B),  K_b = (s_H H + J_g^T W J_g + Sigma_x)_{u_b u_b}
//       [ K_ru  K_rr ]                                               + delta_w I      (dense, p_b x p_b)
//
// Each K_b couples only with a small set N_b of kept unknowns (its neighbours: the state x_k through
// H_xu, the defect rows of interval k through -B_k, any other row touching u_b), so K_ur restricted to
// block b is a dense p_b x q_b block C_b. With the dense Cholesky factor K_b = L_b L_b^T and
// V_b = L_b^{-1} C_b (one left-looking Cholesky of the tall block [K_b; C_b^T] gives [L_b; V_b^T]),
// the Schur complement is
//
//   S = K_rr - sum_b P_b^T (V_b^T V_b) P_b          (P_b selects N_b; the update is dense on N_b x N_b)
//
// whose pattern (the kept part of K's pattern and the cliques N_b x N_b) is computed once; S is
// factorised by CHOLMOD (symbolic analysis once, one numeric LDL^T per factorisation). By Haynsworth's
// inertia additivity, inertia(K) = inertia(K_uu) + inertia(S); every K_b is required to be positive
// definite (its Cholesky factorisation succeeding), so inertia(K) = (sum p_b + n_+(S), n_-(S), n_0(S))
// and K has the SQP's required inertia (n, m_eq) iff S has (n - sum p_b, m_eq). A K_b that is not
// positive definite is reported (eliminated_block_indefinite()): the SQP then raises delta_w, as for a
// wrong inertia (this is sufficient, not necessary, for the inertia of K: K can have the right inertia
// with an indefinite K_b, in which case the full path would accept a smaller delta_w). Solve:
// forward t_b = L_b^{-1} b_{u_b}; S x_r = b_r - sum_b P_b^T V_b^T t_b; back x_{u_b} = L_b^{-T}(t_b - V_b P_b x_r).
// Iterative refinement uses the residual of K itself (all blocks), so the solution and multipliers
// are those of the full system. Blocks that couple with another eliminated block (through H or a
// condensed inequality row) are not eliminated (the first of two coupled blocks is); equality rows may
// touch any number of blocks.
//
// Orderings: the natural ordering is stage-wise when the NLP gives variable stages (the variables of
// stage k, then the equality rows whose leftmost variable is in stage k), banded for multiple shooting;
// AMD and METIS are computed by CHOLMOD. The chosen permutation is applied to the pattern of the
// factorised matrix (S, or K when nothing is eliminated) once, so the numeric factorisation and the
// solves run in CHOLMOD's natural order and allocate nothing.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <numeric>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "proxima/core/exception.hpp"
#include "proxima/core/fwd.hpp"
#include "proxima/solver/cholmod_ldlt.hpp"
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
  /// When an eliminated block is not positive definite, factorise all of K with CHOLMOD instead (its
  /// symbolic analysis is done at set-up too): the inertia and the step are then those of the full
  /// path. false: factorize() fails and eliminated_block_indefinite() is set (the SQP raises delta_w).
  bool full_factorization_fallback = true;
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
  double full_flops = 0;           ///< CHOLMOD's predicted flops for all of K (the fallback), if analysed
  double full_lnz = 0;             ///< nonzeros of that factor
};

class KktSystem {
 public:
  /// hess: lower triangle, n x n; jac_eq: m_eq x n; jac_ineq: m_ineq x n; stages: empty or one per
  /// variable. Builds the natural ordering, analyses the requested ordering(s), builds the permuted
  /// upper CSC pattern and all value maps, and runs the symbolic analysis. Nothing is eliminated.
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
  bool eliminates() const { return !eblocks_.empty(); }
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
  /// One product J_g(row, a) J_g(row, b) of the condensed inequalities (16 bytes: read in every
  /// assembly; the columns of a and b, needed at set-up only, are kept apart there).
  struct PairTerm {
    int k;       // value index
    int row;     // inequality row
    int ja, jb;  // value indices into J_g
  };
  /// An eliminated block: variables [var0, var0 + p), neighbours nb_pos_[nb0 .. nb0 + q) (positions
  /// in the factorised matrix). Its columns of K are stored as the lower trapezoid of the tall m x p
  /// matrix [K_b; C_b^T] (m = p + q), packed by columns (column j holds rows j..m-1: packed_size(m, p)
  /// values), at vals_[kf], and their partial Cholesky factor [L_b; V_b^T] in the same layout at
  /// fac_[ff] (with 1 / diag(L_b) on the diagonal once factorised); its unknowns are at internal
  /// positions [x0, x0 + p).
  struct EBlock {
    Index var0, p, q, m, nb0, kf, ff, x0, clique0;
  };
  using BlockMap = Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>>;
  /// Values of the packed lower trapezoid of an m x p matrix.
  static constexpr Index packed_size(Index m, Index p) { return p * m - p * (p - 1) / 2; }
  /// Offset of column j of a packed trapezoid, minus j: entry (i, j), i >= j, is at packed_col(m, j) + i.
  static constexpr Index packed_col(Index m, Index j) { return j * m - j * (j + 1) / 2; }
  /// Column j of the packed trapezoid at F, indexed by row (rows >= j only).
  static const double* column(const double* F, Index m, Index j) { return F + packed_col(m, j); }
  using ConstBlockMap = Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>;

  /// Left-looking Cholesky of the first p columns of the tall m x p matrix F (in place): F = [L; W]
  /// with L L^T the top p x p block and W = (bottom q x p block) L^{-T}. False if a pivot is not > 0.
  static bool partial_cholesky(BlockMap F);
  /// to[0..n) = from[0..n) (the columns of a block between its packed and unpacked layouts).
  static void copy_column(const double* from, double* to, Index n);
  static double short_dot(const double* a, const double* b, Index n);
  /// s[b] = sum_{r0 <= i < m} c[b][i] z_i for four row-indexed columns c[0..3].
  static void dot4(const double* const* c, Index r0, Index m, const double* z, double* s);
  /// z = [L^{-1} z_u; z_N - W L^{-1} z_u] for F = [L; W] (m x p packed trapezoid, the diagonal of L
  /// stored as its reciprocals): one forward pass.
  static void block_forward(const double* F, Index m, Index p, double* z);
  /// z_u = L^{-T} (z_u - W^T z_N) for F = [L; W]: one backward pass (z_N unchanged).
  static void block_backward(const double* F, Index m, Index p, double* z);
  /// y = [K z_u + C z_N; C^T z_u] for F = [K; C^T] holding K's lower triangle: one pass over F.
  static void block_multiply(const double* F, Index m, Index p, const double* z, double* y);

  /// The fallback: K (vals_ with the current diagonal) gathered into the full CSC and factorised.
  bool factorize_full();

  static double finite_norm(const Vec& r) {
    const double n = r.lpNorm<Eigen::Infinity>();
    return std::isfinite(n) ? n : std::numeric_limits<double>::infinity();
  }

  const double* kvalues() const { return eliminates() ? vals_.data() : ldlt_->values(); }
  double* kvalues() { return eliminates() ? vals_.data() : ldlt_->values(); }

  /// Orderings of the pattern `edges` restricted to the unknowns with pos >= 0 (natural positions pos,
  /// dim of them), the choice of KktOptions::ordering, the final positions fpos, the permuted upper CSC
  /// and CHOLMOD's symbolic analysis.
  void analyse(CholmodLdlt& ldlt, const std::vector<std::pair<Index, Index>>& edges, const std::vector<int>& pos,
               Index dim, std::vector<int>& fpos, std::vector<int>& colptr, std::vector<int>& rowind,
               OrderingInfo& natural, OrderingInfo& amd, OrderingInfo& metis, Ordering& chosen) const;

  void select_blocks(const SparsityPattern& hess, const std::vector<std::pair<Index, Index>>& pair_cols,
                     const std::vector<VariableBlock>& blocks, std::vector<int>& block_of);

  /// x = K^{-1} b in the internal order (factorised matrix first, then the eliminated unknowns) with
  /// the current factors; b and x must not alias.
  bool internal_solve(const double* b, double* x);

  // r = b - K x in the internal order.
  void residual(const Vec& b, const Vec& x, Vec& r) const {
    matvec(x, r);
    r = b - r;
  }

  /// y = K x in the internal order: the upper-triangular CSC part (diagonal last in each column: rows
  /// are sorted and every diagonal entry is stored), then the eliminated blocks.
  void matvec(const Vec& x, Vec& y) const;

  /// pairs_ and, for each, its columns (ca, cb) of J_g (ca <= cb) in pair_cols.
  void collect_pairs(const SparsityPattern& jg, std::vector<std::pair<Index, Index>>& pair_cols);

  /// Upper-triangular CSC (sorted, unique rows) of the entries (pos[a], pos[b]) for the unknown pairs
  /// of `edges` (unknowns with pos < 0 are skipped), plus every diagonal entry 0..dim-1.
  static void build_upper_pattern(const std::vector<std::pair<Index, Index>>& edges, const std::vector<int>& pos,
                                  Index dim, std::vector<int>& colptr, std::vector<int>& rowind);

  KktOptions opt_;
  Index n_, m_, mi_, dim_ = 0, dim_r_ = 0;
  std::unique_ptr<CholmodLdlt> ldlt_;
  KktInfo info_;
  std::vector<int> final_pos_;  // unknown -> internal position
  // -> value index in kvalues(); in hess_map_, jac_map_ and PairTerm::k, ~index marks a term that adds
  // to a value an earlier term of assemble() writes first
  std::vector<int> hess_map_, jac_map_, diag_map_;
  std::vector<char> diag_first_;  // the diagonal term is the first to write its value
  std::vector<PairTerm> pairs_;
  static_assert(sizeof(PairTerm) == 16, "PairTerm is read in every assembly: keep it small");
  Vec base_diag_, work_b_, work_x_, work_r_, work_d_;
  // control elimination
  std::vector<EBlock> eblocks_;
  std::vector<int> nb_pos_;      // neighbours' positions in the factorised matrix, block after block
  std::vector<int> clique_map_;  // CHOLMOD value index of each lower entry of each block's V^T V
  Vec vals_;                     // [K restricted to the kept unknowns (CSC of S's pattern) | packed [K_b; C_b^T] per block]
  Vec fac_;                      // packed [L_b; V_b^T] per block
  Eigen::MatrixXd schur_;        // q_max x q_max scratch for V_b^T V_b
  Eigen::MatrixXd block_;        // m_max x p_max scratch: a block unpacked for its dense Cholesky
  mutable Vec tmp_z_, tmp_y_;    // m_max scratch (also used by the const matvec)
  // the fallback: CHOLMOD's factor of all of K
  std::unique_ptr<CholmodLdlt> full_ldlt_;
  std::vector<int> full_map_;   // vals_ index of each entry of the full CSC
  std::vector<int> full_diag_;  // full CSC index of the diagonal of each primal unknown
  std::vector<int> int2full_;   // internal position -> position in the full factorisation
  Vec full_b_;
  bool using_full_ = false;
  long num_full_factorizations_ = 0;
  Index nnz_r_ = 0;
  Index failed_block_ = -1;
  Index eliminated_ = 0;
  bool factorized_ = false;
  long num_factorizations_ = 0;
  double last_refinement_residual_ = 0, first_residual_ = 0;
  int refinement_steps_ = 0;
};

}  // namespace solver
}  // namespace proxima

#include "proxima/solver/kkt.hxx"  // member function bodies

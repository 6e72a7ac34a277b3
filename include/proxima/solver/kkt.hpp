// proxima/solver/kkt.hpp: the sparse symmetric KKT matrix of an interior-point SQP step, assembled in
// CSC through value maps computed once, and solved by CHOLMOD's simplicial LDL^T with iterative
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
// Orderings: the natural ordering is stage-wise when the NLP gives variable stages (the variables of
// stage k, then the equality rows whose leftmost variable is in stage k), banded for multiple shooting;
// AMD and METIS are computed by CHOLMOD. The chosen permutation is applied to the pattern once, so the
// numeric factorisation and the solves run in CHOLMOD's natural order and allocate nothing.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <numeric>
#include <vector>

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
};

/// What the set-up measured: the analysed orderings and the chosen one.
struct KktInfo {
  Index dim = 0;        ///< n + m_eq
  Index nnz = 0;        ///< stored entries of the upper triangle of K
  Index pair_terms = 0; ///< products J_g(i,a) J_g(i,b) accumulated per assembly
  OrderingInfo natural, amd, metis;
  Ordering chosen = Ordering::Natural;
  double lnz = 0;    ///< nonzeros of L with the chosen ordering
  double flops = 0;  ///< predicted flops with the chosen ordering
};

class KktSystem {
 public:
  /// hess: lower triangle, n x n; jac_eq: m_eq x n; jac_ineq: m_ineq x n; stages: empty or one per
  /// variable. Builds the natural ordering, analyses the requested ordering(s), builds the permuted
  /// upper CSC pattern and all value maps, and runs the symbolic analysis.
  KktSystem(const SparsityPattern& hess, const SparsityPattern& jac_eq, const SparsityPattern& jac_ineq,
            const std::vector<Index>& stages, const KktOptions& options = KktOptions())
      : opt_(options), n_(hess.ncols), m_(jac_eq.nrows), mi_(jac_ineq.nrows) {
    hess.check("KktSystem: Hessian pattern", n_, n_, true);
    jac_eq.check("KktSystem: equality Jacobian pattern", m_, n_, false);
    jac_ineq.check("KktSystem: inequality Jacobian pattern", mi_, n_, false);
    PROXIMA_CHECK(stages.empty() || Index(stages.size()) == n_, DimensionError,
                  "KktSystem: stages has " << stages.size() << " entries, expected 0 or n = " << n_);
    PROXIMA_CHECK(n_ + m_ < Index(std::numeric_limits<int>::max()), DimensionError,
                  "KktSystem: dimension " << n_ + m_ << " exceeds CHOLMOD's int indices");
    PROXIMA_CHECK(opt_.static_reg_primal >= 0 && opt_.static_reg_dual >= 0 && opt_.pivot_floor >= 0, ValueError,
                  "KktOptions: static_reg_primal = " << opt_.static_reg_primal << ", static_reg_dual = "
                                                     << opt_.static_reg_dual << ", pivot_floor = "
                                                     << opt_.pivot_floor << "; expected >= 0");
    PROXIMA_CHECK(opt_.max_refinement_steps >= 0, ValueError,
                  "KktOptions::max_refinement_steps = " << opt_.max_refinement_steps << ", expected >= 0");
    dim_ = n_ + m_;
    // --- natural (stage-wise) ordering of the unknowns: u < n primal, u >= n equality row u - n ------
    std::vector<Index> key(static_cast<std::size_t>(dim_));
    {
      std::vector<Index> row_stage(std::size_t(m_), std::numeric_limits<Index>::max());
      if (!stages.empty()) {
        for (Index k = 0; k < jac_eq.nnz(); ++k) {
          Index& rs = row_stage[std::size_t(jac_eq.rows[std::size_t(k)])];
          rs = std::min(rs, stages[std::size_t(jac_eq.cols[std::size_t(k)])]);
        }
        Index smax = 0;
        for (Index s : stages) smax = std::max(smax, s);
        for (Index& rs : row_stage)
          if (rs == std::numeric_limits<Index>::max()) rs = smax;
      }
      for (Index u = 0; u < dim_; ++u) {
        const Index st = stages.empty() ? 0 : (u < n_ ? stages[std::size_t(u)] : row_stage[std::size_t(u - n_)]);
        key[std::size_t(u)] = 2 * st + (u < n_ ? 0 : 1);
      }
    }
    std::vector<Index> natural(static_cast<std::size_t>(dim_));
    std::iota(natural.begin(), natural.end(), Index(0));
    std::stable_sort(natural.begin(), natural.end(),
                     [&](Index a, Index b) { return key[std::size_t(a)] < key[std::size_t(b)]; });
    std::vector<int> pos(static_cast<std::size_t>(dim_));  // position of unknown u
    for (Index p = 0; p < dim_; ++p) pos[std::size_t(natural[std::size_t(p)])] = int(p);

    // --- the entries of K as unknown pairs ----------------------------------------------------------
    collect_pairs(jac_ineq);
    std::vector<int> colptr, rowind;
    build_upper_pattern(hess, jac_eq, pos, colptr, rowind);

    // --- orderings ------------------------------------------------------------------------------------
    ldlt_.reset(new CholmodLdlt());
    ldlt_->common().dbound = opt_.pivot_floor;
    std::vector<int> perm_nat, perm_amd, perm_metis;
    info_.dim = dim_;
    auto want = [&](Ordering o) { return opt_.ordering == o || opt_.ordering == Ordering::Best; };
    if (want(Ordering::Natural)) info_.natural = ldlt_->compute_ordering(dim_, colptr, rowind, Ordering::Natural, perm_nat);
    if (want(Ordering::Amd)) info_.amd = ldlt_->compute_ordering(dim_, colptr, rowind, Ordering::Amd, perm_amd);
    if (want(Ordering::Metis) && dim_ > 1)
      info_.metis = ldlt_->compute_ordering(dim_, colptr, rowind, Ordering::Metis, perm_metis);
    // Best: the fewest predicted flops, except that the natural (stage-wise, banded) ordering is kept
    // unless another predicts at least 5% fewer: at equal flops it factorises faster (memory locality;
    // see docs/benchmarks.md#solver).
    const OrderingInfo* best = nullptr;
    for (const OrderingInfo* oi : {&info_.natural, &info_.amd, &info_.metis})
      if (oi->available && (!best || oi->flops < best->flops)) best = oi;
    if (best && info_.natural.available && info_.natural.flops <= 1.05 * best->flops) best = &info_.natural;
    if (!best) {  // METIS requested on a 1x1 system, or CHOLMOD refused: fall back to natural
      info_.natural = ldlt_->compute_ordering(dim_, colptr, rowind, Ordering::Natural, perm_nat);
      best = &info_.natural;
    }
    info_.chosen = best->ordering;
    const std::vector<int>& perm =
        best->ordering == Ordering::Natural ? perm_nat : (best->ordering == Ordering::Amd ? perm_amd : perm_metis);
    // final position of unknown u: natural position p = pos[u], final q with perm[q] = p
    std::vector<int> inv(static_cast<std::size_t>(dim_));
    for (Index q = 0; q < dim_; ++q) inv[std::size_t(perm[std::size_t(q)])] = int(q);
    final_pos_.resize(std::size_t(dim_));
    for (Index u = 0; u < dim_; ++u) final_pos_[std::size_t(u)] = inv[std::size_t(pos[std::size_t(u)])];
    build_upper_pattern(hess, jac_eq, final_pos_, colptr, rowind);
    ldlt_->analyze(dim_, colptr, rowind);
    info_.nnz = ldlt_->nnz();
    info_.lnz = ldlt_->factor_nnz();
    info_.flops = ldlt_->predicted_flops();

    // --- value maps -------------------------------------------------------------------------------------
    auto locate = [&](Index ua, Index ub) -> int {
      int qa = final_pos_[std::size_t(ua)], qb = final_pos_[std::size_t(ub)];
      if (qa > qb) std::swap(qa, qb);  // upper: row qa <= col qb
      const int* first = rowind.data() + colptr[std::size_t(qb)];
      const int* last = rowind.data() + colptr[std::size_t(qb) + 1];
      const int* it = std::lower_bound(first, last, qa);
      return int(it - rowind.data());
    };
    hess_map_.resize(std::size_t(hess.nnz()));
    for (Index k = 0; k < hess.nnz(); ++k)
      hess_map_[std::size_t(k)] = locate(hess.rows[std::size_t(k)], hess.cols[std::size_t(k)]);
    jac_map_.resize(std::size_t(jac_eq.nnz()));
    for (Index k = 0; k < jac_eq.nnz(); ++k)
      jac_map_[std::size_t(k)] = locate(n_ + jac_eq.rows[std::size_t(k)], jac_eq.cols[std::size_t(k)]);
    diag_map_.resize(std::size_t(dim_));
    for (Index u = 0; u < dim_; ++u) diag_map_[std::size_t(u)] = locate(u, u);
    for (PairTerm& t : pairs_) t.k = locate(t.ca, t.cb);
    info_.pair_terms = Index(pairs_.size());
    base_diag_.setZero(dim_);
    work_b_.setZero(dim_);
    work_x_.setZero(dim_);
    work_r_.setZero(dim_);
    work_d_.setZero(dim_);
    // one numeric factorisation of diag(I, -I) now, so that CHOLMOD allocates the numeric factor and its
    // workspace here and never in an iteration
    assemble(nullptr, 0.0, nullptr, nullptr, nullptr, nullptr, nullptr);
    for (Index u = 0; u < dim_; ++u) base_diag_(u) = u < n_ ? 1.0 : -1.0;
    factorize(0.0, 0.0);
    num_factorizations_ = 0;
    factorized_ = false;
  }

  Index num_primal() const { return n_; }
  Index num_dual() const { return m_; }
  Index dim() const { return dim_; }
  const KktInfo& info() const { return info_; }
  const KktOptions& options() const { return opt_; }
  CholmodLdlt& ldlt() { return *ldlt_; }

  /// K_base = [hess_scale H + J_g^T diag(ineq_weight) J_g + diag(primal_diag), J_c^T; J_c, diag(dual_diag)].
  /// Any pointer may be null (that term is zero). No allocation.
  void assemble(const double* hess_values, double hess_scale, const double* jac_eq_values,
                const double* jac_ineq_values, const double* ineq_weight, const double* primal_diag,
                const double* dual_diag) {
    double* v = ldlt_->values();
    std::memset(v, 0, sizeof(double) * std::size_t(ldlt_->nnz()));
    if (hess_values)
      for (std::size_t k = 0; k < hess_map_.size(); ++k) v[hess_map_[k]] += hess_scale * hess_values[k];
    if (jac_eq_values)
      for (std::size_t k = 0; k < jac_map_.size(); ++k) v[jac_map_[k]] += jac_eq_values[k];
    if (jac_ineq_values && ineq_weight)
      for (const PairTerm& t : pairs_) v[t.k] += ineq_weight[t.row] * jac_ineq_values[t.ja] * jac_ineq_values[t.jb];
    if (primal_diag)
      for (Index u = 0; u < n_; ++u) v[diag_map_[std::size_t(u)]] += primal_diag[u];
    if (dual_diag)
      for (Index r = 0; r < m_; ++r) v[diag_map_[std::size_t(n_ + r)]] += dual_diag[r];
    for (Index u = 0; u < dim_; ++u) base_diag_(u) = v[diag_map_[std::size_t(u)]];
    factorized_ = false;
  }

  /// Factorises K = K_base + diag(delta_w I, -(delta_c + eps_d) I) (plus eps_p on the primal diagonal,
  /// and pivots floored at pivot_floor, both removed again by the refinement of solve()). Returns false
  /// if CHOLMOD failed; the inertia is then reported with every pivot zero.
  bool factorize(double delta_w, double delta_c) {
    double* v = ldlt_->values();
    for (Index u = 0; u < n_; ++u) v[diag_map_[std::size_t(u)]] = base_diag_(u) + delta_w + opt_.static_reg_primal;
    for (Index u = n_; u < dim_; ++u) v[diag_map_[std::size_t(u)]] = base_diag_(u) - delta_c - opt_.static_reg_dual;
    factorized_ = ldlt_->factorize();
    // A now holds K itself (without the static part): the refinement multiplies by it.
    for (Index u = 0; u < n_; ++u) v[diag_map_[std::size_t(u)]] = base_diag_(u) + delta_w;
    ++num_factorizations_;
    return factorized_;
  }

  Inertia inertia() const { return ldlt_->inertia(); }
  /// True when the factorised matrix has n positive and m_eq negative pivots.
  bool inertia_is_correct() const {
    const Inertia in = inertia();
    return factorized_ && in.zero == 0 && in.positive == n_ && in.negative == m_;
  }
  long num_factorizations() const { return num_factorizations_; }
  /// Refinement steps taken by the last solve, and its relative residual before refinement.
  int last_refinement_steps() const { return refinement_steps_; }
  double last_unrefined_residual() const { return first_residual_; }

  /// Solves K sol = rhs (unknowns ordered primal, then equality rows) with iterative refinement against
  /// K (with eps_d, without eps_p and the pivot floor). Returns ||rhs - K sol||_inf / ||rhs||_inf (0 for rhs = 0),
  /// or +inf when the solve failed. sol may not alias rhs. No allocation.
  double solve(const VecCRef& rhs, VecRef sol) {
    const double bnorm = rhs.lpNorm<Eigen::Infinity>();
    if (!factorized_ || !std::isfinite(bnorm)) {
      sol.setConstant(std::numeric_limits<double>::quiet_NaN());
      return std::numeric_limits<double>::infinity();
    }
    if (bnorm == 0) {
      sol.setZero();
      return 0;
    }
    for (Index u = 0; u < dim_; ++u) work_b_(final_pos_[std::size_t(u)]) = rhs(u);
    if (!ldlt_->solve(work_b_.data(), work_x_.data())) {
      sol.setConstant(std::numeric_limits<double>::quiet_NaN());
      return std::numeric_limits<double>::infinity();
    }
    residual(work_b_, work_x_, work_r_);
    double rnorm = finite_norm(work_r_);
    first_residual_ = rnorm / bnorm;
    refinement_steps_ = 0;
    for (int it = 0; it < opt_.max_refinement_steps && rnorm > opt_.refinement_tol * bnorm; ++it) {
      if (!ldlt_->solve(work_r_.data(), work_d_.data())) break;
      work_d_ += work_x_;  // candidate
      residual(work_b_, work_d_, work_r_);
      const double rnew = finite_norm(work_r_);
      if (!(rnew < rnorm)) break;  // no progress: keep the best iterate
      work_x_.swap(work_d_);
      ++refinement_steps_;
      const bool slow = rnew > 0.25 * rnorm;
      rnorm = rnew;
      if (slow) break;  // contraction too weak to be worth another solve
    }
    last_refinement_residual_ = rnorm / bnorm;
    for (Index u = 0; u < dim_; ++u) sol(u) = work_x_(final_pos_[std::size_t(u)]);
    return last_refinement_residual_;
  }

  /// y = K x (unknowns ordered primal, then equality rows), K as last factorised (with eps_d, without
  /// eps_p). No allocation.
  void multiply(const VecCRef& x, VecRef y) {
    for (Index u = 0; u < dim_; ++u) work_b_(final_pos_[std::size_t(u)]) = x(u);
    matvec(work_b_, work_r_);
    for (Index u = 0; u < dim_; ++u) y(u) = work_r_(final_pos_[std::size_t(u)]);
  }

  /// Dense copy of K (as last factorised, with eps_d, without eps_p), unknown order. For tests.
  Eigen::MatrixXd to_dense() const {
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(dim_, dim_);
    std::vector<int> unknown(static_cast<std::size_t>(dim_));
    for (Index u = 0; u < dim_; ++u) unknown[std::size_t(final_pos_[std::size_t(u)])] = int(u);
    const int* cp = ldlt_->colptr();
    const int* ri = ldlt_->rowind();
    const double* v = ldlt_->values();
    for (Index j = 0; j < dim_; ++j)
      for (int p = cp[j]; p < cp[j + 1]; ++p) {
        const int a = unknown[std::size_t(ri[p])], b = unknown[std::size_t(j)];
        K(a, b) = v[p];
        K(b, a) = v[p];
      }
    return K;
  }

 private:
  struct PairTerm {
    int k;       // CSC index
    int row;     // inequality row
    int ja, jb;  // value indices into J_g
    Index ca, cb;
  };

  static double finite_norm(const Vec& r) {
    const double n = r.lpNorm<Eigen::Infinity>();
    return std::isfinite(n) ? n : std::numeric_limits<double>::infinity();
  }

  // r = b - K x in the final (permuted) order.
  void residual(const Vec& b, const Vec& x, Vec& r) const {
    matvec(x, r);
    r = b - r;
  }

  // y = K x for the upper-triangular CSC storage; the diagonal is the last entry of each column (rows
  // are sorted and every diagonal entry is stored).
  void matvec(const Vec& x, Vec& y) const {
    const int* cp = ldlt_->colptr();
    const int* ri = ldlt_->rowind();
    const double* v = ldlt_->values();
    const double* xp = x.data();
    double* yp = y.data();
    for (Index j = 0; j < dim_; ++j) {
      const int last = cp[j + 1] - 1;
      const double xj = xp[j];
      double yj = v[last] * xj;
      for (int p = cp[j]; p < last; ++p) {
        const int i = ri[p];
        yj += v[p] * xp[i];
        yp[i] += v[p] * xj;
      }
      yp[j] = yj;  // later columns (rows j of columns > j) add to y_j afterwards
    }
  }

  void collect_pairs(const SparsityPattern& jg) {
    // nonzeros of each inequality row
    std::vector<std::vector<int>> row_entries(static_cast<std::size_t>(mi_));
    for (Index k = 0; k < jg.nnz(); ++k) row_entries[std::size_t(jg.rows[std::size_t(k)])].push_back(int(k));
    pairs_.clear();
    for (Index i = 0; i < mi_; ++i) {
      const auto& e = row_entries[std::size_t(i)];
      for (int a : e)
        for (int b : e) {
          const Index ca = jg.cols[std::size_t(a)], cb = jg.cols[std::size_t(b)];
          // one orientation per unordered pair of distinct columns; every (a, b) on a shared column
          if (ca < cb || ca == cb) pairs_.push_back(PairTerm{-1, int(i), a, b, ca, cb});
        }
    }
  }

  // Upper-triangular CSC (sorted, unique rows) of the pattern of K with unknown u at position pos[u].
  void build_upper_pattern(const SparsityPattern& hess, const SparsityPattern& jac,
                           const std::vector<int>& pos, std::vector<int>& colptr, std::vector<int>& rowind) const {
    std::vector<std::pair<int, int>> e;  // (col, row), row <= col
    e.reserve(std::size_t(hess.nnz() + jac.nnz() + dim_) + pairs_.size());
    auto add = [&](Index ua, Index ub) {
      int a = pos[std::size_t(ua)], b = pos[std::size_t(ub)];
      if (a > b) std::swap(a, b);
      e.emplace_back(b, a);
    };
    for (Index k = 0; k < hess.nnz(); ++k) add(hess.rows[std::size_t(k)], hess.cols[std::size_t(k)]);
    for (Index k = 0; k < jac.nnz(); ++k) add(n_ + jac.rows[std::size_t(k)], jac.cols[std::size_t(k)]);
    for (const PairTerm& t : pairs_) add(t.ca, t.cb);
    for (Index u = 0; u < dim_; ++u) add(u, u);
    std::sort(e.begin(), e.end());
    e.erase(std::unique(e.begin(), e.end()), e.end());
    colptr.assign(std::size_t(dim_) + 1, 0);
    rowind.resize(e.size());
    for (std::size_t k = 0; k < e.size(); ++k) {
      ++colptr[std::size_t(e[k].first) + 1];
      rowind[k] = e[k].second;
    }
    for (Index j = 0; j < dim_; ++j) colptr[std::size_t(j) + 1] += colptr[std::size_t(j)];
  }

  KktOptions opt_;
  Index n_, m_, mi_, dim_ = 0;
  std::unique_ptr<CholmodLdlt> ldlt_;
  KktInfo info_;
  std::vector<int> final_pos_;
  std::vector<int> hess_map_, jac_map_, diag_map_;
  std::vector<PairTerm> pairs_;
  Vec base_diag_, work_b_, work_x_, work_r_, work_d_;
  bool factorized_ = false;
  long num_factorizations_ = 0;
  double last_refinement_residual_ = 0, first_residual_ = 0;
  int refinement_steps_ = 0;
};

}  // namespace solver
}  // namespace proxima

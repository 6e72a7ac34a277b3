// proxima/solver/kkt.hxx: the bodies of KktSystem's member functions (the math is described in
// kkt.hpp, kkt_pattern.hpp, control_elimination.hpp and docs/solver.md). Included at the end of
// kkt.hpp; not to be included alone.
#pragma once

#include <algorithm>
#include <cstring>
#include <numeric>

#include "proxima/solver/kkt.hpp"

namespace proxima {
namespace solver {

// ---------------------------------------------------------------------------------------------------
// set-up: natural ordering, blocks to eliminate, patterns, orderings, symbolic analysis, value maps
// ---------------------------------------------------------------------------------------------------
inline KktSystem::KktSystem(const SparsityPattern& hess, const SparsityPattern& jac_eq,
                            const SparsityPattern& jac_ineq, const std::vector<Index>& stages,
                            const std::vector<VariableBlock>& blocks, const KktOptions& options)
    : opt_(options), n_(hess.ncols), m_(jac_eq.nrows), mi_(jac_ineq.nrows) {
  check_input(hess, jac_eq, jac_ineq, stages);
  dim_ = n_ + m_;
  std::vector<Index> natural = detail::natural_order(jac_eq, stages, n_, m_);
  // the entries of K as unknown pairs
  std::vector<detail::UnknownPair> pair_cols;  // columns of each PairTerm's two J_g entries
  detail::collect_pair_terms(jac_ineq, mi_, maps_.pairs, pair_cols);
  const detail::KktEntries entries{hess, jac_eq, pair_cols, n_};

  // --- blocks to eliminate and their neighbours ------------------------------------------------------
  std::vector<int> block_of(static_cast<std::size_t>(n_), -1);
  elimination_.select(hess, pair_cols, blocks, n_, opt_.eliminate_controls, block_of, info_.coupled_blocks);
  const Index B = Index(elimination_.blocks().size());
  auto blk = [&](Index u) { return u < n_ ? block_of[std::size_t(u)] : -1; };
  std::vector<std::vector<Index>> neighbours(static_cast<std::size_t>(B));
  // natural positions of the kept unknowns (the eliminated ones are dropped from the order)
  std::vector<int> pos(static_cast<std::size_t>(dim_), -1);
  factorized_dim_ = 0;
  for (Index p = 0; p < dim_; ++p) {
    const Index u = natural[std::size_t(p)];
    if (blk(u) < 0) pos[std::size_t(u)] = int(factorized_dim_++);
  }
  // pattern of the factorised matrix: the kept entries of K and the cliques N_b x N_b
  std::vector<int> cp_full, ri_full;  // K's upper pattern in unknown order: its entries once each
  if (B > 0) {
    std::vector<int> all(static_cast<std::size_t>(dim_));
    std::iota(all.begin(), all.end(), 0);
    detail::build_upper_pattern(entries, all, dim_, cp_full, ri_full);
    info_.nnz = Index(cp_full.back());
    detail::block_neighbours(cp_full, ri_full, blk, neighbours);
  }
  // the entries of S: K's entries between kept unknowns (once each), then each block's clique
  auto schur_entries = [&](auto&& f) {
    for (Index j = 0; j < dim_; ++j)
      if (blk(j) < 0)
        for (int q = cp_full[std::size_t(j)]; q < cp_full[std::size_t(j) + 1]; ++q)
          if (blk(ri_full[std::size_t(q)]) < 0) f(Index(ri_full[std::size_t(q)]), j);
    for (const auto& nb : neighbours)
      for (std::size_t j = 0; j < nb.size(); ++j)
        for (std::size_t i = j + 1; i < nb.size(); ++i) f(nb[i], nb[j]);
  };
  detail::OrderedPattern pattern;
  ldlt_.reset(new CholmodLdlt());
  info_.dim = dim_;
  const bool staged = !stages.empty();
  if (B > 0)
    detail::analyse_ordering(*ldlt_, schur_entries, pos, factorized_dim_, opt_.ordering, staged,
                             opt_.pivot_floor, pattern, info_.natural, info_.amd, info_.metis, info_.chosen);
  else
    detail::analyse_ordering(*ldlt_, entries, pos, factorized_dim_, opt_.ordering, staged, opt_.pivot_floor,
                             pattern, info_.natural, info_.amd, info_.metis, info_.chosen);
  factorized_nnz_ = ldlt_->nnz();
  if (B == 0) info_.nnz = factorized_nnz_;
  info_.lnz = ldlt_->factor_nnz();
  info_.flops = ldlt_->predicted_flops();
  info_.reduced_dim = factorized_dim_;
  info_.reduced_nnz = factorized_nnz_;

  // --- storage of the eliminated blocks, internal positions, value maps ----------------------------
  const Index value_count = elimination_.lay_out(neighbours, factorized_nnz_, factorized_dim_,
                                                 info_.dense_flops, info_.max_neighbours);
  info_.eliminated_blocks = B;
  info_.eliminated_variables = elimination_.eliminated_variables();
  internal_position_.resize(std::size_t(dim_));
  for (Index u = 0; u < dim_; ++u) {
    const int b = blk(u);
    const detail::EliminatedBlock* e = b < 0 ? nullptr : &elimination_.blocks()[std::size_t(b)];
    internal_position_[std::size_t(u)] =
        b < 0 ? pattern.position[std::size_t(u)] : int(e->position + (u - e->first_variable));
  }
  map_values(hess, jac_eq, pair_cols, pattern, block_of, neighbours);
  if (B > 0) {
    values_.setZero(value_count);
    elimination_.map_neighbours(neighbours, pattern);
  }
  if (B > 0 && opt_.full_factorization_fallback) {
    ri_full.shrink_to_fit();
    fallback_inputs_.reset(new FallbackInputs{std::move(cp_full), std::move(ri_full), std::move(natural),
                                              std::move(pattern), std::move(block_of), std::move(neighbours),
                                              staged});
  }
  maps_.mark_first_contributors(num_values());
  base_diag_.setZero(dim_);
  refine_rhs_.setZero(dim_);
  refine_solution_.setZero(dim_);
  refine_residual_.setZero(dim_);
  refine_candidate_.setZero(dim_);
  // one numeric factorisation of diag(I, -I) now, so that CHOLMOD allocates the numeric factor and its
  // workspace here and never in an iteration
  assemble(nullptr, 0.0, nullptr, nullptr, nullptr, nullptr, nullptr);
  for (Index u = 0; u < dim_; ++u) base_diag_(u) = u < n_ ? 1.0 : -1.0;
  factorize(0.0, 0.0);
  if (fallback_inputs_ && opt_.analyse_fallback_at_setup) {
    set_up_full_factorization();
    full_.factorize(values_.data(), n_, opt_.static_reg_primal);  // its numeric factor, allocated here
  }
  num_factorizations_ = 0;
  num_full_factorizations_ = 0;
  using_full_ = false;
  factorized_ = false;
}

inline void KktSystem::check_input(const SparsityPattern& hess, const SparsityPattern& jac_eq,
                                   const SparsityPattern& jac_ineq, const std::vector<Index>& stages) const {
  hess.check("KktSystem: Hessian pattern", n_, n_, true);
  jac_eq.check("KktSystem: equality Jacobian pattern", m_, n_, false);
  jac_ineq.check("KktSystem: inequality Jacobian pattern", mi_, n_, false);
  PROXIMA_CHECK(stages.empty() || Index(stages.size()) == n_ || Index(stages.size()) == n_ + m_,
                DimensionError,
                "KktSystem: stages has " << stages.size() << " entries, expected 0, n = " << n_
                                         << " or n + m_eq = " << n_ + m_);
  PROXIMA_CHECK(n_ + m_ < Index(std::numeric_limits<int>::max()), DimensionError,
                "KktSystem: dimension " << n_ + m_ << " exceeds CHOLMOD's int indices");
  PROXIMA_CHECK(opt_.static_reg_primal >= 0 && opt_.static_reg_dual >= 0 && opt_.pivot_floor >= 0, ValueError,
                "KktOptions: static_reg_primal = "
                    << opt_.static_reg_primal << ", static_reg_dual = " << opt_.static_reg_dual
                    << ", pivot_floor = " << opt_.pivot_floor << "; expected >= 0");
  PROXIMA_CHECK(opt_.max_refinement_steps >= 0, ValueError,
                "KktOptions::max_refinement_steps = " << opt_.max_refinement_steps << ", expected >= 0");
}

inline int KktSystem::value_index(Index a, Index b, const detail::OrderedPattern& pattern,
                                  const std::vector<int>& block_of,
                                  const std::vector<std::vector<Index>>& neighbours) const {
  auto blk = [&](Index u) { return u < n_ ? block_of[std::size_t(u)] : -1; };
  const int ba = blk(a), bb = blk(b);
  if (ba < 0 && bb < 0) return pattern.locate(a, b);
  const std::vector<detail::EliminatedBlock>& blocks = elimination_.blocks();
  if (ba >= 0 && bb >= 0) {  // same block (coupled blocks are never both eliminated)
    const detail::EliminatedBlock& e = blocks[std::size_t(ba)];
    Index i = a - e.first_variable, j = b - e.first_variable;
    if (i < j) std::swap(i, j);  // lower triangle
    return int(e.value_offset + detail::packed_col(e.m, j) + i);
  }
  const int bl = ba >= 0 ? ba : bb;
  const Index ue = ba >= 0 ? a : b, uk = ba >= 0 ? b : a;
  const detail::EliminatedBlock& e = blocks[std::size_t(bl)];
  const std::vector<Index>& nb = neighbours[std::size_t(bl)];
  const Index j = Index(std::lower_bound(nb.begin(), nb.end(), uk) - nb.begin());
  return int(e.value_offset + detail::packed_col(e.m, ue - e.first_variable) + e.p + j);  // row p + j: C_b^T
}

inline void KktSystem::map_values(const SparsityPattern& hess, const SparsityPattern& jac_eq,
                                  const std::vector<detail::UnknownPair>& pair_cols,
                                  const detail::OrderedPattern& pattern, const std::vector<int>& block_of,
                                  const std::vector<std::vector<Index>>& neighbours) {
  auto dest = [&](Index a, Index b) { return value_index(a, b, pattern, block_of, neighbours); };
  maps_.hessian.resize(std::size_t(hess.nnz()));
  for (Index k = 0; k < hess.nnz(); ++k)
    maps_.hessian[std::size_t(k)] = dest(hess.rows[std::size_t(k)], hess.cols[std::size_t(k)]);
  maps_.jacobian_eq.resize(std::size_t(jac_eq.nnz()));
  for (Index k = 0; k < jac_eq.nnz(); ++k)
    maps_.jacobian_eq[std::size_t(k)] = dest(n_ + jac_eq.rows[std::size_t(k)], jac_eq.cols[std::size_t(k)]);
  maps_.diagonal.resize(std::size_t(dim_));
  for (Index u = 0; u < dim_; ++u) maps_.diagonal[std::size_t(u)] = dest(u, u);
  for (std::size_t t = 0; t < maps_.pairs.size(); ++t)
    maps_.pairs[t].k = dest(pair_cols[t].first, pair_cols[t].second);
  info_.pair_terms = Index(maps_.pairs.size());
}

inline void KktSystem::set_up_full_factorization() {
  const std::unique_ptr<FallbackInputs> in = std::move(fallback_inputs_);
  const detail::CscEntries entries{in->colptr, in->rowind};
  const std::vector<Index>& natural = in->natural;
  const detail::OrderedPattern& pattern = in->pattern;
  const std::vector<int>& block_of = in->block_of;
  const std::vector<std::vector<Index>>& neighbours = in->neighbours;
  std::vector<int> natpos(static_cast<std::size_t>(dim_));
  for (Index p = 0; p < dim_; ++p) natpos[std::size_t(natural[std::size_t(p)])] = int(p);
  detail::OrderedPattern full;
  OrderingInfo nat, amd, metis;
  Ordering chosen;
  full_.ldlt.reset(new CholmodLdlt());
  detail::analyse_ordering(*full_.ldlt, entries, natpos, dim_, opt_.ordering, in->staged, opt_.pivot_floor,
                           full, nat, amd, metis, chosen);
  info_.full_flops = full_.ldlt->predicted_flops();
  info_.full_lnz = full_.ldlt->factor_nnz();
  const std::vector<int>& cpf = full.colptr;
  const std::vector<int>& rif = full.rowind;
  std::vector<Index> unk(static_cast<std::size_t>(dim_));
  for (Index u = 0; u < dim_; ++u) unk[std::size_t(full.position[std::size_t(u)])] = u;
  full_.value_map.resize(std::size_t(cpf.back()));
  for (Index j = 0; j < dim_; ++j)
    for (int q = cpf[std::size_t(j)]; q < cpf[std::size_t(j) + 1]; ++q)
      full_.value_map[std::size_t(q)] = value_index(unk[std::size_t(rif[std::size_t(q)])],
                                                    unk[std::size_t(j)], pattern, block_of, neighbours);
  full_.diagonal.resize(std::size_t(n_));
  for (Index u = 0; u < n_; ++u)
    full_.diagonal[std::size_t(u)] = cpf[std::size_t(full.position[std::size_t(u)]) + 1] - 1;
  full_.position.resize(std::size_t(dim_));
  for (Index u = 0; u < dim_; ++u)
    full_.position[std::size_t(internal_position_[std::size_t(u)])] = full.position[std::size_t(u)];
  full_.rhs.setZero(dim_);
}

// ---------------------------------------------------------------------------------------------------
// assembly and factorisation
// ---------------------------------------------------------------------------------------------------
inline void KktSystem::assemble(const double* hess_values, double hess_scale, const double* jac_eq_values,
                                const double* jac_ineq_values, const double* ineq_weight,
                                const double* primal_diag, const double* dual_diag) {
  double* v = kvalues();
  maps_.assemble(v, num_values(), n_, hess_values, hess_scale, jac_eq_values, jac_ineq_values, ineq_weight,
                 primal_diag, dual_diag);
  for (Index u = 0; u < dim_; ++u) base_diag_(u) = v[maps_.diagonal[std::size_t(u)]];
  factorized_ = false;
}

inline bool KktSystem::factorize(double delta_w, double delta_c) {
  double* v = kvalues();
  const std::vector<int>& diag = maps_.diagonal;
  failed_block_ = -1;
  ++num_factorizations_;
  if (!eliminates()) {
    for (Index u = 0; u < n_; ++u) v[diag[std::size_t(u)]] = base_diag_(u) + delta_w + opt_.static_reg_primal;
    for (Index u = n_; u < dim_; ++u)
      v[diag[std::size_t(u)]] = base_diag_(u) - delta_c - opt_.static_reg_dual;
    factorized_ = ldlt_->factorize();
    // A now holds K itself (without the static part): the refinement multiplies by it.
    for (Index u = 0; u < n_; ++u) v[diag[std::size_t(u)]] = base_diag_(u) + delta_w;
    return factorized_;
  }
  using_full_ = false;
  // K itself (with delta_w, delta_c and eps_d, without eps_p) in values_, for the refinement
  for (Index u = 0; u < n_; ++u) v[diag[std::size_t(u)]] = base_diag_(u) + delta_w;
  for (Index u = n_; u < dim_; ++u) v[diag[std::size_t(u)]] = base_diag_(u) - delta_c - opt_.static_reg_dual;
  // S = K_rr - sum_b P_b^T V_b^T V_b P_b in CHOLMOD's matrix
  double* a = ldlt_->values();
  std::memcpy(a, v, sizeof(double) * std::size_t(factorized_nnz_));
  const double eps_p = opt_.static_reg_primal;
  if (eps_p != 0)
    for (Index u = 0; u < n_; ++u)
      if (internal_position_[std::size_t(u)] < factorized_dim_) a[diag[std::size_t(u)]] += eps_p;
  failed_block_ = elimination_.factorize(v, eps_p, a, opt_.signed_block_pivot_tol);
  if (failed_block_ >= 0) {
    if (fallback_inputs_) set_up_full_factorization();  // the first time the fallback is needed
    if (full_.ldlt) {  // inertia of K not determined by S: factorise K itself
      using_full_ = true;
      ++num_full_factorizations_;
      factorized_ = full_.factorize(v, n_, eps_p);
      return factorized_;
    }
    factorized_ = false;
    return false;
  }
  factorized_ = ldlt_->factorize();
  return factorized_;
}

inline Inertia KktSystem::inertia() const {
  if (!eliminates()) return ldlt_->inertia();
  if (using_full_) return full_.ldlt->inertia();
  Inertia in;
  if (!factorized_) {
    in.zero = dim_;
    return in;
  }
  in = ldlt_->inertia();
  // Haynsworth: the eliminated blocks' pivots count by their signs
  in.positive += elimination_.eliminated_variables() - elimination_.negative_pivots();
  in.negative += elimination_.negative_pivots();
  return in;
}

// ---------------------------------------------------------------------------------------------------
// solves and products
// ---------------------------------------------------------------------------------------------------
inline bool KktSystem::internal_solve(const double* b, double* x) {
  if (!eliminates()) return ldlt_->solve(b, x);
  if (!factorized_) return false;
  if (using_full_) return full_.solve(b, x, dim_);
  std::memcpy(x, b, sizeof(double) * std::size_t(factorized_dim_));
  elimination_.forward(b, x);  // t_b = L_b^{-1} b_u (kept in x_u), x_r = b_r - sum_b P_b^T V_b^T t_b
  if (!ldlt_->solve(x, x)) return false;
  elimination_.backward(x);  // x_u = L_b^{-T} (t_b - V_b P_b x_r)
  return true;
}

inline void KktSystem::matvec(const Vec& x, Vec& y) const {
  const int* cp = ldlt_->colptr();
  const int* ri = ldlt_->rowind();
  const double* v = kvalues();
  const double* xp = x.data();
  double* yp = y.data();
  for (Index j = 0; j < factorized_dim_; ++j) {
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
  elimination_.multiply_add(v, xp, yp);
}

inline double KktSystem::solve(const VecCRef& rhs, VecRef sol) {
  // this solve's statistics, also when it returns early (failure: +inf residuals, rhs = 0: zero)
  refinement_steps_ = 0;
  first_residual_ = last_refinement_residual_ = std::numeric_limits<double>::infinity();
  const double bnorm = rhs.lpNorm<Eigen::Infinity>();
  if (!factorized_ || !std::isfinite(bnorm)) {
    sol.setConstant(std::numeric_limits<double>::quiet_NaN());
    return std::numeric_limits<double>::infinity();
  }
  if (bnorm == 0) {
    sol.setZero();
    first_residual_ = last_refinement_residual_ = 0;
    return 0;
  }
  for (Index u = 0; u < dim_; ++u) refine_rhs_(internal_position_[std::size_t(u)]) = rhs(u);
  if (!internal_solve(refine_rhs_.data(), refine_solution_.data())) {
    sol.setConstant(std::numeric_limits<double>::quiet_NaN());
    return std::numeric_limits<double>::infinity();
  }
  residual(refine_rhs_, refine_solution_, refine_residual_);
  double rnorm = finite_norm(refine_residual_);
  first_residual_ = rnorm / bnorm;
  for (int it = 0; it < opt_.max_refinement_steps && rnorm > opt_.refinement_tol * bnorm; ++it) {
    if (!internal_solve(refine_residual_.data(), refine_candidate_.data())) break;
    refine_candidate_ += refine_solution_;
    residual(refine_rhs_, refine_candidate_, refine_residual_);
    const double rnew = finite_norm(refine_residual_);
    if (!(rnew < rnorm)) break;  // no progress: keep the best iterate
    refine_solution_.swap(refine_candidate_);
    ++refinement_steps_;
    const bool slow = rnew > 0.25 * rnorm;
    rnorm = rnew;
    if (slow) break;  // contraction too weak to be worth another solve
  }
  last_refinement_residual_ = rnorm / bnorm;
  for (Index u = 0; u < dim_; ++u) sol(u) = refine_solution_(internal_position_[std::size_t(u)]);
  return last_refinement_residual_;
}

inline void KktSystem::multiply(const VecCRef& x, VecRef y) {
  for (Index u = 0; u < dim_; ++u) refine_rhs_(internal_position_[std::size_t(u)]) = x(u);
  matvec(refine_rhs_, refine_residual_);
  for (Index u = 0; u < dim_; ++u) y(u) = refine_residual_(internal_position_[std::size_t(u)]);
}

inline Eigen::MatrixXd KktSystem::to_dense() const {
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(dim_, dim_);
  std::vector<int> unknown(static_cast<std::size_t>(dim_));
  for (Index u = 0; u < dim_; ++u) unknown[std::size_t(internal_position_[std::size_t(u)])] = int(u);
  // the CSC part
  const int* cp = ldlt_->colptr();
  const int* ri = ldlt_->rowind();
  const double* v = kvalues();
  for (Index j = 0; j < factorized_dim_; ++j)
    for (int p = cp[j]; p < cp[j + 1]; ++p) {
      const int a = unknown[std::size_t(ri[p])], b = unknown[std::size_t(j)];
      K(a, b) = v[p];
      K(b, a) = v[p];
    }
  elimination_.add_to_dense(v, unknown, K);  // the eliminated blocks
  return K;
}

}  // namespace solver
}  // namespace proxima

// proxima/solver/kkt.hxx: the bodies of KktSystem's member functions (the math is described in
// kkt.hpp and docs/solver.md). Included at the end of kkt.hpp; not to be included alone.
#pragma once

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

  // --- the entries of K as unknown pairs ------------------------------------------------------------
  std::vector<std::pair<Index, Index>> pair_cols;  // columns of each PairTerm's two J_g entries
  collect_pairs(jac_ineq, pair_cols);
  std::vector<std::pair<Index, Index>> edges;
  edges.reserve(std::size_t(hess.nnz() + jac_eq.nnz()) + pairs_.size());
  for (Index k = 0; k < hess.nnz(); ++k) edges.emplace_back(hess.rows[std::size_t(k)], hess.cols[std::size_t(k)]);
  for (Index k = 0; k < jac_eq.nnz(); ++k)
    edges.emplace_back(n_ + jac_eq.rows[std::size_t(k)], jac_eq.cols[std::size_t(k)]);
  for (const auto& pc : pair_cols) edges.push_back(pc);

  // --- blocks to eliminate and their neighbours ------------------------------------------------------
  std::vector<int> block_of(static_cast<std::size_t>(n_), -1);
  select_blocks(hess, pair_cols, blocks, block_of);
  const Index B = Index(eblocks_.size());
  auto blk = [&](Index u) { return u < n_ ? block_of[std::size_t(u)] : -1; };
  std::vector<std::vector<Index>> nbrs(static_cast<std::size_t>(B));
  for (const auto& e : edges) {
    const int ba = blk(e.first), bb = blk(e.second);
    if (ba >= 0 && bb < 0) nbrs[std::size_t(ba)].push_back(e.second);
    if (bb >= 0 && ba < 0) nbrs[std::size_t(bb)].push_back(e.first);
  }
  for (auto& nb : nbrs) {
    std::sort(nb.begin(), nb.end());
    nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
  }
  // natural positions of the kept unknowns (the eliminated ones are dropped from the order)
  std::vector<int> pos(static_cast<std::size_t>(dim_), -1);
  dim_r_ = 0;
  for (Index p = 0; p < dim_; ++p) {
    const Index u = natural[std::size_t(p)];
    if (blk(u) < 0) pos[std::size_t(u)] = int(dim_r_++);
  }
  // pattern of the factorised matrix: the kept entries of K and the cliques N_b x N_b
  std::vector<std::pair<Index, Index>> sedges;
  if (B > 0) {
    std::vector<int> all(static_cast<std::size_t>(dim_));
    std::iota(all.begin(), all.end(), 0);
    std::vector<int> cp_full, ri_full;
    build_upper_pattern(edges, all, dim_, cp_full, ri_full);
    info_.nnz = Index(cp_full.back());
    for (const auto& e : edges)
      if (blk(e.first) < 0 && blk(e.second) < 0) sedges.push_back(e);
    for (const auto& nb : nbrs)
      for (std::size_t j = 0; j < nb.size(); ++j)
        for (std::size_t i = j + 1; i < nb.size(); ++i) sedges.emplace_back(nb[i], nb[j]);
  }
  const std::vector<std::pair<Index, Index>>& fedges = B > 0 ? sedges : edges;
  std::vector<int> colptr, rowind, fpos;
  ldlt_.reset(new CholmodLdlt());
  info_.dim = dim_;
  analyse(*ldlt_, fedges, pos, dim_r_, fpos, colptr, rowind, info_.natural, info_.amd, info_.metis, info_.chosen);
  nnz_r_ = ldlt_->nnz();
  if (B == 0) info_.nnz = nnz_r_;
  info_.lnz = ldlt_->factor_nnz();
  info_.flops = ldlt_->predicted_flops();
  info_.reduced_dim = dim_r_;
  info_.reduced_nnz = nnz_r_;

  // --- storage of the eliminated blocks -----------------------------------------------------------
  Index nv = nnz_r_, nf = 0, xo = dim_r_, nbo = 0, cl = 0, qmax = 0;
  for (Index b = 0; b < B; ++b) {
    EBlock& e = eblocks_[std::size_t(b)];
    e.q = Index(nbrs[std::size_t(b)].size());
    e.m = e.p + e.q;
    e.kf = nv;
    nv += packed_size(e.m, e.p);
    e.ff = nf;
    nf += packed_size(e.m, e.p);
    e.x0 = xo;
    xo += e.p;
    e.nb0 = nbo;
    nbo += e.q;
    e.clique0 = cl;
    cl += e.q * (e.q + 1) / 2;
    qmax = std::max(qmax, e.q);
    info_.dense_flops += double(e.p) * double(e.p) * double(e.p) / 3 + double(e.p) * double(e.p) * double(e.q) +
                         double(e.p) * double(e.q) * double(e.q);
  }
  info_.eliminated_blocks = B;
  info_.eliminated_variables = eliminated_;
  info_.max_neighbours = qmax;
  final_pos_.resize(std::size_t(dim_));
  for (Index u = 0; u < dim_; ++u) {
    const int b = blk(u);
    final_pos_[std::size_t(u)] =
        b < 0 ? fpos[std::size_t(u)] : int(eblocks_[std::size_t(b)].x0 + (u - eblocks_[std::size_t(b)].var0));
  }

  // --- value maps ---------------------------------------------------------------------------------------
  auto locate = [&](Index ua, Index ub) -> int {  // CSC index of kept unknowns (ua, ub)
    int qa = fpos[std::size_t(ua)], qb = fpos[std::size_t(ub)];
    if (qa > qb) std::swap(qa, qb);  // upper: row qa <= col qb
    const int* first = rowind.data() + colptr[std::size_t(qb)];
    const int* last = rowind.data() + colptr[std::size_t(qb) + 1];
    const int* it = std::lower_bound(first, last, qa);
    return int(it - rowind.data());
  };
  auto dest = [&](Index ua, Index ub) -> int {  // value index of the entry (ua, ub) of K
    const int ba = blk(ua), bb = blk(ub);
    if (ba < 0 && bb < 0) return locate(ua, ub);
    if (ba >= 0 && bb >= 0) {  // same block (coupled blocks are never both eliminated)
      const EBlock& e = eblocks_[std::size_t(ba)];
      Index i = ua - e.var0, j = ub - e.var0;
      if (i < j) std::swap(i, j);  // lower triangle
      return int(e.kf + packed_col(e.m, j) + i);
    }
    const int b = ba >= 0 ? ba : bb;
    const Index ue = ba >= 0 ? ua : ub, uk = ba >= 0 ? ub : ua;
    const EBlock& e = eblocks_[std::size_t(b)];
    const std::vector<Index>& nb = nbrs[std::size_t(b)];
    const Index j = Index(std::lower_bound(nb.begin(), nb.end(), uk) - nb.begin());
    return int(e.kf + packed_col(e.m, ue - e.var0) + e.p + j);  // row p + j of column ue: C_b^T
  };
  hess_map_.resize(std::size_t(hess.nnz()));
  for (Index k = 0; k < hess.nnz(); ++k) hess_map_[std::size_t(k)] = dest(hess.rows[std::size_t(k)], hess.cols[std::size_t(k)]);
  jac_map_.resize(std::size_t(jac_eq.nnz()));
  for (Index k = 0; k < jac_eq.nnz(); ++k)
    jac_map_[std::size_t(k)] = dest(n_ + jac_eq.rows[std::size_t(k)], jac_eq.cols[std::size_t(k)]);
  diag_map_.resize(std::size_t(dim_));
  for (Index u = 0; u < dim_; ++u) diag_map_[std::size_t(u)] = dest(u, u);
  for (std::size_t t = 0; t < pairs_.size(); ++t) pairs_[t].k = dest(pair_cols[t].first, pair_cols[t].second);
  info_.pair_terms = Index(pairs_.size());
  nb_pos_.resize(std::size_t(nbo));
  clique_map_.resize(std::size_t(cl));
  for (Index b = 0; b < B; ++b) {
    const EBlock& e = eblocks_[std::size_t(b)];
    const std::vector<Index>& nb = nbrs[std::size_t(b)];
    for (Index j = 0; j < e.q; ++j) nb_pos_[std::size_t(e.nb0 + j)] = fpos[std::size_t(nb[std::size_t(j)])];
    Index c = e.clique0;
    for (Index j = 0; j < e.q; ++j)
      for (Index i = j; i < e.q; ++i) clique_map_[std::size_t(c++)] = locate(nb[std::size_t(i)], nb[std::size_t(j)]);
  }
  if (B > 0 && opt_.full_factorization_fallback) {
    // the fallback's analysis of all of K, in the ordering the full path would use
    std::vector<int> natpos(static_cast<std::size_t>(dim_)), cpf, rif, fposf;
    for (Index p = 0; p < dim_; ++p) natpos[std::size_t(natural[std::size_t(p)])] = int(p);
    OrderingInfo nat, amd, metis;
    Ordering chosen;
    full_ldlt_.reset(new CholmodLdlt());
    analyse(*full_ldlt_, edges, natpos, dim_, fposf, cpf, rif, nat, amd, metis, chosen);
    info_.full_flops = full_ldlt_->predicted_flops();
    info_.full_lnz = full_ldlt_->factor_nnz();
    std::vector<Index> unk(static_cast<std::size_t>(dim_));
    for (Index u = 0; u < dim_; ++u) unk[std::size_t(fposf[std::size_t(u)])] = u;
    full_map_.resize(std::size_t(cpf.back()));
    for (Index j = 0; j < dim_; ++j)
      for (int q = cpf[std::size_t(j)]; q < cpf[std::size_t(j) + 1]; ++q)
        full_map_[std::size_t(q)] = dest(unk[std::size_t(rif[std::size_t(q)])], unk[std::size_t(j)]);
    full_diag_.resize(std::size_t(n_));
    for (Index u = 0; u < n_; ++u) full_diag_[std::size_t(u)] = cpf[std::size_t(fposf[std::size_t(u)]) + 1] - 1;
    int2full_.resize(std::size_t(dim_));
    for (Index u = 0; u < dim_; ++u) int2full_[std::size_t(final_pos_[std::size_t(u)])] = fposf[std::size_t(u)];
    full_b_.setZero(dim_);
  }
  if (B > 0) {
    vals_.setZero(nv);
    fac_.setZero(nf);
    schur_.setZero(qmax, qmax);
    Index mmax = 0, pmax = 0;
    for (const EBlock& e : eblocks_) {
      mmax = std::max(mmax, e.m);
      pmax = std::max(pmax, e.p);
    }
    block_.setZero(mmax, pmax);
    tmp_z_.setZero(mmax);
    tmp_y_.setZero(mmax);
  }
  // first contributor of each value (in the order of assemble(): H, J_c, pairs, diagonals): with
  // every term present it assigns and the others add, so that no memset is needed (values that no
  // term writes stay zero); the encoding ~index marks the adding entries
  {
    std::vector<char> written(eliminates() ? std::size_t(vals_.size()) : std::size_t(ldlt_->nnz()), 0);
    auto mark = [&](int& d) {
      if (written[std::size_t(d)]) {
        d = ~d;
      } else {
        written[std::size_t(d)] = 1;
      }
    };
    for (int& d : hess_map_) mark(d);
    for (int& d : jac_map_) mark(d);
    for (PairTerm& t : pairs_) mark(t.k);
    diag_first_.assign(std::size_t(dim_), 0);
    for (Index u = 0; u < dim_; ++u) {
      const int d = diag_map_[std::size_t(u)];
      diag_first_[std::size_t(u)] = !written[std::size_t(d)];
      written[std::size_t(d)] = 1;
    }
  }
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
  if (full_ldlt_) factorize_full();  // the fallback's numeric factor is allocated here too
  num_factorizations_ = 0;
  num_full_factorizations_ = 0;
  using_full_ = false;
  factorized_ = false;
}

inline void KktSystem::analyse(CholmodLdlt& ldlt, const std::vector<std::pair<Index, Index>>& edges,
                               const std::vector<int>& pos, Index dim, std::vector<int>& fpos,
                               std::vector<int>& colptr, std::vector<int>& rowind, OrderingInfo& natural,
                               OrderingInfo& amd, OrderingInfo& metis, Ordering& chosen) const {
  build_upper_pattern(edges, pos, dim, colptr, rowind);
  ldlt.common().dbound = opt_.pivot_floor;
  std::vector<int> perm_nat, perm_amd, perm_metis;
  auto want = [&](Ordering o) { return opt_.ordering == o || opt_.ordering == Ordering::Best; };
  if (want(Ordering::Natural)) natural = ldlt.compute_ordering(dim, colptr, rowind, Ordering::Natural, perm_nat);
  if (want(Ordering::Amd)) amd = ldlt.compute_ordering(dim, colptr, rowind, Ordering::Amd, perm_amd);
  if (want(Ordering::Metis) && dim > 1) metis = ldlt.compute_ordering(dim, colptr, rowind, Ordering::Metis, perm_metis);
  // Best: the fewest predicted flops, except that the natural (stage-wise, banded) ordering is kept
  // unless another predicts at least 5% fewer: at equal flops it factorises faster (memory locality;
  // see docs/benchmarks.md#solver).
  const OrderingInfo* best = nullptr;
  for (const OrderingInfo* oi : {&natural, &amd, &metis})
    if (oi->available && (!best || oi->flops < best->flops)) best = oi;
  if (best && natural.available && natural.flops <= 1.05 * best->flops) best = &natural;
  if (!best) {  // METIS requested on a 1x1 system, or CHOLMOD refused: fall back to natural
    natural = ldlt.compute_ordering(dim, colptr, rowind, Ordering::Natural, perm_nat);
    best = &natural;
  }
  chosen = best->ordering;
  const std::vector<int>& perm =
      best->ordering == Ordering::Natural ? perm_nat : (best->ordering == Ordering::Amd ? perm_amd : perm_metis);
  // position of unknown u in the factorised matrix: natural position p = pos[u], final q with
  // perm[q] = p (-1 for the unknowns it does not hold)
  std::vector<int> inv(static_cast<std::size_t>(dim));
  for (Index q = 0; q < dim; ++q) inv[std::size_t(perm[std::size_t(q)])] = int(q);
  fpos.assign(pos.size(), -1);
  for (std::size_t u = 0; u < pos.size(); ++u)
    if (pos[u] >= 0) fpos[u] = inv[std::size_t(pos[u])];
  build_upper_pattern(edges, fpos, dim, colptr, rowind);
  ldlt.analyze(dim, colptr, rowind);
}

inline void KktSystem::select_blocks(const SparsityPattern& hess,
                                     const std::vector<std::pair<Index, Index>>& pair_cols,
                                     const std::vector<VariableBlock>& blocks, std::vector<int>& block_of) {
  const Index G = Index(blocks.size());
  std::vector<int> given(static_cast<std::size_t>(n_), -1);
  for (Index b = 0; b < G; ++b) {
    const VariableBlock& vb = blocks[std::size_t(b)];
    PROXIMA_CHECK(vb.offset >= 0 && vb.size >= 0 && vb.offset + vb.size <= n_, DimensionError,
                  "KktSystem: control block " << b << " = [" << vb.offset << ", " << vb.offset + vb.size
                                              << ") is outside the n = " << n_ << " variables");
    for (Index i = vb.offset; i < vb.offset + vb.size; ++i) {
      PROXIMA_CHECK(given[std::size_t(i)] < 0, ValueError,
                    "KktSystem: control blocks " << given[std::size_t(i)] << " and " << b << " overlap at variable " << i);
      given[std::size_t(i)] = int(b);
    }
  }
  if (!opt_.eliminate_controls || G == 0) return;
  // couplings between given blocks through H and through condensed inequality rows
  std::vector<std::vector<int>> adj(static_cast<std::size_t>(G));
  auto couple = [&](Index a, Index c) {
    const int ga = given[std::size_t(a)], gc = given[std::size_t(c)];
    if (ga >= 0 && gc >= 0 && ga != gc) {
      adj[std::size_t(ga)].push_back(gc);
      adj[std::size_t(gc)].push_back(ga);
    }
  };
  for (Index k = 0; k < hess.nnz(); ++k) couple(hess.rows[std::size_t(k)], hess.cols[std::size_t(k)]);
  for (const auto& pc : pair_cols) couple(pc.first, pc.second);
  // first come, first eliminated; a block coupled with an eliminated one stays in the sparse system
  std::vector<int> accepted(static_cast<std::size_t>(G), -1);
  for (Index b = 0; b < G; ++b) {
    const VariableBlock& vb = blocks[std::size_t(b)];
    if (vb.size == 0) continue;
    bool free = true;
    for (int c : adj[std::size_t(b)])
      if (accepted[std::size_t(c)] >= 0) free = false;
    if (!free) {
      ++info_.coupled_blocks;
      continue;
    }
    accepted[std::size_t(b)] = int(eblocks_.size());
    EBlock e{};
    e.var0 = vb.offset;
    e.p = vb.size;
    eblocks_.push_back(e);
    eliminated_ += vb.size;
  }
  for (Index i = 0; i < n_; ++i) {
    const int g = given[std::size_t(i)];
    if (g >= 0 && accepted[std::size_t(g)] >= 0) block_of[std::size_t(i)] = accepted[std::size_t(g)];
  }
}

inline void KktSystem::collect_pairs(const SparsityPattern& jg, std::vector<std::pair<Index, Index>>& pair_cols) {
  // nonzeros of each inequality row
  std::vector<std::vector<int>> row_entries(static_cast<std::size_t>(mi_));
  for (Index k = 0; k < jg.nnz(); ++k) row_entries[std::size_t(jg.rows[std::size_t(k)])].push_back(int(k));
  pairs_.clear();
  pair_cols.clear();
  for (Index i = 0; i < mi_; ++i) {
    const auto& e = row_entries[std::size_t(i)];
    for (int a : e)
      for (int b : e) {
        const Index ca = jg.cols[std::size_t(a)], cb = jg.cols[std::size_t(b)];
        // one orientation per unordered pair of distinct columns; every (a, b) on a shared column
        if (ca < cb || ca == cb) {
          pairs_.push_back(PairTerm{-1, int(i), a, b});
          pair_cols.emplace_back(ca, cb);
        }
      }
  }
}

inline void KktSystem::build_upper_pattern(const std::vector<std::pair<Index, Index>>& edges,
                                           const std::vector<int>& pos, Index dim, std::vector<int>& colptr,
                                           std::vector<int>& rowind) {
  // bucketed by column (a counting sort: the set-up of a 500-stage KKT sorts over a million entries),
  // then each column's rows sorted and deduplicated in place; the diagonal is always present
  const std::size_t nd = std::size_t(dim);
  auto upper = [&](const std::pair<Index, Index>& ed, int& row, int& col) {
    int a = pos[std::size_t(ed.first)], b = pos[std::size_t(ed.second)];
    if (a < 0 || b < 0) return false;
    if (a > b) std::swap(a, b);
    row = a;
    col = b;
    return true;
  };
  colptr.assign(nd + 1, 0);
  int r = 0, c = 0;
  for (const auto& ed : edges)
    if (upper(ed, r, c)) ++colptr[std::size_t(c) + 1];
  for (std::size_t u = 0; u < nd; ++u) ++colptr[u + 1];
  for (std::size_t j = 0; j < nd; ++j) colptr[j + 1] += colptr[j];
  rowind.resize(std::size_t(colptr[nd]));
  std::vector<int> next(colptr.begin(), colptr.end() - 1);
  for (const auto& ed : edges)
    if (upper(ed, r, c)) rowind[std::size_t(next[std::size_t(c)]++)] = r;
  for (std::size_t u = 0; u < nd; ++u) rowind[std::size_t(next[u]++)] = int(u);
  std::size_t out = 0;
  for (std::size_t j = 0; j < nd; ++j) {
    const auto b = rowind.begin() + colptr[j], e = rowind.begin() + colptr[j + 1];
    std::sort(b, e);
    const auto last = std::unique(b, e);
    colptr[j] = int(out);
    for (auto it = b; it != last; ++it) rowind[out++] = *it;
  }
  colptr[nd] = int(out);
  rowind.resize(out);
}

// ---------------------------------------------------------------------------------------------------
// assembly and factorisation
// ---------------------------------------------------------------------------------------------------
inline void KktSystem::assemble(const double* hess_values, double hess_scale, const double* jac_eq_values,
                                const double* jac_ineq_values, const double* ineq_weight, const double* primal_diag,
                                const double* dual_diag) {
  double* v = kvalues();
  auto at = [](int d) { return d >= 0 ? d : ~d; };
  if (hess_values && jac_eq_values && jac_ineq_values && ineq_weight && primal_diag && dual_diag) {
    // every term present: first contributors assign (see the constructor), no memset
    for (std::size_t k = 0; k < hess_map_.size(); ++k) {
      const int d = hess_map_[k];
      const double x = hess_scale * hess_values[k];
      if (d >= 0)
        v[d] = x;
      else
        v[~d] += x;
    }
    for (std::size_t k = 0; k < jac_map_.size(); ++k) {
      const int d = jac_map_[k];
      if (d >= 0)
        v[d] = jac_eq_values[k];
      else
        v[~d] += jac_eq_values[k];
    }
    for (const PairTerm& t : pairs_) {
      const double x = ineq_weight[t.row] * jac_ineq_values[t.ja] * jac_ineq_values[t.jb];
      if (t.k >= 0)
        v[t.k] = x;
      else
        v[~t.k] += x;
    }
    for (Index u = 0; u < dim_; ++u) {
      const double x = u < n_ ? primal_diag[u] : dual_diag[u - n_];
      const int d = diag_map_[std::size_t(u)];
      if (diag_first_[std::size_t(u)])
        v[d] = x;
      else
        v[d] += x;
    }
  } else {
    const std::size_t nv = eliminates() ? std::size_t(vals_.size()) : std::size_t(ldlt_->nnz());
    std::memset(v, 0, sizeof(double) * nv);
    if (hess_values)
      for (std::size_t k = 0; k < hess_map_.size(); ++k) v[at(hess_map_[k])] += hess_scale * hess_values[k];
    if (jac_eq_values)
      for (std::size_t k = 0; k < jac_map_.size(); ++k) v[at(jac_map_[k])] += jac_eq_values[k];
    if (jac_ineq_values && ineq_weight)
      for (const PairTerm& t : pairs_)
        v[at(t.k)] += ineq_weight[t.row] * jac_ineq_values[t.ja] * jac_ineq_values[t.jb];
    if (primal_diag)
      for (Index u = 0; u < n_; ++u) v[diag_map_[std::size_t(u)]] += primal_diag[u];
    if (dual_diag)
      for (Index r = 0; r < m_; ++r) v[diag_map_[std::size_t(n_ + r)]] += dual_diag[r];
  }
  for (Index u = 0; u < dim_; ++u) base_diag_(u) = v[diag_map_[std::size_t(u)]];
  factorized_ = false;
}

inline bool KktSystem::factorize(double delta_w, double delta_c) {
  double* v = kvalues();
  failed_block_ = -1;
  ++num_factorizations_;
  if (!eliminates()) {
    for (Index u = 0; u < n_; ++u) v[diag_map_[std::size_t(u)]] = base_diag_(u) + delta_w + opt_.static_reg_primal;
    for (Index u = n_; u < dim_; ++u) v[diag_map_[std::size_t(u)]] = base_diag_(u) - delta_c - opt_.static_reg_dual;
    factorized_ = ldlt_->factorize();
    // A now holds K itself (without the static part): the refinement multiplies by it.
    for (Index u = 0; u < n_; ++u) v[diag_map_[std::size_t(u)]] = base_diag_(u) + delta_w;
    return factorized_;
  }
  using_full_ = false;
  // K itself (with delta_w, delta_c and eps_d, without eps_p) in vals_, for the refinement
  for (Index u = 0; u < n_; ++u) v[diag_map_[std::size_t(u)]] = base_diag_(u) + delta_w;
  for (Index u = n_; u < dim_; ++u) v[diag_map_[std::size_t(u)]] = base_diag_(u) - delta_c - opt_.static_reg_dual;
  // S = K_rr - sum_b P_b^T V_b^T V_b P_b in CHOLMOD's matrix
  double* a = ldlt_->values();
  std::memcpy(a, v, sizeof(double) * std::size_t(nnz_r_));
  const double eps_p = opt_.static_reg_primal;
  if (eps_p != 0)
    for (Index u = 0; u < n_; ++u)
      if (final_pos_[std::size_t(u)] < dim_r_) a[diag_map_[std::size_t(u)]] += eps_p;
  for (std::size_t b = 0; b < eblocks_.size(); ++b) {
    const EBlock& e = eblocks_[b];
    // unpacked into the m x p scratch (its upper triangle is never read), factorised there, packed back
    double* f = block_.data();
    const Index ld = block_.rows();
    const double* kb = vals_.data() + e.kf;
    for (Index j = 0; j < e.p; ++j) copy_column(kb + packed_col(e.m, j) + j, f + j * ld + j, e.m - j);
    if (eps_p != 0)
      for (Index j = 0; j < e.p; ++j) f[j * ld + j] += eps_p;
    if (!partial_cholesky(BlockMap(f, e.m, e.p, Eigen::OuterStride<>(ld)))) {
      failed_block_ = Index(b);
      if (full_ldlt_) {  // inertia of K not determined by S: factorise K itself
        using_full_ = true;
        ++num_full_factorizations_;
        factorized_ = factorize_full();
        return factorized_;
      }
      factorized_ = false;
      return false;
    }
    const ConstBlockMap W(f + e.p, e.q, e.p, Eigen::OuterStride<>(ld));  // V_b^T
    auto S = schur_.topLeftCorner(e.q, e.q);
    // the full q x q product although only its lower triangle is scattered: Eigen's lower-triangle
    // product (triangularView<Lower>() = W W^T) was measured and rejected (q = 18, p = 24, -march=native:
    // 329 vs 338 us for 500 blocks in isolation, but BM_KktCondensedFactorize/500/0 median CPU time
    // 2.41 vs 2.34 ms over 40 interleaved repetitions: its diagonal blocks go through a temporary)
    S.noalias() = W * W.transpose();
    double* fb = fac_.data() + e.ff;
    for (Index j = 0; j < e.p; ++j) {
      f[j * ld + j] = 1.0 / f[j * ld + j];  // for the solves
      copy_column(f + j * ld + j, fb + packed_col(e.m, j) + j, e.m - j);
    }
    const int* cm = clique_map_.data() + e.clique0;
    for (Index j = 0; j < e.q; ++j)
      for (Index i = j; i < e.q; ++i) a[*cm++] -= S(i, j);
  }
  factorized_ = ldlt_->factorize();
  return factorized_;
}

inline bool KktSystem::factorize_full() {
  double* a = full_ldlt_->values();
  const double* v = vals_.data();
  for (std::size_t k = 0; k < full_map_.size(); ++k) a[k] = v[full_map_[k]];
  if (opt_.static_reg_primal != 0)
    for (Index u = 0; u < n_; ++u) a[full_diag_[std::size_t(u)]] += opt_.static_reg_primal;
  return full_ldlt_->factorize();
}

inline void KktSystem::copy_column(const double* from, double* to, Index n) {
  // inline and vectorised: a call to memcpy per column of a block cost more than the copy
  using V8 = Eigen::Matrix<double, 8, 1>;
  Index i = 0;
  for (; i + 8 <= n; i += 8) Eigen::Map<V8>(to + i) = Eigen::Map<const V8>(from + i);
  for (; i < n; ++i) to[i] = from[i];
}

inline bool KktSystem::partial_cholesky(BlockMap F) {
  const Index m = F.rows(), p = F.cols();
  for (Index j = 0; j < p; ++j) {
    if (j > 0) F.col(j).tail(m - j).noalias() -= F.block(j, 0, m - j, j) * F.row(j).head(j).transpose();
    const double d = F(j, j);
    if (!(d > 0) || !std::isfinite(d)) return false;
    const double s = std::sqrt(d);
    F(j, j) = s;
    F.col(j).tail(m - j - 1) /= s;
  }
  return true;
}

// Dot products over the short columns of the blocks, with Eigen fixed-size 8-vectors as accumulators
// (one AVX-512 register, two AVX2 or four SSE2 ones): a plain loop is not vectorised (reassociation).
inline double KktSystem::short_dot(const double* a, const double* b, Index n) {
  using V8 = Eigen::Matrix<double, 8, 1>;
  using M8 = Eigen::Map<const V8>;
  V8 acc = V8::Zero();
  Index i = 0;
  for (; i + 8 <= n; i += 8) acc += M8(a + i).cwiseProduct(M8(b + i));
  double s = acc.sum();
  for (; i < n; ++i) s += a[i] * b[i];
  return s;
}

inline void KktSystem::dot4(const double* const* c, Index r0, Index m, const double* z, double* s) {
  // s[b] = sum_{r0 <= i < m} c[b][i] z[i], b = 0..3, sharing the loads of z
  using V8 = Eigen::Matrix<double, 8, 1>;
  using M8 = Eigen::Map<const V8>;
  const double *c0 = c[0] + r0, *c1 = c[1] + r0, *c2 = c[2] + r0, *c3 = c[3] + r0;
  const double* zz = z + r0;
  const Index n = m - r0;
  V8 a0 = V8::Zero(), a1 = V8::Zero(), a2 = V8::Zero(), a3 = V8::Zero();
  Index i = 0;
  for (; i + 8 <= n; i += 8) {
    const V8 zk = M8(zz + i);
    a0 += M8(c0 + i).cwiseProduct(zk);
    a1 += M8(c1 + i).cwiseProduct(zk);
    a2 += M8(c2 + i).cwiseProduct(zk);
    a3 += M8(c3 + i).cwiseProduct(zk);
  }
  double t0 = a0.sum(), t1 = a1.sum(), t2 = a2.sum(), t3 = a3.sum();
  for (; i < n; ++i) {
    t0 += c0[i] * zz[i];
    t1 += c1[i] * zz[i];
    t2 += c2[i] * zz[i];
    t3 += c3[i] * zz[i];
  }
  s[0] = t0;
  s[1] = t1;
  s[2] = t2;
  s[3] = t3;
}

inline void KktSystem::block_forward(const double* F, Index m, Index p, double* z) {
  // columns four at a time: the 4 x 4 triangle, then one pass over the rows below it
  Index j = 0;
  for (; j + 4 <= p; j += 4) {
    const double *c0 = column(F, m, j), *c1 = column(F, m, j + 1), *c2 = column(F, m, j + 2),
                 *c3 = column(F, m, j + 3);
    const double z0 = z[j] * c0[j];  // the diagonal holds 1 / L_jj
    const double z1 = (z[j + 1] - z0 * c0[j + 1]) * c1[j + 1];
    const double z2 = (z[j + 2] - z0 * c0[j + 2] - z1 * c1[j + 2]) * c2[j + 2];
    const double z3 = (z[j + 3] - z0 * c0[j + 3] - z1 * c1[j + 3] - z2 * c2[j + 3]) * c3[j + 3];
    z[j] = z0;
    z[j + 1] = z1;
    z[j + 2] = z2;
    z[j + 3] = z3;
    for (Index i = j + 4; i < m; ++i) z[i] -= (z0 * c0[i] + z1 * c1[i]) + (z2 * c2[i] + z3 * c3[i]);
  }
  for (; j < p; ++j) {
    const double* c = column(F, m, j);
    const double zj = z[j] * c[j];
    z[j] = zj;
    for (Index i = j + 1; i < m; ++i) z[i] -= zj * c[i];
  }
}

inline void KktSystem::block_backward(const double* F, Index m, Index p, double* z) {
  // the last p % 4 columns one by one, then four at a time: the dots with the rows below the 4 x 4
  // triangle in one pass, then the triangle
  const Index r = p % 4;
  for (Index j = p - 1; j >= p - r; --j) {
    const double* c = column(F, m, j);
    z[j] = (z[j] - short_dot(c + j + 1, z + j + 1, m - j - 1)) * c[j];
  }
  for (Index j = p - r - 4; j >= 0; j -= 4) {
    const double* c[4] = {column(F, m, j), column(F, m, j + 1), column(F, m, j + 2), column(F, m, j + 3)};
    const double *c0 = c[0], *c1 = c[1], *c2 = c[2], *c3 = c[3];
    double s[4];
    dot4(c, j + 4, m, z, s);
    const double z3 = (z[j + 3] - s[3]) * c3[j + 3];
    const double z2 = (z[j + 2] - s[2] - c2[j + 3] * z3) * c2[j + 2];
    const double z1 = (z[j + 1] - s[1] - c1[j + 2] * z2 - c1[j + 3] * z3) * c1[j + 1];
    const double z0 = (z[j] - s[0] - c0[j + 1] * z1 - c0[j + 2] * z2 - c0[j + 3] * z3) * c0[j];
    z[j] = z0;
    z[j + 1] = z1;
    z[j + 2] = z2;
    z[j + 3] = z3;
  }
}

inline void KktSystem::block_multiply(const double* F, Index m, Index p, const double* z, double* y) {
  std::fill(y, y + m, 0.0);
  Index j = 0;
  for (; j + 4 <= p; j += 4) {
    const double* c[4] = {column(F, m, j), column(F, m, j + 1), column(F, m, j + 2), column(F, m, j + 3)};
    const double *c0 = c[0], *c1 = c[1], *c2 = c[2], *c3 = c[3];
    const double z0 = z[j], z1 = z[j + 1], z2 = z[j + 2], z3 = z[j + 3];
    // the symmetric 4 x 4 diagonal block (lower triangle stored)
    y[j] += c0[j] * z0 + c0[j + 1] * z1 + c0[j + 2] * z2 + c0[j + 3] * z3;
    y[j + 1] += c0[j + 1] * z0 + c1[j + 1] * z1 + c1[j + 2] * z2 + c1[j + 3] * z3;
    y[j + 2] += c0[j + 2] * z0 + c1[j + 2] * z1 + c2[j + 2] * z2 + c2[j + 3] * z3;
    y[j + 3] += c0[j + 3] * z0 + c1[j + 3] * z1 + c2[j + 3] * z2 + c3[j + 3] * z3;
    // the rows below: y_i += K_i,J z_J (one pass) and y_J += K_J,i z_i (four dots)
    double s[4];
    dot4(c, j + 4, m, z, s);
    y[j] += s[0];
    y[j + 1] += s[1];
    y[j + 2] += s[2];
    y[j + 3] += s[3];
    for (Index i = j + 4; i < m; ++i) y[i] += (z0 * c0[i] + z1 * c1[i]) + (z2 * c2[i] + z3 * c3[i]);
  }
  for (; j < p; ++j) {
    const double* c = column(F, m, j);
    const double zj = z[j];
    y[j] += c[j] * zj + short_dot(c + j + 1, z + j + 1, m - j - 1);
    for (Index i = j + 1; i < m; ++i) y[i] += zj * c[i];
  }
}

inline Inertia KktSystem::inertia() const {
  if (!eliminates()) return ldlt_->inertia();
  if (using_full_) return full_ldlt_->inertia();
  Inertia in;
  if (!factorized_) {
    in.zero = dim_;
    return in;
  }
  in = ldlt_->inertia();
  in.positive += eliminated_;  // Haynsworth: every eliminated block is positive definite
  return in;
}

// ---------------------------------------------------------------------------------------------------
// solves and products
// ---------------------------------------------------------------------------------------------------
inline bool KktSystem::internal_solve(const double* b, double* x) {
  if (!eliminates()) return ldlt_->solve(b, x);
  if (!factorized_) return false;
  if (using_full_) {
    double* t = full_b_.data();
    for (Index i = 0; i < dim_; ++i) t[int2full_[std::size_t(i)]] = b[i];
    if (!full_ldlt_->solve(t, t)) return false;
    for (Index i = 0; i < dim_; ++i) x[i] = t[int2full_[std::size_t(i)]];
    return true;
  }
  std::memcpy(x, b, sizeof(double) * std::size_t(dim_r_));
  double* z = tmp_z_.data();
  // forward: t_b = L_b^{-1} b_u (kept in x_u), x_r = b_r - sum_b P_b^T V_b^T t_b
  for (const EBlock& e : eblocks_) {
    std::memcpy(z, b + e.x0, sizeof(double) * std::size_t(e.p));
    std::fill(z + e.p, z + e.m, 0.0);
    block_forward(fac_.data() + e.ff, e.m, e.p, z);
    std::memcpy(x + e.x0, z, sizeof(double) * std::size_t(e.p));
    const int* nb = nb_pos_.data() + e.nb0;
    for (Index j = 0; j < e.q; ++j) x[nb[j]] += z[e.p + j];
  }
  if (!ldlt_->solve(x, x)) return false;
  // back: x_u = L_b^{-T} (t_b - V_b P_b x_r)
  for (const EBlock& e : eblocks_) {
    std::memcpy(z, x + e.x0, sizeof(double) * std::size_t(e.p));
    const int* nb = nb_pos_.data() + e.nb0;
    for (Index j = 0; j < e.q; ++j) z[e.p + j] = x[nb[j]];
    block_backward(fac_.data() + e.ff, e.m, e.p, z);
    std::memcpy(x + e.x0, z, sizeof(double) * std::size_t(e.p));
  }
  return true;
}

inline void KktSystem::matvec(const Vec& x, Vec& y) const {
  const int* cp = ldlt_->colptr();
  const int* ri = ldlt_->rowind();
  const double* v = kvalues();
  const double* xp = x.data();
  double* yp = y.data();
  for (Index j = 0; j < dim_r_; ++j) {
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
  double* z = tmp_z_.data();
  double* w = tmp_y_.data();
  for (const EBlock& e : eblocks_) {
    const int* nb = nb_pos_.data() + e.nb0;
    std::memcpy(z, xp + e.x0, sizeof(double) * std::size_t(e.p));
    for (Index j = 0; j < e.q; ++j) z[e.p + j] = xp[nb[j]];
    block_multiply(vals_.data() + e.kf, e.m, e.p, z, w);
    std::memcpy(yp + e.x0, w, sizeof(double) * std::size_t(e.p));
    for (Index j = 0; j < e.q; ++j) yp[nb[j]] += w[e.p + j];
  }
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
  for (Index u = 0; u < dim_; ++u) work_b_(final_pos_[std::size_t(u)]) = rhs(u);
  if (!internal_solve(work_b_.data(), work_x_.data())) {
    sol.setConstant(std::numeric_limits<double>::quiet_NaN());
    return std::numeric_limits<double>::infinity();
  }
  residual(work_b_, work_x_, work_r_);
  double rnorm = finite_norm(work_r_);
  first_residual_ = rnorm / bnorm;
  for (int it = 0; it < opt_.max_refinement_steps && rnorm > opt_.refinement_tol * bnorm; ++it) {
    if (!internal_solve(work_r_.data(), work_d_.data())) break;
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

inline void KktSystem::multiply(const VecCRef& x, VecRef y) {
  for (Index u = 0; u < dim_; ++u) work_b_(final_pos_[std::size_t(u)]) = x(u);
  matvec(work_b_, work_r_);
  for (Index u = 0; u < dim_; ++u) y(u) = work_r_(final_pos_[std::size_t(u)]);
}

inline Eigen::MatrixXd KktSystem::to_dense() const {
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(dim_, dim_);
  std::vector<int> unknown(static_cast<std::size_t>(dim_));
  for (Index u = 0; u < dim_; ++u) unknown[std::size_t(final_pos_[std::size_t(u)])] = int(u);
  // the CSC part
  const int* cp = ldlt_->colptr();
  const int* ri = ldlt_->rowind();
  const double* v = kvalues();
  for (Index j = 0; j < dim_r_; ++j)
    for (int p = cp[j]; p < cp[j + 1]; ++p) {
      const int a = unknown[std::size_t(ri[p])], b = unknown[std::size_t(j)];
      K(a, b) = v[p];
      K(b, a) = v[p];
    }
  // the eliminated blocks
  for (const EBlock& e : eblocks_) {
    for (Index j = 0; j < e.p; ++j)
      for (Index i = j; i < e.p; ++i) {
        const double kij = vals_(e.kf + packed_col(e.m, j) + i);
        K(e.var0 + i, e.var0 + j) = kij;
        K(e.var0 + j, e.var0 + i) = kij;
      }
    for (Index j = 0; j < e.q; ++j) {
      const int u = unknown[std::size_t(nb_pos_[std::size_t(e.nb0 + j)])];
      for (Index i = 0; i < e.p; ++i) {
        const double c = vals_(e.kf + packed_col(e.m, i) + e.p + j);
        K(e.var0 + i, u) = c;
        K(u, e.var0 + i) = c;
      }
    }
  }
  return K;
}

}  // namespace solver
}  // namespace proxima

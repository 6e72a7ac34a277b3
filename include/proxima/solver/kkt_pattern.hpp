// proxima/solver/kkt_pattern.hpp: the fixed pattern of the KKT matrix K (kkt.hpp) and the value maps
// through which it is assembled, all computed once.
//
// The unknowns of K are u < n (primal variables) and u = n + r (equality row r). Its entries, as
// pairs of unknowns, are those of the Hessian H, of J_c, and one per product J_g(i,a) J_g(i,b) of two
// entries in a row i of the condensed inequalities (a pair term):
//
//   K(a, b) += w_i J_g(i,a) J_g(i,b)    for every inequality row i and entries a, b of that row.
//
// Natural ordering: stage-wise when the NLP gives variable stages (the variables of stage k, then the
// equality rows whose leftmost variable is in stage k), banded for multiple shooting. AMD and METIS
// are computed by CHOLMOD; Ordering::Best keeps the natural ordering unless another predicts at least
// 5% fewer flops. With stages, Best compares the natural ordering with AMD only: on a chain of stages
// nested dissection cannot beat the band (METIS predicted 3x the band's flops on the reduced KKT of
// every stairs OCP, 1.8x on the solver benchmark's full KKT, docs/solver.md), and it was the largest
// cost of the set-up. The chosen permutation is applied to the pattern once: the upper-triangular CSC
// (rows sorted, every diagonal entry stored) is built in the final order, so that CHOLMOD factorises
// and the solves run in its natural order and allocate nothing.
//
// Value maps: one value index per Hessian triplet, per J_c triplet, per pair term and per diagonal
// entry. The assembly (ValueMaps::assemble) writes every term through them; the first term to reach a
// value assigns it and the others add (~index marks an adding term), so that no memset is needed.
#pragma once

#include <algorithm>
#include <cstring>
#include <limits>
#include <numeric>
#include <utility>
#include <vector>

#include "proxima/core/fwd.hpp"
#include "proxima/solver/cholmod_ldlt.hpp"
#include "proxima/solver/nlp.hpp"

namespace proxima {
namespace solver {
namespace detail {

/// An entry of K as the pair of its unknowns (row, column in either order).
using UnknownPair = std::pair<Index, Index>;

/// One product J_g(row, a) J_g(row, b) of the condensed inequalities (16 bytes: read in every
/// assembly; the columns of a and b, needed at set-up only, are kept apart there).
struct PairTerm {
  int k;       // value index
  int row;     // inequality row
  int ja, jb;  // value indices into J_g
};
static_assert(sizeof(PairTerm) == 16, "PairTerm is read in every assembly: keep it small");

/// The natural (stage-wise) order of the n + m_eq unknowns: natural[p] is the unknown at position p.
/// stages: empty, one per variable (an equality row then belongs to the stage of its leftmost
/// variable), or one per variable and then one per equality row (Nlp::equality_row_stages).
inline std::vector<Index> natural_order(const SparsityPattern& jac_eq, const std::vector<Index>& stages,
                                        Index n, Index m) {
  const Index dim = n + m;
  std::vector<Index> key(static_cast<std::size_t>(dim));
  std::vector<Index> row_stage(std::size_t(m), std::numeric_limits<Index>::max());
  if (Index(stages.size()) == n + m && m > 0) {
    std::copy(stages.begin() + n, stages.end(), row_stage.begin());
  } else if (!stages.empty()) {
    for (Index k = 0; k < jac_eq.nnz(); ++k) {
      Index& rs = row_stage[std::size_t(jac_eq.rows[std::size_t(k)])];
      rs = std::min(rs, stages[std::size_t(jac_eq.cols[std::size_t(k)])]);
    }
    Index smax = 0;
    for (Index s : stages) smax = std::max(smax, s);
    for (Index& rs : row_stage)
      if (rs == std::numeric_limits<Index>::max()) rs = smax;
  }
  for (Index u = 0; u < dim; ++u) {
    const Index st = stages.empty() ? 0 : (u < n ? stages[std::size_t(u)] : row_stage[std::size_t(u - n)]);
    key[std::size_t(u)] = 2 * st + (u < n ? 0 : 1);
  }
  std::vector<Index> natural(static_cast<std::size_t>(dim));
  std::iota(natural.begin(), natural.end(), Index(0));
  std::stable_sort(natural.begin(), natural.end(),
                   [&](Index a, Index b) { return key[std::size_t(a)] < key[std::size_t(b)]; });
  return natural;
}

/// The pair terms of the m_ineq rows of jg (value indices -1) and, for each, its columns (ca, cb) of
/// J_g (ca <= cb) in pair_cols.
inline void collect_pair_terms(const SparsityPattern& jg, Index m_ineq, std::vector<PairTerm>& pairs,
                               std::vector<UnknownPair>& pair_cols) {
  // nonzeros of each inequality row, as a CSR of J_g's entry indices (a counting sort by row)
  const std::size_t mi = std::size_t(m_ineq);
  std::vector<int> row_start(mi + 1, 0);
  for (Index k = 0; k < jg.nnz(); ++k) ++row_start[std::size_t(jg.rows[std::size_t(k)]) + 1];
  std::size_t count = 0;
  for (std::size_t i = 0; i < mi; ++i) {
    const std::size_t d = std::size_t(row_start[i + 1]);
    count += d * (d + 1) / 2;  // exact when a row repeats no column (a reservation only otherwise)
    row_start[i + 1] += row_start[i];
  }
  std::vector<int> row_entries(std::size_t(jg.nnz()));
  std::vector<int> next(row_start.begin(), row_start.end() - 1);
  for (Index k = 0; k < jg.nnz(); ++k)
    row_entries[std::size_t(next[std::size_t(jg.rows[std::size_t(k)])]++)] = int(k);
  pairs.clear();
  pair_cols.clear();
  pairs.reserve(count);
  pair_cols.reserve(count);
  for (std::size_t i = 0; i < mi; ++i) {
    const int* first = row_entries.data() + row_start[i];
    const int* last = row_entries.data() + row_start[i + 1];
    for (const int* pa = first; pa != last; ++pa)
      for (const int* pb = first; pb != last; ++pb) {
        const Index ca = jg.cols[std::size_t(*pa)], cb = jg.cols[std::size_t(*pb)];
        // one orientation per unordered pair of distinct columns; every (a, b) on a shared column
        if (ca < cb || ca == cb) {
          pairs.push_back(PairTerm{-1, int(i), *pa, *pb});
          pair_cols.emplace_back(ca, cb);
        }
      }
  }
}

/// The entries of K as a visitor each(f), calling f(a, b) for every entry's pair of unknowns: H, J_c
/// (row r is unknown n + r) and the pair terms' columns, in this order, repeats included (a Hessian
/// triplet and a pair term on the same entry are two calls). Nothing is copied: the set-up of a
/// 500-stage OCP has ~600 000 of them.
struct KktEntries {
  const SparsityPattern& hess;
  const SparsityPattern& jac_eq;
  const std::vector<UnknownPair>& pair_cols;
  Index n;

  template <class F>
  void operator()(F&& f) const {
    for (Index k = 0; k < hess.nnz(); ++k) f(hess.rows[std::size_t(k)], hess.cols[std::size_t(k)]);
    for (Index k = 0; k < jac_eq.nnz(); ++k) f(n + jac_eq.rows[std::size_t(k)], jac_eq.cols[std::size_t(k)]);
    for (const auto& pc : pair_cols) f(pc.first, pc.second);
  }
};

/// The entries of an upper-triangular CSC pattern (row, column), column by column, as a visitor.
struct CscEntries {
  const std::vector<int>& colptr;
  const std::vector<int>& rowind;

  template <class F>
  void operator()(F&& f) const {
    for (std::size_t j = 0; j + 1 < colptr.size(); ++j)
      for (int q = colptr[j]; q < colptr[j + 1]; ++q) f(Index(rowind[std::size_t(q)]), Index(j));
  }
};

/// Upper-triangular CSC (sorted, unique rows) of the entries (pos[a], pos[b]) for the unknown pairs
/// that each(f) visits (unknowns with pos < 0 are skipped), plus every diagonal entry 0..dim-1.
template <class Entries>
void build_upper_pattern(const Entries& each, const std::vector<int>& pos, Index dim,
                         std::vector<int>& colptr, std::vector<int>& rowind) {
  // bucketed by column (a counting sort: the set-up of a 500-stage KKT sorts over half a million
  // entries), then each column's rows sorted and deduplicated in place; the diagonal is always present
  const std::size_t nd = std::size_t(dim);
  colptr.assign(nd + 1, 0);
  each([&](Index ua, Index ub) {
    const int a = pos[std::size_t(ua)], b = pos[std::size_t(ub)];
    if (a >= 0 && b >= 0) ++colptr[std::size_t(std::max(a, b)) + 1];
  });
  for (std::size_t u = 0; u < nd; ++u) ++colptr[u + 1];
  for (std::size_t j = 0; j < nd; ++j) colptr[j + 1] += colptr[j];
  rowind.resize(std::size_t(colptr[nd]));
  std::vector<int> next(colptr.begin(), colptr.end() - 1);
  each([&](Index ua, Index ub) {
    const int a = pos[std::size_t(ua)], b = pos[std::size_t(ub)];
    if (a >= 0 && b >= 0) rowind[std::size_t(next[std::size_t(std::max(a, b))]++)] = std::min(a, b);
  });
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

/// N_b, sorted: for each eliminated block b, the kept unknowns sharing an entry of K with it, from K's
/// upper pattern in unknown order (colptr, rowind); block_of(u) is u's block, or -1 if u is kept.
template <class BlockOf>
void block_neighbours(const std::vector<int>& colptr, const std::vector<int>& rowind, BlockOf&& block_of,
                      std::vector<std::vector<Index>>& neighbours) {
  // column j ascending: a row's block sees its columns in order; a column's block sees the rows of
  // several columns and is sorted after
  for (std::size_t j = 0; j + 1 < colptr.size(); ++j) {
    const int bj = block_of(Index(j));
    for (int q = colptr[j]; q < colptr[j + 1]; ++q) {
      const Index i = rowind[std::size_t(q)];
      const int bi = block_of(i);
      if (bi >= 0 && bj < 0) {
        std::vector<Index>& nb = neighbours[std::size_t(bi)];
        if (nb.empty() || nb.back() != Index(j)) nb.push_back(Index(j));
      } else if (bj >= 0 && bi < 0) {
        neighbours[std::size_t(bj)].push_back(i);
      }
    }
  }
  for (auto& nb : neighbours) {
    std::sort(nb.begin(), nb.end());
    nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
  }
}

/// The pattern of a factorised matrix in its final ordering.
struct OrderedPattern {
  std::vector<int> position;        ///< unknown -> row and column in the factorised matrix (-1: not in it)
  std::vector<int> colptr, rowind;  ///< upper-triangular CSC

  /// CSC index of the entry of unknowns (a, b), both in the matrix.
  int locate(Index a, Index b) const {
    int qa = position[std::size_t(a)], qb = position[std::size_t(b)];
    if (qa > qb) std::swap(qa, qb);  // upper: row qa <= col qb
    const int* first = rowind.data() + colptr[std::size_t(qb)];
    const int* last = rowind.data() + colptr[std::size_t(qb) + 1];
    const int* it = std::lower_bound(first, last, qa);
    return int(it - rowind.data());
  }
};

/// The orderings of the pattern of `entries` (a visitor, as KktEntries) restricted to the unknowns with
/// natural_pos >= 0 (dim of them), the choice among them for `requested` (see the header comment;
/// `staged`: the natural ordering is stage-wise), the final pattern and CHOLMOD's symbolic analysis of
/// it (pivots floored at pivot_floor).
template <class Entries>
void analyse_ordering(CholmodLdlt& ldlt, const Entries& entries, const std::vector<int>& natural_pos,
                      Index dim, Ordering requested, bool staged, double pivot_floor, OrderedPattern& pattern,
                      OrderingInfo& natural, OrderingInfo& amd, OrderingInfo& metis, Ordering& chosen) {
  std::vector<int>& colptr = pattern.colptr;
  std::vector<int>& rowind = pattern.rowind;
  build_upper_pattern(entries, natural_pos, dim, colptr, rowind);
  ldlt.common().dbound = pivot_floor;
  auto want = [&](Ordering o) { return requested == o || requested == Ordering::Best; };
  // the natural ordering's analysis is the final one when it is kept: it is run once, on the pattern
  // CHOLMOD will factorise
  bool analysed = false;
  auto analyse_natural = [&] {
    ldlt.analyze(dim, colptr, rowind);
    analysed = true;
    natural.ordering = Ordering::Natural;
    natural.flops = ldlt.predicted_flops();
    natural.lnz = ldlt.factor_nnz();
    natural.available = true;
  };
  std::vector<int> perm_amd, perm_metis;
  if (want(Ordering::Natural)) analyse_natural();
  if (want(Ordering::Amd)) amd = ldlt.compute_ordering(dim, colptr, rowind, Ordering::Amd, perm_amd);
  if ((requested == Ordering::Metis || (requested == Ordering::Best && !staged)) && dim > 1)
    metis = ldlt.compute_ordering(dim, colptr, rowind, Ordering::Metis, perm_metis);
  // Best: the fewest predicted flops, except that the natural (stage-wise, banded) ordering is kept
  // unless another predicts at least 5% fewer: at equal flops it factorises faster (memory locality;
  // see docs/benchmarks.md#solver).
  const OrderingInfo* best = nullptr;
  for (const OrderingInfo* oi : {&natural, &amd, &metis})
    if (oi->available && (!best || oi->flops < best->flops)) best = oi;
  if (best && natural.available && natural.flops <= 1.05 * best->flops) best = &natural;
  if (!best) {  // METIS requested on a 1x1 system, or CHOLMOD refused: fall back to natural
    analyse_natural();
    best = &natural;
  }
  chosen = best->ordering;
  // position of unknown u in the factorised matrix: natural position p = natural_pos[u], final q with
  // perm[q] = p (-1 for the unknowns it does not hold)
  if (chosen == Ordering::Natural) {  // the identity: the pattern built and analysed above is the final one
    pattern.position = natural_pos;
    return;
  }
  const std::vector<int>& perm = chosen == Ordering::Amd ? perm_amd : perm_metis;
  std::vector<int> inv(static_cast<std::size_t>(dim));
  for (Index q = 0; q < dim; ++q) inv[std::size_t(perm[std::size_t(q)])] = int(q);
  pattern.position.assign(natural_pos.size(), -1);
  for (std::size_t u = 0; u < natural_pos.size(); ++u)
    if (natural_pos[u] >= 0) pattern.position[u] = inv[std::size_t(natural_pos[u])];
  build_upper_pattern(entries, pattern.position, dim, colptr, rowind);
  if (analysed) ldlt.release();
  ldlt.analyze(dim, colptr, rowind);
}

/// Where each term of the assembly goes: value indices (~index for a term adding to a value that an
/// earlier term writes first).
struct ValueMaps {
  std::vector<int> hessian;          ///< per Hessian triplet
  std::vector<int> jacobian_eq;      ///< per J_c triplet
  std::vector<int> diagonal;         ///< per unknown
  std::vector<char> diagonal_first;  ///< the diagonal term is the first to write its value
  std::vector<PairTerm> pairs;       ///< per pair term (PairTerm::k)

  /// Marks the first contributor of each of the num_values values, in the order of assemble() (H,
  /// J_c, pair terms, diagonals): with every term present it assigns and the others add, so that no
  /// memset is needed (values that no term writes stay zero).
  void mark_first_contributors(std::size_t num_values) {
    std::vector<char> written(num_values, 0);
    auto mark = [&](int& d) {
      if (written[std::size_t(d)]) {
        d = ~d;
      } else {
        written[std::size_t(d)] = 1;
      }
    };
    for (int& d : hessian) mark(d);
    for (int& d : jacobian_eq) mark(d);
    for (PairTerm& t : pairs) mark(t.k);
    diagonal_first.assign(diagonal.size(), 0);
    for (std::size_t u = 0; u < diagonal.size(); ++u) {
      const int d = diagonal[u];
      diagonal_first[u] = !written[std::size_t(d)];
      written[std::size_t(d)] = 1;
    }
  }

  /// v (num_values values) = [hess_scale H + J_g^T diag(ineq_weight) J_g + diag(primal_diag), J_c^T;
  /// J_c, diag(dual_diag)] through the maps (n primal unknowns; a null pointer: that term is zero).
  void assemble(double* v, std::size_t num_values, Index n, const double* hess_values, double hess_scale,
                const double* jac_eq_values, const double* jac_ineq_values, const double* ineq_weight,
                const double* primal_diag, const double* dual_diag) const {
    auto at = [](int d) { return d >= 0 ? d : ~d; };
    const Index dim = Index(diagonal.size());
    if (hess_values && jac_eq_values && jac_ineq_values && ineq_weight && primal_diag && dual_diag) {
      // every term present: first contributors assign, no memset
      for (std::size_t k = 0; k < hessian.size(); ++k) {
        const int d = hessian[k];
        const double x = hess_scale * hess_values[k];
        if (d >= 0)
          v[d] = x;
        else
          v[~d] += x;
      }
      for (std::size_t k = 0; k < jacobian_eq.size(); ++k) {
        const int d = jacobian_eq[k];
        if (d >= 0)
          v[d] = jac_eq_values[k];
        else
          v[~d] += jac_eq_values[k];
      }
      for (const PairTerm& t : pairs) {
        const double x = ineq_weight[t.row] * jac_ineq_values[t.ja] * jac_ineq_values[t.jb];
        if (t.k >= 0)
          v[t.k] = x;
        else
          v[~t.k] += x;
      }
      for (Index u = 0; u < dim; ++u) {
        const double x = u < n ? primal_diag[u] : dual_diag[u - n];
        const int d = diagonal[std::size_t(u)];
        if (diagonal_first[std::size_t(u)])
          v[d] = x;
        else
          v[d] += x;
      }
      return;
    }
    std::memset(v, 0, sizeof(double) * num_values);
    if (hess_values)
      for (std::size_t k = 0; k < hessian.size(); ++k) v[at(hessian[k])] += hess_scale * hess_values[k];
    if (jac_eq_values)
      for (std::size_t k = 0; k < jacobian_eq.size(); ++k) v[at(jacobian_eq[k])] += jac_eq_values[k];
    if (jac_ineq_values && ineq_weight)
      for (const PairTerm& t : pairs)
        v[at(t.k)] += ineq_weight[t.row] * jac_ineq_values[t.ja] * jac_ineq_values[t.jb];
    if (primal_diag)
      for (Index u = 0; u < n; ++u) v[diagonal[std::size_t(u)]] += primal_diag[u];
    if (dual_diag)
      for (Index r = 0; r < dim - n; ++r) v[diagonal[std::size_t(n + r)]] += dual_diag[r];
  }
};

}  // namespace detail
}  // namespace solver
}  // namespace proxima

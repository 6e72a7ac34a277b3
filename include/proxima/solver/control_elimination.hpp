// proxima/solver/control_elimination.hpp: the dense elimination of control blocks from the KKT matrix
// before CHOLMOD factorises the rest (KktOptions::eliminate_controls; as HPIPM keeps its partial
// condensing apart from the factorisation of what remains).
//
// Order the unknowns as (u, r), u the union of the eliminated blocks u_1..u_B, r the rest (kept
// variables and all equality rows):
//
//   K = [ K_uu  K_ur ]      K_uu = blockdiag(K_1, ..., K_B),  K_b = (s_H H + J_g^T W J_g + Sigma_x)_{u_b u_b}
//       [ K_ru  K_rr ]                                               + delta_w I      (dense, p_b x p_b)
//
// Each K_b couples only with a small set N_b of kept unknowns (its neighbours: the state x_k through
// H_xu, the defect rows of interval k through -B_k, any other row touching u_b), so K_ur restricted to
// block b is a dense p_b x q_b block C_b. With the dense Cholesky factor K_b = L_b L_b^T and
// V_b = L_b^{-1} C_b (one left-looking Cholesky of the tall block [K_b; C_b^T] gives [L_b; V_b^T],
// dense_block_kernels.hpp), the Schur complement is
//
//   S = K_rr - sum_b P_b^T (V_b^T V_b) P_b          (P_b selects N_b; the update is dense on N_b x N_b)
//
// whose pattern (the kept part of K's pattern and the cliques N_b x N_b) is computed once; S is
// factorised by CHOLMOD. By Haynsworth's inertia additivity, inertia(K) = inertia(K_uu) + inertia(S)
// for any nonsingular K_uu: with every K_b positive definite (its Cholesky factorisation succeeding),
// inertia(K) = (sum p_b + n_+(S), n_-(S), n_0(S)). A K_b that is not is factorised again as
// K_b = L_b Sigma_b L_b^T with Sigma_b = diag(+-1) the pivots' signs (no pivoting, so a negative pivot
// must not be tiny: KktOptions::signed_block_pivot_tol), V_b^T = C_b^T L_b^{-T} Sigma_b and
// S = K_rr - sum_b P_b^T V_b^T Sigma_b V_b P_b; its -1s count as negative eigenvalues of K (the rest
// of the elimination and the forward pass are unchanged; the back substitution starts from
// Sigma_b t_b). Indefinite control blocks are the rule in the centroidal OCP (the exact Hessian of the
// RK4 defects has force x force terms through c x f, weighted by the multipliers). A block that
// cannot be factorised either stops the factorisation (KktOptions::full_factorization_fallback then
// factorises all of K: FullFactorization).
// Solve: forward t_b = L_b^{-1} b_{u_b}; S x_r = b_r - sum_b P_b^T V_b^T t_b; back
// x_{u_b} = L_b^{-T}(Sigma_b t_b - V_b P_b x_r). Blocks that couple with another eliminated block (through H or
// a condensed inequality row) are not eliminated (the first of two coupled blocks is); equality rows
// may touch any number of blocks.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstring>
#include <memory>
#include <vector>

#include "proxima/core/exception.hpp"
#include "proxima/core/fwd.hpp"
#include "proxima/solver/cholmod_ldlt.hpp"
#include "proxima/solver/dense_block_kernels.hpp"
#include "proxima/solver/kkt_pattern.hpp"
#include "proxima/solver/nlp.hpp"

namespace proxima {
namespace solver {
namespace detail {

/// An eliminated block: variables [first_variable, first_variable + p), neighbours
/// neighbour_position[first_neighbour .. first_neighbour + q) (positions in the factorised matrix).
/// Its columns of K are stored as the packed lower trapezoid of the tall m x p matrix [K_b; C_b^T]
/// (m = p + q) at values + value_offset, their partial Cholesky factor [L_b; V_b^T] in the same layout
/// at factors + factor_offset (with 1 / diag(L_b) on the diagonal once factorised); its unknowns are at
/// internal positions [position, position + p).
struct EliminatedBlock {
  Index first_variable, p, q, m, first_neighbour, value_offset, factor_offset, position, first_clique;
};

class ControlElimination {
 public:
  const std::vector<EliminatedBlock>& blocks() const { return blocks_; }
  bool empty() const { return blocks_.empty(); }
  Index eliminated_variables() const { return eliminated_; }
  /// The -1s of the Sigma_b of the last factorize() (0 when every block was positive definite).
  Index negative_pivots() const { return negative_pivots_; }

  /// Checks the given blocks against the n variables (DimensionError/ValueError) and, when enabled,
  /// selects those to eliminate: first come, first eliminated; a block coupled with an eliminated one
  /// (through H or a pair term) stays in the sparse system (counted in `coupled`). block_of[i] is then
  /// the index of variable i's eliminated block (left -1 otherwise).
  void select(const SparsityPattern& hess, const std::vector<UnknownPair>& pair_cols,
              const std::vector<VariableBlock>& blocks, Index n, bool enabled, std::vector<int>& block_of,
              Index& coupled) {
    const Index G = Index(blocks.size());
    std::vector<int> given(static_cast<std::size_t>(n), -1);
    for (Index b = 0; b < G; ++b) {
      const VariableBlock& vb = blocks[std::size_t(b)];
      PROXIMA_CHECK(vb.offset >= 0 && vb.size >= 0 && vb.offset + vb.size <= n, DimensionError,
                    "KktSystem: control block " << b << " = [" << vb.offset << ", " << vb.offset + vb.size
                                                << ") is outside the n = " << n << " variables");
      for (Index i = vb.offset; i < vb.offset + vb.size; ++i) {
        PROXIMA_CHECK(given[std::size_t(i)] < 0, ValueError,
                      "KktSystem: control blocks " << given[std::size_t(i)] << " and " << b
                                                   << " overlap at variable " << i);
        given[std::size_t(i)] = int(b);
      }
    }
    if (!enabled || G == 0) return;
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
    std::vector<int> accepted(static_cast<std::size_t>(G), -1);
    for (Index b = 0; b < G; ++b) {
      const VariableBlock& vb = blocks[std::size_t(b)];
      if (vb.size == 0) continue;
      bool free = true;
      for (int c : adj[std::size_t(b)])
        if (accepted[std::size_t(c)] >= 0) free = false;
      if (!free) {
        ++coupled;
        continue;
      }
      accepted[std::size_t(b)] = int(blocks_.size());
      EliminatedBlock e{};
      e.first_variable = vb.offset;
      e.p = vb.size;
      blocks_.push_back(e);
      eliminated_ += vb.size;
    }
    for (Index i = 0; i < n; ++i) {
      const int g = given[std::size_t(i)];
      if (g >= 0 && accepted[std::size_t(g)] >= 0) block_of[std::size_t(i)] = accepted[std::size_t(g)];
    }
  }

  /// Lays the blocks out (their neighbours N_b sorted, one list per block): values from value0 on,
  /// internal positions from position0 on; returns one past the last value. Adds each block's dense
  /// flops to dense_flops; the largest q to max_neighbours.
  Index lay_out(const std::vector<std::vector<Index>>& neighbours, Index value0, Index position0,
                double& dense_flops, Index& max_neighbours) {
    Index nv = value0, nf = 0, xo = position0, nbo = 0, cl = 0;
    for (std::size_t b = 0; b < blocks_.size(); ++b) {
      EliminatedBlock& e = blocks_[b];
      e.q = Index(neighbours[b].size());
      e.m = e.p + e.q;
      e.value_offset = nv;
      nv += packed_size(e.m, e.p);
      e.factor_offset = nf;
      nf += packed_size(e.m, e.p);
      e.position = xo;
      xo += e.p;
      e.first_neighbour = nbo;
      nbo += e.q;
      e.first_clique = cl;
      cl += e.q * (e.q + 1) / 2;
      max_neighbours = std::max(max_neighbours, e.q);
      dense_flops += double(e.p) * double(e.p) * double(e.p) / 3 + double(e.p) * double(e.p) * double(e.q) +
                     double(e.p) * double(e.q) * double(e.q);
    }
    first_position_ = position0;
    sigma_.setOnes(xo - position0);
    block_negatives_.assign(blocks_.size(), 0);
    neighbour_position_.resize(std::size_t(nbo));
    clique_map_.resize(std::size_t(cl));
    factors_.setZero(nf);
    return nv;
  }

  /// The neighbours' positions and the value index in `pattern` (S's) of each lower entry of each
  /// block's clique N_b x N_b; the scratch of the factorisation and of the solves.
  void map_neighbours(const std::vector<std::vector<Index>>& neighbours, const OrderedPattern& pattern) {
    Index qmax = 0, mmax = 0, pmax = 0;
    for (std::size_t b = 0; b < blocks_.size(); ++b) {
      const EliminatedBlock& e = blocks_[b];
      const std::vector<Index>& nb = neighbours[b];
      for (Index j = 0; j < e.q; ++j)
        neighbour_position_[std::size_t(e.first_neighbour + j)] =
            pattern.position[std::size_t(nb[std::size_t(j)])];
      Index c = e.first_clique;
      for (Index j = 0; j < e.q; ++j)
        for (Index i = j; i < e.q; ++i)
          clique_map_[std::size_t(c++)] = pattern.locate(nb[std::size_t(i)], nb[std::size_t(j)]);
      qmax = std::max(qmax, e.q);
      mmax = std::max(mmax, e.m);
      pmax = std::max(pmax, e.p);
    }
    schur_block_.setZero(qmax, qmax);
    signed_block_.setZero(qmax, pmax);
    unpacked_.setZero(mmax, pmax);
    scratch_z_.setZero(mmax);
    scratch_y_.setZero(mmax);
  }

  /// The factors [L_b; V_b^T] of the blocks in `values` (K's values, the diagonal included; eps_p added
  /// to the factorised copies only), and S -= sum_b P_b^T V_b^T Sigma_b V_b P_b in schur_values (the
  /// kept part of K, already there). A block that is not positive definite is factorised again as
  /// L_b Sigma_b L_b^T when signed_pivot_tol >= 0, its negative pivots required to be at least
  /// signed_pivot_tol times the largest |diagonal entry| of the block (and 1e-300); Sigma_b = I
  /// otherwise. Returns -1, or the index of the first block that could not be factorised (the blocks
  /// after it are not). negative_pivots() then counts the Sigma_b's -1s. No allocation.
  Index factorize(const double* values, double eps_p, double* schur_values, double signed_pivot_tol = -1) {
    double* a = schur_values;
    negative_pivots_ = 0;
    for (std::size_t b = 0; b < blocks_.size(); ++b) {
      const EliminatedBlock& e = blocks_[b];
      // unpacked into the m x p scratch (its upper triangle is never read), factorised there, packed back
      double* f = unpacked_.data();
      const Index ld = unpacked_.rows();
      const double* kb = values + e.value_offset;
      auto unpack = [&] {
        for (Index j = 0; j < e.p; ++j) copy_column(kb + packed_col(e.m, j) + j, f + j * ld + j, e.m - j);
        if (eps_p != 0)
          for (Index j = 0; j < e.p; ++j) f[j * ld + j] += eps_p;
      };
      unpack();
      Index negatives = 0;
      double* sigma = sigma_.data() + (e.position - first_position_);
      if (!partial_cholesky(BlockMap(f, e.m, e.p, Eigen::OuterStride<>(ld)))) {
        if (!(signed_pivot_tol >= 0)) return Index(b);
        unpack();
        double dmax = 0;
        for (Index j = 0; j < e.p; ++j) dmax = std::max(dmax, std::abs(f[j * ld + j]));
        const double min_negative = std::max(signed_pivot_tol * dmax, 1e-300);
        if (!partial_signed_cholesky(BlockMap(f, e.m, e.p, Eigen::OuterStride<>(ld)), min_negative, sigma,
                                     scratch_y_.data(), negatives))
          return Index(b);
      }
      block_negatives_[b] = negatives;
      negative_pivots_ += negatives;
      const ConstBlockMap W(f + e.p, e.q, e.p, Eigen::OuterStride<>(ld));  // V_b^T
      auto S = schur_block_.topLeftCorner(e.q, e.q);
      // the full q x q product although only its lower triangle is scattered: Eigen's lower-triangle
      // product (triangularView<Lower>() = W W^T) was measured and rejected (q = 18, p = 24, -march=native:
      // 329 vs 338 us for 500 blocks in isolation, but BM_KktCondensedFactorize/500/0 median CPU time
      // 2.41 vs 2.34 ms over 40 interleaved repetitions: its diagonal blocks go through a temporary)
      if (negatives == 0) {
        S.noalias() = W * W.transpose();
      } else {  // W Sigma W^T through a scaled copy (a diagonal product would allocate a temporary)
        auto WS = signed_block_.topLeftCorner(e.q, e.p);
        for (Index j = 0; j < e.p; ++j) WS.col(j) = sigma[j] * W.col(j);
        S.noalias() = WS * W.transpose();
      }
      double* fb = factors_.data() + e.factor_offset;
      for (Index j = 0; j < e.p; ++j) {
        f[j * ld + j] = 1.0 / f[j * ld + j];  // for the solves
        copy_column(f + j * ld + j, fb + packed_col(e.m, j) + j, e.m - j);
      }
      const int* cm = clique_map_.data() + e.first_clique;
      for (Index j = 0; j < e.q; ++j)
        for (Index i = j; i < e.q; ++i) a[*cm++] -= S(i, j);
    }
    return -1;
  }

  /// Forward elimination (internal order): x_{u_b} = t_b = L_b^{-1} b_{u_b} and x_r -= P_b^T V_b^T t_b
  /// for every block; x_r must hold b_r.
  void forward(const double* b, double* x) {
    double* z = scratch_z_.data();
    for (const EliminatedBlock& e : blocks_) {
      std::memcpy(z, b + e.position, sizeof(double) * std::size_t(e.p));
      std::fill(z + e.p, z + e.m, 0.0);
      block_forward(factors_.data() + e.factor_offset, e.m, e.p, z);
      std::memcpy(x + e.position, z, sizeof(double) * std::size_t(e.p));
      const int* nb = neighbour_position_.data() + e.first_neighbour;
      for (Index j = 0; j < e.q; ++j) x[nb[j]] += z[e.p + j];
    }
  }

  /// Back substitution, once x_r solves S: x_{u_b} = L_b^{-T} (Sigma_b t_b - V_b P_b x_r).
  void backward(double* x) {
    double* z = scratch_z_.data();
    for (std::size_t b = 0; b < blocks_.size(); ++b) {
      const EliminatedBlock& e = blocks_[b];
      std::memcpy(z, x + e.position, sizeof(double) * std::size_t(e.p));
      if (block_negatives_[b] > 0) {
        const double* sigma = sigma_.data() + (e.position - first_position_);
        for (Index j = 0; j < e.p; ++j) z[j] *= sigma[j];
      }
      const int* nb = neighbour_position_.data() + e.first_neighbour;
      for (Index j = 0; j < e.q; ++j) z[e.p + j] = x[nb[j]];
      block_backward(factors_.data() + e.factor_offset, e.m, e.p, z);
      std::memcpy(x + e.position, z, sizeof(double) * std::size_t(e.p));
    }
  }

  /// y += (the blocks' columns and rows of K) x, internal order, from K's values.
  void multiply_add(const double* values, const double* x, double* y) const {
    double* z = scratch_z_.data();
    double* w = scratch_y_.data();
    for (const EliminatedBlock& e : blocks_) {
      const int* nb = neighbour_position_.data() + e.first_neighbour;
      std::memcpy(z, x + e.position, sizeof(double) * std::size_t(e.p));
      for (Index j = 0; j < e.q; ++j) z[e.p + j] = x[nb[j]];
      block_multiply(values + e.value_offset, e.m, e.p, z, w);
      std::memcpy(y + e.position, w, sizeof(double) * std::size_t(e.p));
      for (Index j = 0; j < e.q; ++j) y[nb[j]] += w[e.p + j];
    }
  }

  /// The blocks' entries of K into the dense K (unknown order; `unknown` maps internal positions to
  /// unknowns).
  void add_to_dense(const double* values, const std::vector<int>& unknown, Eigen::MatrixXd& K) const {
    for (const EliminatedBlock& e : blocks_) {
      for (Index j = 0; j < e.p; ++j)
        for (Index i = j; i < e.p; ++i) {
          const double kij = values[e.value_offset + packed_col(e.m, j) + i];
          K(e.first_variable + i, e.first_variable + j) = kij;
          K(e.first_variable + j, e.first_variable + i) = kij;
        }
      for (Index j = 0; j < e.q; ++j) {
        const int u = unknown[std::size_t(neighbour_position_[std::size_t(e.first_neighbour + j)])];
        for (Index i = 0; i < e.p; ++i) {
          const double c = values[e.value_offset + packed_col(e.m, i) + e.p + j];
          K(e.first_variable + i, u) = c;
          K(u, e.first_variable + i) = c;
        }
      }
    }
  }

 private:
  std::vector<EliminatedBlock> blocks_;
  Index eliminated_ = 0;  ///< sum of the blocks' sizes
  std::vector<int>
      neighbour_position_;              ///< neighbours' positions in the factorised matrix, block after block
  std::vector<int> clique_map_;         ///< S's value index of each lower entry of each block's V^T V
  Vec factors_;                         ///< packed [L_b; V_b^T] per block
  Eigen::MatrixXd schur_block_;         ///< q_max x q_max scratch for V_b^T V_b
  Eigen::MatrixXd signed_block_;        ///< q_max x p_max scratch for V_b^T Sigma_b
  Vec sigma_;                           ///< the pivots' signs, block after block (from first_position_)
  std::vector<Index> block_negatives_;  ///< per block, its -1s in the last factorize()
  Index negative_pivots_ = 0;
  Index first_position_ = 0;
  Eigen::MatrixXd unpacked_;           ///< m_max x p_max scratch: a block unpacked for its dense Cholesky
  mutable Vec scratch_z_, scratch_y_;  ///< m_max scratch (also used by the const multiply_add)
};

/// The fallback of control elimination: CHOLMOD's factorisation of all of K, gathered from the same
/// values (analysed at set-up in the full path's ordering).
struct FullFactorization {
  std::unique_ptr<CholmodLdlt> ldlt;
  std::vector<int> value_map;  ///< index in K's values of each entry of the full CSC
  std::vector<int> diagonal;   ///< full CSC index of the diagonal of each primal unknown
  std::vector<int> position;   ///< internal position -> position in the full factorisation
  Vec rhs;                     ///< the right-hand side in the full factorisation's order

  /// K (values, with the current diagonal; eps_p added to the n primal pivots) gathered and factorised.
  bool factorize(const double* values, Index n, double eps_p) {
    double* a = ldlt->values();
    for (std::size_t k = 0; k < value_map.size(); ++k) a[k] = values[value_map[k]];
    if (eps_p != 0)
      for (Index u = 0; u < n; ++u) a[diagonal[std::size_t(u)]] += eps_p;
    return ldlt->factorize();
  }

  /// x = K^{-1} b in the internal order (dim unknowns).
  bool solve(const double* b, double* x, Index dim) {
    double* t = rhs.data();
    for (Index i = 0; i < dim; ++i) t[position[std::size_t(i)]] = b[i];
    if (!ldlt->solve(t, t)) return false;
    for (Index i = 0; i < dim; ++i) x[i] = t[position[std::size_t(i)]];
    return true;
  }
};

}  // namespace detail
}  // namespace solver
}  // namespace proxima

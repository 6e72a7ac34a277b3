// proxima/solver/nlp.hpp: the sparse nonlinear program the SQP solver (and the IPOPT adapter) solve.
//
//   min_w  f(w)
//   s.t.   c(w) = 0          (m_eq rows)
//          g(w) >= 0         (m_ineq rows)
//          w_L <= w <= w_U   (bounds, +-inf allowed)
//
// with sparse Jacobians J_c = dc/dw, J_g = dg/dw and the Hessian of the Lagrangian
//
//   L(w, y_eq, y_ineq) = sigma f(w) + y_eq^T c(w) + y_ineq^T g(w)        (IPOPT's sign convention:
//                                                                          y_ineq <= 0 at a solution)
//
// given as triplet patterns that are fixed once, at set-up: the evaluations write values only, in the
// order of the pattern (duplicated (row, col) pairs are summed). The Hessian pattern holds the lower
// triangle (row >= col).
//
// Multiple-shooting structure: `variable_stages()` may give the stage index of each variable
// (x_k and u_k in stage k). The KKT layer then orders its natural (banded) ordering stage by stage:
// the variables of stage k, then the equality rows of stage k: those `equality_row_stages()` puts
// there, or by default those whose leftmost variable is in stage k (the defect x_{k+1} - F(x_k, u_k) = 0
// of interval k, the initial condition with stage 0). MultipleShootingLayout computes the variables'
// offsets and stages, MultipleShootingRows the rows'; SparsityPattern::add_block() hands out value
// offsets so that an evaluation writes each dense block (A_k, B_k, Hessian blocks) with one Eigen::Map.
//
// Control blocks: `control_blocks()` may name contiguous blocks of variables (the controls u_k of a
// multiple-shooting problem, MultipleShootingLayout::control_blocks()) that the KKT layer eliminates
// before the sparse factorisation (kkt.hpp, KktOptions::eliminate_controls): each block's KKT rows
// then form a dense symmetric block whose Cholesky factor and Schur complement are computed with dense
// kernels. Any blocks are valid; a block whose Hessian entries or condensed inequality rows couple it
// with another eliminated block is kept in the sparse system instead.
//
// All numerical code of the solver is in double: CHOLMOD factorises double (and complex) matrices only,
// so the NLP interface is not templated on the scalar (a documented exception to STYLE.md (3)).
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "proxima/core/exception.hpp"
#include "proxima/core/fwd.hpp"

namespace proxima {
namespace solver {

using Vec = Eigen::VectorXd;
using VecRef = Eigen::Ref<Vec>;
using VecCRef = Eigen::Ref<const Vec>;

/// A triplet sparsity pattern (row, col) of an nrows x ncols matrix. Values live outside, in the same
/// order as the triplets.
struct SparsityPattern {
  Index nrows = 0;
  Index ncols = 0;
  std::vector<Index> rows;
  std::vector<Index> cols;

  SparsityPattern() = default;
  SparsityPattern(Index nr, Index nc) : nrows(nr), ncols(nc) {}

  Index nnz() const { return Index(rows.size()); }

  void clear() {
    rows.clear();
    cols.clear();
  }

  /// Room for nnz triplets (a pattern built entry by entry grows without reallocating).
  void reserve(Index nnz) {
    rows.reserve(std::size_t(nnz));
    cols.reserve(std::size_t(nnz));
  }

  /// Appends one entry; returns its value offset.
  Index add(Index r, Index c) {
    rows.push_back(r);
    cols.push_back(c);
    return Index(rows.size()) - 1;
  }

  /// Appends a dense nr x nc block with top-left corner (r0, c0), column-major; returns the offset of
  /// its first value (write it with write_block()).
  Index add_block(Index r0, Index c0, Index nr, Index nc) {
    const Index off = nnz();
    for (Index j = 0; j < nc; ++j)
      for (Index i = 0; i < nr; ++i) add(r0 + i, c0 + j);
    return off;
  }

  /// Appends the lower triangle (diagonal included) of a dense n x n block on the diagonal at (r0, r0),
  /// column by column; returns the offset of its first value (write it with write_lower_block()).
  Index add_lower_block(Index r0, Index n) {
    const Index off = nnz();
    for (Index j = 0; j < n; ++j)
      for (Index i = j; i < n; ++i) add(r0 + i, r0 + j);
    return off;
  }

  /// Appends the n diagonal entries (r0 + i, c0 + i); returns the offset of the first.
  Index add_diagonal(Index r0, Index c0, Index n) {
    const Index off = nnz();
    for (Index i = 0; i < n; ++i) add(r0 + i, c0 + i);
    return off;
  }

  /// Throws DimensionError/ValueError naming `what` and the first bad entry; `lower` requires row >= col.
  void check(const char* what, Index expected_rows, Index expected_cols, bool lower) const {
    PROXIMA_CHECK(rows.size() == cols.size(), DimensionError,
                  what << ": rows has " << rows.size() << " entries but cols has " << cols.size());
    PROXIMA_CHECK(nrows == expected_rows && ncols == expected_cols, DimensionError,
                  what << ": pattern is " << nrows << " x " << ncols << ", expected " << expected_rows
                       << " x " << expected_cols);
    for (std::size_t k = 0; k < rows.size(); ++k) {
      PROXIMA_CHECK(rows[k] >= 0 && rows[k] < nrows && cols[k] >= 0 && cols[k] < ncols, DimensionError,
                    what << ": entry " << k << " = (" << rows[k] << ", " << cols[k] << ") is outside the "
                         << nrows << " x " << ncols << " matrix");
      PROXIMA_CHECK(!lower || rows[k] >= cols[k], ValueError,
                    what << ": entry " << k << " = (" << rows[k] << ", " << cols[k]
                         << ") is above the diagonal; Hessian patterns hold the lower triangle");
    }
  }
};

/// Writes a dense block (column-major, as laid out by SparsityPattern::add_block) at `offset`.
template <class D>
void write_block(VecRef values, Index offset, const Eigen::MatrixBase<D>& block) {
  Eigen::Map<Eigen::Matrix<double, D::RowsAtCompileTime, D::ColsAtCompileTime>> m(values.data() + offset,
                                                                                  block.rows(), block.cols());
  m = block;
}

/// Writes the lower triangle of a symmetric block (as laid out by add_lower_block) at `offset`.
template <class D>
void write_lower_block(VecRef values, Index offset, const Eigen::MatrixBase<D>& block) {
  Index k = offset;
  for (Index j = 0; j < block.cols(); ++j)
    for (Index i = j; i < block.rows(); ++i) values(k++) = block(i, j);
}

/// A contiguous block of variables [offset, offset + size).
struct VariableBlock {
  Index offset = 0;
  Index size = 0;
};

struct NlpDims {
  Index n = 0;       ///< variables
  Index m_eq = 0;    ///< equality rows c(w) = 0
  Index m_ineq = 0;  ///< inequality rows g(w) >= 0
};

/// The problem interface. Patterns and bounds are queried once (by the solver's constructor); the
/// evaluations are called in every iteration and must not change the patterns. An evaluation returns
/// false when it cannot evaluate at w (outside its domain); the solver then shortens its step, or
/// reports SolveStatus::NonFiniteValue at a point it cannot leave. NaN or inf values are treated the
/// same way.
///
/// The new-point signal (IPOPT's new_x): new_point(w) is called before the first evaluation at a point
/// w that differs from the point of the previous evaluation (it may also be called again at the same
/// point), and every evaluation until the next call is at that same w. An implementation may
/// therefore compute the work its evaluations share (the stage dynamics, the densities) once per
/// point, without comparing points itself. The SQP solver's calls at a trial point are objective,
/// constraints_eq, constraints_ineq; once the point is accepted, without a new signal: gradient,
/// jacobian_eq, jacobian_ineq, hessian. (A point evaluated again later, e.g. the restoration's return
/// to an earlier iterate, is signalled again.)
class Nlp {
 public:
  virtual ~Nlp() = default;

  virtual NlpDims dims() const = 0;

  /// Pattern of J_c (m_eq x n). Default: empty (m_eq must be 0).
  virtual void jacobian_eq_pattern(SparsityPattern& p) const { p = SparsityPattern(dims().m_eq, dims().n); }
  /// Pattern of J_g (m_ineq x n). Default: empty (m_ineq must be 0).
  virtual void jacobian_ineq_pattern(SparsityPattern& p) const {
    p = SparsityPattern(dims().m_ineq, dims().n);
  }
  /// Pattern of the lower triangle of the Lagrangian Hessian (n x n).
  virtual void hessian_pattern(SparsityPattern& p) const = 0;

  /// Variable bounds; default: none (-inf, +inf).
  virtual void bounds(VecRef lower, VecRef upper) const {
    lower.setConstant(-std::numeric_limits<double>::infinity());
    upper.setConstant(std::numeric_limits<double>::infinity());
  }
  /// The starting point used when solve() is given none; default: zero.
  virtual void initial_point(VecRef w) const { w.setZero(); }
  /// Stage index of each variable (non-decreasing along w is not required); empty: no stage structure.
  virtual std::vector<Index> variable_stages() const { return {}; }
  /// Stage index of each equality row (MultipleShootingRows::equality_stages()), for the KKT's
  /// stage-wise ordering; empty: each row belongs to the stage of its leftmost variable. Only read
  /// with variable_stages().
  virtual std::vector<Index> equality_row_stages() const { return {}; }
  /// Blocks of variables the KKT layer may eliminate first (the controls u_k of a multiple-shooting
  /// problem: MultipleShootingLayout::control_blocks()); empty: none. See kkt.hpp.
  virtual std::vector<VariableBlock> control_blocks() const { return {}; }

  /// The evaluations that follow are at w (see the class comment); default: nothing to do.
  virtual void new_point(const VecCRef& /*w*/) {}

  virtual bool objective(const VecCRef& w, double& f) = 0;
  virtual bool gradient(const VecCRef& w, VecRef grad) = 0;
  virtual bool constraints_eq(const VecCRef& /*w*/, VecRef c) { return c.size() == 0; }
  virtual bool constraints_ineq(const VecCRef& /*w*/, VecRef g) { return g.size() == 0; }
  /// Values of J_c in the order of jacobian_eq_pattern().
  virtual bool jacobian_eq(const VecCRef& /*w*/, VecRef values) { return values.size() == 0; }
  /// Values of J_g in the order of jacobian_ineq_pattern().
  virtual bool jacobian_ineq(const VecCRef& /*w*/, VecRef values) { return values.size() == 0; }
  /// Values of the lower triangle of the Hessian of sigma f + y_eq^T c + y_ineq^T g, in pattern order.
  virtual bool hessian(const VecCRef& w, double sigma, const VecCRef& y_eq, const VecCRef& y_ineq,
                       VecRef values) = 0;
};

/// The three patterns of an Nlp, as every user of one (the SQP solver, the IPOPT adapter, the derivative
/// check) reads them first.
struct NlpPatterns {
  SparsityPattern hessian, jacobian_eq, jacobian_ineq;
};

/// Reads the patterns of nlp and checks them against d = nlp.dims() (SparsityPattern::check; the
/// errors begin with "<who>: Nlp::<pattern>").
inline NlpPatterns read_patterns(const Nlp& nlp, const NlpDims& d, const std::string& who) {
  NlpPatterns p;
  nlp.hessian_pattern(p.hessian);
  nlp.jacobian_eq_pattern(p.jacobian_eq);
  nlp.jacobian_ineq_pattern(p.jacobian_ineq);
  p.hessian.check((who + ": Nlp::hessian_pattern").c_str(), d.n, d.n, true);
  p.jacobian_eq.check((who + ": Nlp::jacobian_eq_pattern").c_str(), d.m_eq, d.n, false);
  p.jacobian_ineq.check((who + ": Nlp::jacobian_ineq_pattern").c_str(), d.m_ineq, d.n, false);
  return p;
}

/// Offsets and stages of the multiple-shooting variable vector w = (x_0, u_0, x_1, u_1, ..., u_{N-1}, x_N)
/// with nx states per node and nu[k] controls on interval k. The defect of interval k,
/// x_{k+1} - F_k(x_k, u_k) = 0, couples stages k and k+1; its Jacobian is [-dF/dx, -dF/du, I].
class MultipleShootingLayout {
 public:
  struct DefectOffsets {
    Index dx;     ///< nx x nx block -dF/dx (column-major)
    Index du;     ///< nx x nu[k] block -dF/du (column-major)
    Index dnext;  ///< nx diagonal entries of I
  };

  MultipleShootingLayout(Index num_intervals, Index nx, const std::vector<Index>& nu)
      : N_(num_intervals), nx_(nx), nu_(nu) {
    PROXIMA_CHECK(num_intervals >= 1, ValueError,
                  "MultipleShootingLayout: num_intervals = " << num_intervals << ", expected >= 1");
    PROXIMA_CHECK(nx >= 1, ValueError, "MultipleShootingLayout: nx = " << nx << ", expected >= 1");
    PROXIMA_CHECK(Index(nu.size()) == num_intervals, DimensionError,
                  "MultipleShootingLayout: nu has "
                      << nu.size() << " entries, expected num_intervals = " << num_intervals);
    x_off_.resize(std::size_t(N_ + 1));
    u_off_.resize(std::size_t(N_));
    Index off = 0;
    for (Index k = 0; k < N_; ++k) {
      PROXIMA_CHECK(nu[std::size_t(k)] >= 0, ValueError,
                    "MultipleShootingLayout: nu[" << k << "] = " << nu[std::size_t(k)] << " < 0");
      x_off_[std::size_t(k)] = off;
      off += nx_;
      u_off_[std::size_t(k)] = off;
      off += nu[std::size_t(k)];
    }
    x_off_[std::size_t(N_)] = off;
    n_ = off + nx_;
  }
  MultipleShootingLayout(Index num_intervals, Index nx, Index nu)
      : MultipleShootingLayout(num_intervals, nx, std::vector<Index>(std::size_t(num_intervals), nu)) {}

  // The accessors taking a stage or interval k check it (DimensionError with the range): one compare
  // against a member, not measurable next to the evaluation work they index. The class itself uses
  // the unchecked arrays.
  Index num_intervals() const { return N_; }
  Index nx() const { return nx_; }
  /// Controls of interval k, k in [0, N).
  Index nu(Index k) const {
    PROXIMA_CHECK(k >= 0 && k < N_, DimensionError,
                  "MultipleShootingLayout::nu: interval " << k << " outside [0, " << N_ << ")");
    return nu_[std::size_t(k)];
  }
  Index num_variables() const { return n_; }
  /// Offset of x_k in w, k in [0, N].
  Index x_offset(Index k) const {
    PROXIMA_CHECK(k >= 0 && k <= N_, DimensionError,
                  "MultipleShootingLayout::x_offset: stage " << k << " outside [0, " << N_ << "]");
    return x_off_[std::size_t(k)];
  }
  /// Offset of u_k in w, k in [0, N).
  Index u_offset(Index k) const {
    PROXIMA_CHECK(k >= 0 && k < N_, DimensionError,
                  "MultipleShootingLayout::u_offset: interval " << k << " outside [0, " << N_ << ")");
    return u_off_[std::size_t(k)];
  }

  /// Stage of every variable: x_k, u_k -> k; x_N -> N.
  std::vector<Index> variable_stages() const {
    std::vector<Index> st(static_cast<std::size_t>(n_));
    for (Index k = 0; k <= N_; ++k) {
      const Index len = nx_ + (k < N_ ? nu_[std::size_t(k)] : 0);
      for (Index i = 0; i < len; ++i) st[std::size_t(x_off_[std::size_t(k)] + i)] = k;
    }
    return st;
  }

  /// The control blocks u_0, ..., u_{N-1} (intervals with nu[k] = 0 have none), for Nlp::control_blocks().
  std::vector<VariableBlock> control_blocks() const {
    std::vector<VariableBlock> b;
    for (std::size_t k = 0; k < std::size_t(N_); ++k)
      if (nu_[k] > 0) b.push_back(VariableBlock{u_off_[k], nu_[k]});
    return b;
  }

  /// Appends the Jacobian pattern of the defect of interval k in [0, N), occupying rows [row0, row0 + nx).
  DefectOffsets add_defect_pattern(SparsityPattern& jac, Index row0, Index k) const {
    PROXIMA_CHECK(k >= 0 && k < N_, DimensionError,
                  "add_defect_pattern: interval " << k << " outside [0, " << N_ << ")");
    const std::size_t kk = std::size_t(k);
    DefectOffsets d;
    d.dx = jac.add_block(row0, x_off_[kk], nx_, nx_);
    d.du = jac.add_block(row0, u_off_[kk], nx_, nu_[kk]);
    d.dnext = jac.add_diagonal(row0, x_off_[kk + 1], nx_);
    return d;
  }

  /// Appends the lower triangle of the dense (x_k, u_k) Hessian block of stage k in [0, N] (x_N alone
  /// for k = N).
  Index add_stage_hessian_pattern(SparsityPattern& hess, Index k) const {
    PROXIMA_CHECK(k >= 0 && k <= N_, DimensionError,
                  "add_stage_hessian_pattern: stage " << k << " outside [0, " << N_ << "]");
    const Index len = nx_ + (k < N_ ? nu_[std::size_t(k)] : 0);
    return hess.add_lower_block(x_off_[std::size_t(k)], len);
  }

 private:
  Index N_, nx_, n_ = 0;
  std::vector<Index> nu_, x_off_, u_off_;
};

/// The rows of a multiple-shooting NLP, beside MultipleShootingLayout: blocks of equality and of
/// inequality rows, each belonging to a stage, appended in row order (initial state, defects, path
/// and terminal rows); each add_* returns the block's first row. equality_stages() is what the Nlp
/// returns from equality_row_stages(), so that the KKT orders every row with its stage whatever its
/// leftmost variable (a row tying x_0 to x_N, say, declared with stage N, keeps the band narrow).
class MultipleShootingRows {
 public:
  /// Stages 0..num_stages-1 (N + 1 for N intervals).
  explicit MultipleShootingRows(Index num_stages) : S_(num_stages) {
    PROXIMA_CHECK(num_stages >= 1, ValueError,
                  "MultipleShootingRows: num_stages = " << num_stages << ", expected >= 1");
  }

  /// Appends `count` equality rows of stage k; returns the first one's index.
  Index add_equality(Index k, Index count) { return add(eq_, k, count, "add_equality"); }
  /// Appends `count` inequality rows of stage k; returns the first one's index.
  Index add_inequality(Index k, Index count) { return add(in_, k, count, "add_inequality"); }

  Index num_stages() const { return S_; }
  Index num_equality() const { return Index(eq_.size()); }
  Index num_inequality() const { return Index(in_.size()); }
  /// The stage of every equality row (Nlp::equality_row_stages()).
  const std::vector<Index>& equality_stages() const { return eq_; }
  /// The stage of every inequality row.
  const std::vector<Index>& inequality_stages() const { return in_; }

 private:
  Index add(std::vector<Index>& rows, Index k, Index count, const char* what) {
    PROXIMA_CHECK(k >= 0 && k < S_, DimensionError,
                  "MultipleShootingRows::" << what << ": stage " << k << " outside [0, " << S_ << ")");
    PROXIMA_CHECK(count >= 0, ValueError,
                  "MultipleShootingRows::" << what << ": count = " << count << " < 0");
    const Index first = Index(rows.size());
    rows.insert(rows.end(), std::size_t(count), k);
    return first;
  }

  Index S_;
  std::vector<Index> eq_, in_;
};

}  // namespace solver
}  // namespace proxima

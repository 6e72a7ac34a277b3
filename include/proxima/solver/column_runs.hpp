// proxima/solver/column_runs.hpp: the products J^T y and J x with a triplet Jacobian (nlp.hpp) in every
// SQP iteration.
//
// A Jacobian pattern is read as runs of consecutive entries in one column (the dense blocks of
// multiple shooting are laid out column by column), with 32-bit rows: about a quarter of the bytes of
// the pattern's two Index vectors. Then
//
//   (J^T y)_c = sum_{k in run of c} v_k y_{row(k)}     (each run summed in a register, in entry order)
//   (J x)_r  += v_k x_c                                 (in entry order)
#pragma once

#include <limits>
#include <vector>

#include "proxima/core/exception.hpp"
#include "proxima/core/fwd.hpp"
#include "proxima/solver/nlp.hpp"

namespace proxima {
namespace solver {
namespace detail {

/// A Jacobian pattern as runs of consecutive entries in one column.
struct ColumnRuns {
  std::vector<int> row;      ///< row of each entry, in the pattern's entry order
  std::vector<int> run_col;  ///< column of each run
  std::vector<int> run_end;  ///< one past the last entry of each run

  explicit ColumnRuns(const SparsityPattern& p = SparsityPattern()) {
    const Index nnz = p.nnz();
    constexpr Index kMax = std::numeric_limits<int>::max();
    PROXIMA_CHECK(nnz < kMax && p.nrows < kMax && p.ncols < kMax, DimensionError,
                  "SqpSolver: a Jacobian of " << p.nrows << " x " << p.ncols << " with " << nnz
                                              << " entries exceeds 32-bit indices");
    row.resize(std::size_t(nnz));
    for (Index k = 0; k < nnz; ++k) {
      row[std::size_t(k)] = int(p.rows[std::size_t(k)]);
      if (k == 0 || p.cols[std::size_t(k)] != p.cols[std::size_t(k - 1)]) {
        run_col.push_back(int(p.cols[std::size_t(k)]));
        run_end.push_back(int(k));
      }
      run_end.back() = int(k + 1);
    }
  }
};

/// out += J^T y (J's values vals on the pattern of p), entries summed run by run in entry order.
inline void add_transpose_product(const ColumnRuns& p, const Vec& vals, const Vec& y, Vec& out) {
  // a run's entries are summed in a register: no chain of read-modify-writes of out(c)
  const int* row = p.row.data();
  const double* v = vals.data();
  const double* yp = y.data();
  int k = 0;
  for (std::size_t r = 0; r < p.run_col.size(); ++r) {
    const int end = p.run_end[r];
    double acc = 0;
    for (; k < end; ++k) acc += v[k] * yp[row[k]];
    out(p.run_col[r]) += acc;
  }
}

/// out = J x, accumulated in entry order.
inline void product(const ColumnRuns& p, const Vec& vals, const Vec& x, Vec& out) {
  out.setZero();
  const int* row = p.row.data();
  const double* v = vals.data();
  double* o = out.data();
  int k = 0;
  for (std::size_t r = 0; r < p.run_col.size(); ++r) {
    const int end = p.run_end[r];
    const double xc = x(p.run_col[r]);
    for (; k < end; ++k) o[row[k]] += v[k] * xc;
  }
}

}  // namespace detail
}  // namespace solver
}  // namespace proxima

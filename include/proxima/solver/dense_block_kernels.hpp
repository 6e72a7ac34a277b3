// proxima/solver/dense_block_kernels.hpp: the dense kernels of the control elimination
// (control_elimination.hpp), on tall blocks stored as packed lower trapezoids.
//
// An m x p block F (m = p + q >= p) is stored by columns, column j holding rows j..m-1 only:
//
//   F = [ F_11      ]   (p x p, lower triangle)       packed_size(m, p) = p m - p (p - 1) / 2 values,
//       [ F_21      ]   (q x p)                       entry (i, j), i >= j, at packed_col(m, j) + i.
//
// For the block [K_b; C_b^T] of a control block (K_b its symmetric p x p KKT block, lower triangle
// stored; C_b^T its coupling with the q neighbours) the kernels are
//
//   partial_cholesky:  [K_b; C_b^T] -> [L_b; V_b^T],  K_b = L_b L_b^T,  V_b^T = C_b^T L_b^{-T}
//                      (left-looking, in an unpacked m x p scratch);
//   partial_signed_cholesky: the same for an indefinite K_b = L_b Sigma_b L_b^T, Sigma_b = diag(+-1);
//   block_forward:     z -> [L_b^{-1} z_u; z_N - V_b^T L_b^{-1} z_u]                   (one pass);
//   block_backward:    z_u -> L_b^{-T} (z_u - V_b z_N)                                 (one pass);
//   block_multiply:    y = [K_b z_u + C_b z_N; C_b^T z_u]                               (one pass);
//
// the factor's diagonal holding 1 / diag(L_b) for the two substitutions. Dot products over the short
// columns use Eigen fixed-size 8-vectors as accumulators (one AVX-512 register, two AVX2 or four SSE2
// ones): a plain loop is not vectorised (reassociation).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "proxima/core/fwd.hpp"

namespace proxima {
namespace solver {
namespace detail {

using BlockMap = Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>>;
using ConstBlockMap = Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>;

/// Values of the packed lower trapezoid of an m x p matrix.
constexpr Index packed_size(Index m, Index p) {
  return p * m - p * (p - 1) / 2;
}
/// Offset of column j of a packed trapezoid, minus j: entry (i, j), i >= j, is at packed_col(m, j) + i.
constexpr Index packed_col(Index m, Index j) {
  return j * m - j * (j + 1) / 2;
}
/// Column j of the packed trapezoid at F, indexed by row (rows >= j only).
inline const double* column(const double* F, Index m, Index j) {
  return F + packed_col(m, j);
}

/// to[0..n) = from[0..n) (the columns of a block between its packed and unpacked layouts).
inline void copy_column(const double* from, double* to, Index n) {
  // inline and vectorised: a call to memcpy per column of a block cost more than the copy
  using V8 = Eigen::Matrix<double, 8, 1>;
  Index i = 0;
  for (; i + 8 <= n; i += 8) Eigen::Map<V8>(to + i) = Eigen::Map<const V8>(from + i);
  for (; i < n; ++i) to[i] = from[i];
}

/// Left-looking Cholesky of the first p columns of the tall m x p matrix F (in place): F = [L; W]
/// with L L^T the top p x p block and W = (bottom q x p block) L^{-T}. False if a pivot is not > 0.
inline bool partial_cholesky(BlockMap F) {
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

/// The signed variant for a symmetric indefinite top block: F = [L; W] with L Sigma L^T the top p x p
/// block, Sigma = diag(sigma) (sigma_j = +-1, the sign of pivot j) and W = (bottom q x p block)
/// L^{-T} Sigma, so that the Schur complement of the top block is bottom-right - W Sigma W^T. Positive
/// pivots are taken as partial_cholesky takes them; a negative one only if |d| >= min_negative_pivot
/// (there is no pivoting: a tiny one would let the Schur complement grow without bound). False
/// otherwise, or on a non-finite pivot. `scaled` is p-vector scratch. Returns the negative pivots'
/// count through `negatives`.
inline bool partial_signed_cholesky(BlockMap F, double min_negative_pivot, double* sigma, double* scaled,
                                    Index& negatives) {
  const Index m = F.rows(), p = F.cols();
  negatives = 0;
  for (Index j = 0; j < p; ++j) {
    if (j > 0) {
      for (Index k = 0; k < j; ++k) scaled[k] = sigma[k] * F(j, k);
      F.col(j).tail(m - j).noalias() -=
          F.block(j, 0, m - j, j) * Eigen::Map<const Eigen::VectorXd>(scaled, j);
    }
    const double d = F(j, j);
    if (!std::isfinite(d)) return false;
    double sj = 1.0;
    if (!(d > 0)) {
      if (!(-d >= min_negative_pivot)) return false;
      sj = -1.0;
      ++negatives;
    }
    sigma[j] = sj;
    const double s = std::sqrt(sj * d);
    F(j, j) = s;
    F.col(j).tail(m - j - 1) *= sj / s;
  }
  return true;
}

/// sum_{0 <= i < n} a_i b_i.
inline double short_dot(const double* a, const double* b, Index n) {
  using V8 = Eigen::Matrix<double, 8, 1>;
  using M8 = Eigen::Map<const V8>;
  V8 acc = V8::Zero();
  Index i = 0;
  for (; i + 8 <= n; i += 8) acc += M8(a + i).cwiseProduct(M8(b + i));
  double s = acc.sum();
  for (; i < n; ++i) s += a[i] * b[i];
  return s;
}

/// s[b] = sum_{r0 <= i < m} c[b][i] z_i for four row-indexed columns c[0..3], sharing the loads of z.
inline void dot4(const double* const* c, Index r0, Index m, const double* z, double* s) {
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

/// z = [L^{-1} z_u; z_N - W L^{-1} z_u] for F = [L; W] (m x p packed trapezoid, the diagonal of L
/// stored as its reciprocals): one forward pass.
inline void block_forward(const double* F, Index m, Index p, double* z) {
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

/// z_u = L^{-T} (z_u - W^T z_N) for F = [L; W]: one backward pass (z_N unchanged).
inline void block_backward(const double* F, Index m, Index p, double* z) {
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

/// y = [K z_u + C z_N; C^T z_u] for F = [K; C^T] holding K's lower triangle: one pass over F.
inline void block_multiply(const double* F, Index m, Index p, const double* z, double* y) {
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

}  // namespace detail
}  // namespace solver
}  // namespace proxima

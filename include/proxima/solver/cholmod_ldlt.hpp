// proxima/solver/cholmod_ldlt.hpp: RAII ownership of CHOLMOD, and the simplicial LDL^T of a symmetric
// (indefinite, quasi-definite) sparse matrix
//
//   P K P^T = L D L^T,   L unit lower triangular, D diagonal,
//
// with the symbolic analysis done once and one numeric factorisation per call. By Sylvester's law of
// inertia the signs of D are the inertia of K (numbers of positive, negative and zero eigenvalues),
// whatever the permutation P, as long as the factorisation exists (no zero pivot).
//
// The matrix is handed over in compressed sparse columns holding its UPPER triangle (CHOLMOD stype = 1),
// already permuted: with the natural ordering, CHOLMOD's up-looking simplicial factorisation reads that
// storage in place (a permuted factorisation would copy A(p,p) in every call), and the triangular solves,
// written here on CHOLMOD's factor, need no permutation; after the first factorisation nothing
// allocates. Fill-reducing permutations (AMD, METIS) are computed by `compute_ordering()` and applied by
// the caller (kkt.hpp) to its pattern.
#pragma once

#include <cholmod.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include "proxima/core/exception.hpp"
#include "proxima/core/fwd.hpp"

namespace proxima {
namespace solver {

/// Fill-reducing ordering of the KKT matrix.
enum class Ordering {
  Natural,  ///< the assembly order: stage by stage for multiple-shooting problems (banded)
  Amd,      ///< approximate minimum degree (CHOLMOD's AMD)
  Metis,    ///< nested dissection (CHOLMOD's METIS interface)
  Best,     ///< analyse all three; natural unless another predicts >= 5% fewer flops (kkt.hpp)
};

inline const char* to_string(Ordering o) {
  switch (o) {
    case Ordering::Natural:
      return "natural";
    case Ordering::Amd:
      return "amd";
    case Ordering::Metis:
      return "metis";
    case Ordering::Best:
      return "best";
  }
  return "unknown";
}

/// Number of positive, negative and zero (or non-finite) pivots of D.
struct Inertia {
  Index positive = 0;
  Index negative = 0;
  Index zero = 0;
};

/// What an analysis predicts for one ordering.
struct OrderingInfo {
  Ordering ordering = Ordering::Natural;
  double flops = 0;  ///< CHOLMOD's flop count of an LL^T factorisation with this ordering
  double lnz = 0;    ///< nonzeros of L
  bool available = false;
};

/// Owns a cholmod_common and everything allocated through it: the matrix A (its arrays are written by
/// the caller), and the symbolic/numeric factor. Not copyable, not movable
/// (CHOLMOD objects must be freed with the common that made them); hold it by unique_ptr to move it.
class CholmodLdlt {
 public:
  CholmodLdlt() {
    cholmod_start(&common_);
    common_.print = 0;
    common_.supernodal = CHOLMOD_SIMPLICIAL;
    common_.final_ll = 0;
    common_.final_asis = 1;
    common_.final_pack = 1;
    common_.grow0 = 0;  // no update/downdate: allocate exactly ColCount
    common_.grow2 = 0;
    common_.try_catch = 0;
    common_.quick_return_if_not_posdef = 0;
    common_.error_handler = nullptr;
  }
  ~CholmodLdlt() {
    if (factor_) cholmod_free_factor(&factor_, &common_);
    if (A_) cholmod_free_sparse(&A_, &common_);
    cholmod_finish(&common_);
  }
  CholmodLdlt(const CholmodLdlt&) = delete;
  CholmodLdlt& operator=(const CholmodLdlt&) = delete;

  /// A fill-reducing permutation of the symmetric n x n pattern given as upper-triangular CSC
  /// (colptr size n+1, rowind size colptr[n]). perm[new] = old. Returns the predicted cost; for
  /// Ordering::Natural the identity (no postordering).
  OrderingInfo compute_ordering(Index n, const std::vector<int>& colptr, const std::vector<int>& rowind,
                                Ordering method, std::vector<int>& perm) {
    PROXIMA_CHECK(method != Ordering::Best, ValueError, "compute_ordering: pass a concrete ordering");
    cholmod_sparse* P = make_pattern(n, colptr, rowind, CHOLMOD_PATTERN);
    common_.nmethods = 1;
    common_.method[0].ordering = method == Ordering::Natural
                                     ? CHOLMOD_NATURAL
                                     : (method == Ordering::Amd ? CHOLMOD_AMD : CHOLMOD_METIS);
    common_.postorder = method == Ordering::Natural ? 0 : 1;
    cholmod_factor* L = cholmod_analyze(P, &common_);
    OrderingInfo info;
    info.ordering = method;
    if (L && common_.status >= CHOLMOD_OK) {
      info.available = true;
      info.flops = common_.fl;
      info.lnz = common_.lnz;
      perm.resize(std::size_t(n));
      const int* p = static_cast<const int*>(L->Perm);
      for (Index i = 0; i < n; ++i) perm[std::size_t(i)] = method == Ordering::Natural ? int(i) : p[i];
    }
    if (L) cholmod_free_factor(&L, &common_);
    cholmod_free_sparse(&P, &common_);
    common_.status = CHOLMOD_OK;
    return info;
  }

  /// Takes the final (permuted) upper-triangular CSC pattern, allocates A and the factor, and runs the
  /// symbolic analysis with the natural ordering. Values are set through values().
  void analyze(Index n, const std::vector<int>& colptr, const std::vector<int>& rowind) {
    PROXIMA_CHECK(!A_, Error, "CholmodLdlt::analyze called twice");
    n_ = n;
    A_ = make_pattern(n, colptr, rowind, CHOLMOD_REAL);
    std::memset(A_->x, 0, sizeof(double) * A_->nzmax);
    common_.nmethods = 1;
    common_.method[0].ordering = CHOLMOD_NATURAL;
    common_.postorder = 0;
    factor_ = cholmod_analyze(A_, &common_);
    PROXIMA_CHECK(factor_ && common_.status >= CHOLMOD_OK, Error,
                  "CholmodLdlt::analyze: cholmod_analyze failed with status " << common_.status);
    flops_ = common_.fl;
    lnz_ = common_.lnz;
    PROXIMA_CHECK(!factor_->is_super && factor_->ordering == CHOLMOD_NATURAL, Error,
                  "CholmodLdlt::analyze: expected a simplicial factor in the natural ordering");
  }

  /// Frees A and the factor, so that analyze() may be called again (another ordering chosen after the
  /// natural one was analysed).
  void release() {
    if (factor_) cholmod_free_factor(&factor_, &common_);
    if (A_) cholmod_free_sparse(&A_, &common_);
    n_ = 0;
    flops_ = lnz_ = 0;
  }

  Index size() const { return n_; }
  Index nnz() const { return A_ ? Index(static_cast<const int*>(A_->p)[n_]) : 0; }
  double* values() { return static_cast<double*>(A_->x); }
  const double* values() const { return static_cast<const double*>(A_->x); }
  const int* colptr() const { return static_cast<const int*>(A_->p); }
  const int* rowind() const { return static_cast<const int*>(A_->i); }
  double predicted_flops() const { return flops_; }
  double factor_nnz() const { return lnz_; }
  cholmod_common& common() { return common_; }

  /// Numeric LDL^T of the current values. Returns false if CHOLMOD reports an error (out of memory, or
  /// non-finite entries); a zero pivot is not an error here: it shows in inertia().zero.
  bool factorize() {
    common_.status = CHOLMOD_OK;
    const int ok = cholmod_factorize(A_, factor_, &common_);
    factorized_ = ok && common_.status >= CHOLMOD_OK && !factor_->is_ll && !factor_->is_super &&
                  factor_->xtype == CHOLMOD_REAL;  // warnings (a zero pivot) are > 0
    common_.status = CHOLMOD_OK;
    return factorized_;
  }

  /// Signs of D from the last factorisation; non-finite pivots count as zero.
  Inertia inertia() const {
    Inertia in;
    if (!factorized_) {
      in.zero = n_;
      return in;
    }
    const int* Lp = static_cast<const int*>(factor_->p);
    const double* Lx = static_cast<const double*>(factor_->x);
    for (Index j = 0; j < n_; ++j) {
      const double d = Lx[Lp[j]];
      if (!std::isfinite(d) || d == 0.0)
        ++in.zero;
      else if (d > 0)
        ++in.positive;
      else
        ++in.negative;
    }
    return in;
  }

  /// x = K^{-1} b with the last factorisation (b and x of size n; they may alias): forward
  /// substitution with the unit lower triangular L, division by D, back substitution with L^T, applied
  /// to CHOLMOD's simplicial factor in place (cholmod_solve2 reallocates its workspace on every call in
  /// CHOLMOD 3.0.14). Allocates nothing. Returns false if there is no valid factorisation.
  bool solve(const double* b, double* x) const {
    if (!factorized_) return false;
    const int* Lp = static_cast<const int*>(factor_->p);
    const int* Li = static_cast<const int*>(factor_->i);
    const int* Lnz = static_cast<const int*>(factor_->nz);
    const double* Lx = static_cast<const double*>(factor_->x);
    if (x != b) std::memcpy(x, b, sizeof(double) * std::size_t(n_));
    for (Index j = 0; j < n_; ++j) {
      const double xj = x[j];
      if (xj != 0.0)
        for (int p = Lp[j] + 1; p < Lp[j] + Lnz[j]; ++p) x[Li[p]] -= Lx[p] * xj;
    }
    for (Index j = 0; j < n_; ++j) x[j] /= Lx[Lp[j]];
    for (Index j = n_ - 1; j >= 0; --j) {
      double s = x[j];
      for (int p = Lp[j] + 1; p < Lp[j] + Lnz[j]; ++p) s -= Lx[p] * x[Li[p]];
      x[j] = s;
    }
    return true;
  }

 private:
  cholmod_sparse* make_pattern(Index n, const std::vector<int>& colptr, const std::vector<int>& rowind,
                               int xtype) {
    PROXIMA_CHECK(Index(colptr.size()) == n + 1, DimensionError,
                  "CholmodLdlt: colptr has " << colptr.size() << " entries, expected n + 1 = " << n + 1);
    const std::size_t nz = std::size_t(colptr[std::size_t(n)]);
    PROXIMA_CHECK(rowind.size() >= nz, DimensionError,
                  "CholmodLdlt: rowind has " << rowind.size() << " entries, colptr[n] = " << nz);
    cholmod_sparse* S =
        cholmod_allocate_sparse(std::size_t(n), std::size_t(n), nz > 0 ? nz : 1, 1, 1, 1, xtype, &common_);
    PROXIMA_CHECK(S, Error, "CholmodLdlt: cholmod_allocate_sparse failed for n = " << n << ", nnz = " << nz);
    std::memcpy(S->p, colptr.data(), sizeof(int) * std::size_t(n + 1));
    if (nz > 0) std::memcpy(S->i, rowind.data(), sizeof(int) * nz);
    return S;
  }

  cholmod_common common_;
  cholmod_sparse* A_ = nullptr;
  cholmod_factor* factor_ = nullptr;
  Index n_ = 0;
  double flops_ = 0, lnz_ = 0;
  bool factorized_ = false;
};

}  // namespace solver
}  // namespace proxima

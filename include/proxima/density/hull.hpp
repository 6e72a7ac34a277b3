// proxima/density/hull.hpp: a convex polytope in R^3 as linear inequalities, the proxy of the later LAAS
// planners (the CoM inside the convex hull of its reachable samples, in an end-effector frame).
//
//   P = { x : a_j . x <= b_j, j = 1..F },  |a_j| = 1;   as rows g(x) = b - A x >= 0 (constant Jacobian -A).
//
// g_j is the signed distance from x to facet j's plane (positive inside), so min_j g_j(x) is the depth
// of x inside P (its distance to the boundary for a point inside). Fitting from samples (qhull, then at
// most max_facets facets) is in density/hull_fit.hpp; this header needs nothing but Eigen.
#pragma once

#include <cmath>

#include "proxima/core/exception.hpp"
#include "proxima/core/fwd.hpp"

namespace proxima {

/// At most this many facets in a HullModel (the fit's default simplification target).
constexpr int kMaxHullFacets = 64;

struct HullModel {
  using Normals = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor, kMaxHullFacets, 3>;
  using Offsets = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxHullFacets, 1>;
  Normals A;  ///< unit outward normals, one row per facet
  Offsets b;  ///< offsets: a_j . x <= b_j inside

  HullModel() : A(0, 3), b(0) {}
  /// 4 <= rows <= kMaxHullFacets, unit rows (to 1e-9), finite.
  template <class DA, class Db>
  HullModel(const Eigen::MatrixBase<DA>& normals, const Eigen::MatrixBase<Db>& offsets) {
    PROXIMA_CHECK(normals.cols() == 3, DimensionError,
                  "HullModel: the normals have " << normals.cols() << " columns, expected 3");
    PROXIMA_CHECK(normals.rows() >= 4 && normals.rows() <= kMaxHullFacets, ValueError,
                  "HullModel: " << normals.rows() << " facets, expected 4 to " << kMaxHullFacets);
    PROXIMA_CHECK(offsets.size() == normals.rows(), DimensionError,
                  "HullModel: " << offsets.size() << " offsets for " << normals.rows() << " facets");
    PROXIMA_CHECK(normals.allFinite() && offsets.allFinite(), ValueError, "HullModel: not finite");
    for (Index j = 0; j < normals.rows(); ++j)
      PROXIMA_CHECK(std::abs(normals.row(j).norm() - 1) <= 1e-9, ValueError,
                    "HullModel: normal " << j << " has norm " << normals.row(j).norm() << ", expected 1");
    A = normals;
    b = offsets;
  }

  int num_facets() const { return int(A.rows()); }
  /// g = b - A x (num_facets() values, >= 0 inside).
  template <class Dx, class Dg>
  void calc(const Eigen::MatrixBase<Dx>& x, Eigen::MatrixBase<Dg>& g) const {
    g.noalias() = b - A * x;
  }
  /// min_j (b_j - a_j . x): the depth inside (> 0), negative outside.
  double margin(const Vec3d& x) const { return (b - A * x).minCoeff(); }
  bool contains(const Vec3d& x, double tol = 0) const { return margin(x) >= -tol; }
  bool operator==(const HullModel& o) const { return A == o.A && b == o.b; }
};

/// What the fit of density/hull_fit.hpp saw of the exact hull (written to hull files as provenance).
struct HullFitInfo {
  int hull_facets = 0;     ///< facets of the exact hull (after qhull's merging)
  int hull_vertices = 0;   ///< vertices of the exact hull
  double hull_volume = 0;  ///< m^3, of the exact hull
};

}  // namespace proxima

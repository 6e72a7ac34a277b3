// proxima/density/box.hpp: the axis-aligned box of a point cloud, the classic set-membership proxy.
//
//   B = { x : lower <= x <= upper },   lower_i = min_m x_m,i,   upper_i = max_m x_m,i
//
// over the training samples x_m (the CoM in an end-effector frame). As inequality rows g(x) >= 0:
//   g = (x - lower, upper - x)     (2 D rows, constant Jacobian (I; -I)).
#pragma once

#include <cmath>

#include "proxima/core/exception.hpp"
#include "proxima/core/fwd.hpp"

namespace proxima {

template <int D = 3>
struct BoxModel {
  using Vec = Eigen::Matrix<double, D, 1>;
  static constexpr int rows = 2 * D;
  Vec lower = Vec::Zero();
  Vec upper = Vec::Zero();

  BoxModel() = default;
  /// lower <= upper, both finite.
  BoxModel(const Vec& lo, const Vec& hi) : lower(lo), upper(hi) {
    PROXIMA_CHECK(lo.allFinite() && hi.allFinite(), ValueError, "BoxModel: the bounds are not finite");
    for (int i = 0; i < D; ++i)
      PROXIMA_CHECK(lo(i) <= hi(i), ValueError,
                    "BoxModel: lower[" << i << "] = " << lo(i) << " > upper[" << i << "] = " << hi(i));
  }

  bool contains(const Vec& x, double tol = 0) const {
    return (x.array() >= lower.array() - tol).all() && (x.array() <= upper.array() + tol).all();
  }
  /// g(x) = (x - lower, upper - x), >= 0 inside.
  template <class Dx, class Dg>
  void calc(const Eigen::MatrixBase<Dx>& x, Eigen::MatrixBase<Dg>& g) const {
    g.template head<D>() = x - lower;
    g.template tail<D>() = upper - x;
  }
  /// The smallest entry of g: the signed distance to the nearest face inside, negative outside.
  double margin(const Vec& x) const { return std::min((x - lower).minCoeff(), (upper - x).minCoeff()); }
  bool operator==(const BoxModel& o) const { return lower == o.lower && upper == o.upper; }
};

/// The bounding box of the columns of X (D x M, M >= 1, finite).
template <int D, class DX>
BoxModel<D> fit_box(const Eigen::MatrixBase<DX>& X) {
  PROXIMA_CHECK(X.rows() == D, DimensionError, "fit_box: X has " << X.rows() << " rows, expected " << D);
  PROXIMA_CHECK(X.cols() >= 1, ValueError, "fit_box: no samples");
  PROXIMA_CHECK(X.allFinite(), ValueError, "fit_box: the samples are not finite");
  return BoxModel<D>(X.rowwise().minCoeff(), X.rowwise().maxCoeff());
}

}  // namespace proxima

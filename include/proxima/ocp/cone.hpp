// proxima/ocp/cone.hpp: the friction cone rows of one contact point, as the OCP writes them.
//
// With fn = n.f and the tangential force ft = f - fn n, the exact cone |ft| <= mu fn is written
//   g0 = fn - f_min >= 0,   g1 = mu fn - |ft|^2 / (mu fn) >= 0      [, g2 = f_max - fn >= 0]
// (ConeForm::Concave, the default). For fn > 0, g1 >= 0 iff mu^2 fn^2 >= |ft|^2: the same set as the
// quadratic form (1 + mu^2) fn^2 - |f|^2 >= 0 of contact/friction_cone.hpp, but g1 is concave (mu fn
// minus the perspective of a convex function), so with the interior point's multipliers y <= 0 its
// curvature y d2g1 is positive semidefinite: the control blocks of the KKT matrix stay positive definite
// (the quadratic form's curvature is negative along n). g1 is homogeneous of degree 1, so it has the
// units of a force, like g0. It is undefined at fn <= 0: the evaluation then fails and the solver
// shortens its step (the interior point keeps fn >= f_min > 0 at its iterates).
//   dg1/df = mu n - (2 ft / fn - |ft|^2 n / fn^2) / mu
//   d2g1/df2 = -(2 / mu) [ P / fn - (ft n^T + n ft^T) / fn^2 + |ft|^2 n n^T / fn^3 ],   P = I - n n^T.
// ConeForm::Quadratic keeps FrictionCone's rows (g1 = (1 + mu^2) fn^2 - |f|^2) and the pyramid is
// FrictionCone's, both with g0 (or, for the pyramid, an added row) shifted by f_min.
#pragma once

#include "proxima/contact/friction_cone.hpp"

namespace proxima {
namespace ocp {

enum class ConeForm { Concave, Quadratic };

class PointCone {
 public:
  PointCone(const FrictionConed& cone, ConeForm form, double min_normal_force)
      : cone_(cone),
        concave_(form == ConeForm::Concave && cone.spec().model == ConeModel::Quadratic),
        fmin_(min_normal_force) {}

  const FrictionConed& cone() const { return cone_; }
  /// Rows: the cone's own, plus fn - f_min for the pyramid when f_min > 0.
  int rows() const { return cone_.rows() + (pyramid_min() ? 1 : 0); }

  /// g (rows() values); false where the concave form is undefined (fn <= 0).
  template <class Df, class Dg>
  bool calc(const Eigen::MatrixBase<Df>& f, Eigen::MatrixBase<Dg>& g) const {
    const Vec3d& n = cone_.normal();
    const double fn = n.dot(f);
    if (concave_) {
      if (!(fn > 0)) return false;
      const double mu = cone_.mu();
      const double q = f.squaredNorm() - fn * fn;
      g(0) = fn - fmin_;
      g(1) = mu * fn - q / (mu * fn);
      if (cone_.max_normal_force() > 0) g(2) = cone_.max_normal_force() - fn;
      return true;
    }
    cone_.calc(f, g.head(cone_.rows()));
    if (cone_.spec().model == ConeModel::Quadratic)
      g(0) -= fmin_;
    else if (pyramid_min())
      g(cone_.rows()) = fn - fmin_;
    return true;
  }

  /// dg_df (rows() x 3).
  template <class Df, class DJ>
  void calc_diff(const Eigen::MatrixBase<Df>& f, Eigen::MatrixBase<DJ>& J) const {
    const Vec3d& n = cone_.normal();
    if (concave_) {
      const double mu = cone_.mu(), fn = n.dot(f);
      const Vec3d ft = f - fn * n;
      const double q = ft.squaredNorm();
      J.row(0) = n.transpose();
      J.row(1) = (mu * n - (2 * ft / fn - (q / (fn * fn)) * n) / mu).transpose();
      if (cone_.max_normal_force() > 0) J.row(2) = -n.transpose();
      return;
    }
    Eigen::Matrix<double, Eigen::Dynamic, 3, 0, kMaxConeRows, 3> Jd(cone_.rows(), 3);
    cone_.calc_diff(f, Jd);
    J.topRows(cone_.rows()) = Jd;
    if (pyramid_min()) J.row(cone_.rows()) = n.transpose();
  }

  /// H += sum_r y_r d2 g_r / df2.
  template <class Df, class Dy>
  void add_hessian(const Eigen::MatrixBase<Df>& f, const Eigen::MatrixBase<Dy>& y, Mat3d& H) const {
    if (concave_) {
      const Vec3d& n = cone_.normal();
      const double mu = cone_.mu(), fn = n.dot(f);
      const Vec3d ft = f - fn * n;
      const double q = ft.squaredNorm();
      Mat3d P = -n * n.transpose();
      P.diagonal().array() += 1;
      const Mat3d D = P / fn - (ft * n.transpose() + n * ft.transpose()) / (fn * fn) +
                      (q / (fn * fn * fn)) * n * n.transpose();
      H += (-2 * y(1) / mu) * D;
      return;
    }
    cone_.add_hessian(y.head(cone_.rows()), H);
  }

 private:
  bool pyramid_min() const { return cone_.spec().model == ConeModel::Pyramid && fmin_ > 0; }
  FrictionConed cone_;
  bool concave_;
  double fmin_;
};

}  // namespace ocp
}  // namespace proxima

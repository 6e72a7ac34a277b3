// proxima/contact/friction_cone.hpp: friction cones at a contact point, in the world frame.
//
// At a point with unit normal n (pointing from the environment into the robot's body: the direction
// of a pushing force) and tangent basis (t1, t2), a force f = fn n + ft1 t1 + ft2 t2 satisfies
//   exact (paper's) quadratic cone:   |(ft1, ft2)| <= mu fn.
// Two representations are offered, both exact:
//   * smooth inequalities g(f) >= 0 (ConeModel::Quadratic), 2 rows:
//       g0 = fn = n.f,   g1 = mu^2 fn^2 - |ft|^2 = (1 + mu^2)(n.f)^2 - |f|^2,
//     with dg1/df = 2 (1 + mu^2)(n.f) n - 2 f and the constant Hessian 2 (1 + mu^2) n n^T - 2 I.
//     (g1 >= 0 alone is the double cone; g0 >= 0 keeps the upper nappe. At f = 0 both gradients
//     vanish or degenerate: a solver sees the apex as a corner, as with any exact cone.)
//   * a second-order cone: f is inside iff A f = (mu fn, ft1, ft2) lies in {(t, z) : |z| <= t};
//     soc_map() returns A and soc_margin(f) = mu fn - |ft| (differentiable where ft != 0).
// Inner linear pyramid with m facets (ConeModel::Pyramid), m rows:
//   g_j = mu' fn - d_j . f >= 0,  d_j = cos(2 pi j / m) t1 + sin(2 pi j / m) t2,  mu' = mu cos(pi / m),
// the regular m-gon of inradius mu' fn, whose vertices lie on the circle of radius mu fn: the pyramid
// is inscribed in the exact cone (lies inside it, touching it along m edges).
// Either model may add the row g = f_max - fn >= 0 (a bounded normal force, e.g. a grasp's grip).
// Values and Jacobians are written to caller-owned storage; nothing is allocated.
#pragma once

#include <cassert>
#include <cmath>
#include <string>
#include <string_view>

#include "proxima/core/config.hpp"
#include "proxima/core/exception.hpp"
#include "proxima/core/fwd.hpp"

namespace proxima {

enum class ConeModel { Quadratic, Pyramid };

inline const char* to_string(ConeModel m) {
  return m == ConeModel::Quadratic ? "quadratic" : "pyramid";
}

/// Parses "quadratic" or "pyramid"; throws FieldError (a ValueError) naming the string otherwise.
inline ConeModel cone_model_from_string(const std::string& s) {
  if (s == "quadratic") return ConeModel::Quadratic;
  if (s == "pyramid") return ConeModel::Pyramid;
  PROXIMA_THROW_FIELD("", "unknown cone model '" << s << "', expected quadratic or pyramid");
}

constexpr int kMaxConeFacets = 16;
constexpr int kMaxConeRows = kMaxConeFacets + 1;

/// Which cone, and how many facets for the pyramid (3 <= facets <= kMaxConeFacets).
struct ConeSpec {
  ConeModel model = ConeModel::Quadratic;
  int facets = 4;
  /// facets only matters for the pyramid: two quadratic cones are equal whatever their facets field.
  bool operator==(const ConeSpec& o) const {
    return model == o.model && (model == ConeModel::Quadratic || facets == o.facets);
  }
  bool operator!=(const ConeSpec& o) const { return !(*this == o); }
};

/// FieldError unless the friction coefficient is finite and > 0.
inline void check_friction(double mu, std::string_view field = "mu") {
  check_positive(mu, field);
}

/// FieldError unless a bound on the normal force is >= 0 (0: unbounded).
inline void check_max_normal_force(double f, std::string_view field = "max_normal_force") {
  PROXIMA_CHECK_FIELD(f >= 0, field, "expected >= 0 (0 for none), got " << f);
}

/// FieldError ("<field>.facets") unless 3 <= facets <= kMaxConeFacets.
inline void check_cone_spec(const ConeSpec& c, std::string_view field = "cone") {
  PROXIMA_CHECK_FIELD(c.facets >= 3 && c.facets <= kMaxConeFacets, field_path(field, "facets"),
                      "expected in [3, " << kMaxConeFacets << "], got " << c.facets);
}

template <class S>
class FrictionCone {
 public:
  using Rows = Eigen::Matrix<S, Eigen::Dynamic, 3, Eigen::RowMajor, kMaxConeRows, 3>;

  /// mu > 0; n: unit normal; t1: a unit tangent (orthogonal to n); max_normal_force: 0 for none,
  /// else > 0 (adds a last row f_max - n.f >= 0).
  FrictionCone(S mu, const Vec3<S>& n, const Vec3<S>& t1, ConeSpec spec = ConeSpec(),
               S max_normal_force = S(0))
      : mu_(mu), fmax_(max_normal_force), spec_(spec), n_(n), t1_(t1), t2_(n.cross(t1)) {
    using std::abs;
    using std::cos;
    using std::sin;
    check_friction(scalar_value(mu));
    check_max_normal_force(scalar_value(max_normal_force));
    check_cone_spec(spec, "");
    PROXIMA_CHECK(
        abs(n.norm() - S(1)) < S(1e-9) && abs(t1.norm() - S(1)) < S(1e-9) && abs(n.dot(t1)) < S(1e-9),
        ValueError, "FrictionCone: n and t1 must be orthonormal");
    if (spec.model == ConeModel::Pyramid) {
      const S pi = S(kPi);
      const S mu_in = mu * cos(pi / S(spec.facets));
      A_.resize(spec.facets + (fmax_ > S(0) ? 1 : 0), 3);
      for (int j = 0; j < spec.facets; ++j) {
        const S th = S(2) * pi * S(j) / S(spec.facets);
        A_.row(j) = (mu_in * n_ - cos(th) * t1_ - sin(th) * t2_).transpose();
      }
      if (fmax_ > S(0)) A_.row(spec.facets) = -n_.transpose();
    }
  }

  /// Number of rows of g.
  int rows() const {
    return (spec_.model == ConeModel::Quadratic ? 2 : spec_.facets) + (fmax_ > S(0) ? 1 : 0);
  }
  const ConeSpec& spec() const { return spec_; }
  S mu() const { return mu_; }
  S max_normal_force() const { return fmax_; }
  const Vec3<S>& normal() const { return n_; }
  const Vec3<S>& tangent1() const { return t1_; }
  const Vec3<S>& tangent2() const { return t2_; }

  /// g(f) (rows() values, >= 0 inside).
  template <class DF>
  void calc(const Eigen::MatrixBase<DF>& f, Eigen::Ref<VecX<S>> g) const {
    PROXIMA_CHECK(g.size() == rows(), DimensionError,
                  "FrictionCone::calc: g has size " << g.size() << ", expected rows() = " << rows());
    const S fn = n_.dot(f);
    if (spec_.model == ConeModel::Quadratic) {
      g(0) = fn;
      g(1) = (S(1) + mu_ * mu_) * fn * fn - f.squaredNorm();
      if (fmax_ > S(0)) g(2) = fmax_ - fn;
    } else {
      g.noalias() = A_ * f;
      if (fmax_ > S(0)) g(spec_.facets) += fmax_;
    }
  }

  /// dg_df (rows() x 3).
  template <class DF>
  void calc_diff(const Eigen::MatrixBase<DF>& f, Eigen::Ref<MatX<S>> dg_df) const {
    PROXIMA_CHECK(dg_df.rows() == rows() && dg_df.cols() == 3, DimensionError,
                  "FrictionCone::calc_diff: dg_df is " << dg_df.rows() << " x " << dg_df.cols()
                                                       << ", expected " << rows() << " x 3");
    if (spec_.model == ConeModel::Quadratic) {
      const S fn = n_.dot(f);
      dg_df.row(0) = n_.transpose();
      dg_df.row(1) = (S(2) * (S(1) + mu_ * mu_) * fn) * n_.transpose() - S(2) * f.transpose();
      if (fmax_ > S(0)) dg_df.row(2) = -n_.transpose();
    } else {
      dg_df = A_;
    }
  }

  /// H += sum_r lambda_r d2 g_r / df2 (only the quadratic row g1 has a Hessian, a constant one).
  template <class DL>
  void add_hessian(const Eigen::MatrixBase<DL>& lambda, Mat3<S>& H) const {
    if (spec_.model == ConeModel::Quadratic)
      H += lambda(1) * (S(2) * (S(1) + mu_ * mu_) * n_ * n_.transpose() - S(2) * Mat3<S>::Identity());
  }

  /// A with f in the cone iff A f = (t, z) satisfies |z| <= t: rows mu n^T, t1^T, t2^T.
  Mat3<S> soc_map() const {
    Mat3<S> A;
    A.row(0) = mu_ * n_.transpose();
    A.row(1) = t1_.transpose();
    A.row(2) = t2_.transpose();
    return A;
  }

  /// mu fn - |ft|: >= 0 inside the exact cone (a signed margin in newtons).
  template <class DF>
  S soc_margin(const Eigen::MatrixBase<DF>& f) const {
    using std::sqrt;
    const S a = t1_.dot(f), b = t2_.dot(f);
    return mu_ * n_.dot(f) - sqrt(a * a + b * b);
  }
  /// Gradient of soc_margin; at ft = 0 (the cone's axis) the subgradient mu n is returned.
  template <class DF>
  Vec3<S> soc_margin_gradient(const Eigen::MatrixBase<DF>& f) const {
    using std::sqrt;
    const S a = t1_.dot(f), b = t2_.dot(f);
    const S r = sqrt(a * a + b * b);
    if (r == S(0)) return mu_ * n_;
    return mu_ * n_ - (a / r) * t1_ - (b / r) * t2_;
  }

  /// Inside the exact quadratic cone (and under the bound), up to tol newtons.
  template <class DF>
  bool in_exact_cone(const Eigen::MatrixBase<DF>& f, S tol = S(0)) const {
    return soc_margin(f) >= -tol && (fmax_ == S(0) || n_.dot(f) <= fmax_ + tol);
  }

 private:
  S mu_;
  S fmax_;
  ConeSpec spec_;
  Vec3<S> n_, t1_, t2_;
  Rows A_;  // pyramid rows (and the bound row), empty for the quadratic model
};

using FrictionConed = FrictionCone<double>;

}  // namespace proxima

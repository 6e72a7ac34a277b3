// urdf2hpp/capsule_fit.hpp: capsules fitted to the collision geometry of a body.
//
// Two fits. fit_surface_capsule (the default of urdf2hpp): a least-squares fit to the surface. The
// surface is sampled uniformly by area (a deterministic low-discrepancy set on every triangle); for a
// candidate axis u through the area-weighted centroid of the samples' projection, the radius is the
// weighted mean radial distance and the segment spans the axial extent shortened by r at both ends;
// the candidate minimising the weighted mean of (dist(x, segment) - r)^2 wins. Corners of box-like
// cross-sections stick out of such a capsule and its sides bulge past flat faces: it approximates the
// geometry, it does not bound it.
//
// fit_bounding_capsule: the least-volume bounding capsule. For a candidate axis u, the radius r is that
// of the smallest circle enclosing the points projected on the plane orthogonal to u (Welzl's
// algorithm, iterative form), centred on the line through that circle's centre along u. The segment
// [t_lo, t_hi] on that line is the shortest one keeping every point within r of it: a point at axial
// coordinate t and radial distance rho needs t_lo <= t + sqrt(r^2 - rho^2) and
// t_hi >= t - sqrt(r^2 - rho^2). When t_lo > t_hi the capsule degenerates to a ball around the
// midpoint. Candidate axes: the body frame's x, y, z and the three principal axes of the points; the
// capsule of least volume wins. The result contains every point.
#pragma once

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <vector>

#include "proxima/core/config.hpp"
#include "proxima/core/fwd.hpp"

namespace urdf2hpp {

using proxima::kPi;

struct FittedCapsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  double radius = 0.0;
  double volume() const {
    return kPi * radius * radius * (b - a).norm() + 4.0 / 3.0 * kPi * radius * radius * radius;
  }
};

namespace detail {

struct Circle {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  double r = -1.0;
  bool contains(const Eigen::Vector2d& p) const { return (p - c).norm() <= r * (1 + 1e-12) + 1e-15; }
};

inline Circle circle2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return Circle{0.5 * (a + b), 0.5 * (a - b).norm()};
}

inline Circle circle3(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const Eigen::Vector2d ab = b - a, ac = c - a;
  const double d = 2.0 * (ab.x() * ac.y() - ab.y() * ac.x());
  if (std::abs(d) < 1e-18) {  // collinear: the circle on the farthest pair
    Circle best = circle2(a, b);
    for (const Circle& k : {circle2(a, c), circle2(b, c)})
      if (k.r > best.r) best = k;
    return best;
  }
  const double ab2 = ab.squaredNorm(), ac2 = ac.squaredNorm();
  const Eigen::Vector2d o(ac.y() * ab2 - ab.y() * ac2, ab.x() * ac2 - ac.x() * ab2);
  const Eigen::Vector2d center = a + o / d;
  return Circle{center, std::max({(a - center).norm(), (b - center).norm(), (c - center).norm()})};
}

/// Smallest enclosing circle; `pts` is shuffled deterministically first (expected linear time).
inline Circle min_enclosing_circle(std::vector<Eigen::Vector2d> pts) {
  std::uint64_t s = 0x9E3779B97F4A7C15ull;
  for (std::size_t i = pts.size(); i > 1; --i) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    std::swap(pts[i - 1], pts[(s >> 33) % i]);
  }
  Circle c;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (c.r >= 0 && c.contains(pts[i])) continue;
    c = Circle{pts[i], 0.0};
    for (std::size_t j = 0; j < i; ++j) {
      if (c.contains(pts[j])) continue;
      c = circle2(pts[i], pts[j]);
      for (std::size_t k = 0; k < j; ++k)
        if (!c.contains(pts[k])) c = circle3(pts[i], pts[j], pts[k]);
    }
  }
  return c;
}

inline FittedCapsule fit_along(const std::vector<Eigen::Vector3d>& pts, const Eigen::Vector3d& u_) {
  const Eigen::Vector3d u = u_.normalized();
  Eigen::Vector3d v = std::abs(u.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  v = (v - v.dot(u) * u).normalized();
  const Eigen::Vector3d w = u.cross(v);
  std::vector<Eigen::Vector2d> flat;
  flat.reserve(pts.size());
  for (const auto& p : pts) flat.emplace_back(p.dot(v), p.dot(w));
  const Circle circ = min_enclosing_circle(flat);
  const double r = std::max(circ.r, 0.0);
  double lo = 1e300, hi = -1e300;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const double t = pts[i].dot(u);
    const double rho2 = (flat[i] - circ.c).squaredNorm();
    const double h = std::sqrt(std::max(r * r - rho2, 0.0));
    lo = std::min(lo, t + h);
    hi = std::max(hi, t - h);
  }
  const Eigen::Vector3d base = circ.c.x() * v + circ.c.y() * w;
  FittedCapsule cap;
  if (lo <= hi) {
    cap.a = base + lo * u;
    cap.b = base + hi * u;
    cap.radius = r;
  } else {
    const Eigen::Vector3d m = base + 0.5 * (lo + hi) * u;
    cap.a = cap.b = m;
    double rr = 0;
    for (const auto& p : pts) rr = std::max(rr, (p - m).norm());
    cap.radius = rr;
  }
  return cap;
}

}  // namespace detail

inline FittedCapsule fit_bounding_capsule(const std::vector<Eigen::Vector3d>& pts) {
  FittedCapsule best;
  if (pts.empty()) return best;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= double(pts.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) C += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  std::vector<Eigen::Vector3d> axes = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                       Eigen::Vector3d::UnitZ()};
  for (int k = 2; k >= 0; --k) {
    Eigen::Vector3d e = es.eigenvectors().col(k);
    // A deterministic sign: largest component positive.
    Eigen::Index i;
    e.cwiseAbs().maxCoeff(&i);
    if (e(i) < 0) e = -e;
    axes.push_back(e);
  }
  bool first = true;
  for (const auto& u : axes) {
    const FittedCapsule c = detail::fit_along(pts, u);
    if (first || c.volume() < best.volume() * (1 - 1e-9)) {
      best = c;
      first = false;
    }
  }
  return best;
}

struct SurfaceSample {
  Eigen::Vector3d x;
  double w;
};

/// Area-uniform deterministic samples of a triangle soup, about one per spacing^2 of area.
inline std::vector<SurfaceSample> sample_surface(const std::vector<Eigen::Vector3d>& v,
                                                 const std::vector<std::array<int, 3>>& f, double spacing) {
  std::vector<SurfaceSample> out;
  const double a1 = 0.7548776662466927, a2 = 0.5698402909980532;  // R2 sequence (plastic number)
  for (const auto& t : f) {
    const Eigen::Vector3d &A = v[t[0]], &B = v[t[1]], &C = v[t[2]];
    const double area = 0.5 * (B - A).cross(C - A).norm();
    if (!(area > 0)) continue;
    const int n = std::max(1, int(std::lround(area / (spacing * spacing))));
    for (int k = 0; k < n; ++k) {
      double u = std::fmod(0.5 + (k + 1) * a1, 1.0), w = std::fmod(0.5 + (k + 1) * a2, 1.0);
      if (u + w > 1) {
        u = 1 - u;
        w = 1 - w;
      }
      out.push_back({A + u * (B - A) + w * (C - A), area / n});
    }
  }
  return out;
}

namespace detail {

inline std::vector<Eigen::Vector3d> candidate_axes(const std::vector<SurfaceSample>& s) {
  double W = 0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : s) {
    mean += p.w * p.x;
    W += p.w;
  }
  mean /= W;
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& p : s) C += p.w * (p.x - mean) * (p.x - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  std::vector<Eigen::Vector3d> axes = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                       Eigen::Vector3d::UnitZ()};
  for (int k = 2; k >= 0; --k) {
    Eigen::Vector3d e = es.eigenvectors().col(k);
    Eigen::Index i;
    e.cwiseAbs().maxCoeff(&i);
    if (e(i) < 0) e = -e;
    axes.push_back(e);
  }
  return axes;
}

inline double point_segment_distance(const Eigen::Vector3d& x, const Eigen::Vector3d& a,
                                     const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double L2 = d.squaredNorm();
  const double t = L2 > 0 ? std::min(1.0, std::max(0.0, (x - a).dot(d) / L2)) : 0.0;
  return (a + t * d - x).norm();
}

inline FittedCapsule surface_fit_along(const std::vector<SurfaceSample>& s, const Eigen::Vector3d& u_,
                                       double& residual) {
  const Eigen::Vector3d u = u_.normalized();
  Eigen::Vector3d v = std::abs(u.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  v = (v - v.dot(u) * u).normalized();
  const Eigen::Vector3d w = u.cross(v);
  double W = 0;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  double tmin = 1e300, tmax = -1e300;
  for (const auto& p : s) {
    c += p.w * Eigen::Vector2d(p.x.dot(v), p.x.dot(w));
    W += p.w;
    tmin = std::min(tmin, p.x.dot(u));
    tmax = std::max(tmax, p.x.dot(u));
  }
  c /= W;
  double r = 0;
  for (const auto& p : s) r += p.w * (Eigen::Vector2d(p.x.dot(v), p.x.dot(w)) - c).norm();
  r /= W;
  const Eigen::Vector3d base = c.x() * v + c.y() * w;
  FittedCapsule cap;
  if (tmin + r <= tmax - r) {
    cap.a = base + (tmin + r) * u;
    cap.b = base + (tmax - r) * u;
    cap.radius = r;
  } else {
    cap.a = cap.b = base + 0.5 * (tmin + tmax) * u;
    double rr = 0;
    for (const auto& p : s) rr += p.w * (p.x - cap.a).norm();
    cap.radius = rr / W;
  }
  residual = 0;
  for (const auto& p : s) {
    const double e = point_segment_distance(p.x, cap.a, cap.b) - cap.radius;
    residual += p.w * e * e;
  }
  residual /= W;
  return cap;
}

}  // namespace detail

inline FittedCapsule fit_surface_capsule(const std::vector<SurfaceSample>& s) {
  FittedCapsule best;
  double best_res = 1e300;
  for (const auto& u : detail::candidate_axes(s)) {
    double res;
    const FittedCapsule c = detail::surface_fit_along(s, u, res);
    if (res < best_res * (1 - 1e-9)) {
      best = c;
      best_res = res;
    }
  }
  return best;
}

}  // namespace urdf2hpp

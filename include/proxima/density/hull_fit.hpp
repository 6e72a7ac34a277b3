// proxima/density/hull_fit.hpp: the convex hull of a 3-D point cloud (qhull), simplified to at most
// max_facets facets that still contain every point.
//
// 1. qhull (Debian libqhull-dev, the reentrant C library libqhull_r; link Qhull::qhull_r) computes the
//    hull of the samples with its default merging of coplanar facets: F facets with unit outward
//    normals n_f and areas a_f, and the hull's vertices v.
// 2. F <= max_facets: the facets are the model (b_f = max_v n_f . v, the facet's own plane).
//    Otherwise the normals are clustered into max_facets directions by an area-weighted k-means on the
//    sphere (farthest-point seeding from the largest facet, then Lloyd steps d_j = normalize(sum a_f n_f)
//    over the facets nearest to d_j, 50 at most), and each direction gets its support value
//    b_j = max_v d_j . v. The result {x : d_j . x <= b_j} is an outer approximation of the hull by
//    supporting planes: it contains every sample, and is the hull itself when F <= max_facets.
// Deterministic: the same points (in the same order) give the same model.
#pragma once

#include <algorithm>
#include <cstdio>
#include <vector>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

#include "proxima/core/exception.hpp"
#include "proxima/density/hull.hpp"

namespace proxima {

/// The hull of the columns of X (3 x M, M >= 4, finite, not coplanar), with at most max_facets facets.
template <class DX>
HullModel fit_hull(const Eigen::MatrixBase<DX>& X, int max_facets = kMaxHullFacets,
                   HullFitInfo* info = nullptr) {
  PROXIMA_CHECK(X.rows() == 3, DimensionError, "fit_hull: X has " << X.rows() << " rows, expected 3");
  PROXIMA_CHECK(X.cols() >= 4, ValueError, "fit_hull: " << X.cols() << " samples, expected at least 4");
  PROXIMA_CHECK(X.allFinite(), ValueError, "fit_hull: the samples are not finite");
  PROXIMA_CHECK(max_facets >= 4 && max_facets <= kMaxHullFacets, ValueError,
                "fit_hull: max_facets = " << max_facets << ", expected 4 to " << kMaxHullFacets);
  std::vector<coordT> pts(std::size_t(3 * X.cols()));
  for (Index m = 0; m < X.cols(); ++m)
    for (int i = 0; i < 3; ++i) pts[std::size_t(3 * m + i)] = X(i, m);

  std::vector<Vec3d> normals, vertices;
  std::vector<double> areas;
  double volume = 0;
  {
    qhT qh_storage;
    qhT* qh = &qh_storage;
    qh_zero(qh, stderr);
    char options[] = "qhull FA";  // FA: facet areas and the total volume
    const int rc = qh_new_qhull(qh, 3, int(X.cols()), pts.data(), False, options, nullptr, nullptr);
    if (rc == 0) {
      facetT* facet;
      FORALLfacets {
        normals.emplace_back(facet->normal[0], facet->normal[1], facet->normal[2]);
        areas.push_back(qh_facetarea(qh, facet));
      }
      vertexT* vertex;
      FORALLvertices {
        vertices.emplace_back(vertex->point[0], vertex->point[1], vertex->point[2]);
      }
      volume = qh->totvol;
    }
    qh_freeqhull(qh, !qh_ALL);
    int curlong = 0, totlong = 0;
    qh_memfreeshort(qh, &curlong, &totlong);
    PROXIMA_CHECK(rc == 0, ValueError,
                  "fit_hull: qhull failed (exit code " << rc << "; are the samples coplanar?)");
  }
  const int F = int(normals.size());
  if (info) {
    info->hull_facets = F;
    info->hull_vertices = int(vertices.size());
    info->hull_volume = volume;
  }

  std::vector<Vec3d> dirs;
  if (F <= max_facets) {
    dirs = normals;
  } else {
    // Farthest-point seeding: the largest facet first, then the facet whose normal is farthest (by
    // area-weighted angular gap 1 - max_j d_j . n) from the directions chosen so far.
    std::vector<double> gap(std::size_t(F), 2.0);
    int first = int(std::max_element(areas.begin(), areas.end()) - areas.begin());
    dirs.push_back(normals[std::size_t(first)]);
    while (int(dirs.size()) < max_facets) {
      int best = 0;
      double best_score = -1;
      for (int f = 0; f < F; ++f) {
        gap[std::size_t(f)] = std::min(gap[std::size_t(f)], 1 - dirs.back().dot(normals[std::size_t(f)]));
        const double score = areas[std::size_t(f)] * gap[std::size_t(f)];
        if (score > best_score) {
          best_score = score;
          best = f;
        }
      }
      dirs.push_back(normals[std::size_t(best)]);
    }
    std::vector<int> owner(std::size_t(F), -1);
    for (int it = 0; it < 50; ++it) {
      bool changed = false;
      for (int f = 0; f < F; ++f) {
        int best = 0;
        double best_dot = -2;
        for (int j = 0; j < max_facets; ++j) {
          const double d = dirs[std::size_t(j)].dot(normals[std::size_t(f)]);
          if (d > best_dot) {
            best_dot = d;
            best = j;
          }
        }
        if (owner[std::size_t(f)] != best) changed = true;
        owner[std::size_t(f)] = best;
      }
      if (!changed && it > 0) break;
      std::vector<Vec3d> sum(std::size_t(max_facets), Vec3d::Zero());
      for (int f = 0; f < F; ++f)
        sum[std::size_t(owner[std::size_t(f)])] += areas[std::size_t(f)] * normals[std::size_t(f)];
      for (int j = 0; j < max_facets; ++j)
        if (sum[std::size_t(j)].norm() > 0) dirs[std::size_t(j)] = sum[std::size_t(j)].normalized();
    }
  }
  HullModel::Normals A(Index(dirs.size()), 3);
  HullModel::Offsets b(Index(dirs.size()));
  for (std::size_t j = 0; j < dirs.size(); ++j) {
    const Vec3d d = dirs[j].normalized();
    double support = -1e300;
    for (const Vec3d& v : vertices) support = std::max(support, d.dot(v));
    A.row(Index(j)) = d.transpose();
    b(Index(j)) = support;
  }
  return HullModel(A, b);
}

}  // namespace proxima

// proxima/ocp/proxy.hpp: the feasibility proxies of the centroidal OCP, one per end-effector, as one
// std::variant.
//
// Every proxy reads the CoM in the frame of an end-effector in contact, placed at M_i = (R_i, p_i):
//   c_i = R_i^T (c - p_i),   dc_i/dc = R_i^T   (the one chain rule: a world gradient is R_i g_i, a world
//                                                Hessian R_i H_i R_i^T, a world Jacobian row J_i R_i^T).
// The four proxies:
//   none  no term (the paper's Fig. 5 without the log-density);
//   gmm   the cost -log p_i(c_i) of the learned mixture (density/gmm.hpp), with its exact Hessian, and
//         optionally the floor rows g = log p_i(c_i) - tau_i >= 0 (GmmProxy::floors, NaN: none; in
//         the phases of GmmProxy::floor_phases, all if empty; docs/ocp.md#log-density-floor),
//         evaluated by the stage (stage.hpp) with its mixture workspace;
//   box   the rows g = (c_i - lower, upper - c_i) >= 0 of the samples' bounding box (density/box.hpp);
//   hull  the rows g = b - A c_i >= 0 of the samples' convex hull (density/hull.hpp).
// A proxy holds the models of all four end-effectors (an end-effector never in contact may have none).
#pragma once

#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "proxima/core/exception.hpp"
#include "proxima/density/box.hpp"
#include "proxima/density/gmm.hpp"
#include "proxima/density/hull.hpp"
#include "proxima/robots/end_effectors.hpp"

namespace proxima {
namespace ocp {

enum class ProxyKind { None, Gmm, Box, Hull };

inline const char* to_string(ProxyKind k) {
  switch (k) {
    case ProxyKind::None:
      return "none";
    case ProxyKind::Gmm:
      return "gmm";
    case ProxyKind::Box:
      return "box";
    case ProxyKind::Hull:
      return "hull";
  }
  return "?";
}

inline ProxyKind proxy_kind_from_string(const std::string& s) {
  for (ProxyKind k : {ProxyKind::None, ProxyKind::Gmm, ProxyKind::Box, ProxyKind::Hull})
    if (s == to_string(k)) return k;
  PROXIMA_THROW(ValueError, "unknown proxy '" << s << "', expected one of none, gmm, box, hull");
}

template <class M>
using PerEndEffector = std::array<std::optional<M>, kNumEndEffectors>;

struct NoProxy {};
struct GmmProxy {
  PerEndEffector<GmmModel<double, 3>> models;
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  /// tau_i of the floor row log p_i(c_i) - tau_i >= 0 of each end-effector in contact; NaN: no row.
  std::array<double, kNumEndEffectors> floors{kNaN, kNaN, kNaN, kNaN};
  /// Where the floor rows are: per phase of the sequence, whether each end-effector has its row there;
  /// empty: in every phase (the planner's adaptive floor places them where they are needed).
  std::vector<std::array<bool, kNumEndEffectors>> floor_phases;
};
struct BoxProxy {
  PerEndEffector<BoxModel<3>> models;
};
struct HullProxy {
  PerEndEffector<HullModel> models;
};

/// The placement of an end-effector in contact, and the CoM in its frame.
struct ContactFrame {
  EndEffector ee = EndEffector::RF;
  Mat3d R = Mat3d::Identity();
  Vec3d p = Vec3d::Zero();
  Vec3d com_in_frame(const Vec3d& c) const { return R.transpose() * (c - p); }
};

class Proxy {
 public:
  using Variant = std::variant<NoProxy, GmmProxy, BoxProxy, HullProxy>;

  Proxy() = default;
  Proxy(Variant v) : v_(std::move(v)) {}  // NOLINT: implicit from each alternative

  ProxyKind kind() const { return ProxyKind(v_.index()); }
  const Variant& variant() const { return v_; }
  /// Whether end-effector e has a model (always true for none).
  bool has(EndEffector e) const {
    return std::visit(
        [e](const auto& p) -> bool {
          if constexpr (std::is_same_v<std::decay_t<decltype(p)>, NoProxy>)
            return true;
          else
            return p.models[std::size_t(index(e))].has_value();
        },
        v_);
  }
  /// Inequality rows g >= 0 for end-effector e in contact in phase `phase` (0 for none, 1 for gmm with
  /// a floor there).
  int rows(EndEffector e, Index phase) const {
    if (std::get_if<GmmProxy>(&v_)) return gmm_floor(e, phase) ? 1 : 0;
    if (const auto* b = std::get_if<BoxProxy>(&v_)) return b->models[std::size_t(index(e))] ? 6 : 0;
    if (const auto* h = std::get_if<HullProxy>(&v_)) {
      const auto& m = h->models[std::size_t(index(e))];
      return m ? m->num_facets() : 0;
    }
    return 0;
  }
  /// tau_e of the floor row log p_e(c_e) - tau_e >= 0 (gmm with a model and a floor for e), else null.
  const double* gmm_floor(EndEffector e) const {
    const auto* g = std::get_if<GmmProxy>(&v_);
    const auto i = std::size_t(index(e));
    return g && g->models[i] && !std::isnan(g->floors[i]) ? &g->floors[i] : nullptr;
  }
  /// The same, if e's floor row is in phase `phase` (GmmProxy::floor_phases).
  const double* gmm_floor(EndEffector e, Index phase) const {
    const double* tau = gmm_floor(e);
    if (!tau) return nullptr;
    const auto& where = std::get<GmmProxy>(v_).floor_phases;
    if (where.empty()) return tau;
    return phase >= 0 && std::size_t(phase) < where.size() && where[std::size_t(phase)][std::size_t(index(e))]
               ? tau
               : nullptr;
  }
  /// Whether the gmm floor rows are placed by phase (GmmProxy::floor_phases not empty: the planner's
  /// adaptive floor, ocp/floor.hpp).
  bool floors_by_phase() const {
    const auto* g = std::get_if<GmmProxy>(&v_);
    return g && !g->floor_phases.empty();
  }
  const GmmModel<double, 3>* gmm(EndEffector e) const {
    const auto* g = std::get_if<GmmProxy>(&v_);
    return g && g->models[std::size_t(index(e))] ? &*g->models[std::size_t(index(e))] : nullptr;
  }

  /// The linear rows g(c) >= 0 of frame f (box, hull) at the world CoM c (rows(f.ee) values); their
  /// Jacobian with respect to c (rows x 3) is rows_jacobian's. The gmm floor is the stage's (stage.hpp).
  template <class Dg>
  void calc_rows(const ContactFrame& f, const Vec3d& c, Eigen::MatrixBase<Dg>& g) const {
    const Vec3d ci = f.com_in_frame(c);
    if (const auto* b = std::get_if<BoxProxy>(&v_)) {
      const auto& m = *b->models[std::size_t(index(f.ee))];
      auto gb = g.template head<6>();
      m.calc(ci, gb);
    } else if (const auto* h = std::get_if<HullProxy>(&v_)) {
      const auto& m = *h->models[std::size_t(index(f.ee))];
      auto gh = g.head(m.num_facets());
      m.calc(ci, gh);
    }
  }
  template <class DJ>
  void rows_jacobian(const ContactFrame& f, Eigen::MatrixBase<DJ>& J) const {
    if (std::get_if<BoxProxy>(&v_)) {
      J.template topRows<3>() = f.R.transpose();
      J.template bottomRows<3>() = -f.R.transpose();
    } else if (const auto* h = std::get_if<HullProxy>(&v_)) {
      const auto& m = *h->models[std::size_t(index(f.ee))];
      J.topRows(m.num_facets()).noalias() = -m.A * f.R.transpose();
    }
  }

 private:
  Variant v_;
};

/// -log p_i(c_i) at the world CoM c and, if asked, its world gradient and Hessian (exact, indefinite
/// in general): dcost_dc = -R_i g_i, d2cost_dc2 = -R_i H_i R_i^T.
inline double neg_log_density(const GmmModel<double, 3>& m, GmmData<double, 3>& d, const ContactFrame& f,
                              const Vec3d& c, Vec3d* grad = nullptr, Mat3d* hess = nullptr) {
  const Vec3d ci = f.com_in_frame(c);
  if (!grad) return -log_pdf(m, d, ci);
  Vec3d gi;
  double v;
  if (hess) {
    Mat3d Hi;
    v = -log_pdf_hessian(m, d, ci, gi, Hi);
    *hess = -(f.R * Hi * f.R.transpose());
  } else {
    v = -log_pdf_gradient(m, d, ci, gi);
  }
  *grad = -(f.R * gi);
  return v;
}

}  // namespace ocp
}  // namespace proxima

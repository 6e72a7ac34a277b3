// proxima/ocp/stage.hpp: one shooting interval of the centroidal OCP, as a Model/Data pair.
//
// Interval k of length h, in phase s, with the n contact points p_1..p_n of s (world frame) and the
// end-effectors in contact with their placements M_i = (R_i, p_i). Stage variables z = (x_k, u_k),
// x = (c, cdot, L), u = (f_1, ..., f_n) (world forces, constant on the interval).
//
// Cost (the paper's eq. 5 by the rectangle rule: the integrand at the start of the interval, weight h):
//   l_k = h [ w_x |e|^2 - sum_i eta_i log p_i(R_i^T (c - p_i)) + w_u |f|^2 + w_i f^T P f ],
//   e = xdot = f(x, u) = (cdot, F/m + g, tau - c x F)
// with F = sum f_j, tau = sum p_j x f_j (the log-density only with the gmm proxy; eta_i = 1 for a
// foot, w_h for a gripper, StageModel::log_density_weight). With r_j = p_j - c,
// J = de/dz and [a]x the cross-product matrix, the exact Hessian of w_x |e|^2 is 2 w_x (J^T J + S) with
//   (c, c): [F]x^T [F]x   (cdot, cdot): I   (c, f_j): [F]x^T [r_j]x + [e_L]x
//   (f_i, f_j): I/m^2 + [r_i]x^T [r_j]x
// (S, the curvature of e_L = tau - c x F weighted by e_L itself, only in (c, f_j)). The two force
// regularisations are constant quadratics: w_u |f|^2 on every force, w_i f^T P f on the internal forces
// only (P the projector of internal_force_projector, constant per phase), Hessians 2 w_u I and 2 w_i P.
// Defect: x_{k+1} - Phi(x_k, u_k), Phi the RK4 step of centroidal/rk4.hpp (value and first derivatives).
// For these dynamics RK4 is exact: with F and tau constant, xdot = A(F) x + b(u) with A nilpotent
// (A^3 = 0), so the 4th-order Taylor polynomial RK4 reproduces is the exact flow, for any number of
// sub-steps. Its closed form
//   c+ = c + h cdot + h^2/2 a,   cdot+ = cdot + h a,   L+ = L + h tau - (h c + h^2/2 cdot) x F - h^3/6 g x F
// (a = F/m + g) gives the second-order sensitivities: the only nonzero blocks of d2(y^T Phi)/dz2 are
//   (c, f_j) = h [y_L]x,   (cdot, f_j) = h^2/2 [y_L]x      (y_L: the multipliers of the L rows).
// Inequalities g >= 0: the friction cone rows of each point (contact/friction_cone.hpp) on u_k, then
// the proxy rows of each end-effector in contact on c_k (box, hull; none for gmm and none).
#pragma once

#include <memory>
#include <vector>

#include "proxima/centroidal/dynamics.hpp"
#include "proxima/centroidal/rk4.hpp"
#include "proxima/ocp/cone.hpp"
#include "proxima/ocp/proxy.hpp"

namespace proxima {
namespace ocp {

using Dynamics = CentroidalModel<double>;
using Vec9d = Vec9<double>;

struct StageModel {
  Index interval = 0;
  Index phase = 0;
  double h = 0;    ///< s
  double wx = 10;  ///< weight of |xdot|^2
  double wu = 0;   ///< weight of |f|^2, the forces in N (OcpOptions::wu / (m |g|)^2)
  double wl = 1;   ///< weight of |Ldot|^2 in |xdot|^2 (OcpOptions::wl / m^2)
  double wi = 0;   ///< weight of |P f|^2, the internal forces (OcpOptions::wi / (m |g|)^2)
  double wh = 1;   ///< weight of a gripper's -log p_i (OcpOptions::wh; a foot's: 1)
  std::shared_ptr<const MatXd> internal;  ///< P (3n square), internal_force_projector of the points; with wi
  int substeps = 1;                       ///< RK4 sub-steps
  double force_scale = 1;                 ///< N: the controls are the forces divided by this (u = f / s_f)
  Dynamics dynamics{1.0};                 ///< mass, gravity, the contact points (3 x n)
  std::vector<PointCone> cones;           ///< one per contact point, in units of u
  std::vector<int> cone_rows;             ///< rows of each cone
  std::vector<ContactFrame> frames;       ///< end-effectors in contact
  std::vector<int> proxy_rows;            ///< rows of each frame's proxy
  std::vector<int> mixture;               ///< index in StageData::gmm of each frame's mixture (-1: none)
  int num_cone_rows = 0;
  int num_proxy_rows = 0;

  Index nu() const { return dynamics.nu(); }
  Index num_points() const { return dynamics.num_points(); }
  int num_ineq() const { return num_cone_rows + num_proxy_rows; }
  /// The weight of frame f's -log p_i in the cost.
  double log_density_weight(const ContactFrame& f) const { return is_foot(f.ee) ? 1.0 : wh; }
};

struct StageData {
  Rk4Data<Dynamics> rk4;
  CentroidalData<double> dyn;
  Vec9d xdot = Vec9d::Zero();
  std::vector<GmmData<double, 3>> gmm;  ///< one per frame with a mixture (gmm proxy)
  std::vector<Mat3d> gmm_hessians;      ///< d2(-log p_i)/dc2 per frame with a mixture (stage_cost's)
  Dynamics::Control u;
  Dynamics::Control pf;  ///< P f (with wi)

  StageData(const StageModel& m, const Proxy& proxy)
      : rk4(m.dynamics), dyn(m.dynamics), u(m.nu()), pf(m.nu()) {
    gmm.reserve(m.frames.size());
    for (const auto& f : m.frames)
      if (const auto* g = proxy.gmm(f.ee)) gmm.emplace_back(*g);
    gmm_hessians.assign(gmm.size(), Mat3d::Zero());
  }
};

/// P = I - G^+ G, the orthogonal projector onto the point forces f = (f_1, ..., f_n) that exert no net
/// wrench, G f = (sum f_j, sum p_j x f_j) = 0: the internal forces by which contacts squeeze against
/// each other. The dynamics see G f only, so nothing else in the OCP bounds P f. (The torque is taken
/// about the points' centroid, which changes G by an invertible row operation, not its kernel.)
inline MatXd internal_force_projector(const Eigen::Ref<const Eigen::Matrix3Xd>& points) {
  const Index n = points.cols();
  const Vec3d centroid = n > 0 ? Vec3d(points.rowwise().mean()) : Vec3d::Zero();
  MatXd G(6, 3 * n);
  for (Index j = 0; j < n; ++j) {
    G.block<3, 3>(0, 3 * j).setIdentity();
    G.block<3, 3>(3, 3 * j) = skew(Vec3d(points.col(j) - centroid));
  }
  Eigen::JacobiSVD<MatXd> svd(G, Eigen::ComputeFullV);
  svd.setThreshold(1e-10);
  const Index r = svd.rank();
  const auto K = svd.matrixV().rightCols(3 * n - r);  // an orthonormal basis of ker G
  return K * K.transpose();
}

namespace detail {
inline Mat3d cross_t_cross(const Vec3d& a, const Vec3d& b) {  // [a]x^T [b]x = (a.b) I - b a^T
  Mat3d m = -b * a.transpose();
  m.diagonal().array() += a.dot(b);
  return m;
}
}  // namespace detail

/// xdot = f(x_k, s_f u_k) into data.xdot (and F, tau in data.dyn; the forces s_f u_k in data.u).
inline void stage_xdot(const StageModel& m, StageData& d, const Eigen::Ref<const Vec9d>& x,
                       const Eigen::Ref<const VecXd>& u) {
  d.u = m.force_scale * u;
  m.dynamics.calc(d.dyn, x, d.u, d.xdot);
}

/// l_k; with the gradient, also dl_dx (9) and dl_du (nu); with store_gmm_hessians as well, each
/// log-density's Hessian d2(-log p_i)/dc2 from the same evaluation, into d.gmm_hessians (for
/// stage_cost_hessian at this point).
inline double stage_cost(const StageModel& m, StageData& d, const Proxy& proxy,
                         const Eigen::Ref<const Vec9d>& x, const Eigen::Ref<const VecXd>& u,
                         Vec9d* dl_dx = nullptr, Dynamics::Control* dl_du = nullptr,
                         bool store_gmm_hessians = false) {
  stage_xdot(m, d, x, u);
  const Vec3d c = x.head<3>();
  double l = m.wx * (d.xdot.head<6>().squaredNorm() + m.wl * d.xdot.tail<3>().squaredNorm()) +
             m.wu * d.u.squaredNorm();
  if (m.wi > 0) {
    d.pf.noalias() = *m.internal * d.u;
    l += m.wi * d.u.dot(d.pf);
  }
  if (dl_dx) {
    const double s = 2 * m.wx * m.h;
    const Vec3d eL = m.wl * d.xdot.tail<3>();
    // de/dc^T e_L = [F]x^T e_L = e_L x F
    dl_dx->head<3>() = s * eL.cross(d.dyn.F);
    dl_dx->segment<3>(3) = s * d.xdot.head<3>();
    dl_dx->tail<3>().setZero();
    const Vec3d ev = d.xdot.segment<3>(3) * m.dynamics.inv_mass;
    for (Index j = 0; j < m.num_points(); ++j) {
      const Vec3d r = m.dynamics.points.col(j) - c;
      // [r]x^T e_L = e_L x r
      dl_du->segment<3>(3 * j) =
          m.force_scale * (s * (ev + eL.cross(r)) + (2 * m.wu * m.h) * d.u.segment<3>(3 * j));
    }
    if (m.wi > 0) *dl_du += (2 * m.wi * m.h * m.force_scale) * d.pf;
  }
  const bool store = dl_dx && store_gmm_hessians;
  std::size_t g = 0;
  for (const auto& f : m.frames) {
    const auto* gm = proxy.gmm(f.ee);
    if (!gm) continue;
    Vec3d grad;
    const double wf = m.log_density_weight(f);
    l += wf *
         neg_log_density(*gm, d.gmm[g], f, c, dl_dx ? &grad : nullptr, store ? &d.gmm_hessians[g] : nullptr);
    ++g;
    if (dl_dx) dl_dx->head<3>() += (wf * m.h) * grad;
  }
  return m.h * l;
}

/// H += sigma d2 l_k / dz2 (dense, (9 + nu) square; both triangles written). stored_gmm_hessians: use
/// the log-densities' Hessians stage_cost stored at this same point (d.gmm_hessians) instead of
/// evaluating them again (ignored with gmm_convex).
template <class DH>
void stage_cost_hessian(const StageModel& m, StageData& d, const Proxy& proxy,
                        const Eigen::Ref<const Vec9d>& x, const Eigen::Ref<const VecXd>& u, double sigma,
                        Eigen::MatrixBase<DH>& H, bool gauss_newton = false, bool gmm_convex = false,
                        bool stored_gmm_hessians = false) {
  if (sigma == 0) return;
  stage_xdot(m, d, x, u);
  const Vec3d c = x.head<3>();
  const double s = 2 * m.wx * m.h * sigma;
  const Vec3d& F = d.dyn.F;
  const Vec3d eL = d.xdot.tail<3>();
  const Index n = m.num_points();
  const double wl = m.wl;
  H.template block<3, 3>(0, 0) += (s * wl) * detail::cross_t_cross(F, F);
  H.template block<3, 3>(3, 3).diagonal().array() += s;
  const Mat3d SeL = gauss_newton ? Mat3d::Zero() : Mat3d(skew(eL));
  const double im2 = m.dynamics.inv_mass * m.dynamics.inv_mass;
  for (Index j = 0; j < n; ++j) {
    const Vec3d rj = m.dynamics.points.col(j) - c;
    const Mat3d Bcj = (s * wl) * (detail::cross_t_cross(F, rj) + SeL);
    H.template block<3, 3>(0, 9 + 3 * j) += Bcj;
    H.template block<3, 3>(9 + 3 * j, 0) += Bcj.transpose();
    for (Index i = j; i < n; ++i) {
      const Vec3d ri = m.dynamics.points.col(i) - c;
      Mat3d Bij = wl * detail::cross_t_cross(ri, rj);
      Bij.diagonal().array() += im2;
      Bij *= s;
      H.template block<3, 3>(9 + 3 * i, 9 + 3 * j) += Bij;
      if (i != j) H.template block<3, 3>(9 + 3 * j, 9 + 3 * i) += Bij.transpose();
    }
  }
  if (m.wu > 0) H.diagonal().tail(3 * n).array() += 2 * m.wu * m.h * sigma;
  if (m.wi > 0) H.bottomRightCorner(3 * n, 3 * n) += (2 * m.wi * m.h * sigma) * *m.internal;
  if (stored_gmm_hessians && !gmm_convex) {  // d.gmm_hessians: one per frame with a mixture, in order
    std::size_t g = 0;
    for (const auto& f : m.frames)
      if (proxy.gmm(f.ee))
        H.template block<3, 3>(0, 0) += (sigma * m.h * m.log_density_weight(f)) * d.gmm_hessians[g++];
    return;
  }
  std::size_t g = 0;
  for (const auto& f : m.frames) {
    const auto* gm = proxy.gmm(f.ee);
    if (!gm) continue;
    Vec3d grad;
    Mat3d hc;
    if (gmm_convex) {
      const Vec3d ci = f.com_in_frame(c);
      Vec3d gi;
      Mat3d Hi;
      neg_log_pdf_gauss_newton(*gm, d.gmm[g++], ci, gi, Hi);
      hc = f.R * Hi * f.R.transpose();
    } else {
      neg_log_density(*gm, d.gmm[g++], f, c, &grad, &hc);
    }
    H.template block<3, 3>(0, 0) += (sigma * m.h * m.log_density_weight(f)) * hc;
  }
}

/// H -= d2 (y^T Phi) / dz2: the curvature of the defect x_{k+1} - Phi(x_k, u_k) with multipliers y (9).
template <class DH>
void stage_defect_hessian(const StageModel& m, const Eigen::Ref<const Vec9d>& y, Eigen::MatrixBase<DH>& H) {
  const Mat3d S = skew(Vec3d(y.tail<3>()));
  const Mat3d Bc = -m.h * S, Bv = (-0.5 * m.h * m.h) * S;
  for (Index j = 0; j < m.num_points(); ++j) {
    H.template block<3, 3>(0, 9 + 3 * j) += Bc;
    H.template block<3, 3>(9 + 3 * j, 0) += Bc.transpose();
    H.template block<3, 3>(3, 9 + 3 * j) += Bv;
    H.template block<3, 3>(9 + 3 * j, 3) += Bv.transpose();
  }
}

/// H += sum of the cone rows' curvatures weighted by their multipliers y (the stage's cone rows first).
template <class DH>
void stage_cone_hessian(const StageModel& m, const Eigen::Ref<const VecXd>& u,
                        const Eigen::Ref<const VecXd>& y, Eigen::MatrixBase<DH>& H) {
  Index r = 0;
  for (Index j = 0; j < m.num_points(); ++j) {
    const int nr = m.cone_rows[std::size_t(j)];
    Mat3d Hj = Mat3d::Zero();
    m.cones[std::size_t(j)].add_hessian(u.segment<3>(3 * j), y.segment(r, nr), Hj);
    H.template block<3, 3>(9 + 3 * j, 9 + 3 * j) += Hj;
    r += nr;
  }
}

/// The stage's inequality rows g >= 0 (cones, then proxies), num_ineq() values; false where a cone row
/// is undefined. A gmm floor row is log p_i(c_i) - tau_i, evaluated with the frame's mixture workspace.
inline bool stage_ineq(const StageModel& m, StageData& d, const Proxy& proxy,
                       const Eigen::Ref<const Vec9d>& x, const Eigen::Ref<const VecXd>& u,
                       Eigen::Ref<VecXd> g) {
  Index r = 0;
  for (Index j = 0; j < m.num_points(); ++j) {
    const int nr = m.cone_rows[std::size_t(j)];
    auto gj = g.segment(r, nr);
    if (!m.cones[std::size_t(j)].calc(u.segment<3>(3 * j), gj)) return false;
    r += nr;
  }
  const Vec3d c = x.head<3>();
  for (std::size_t i = 0; i < m.frames.size(); ++i) {
    const ContactFrame& f = m.frames[i];
    if (const double* tau = proxy.gmm_floor(f.ee, m.phase)) {
      g(r) = -neg_log_density(*proxy.gmm(f.ee), d.gmm[std::size_t(m.mixture[i])], f, c) - *tau;
    } else {
      auto gf = g.segment(r, m.proxy_rows[i]);
      proxy.calc_rows(f, c, gf);
    }
    r += m.proxy_rows[i];
  }
  return true;
}

/// The gmm floor rows' Jacobian with respect to c at frame i: d(log p_i)/dc = R_i grad_i (1 x 3).
inline Eigen::RowVector3d stage_floor_jacobian(const StageModel& m, StageData& d, const Proxy& proxy,
                                               std::size_t frame, const Vec3d& c) {
  const ContactFrame& f = m.frames[frame];
  Vec3d grad;
  neg_log_density(*proxy.gmm(f.ee), d.gmm[std::size_t(m.mixture[frame])], f, c, &grad);
  return -grad.transpose();
}

/// H(c, c) += sum over the floor rows of y_r d2(log p_i)/dc2 (y: the stage's proxy rows' multipliers,
/// after its cone rows). stored: the Hessians of -log p_i that stage_cost stored at this same point
/// (d.gmm_hessians) are used instead of evaluating the mixtures again.
template <class DH>
void stage_floor_hessian(const StageModel& m, StageData& d, const Proxy& proxy, const Vec3d& c,
                         const Eigen::Ref<const VecXd>& y, bool stored, Eigen::MatrixBase<DH>& H) {
  Index r = 0;
  for (std::size_t i = 0; i < m.frames.size(); ++i) {
    const ContactFrame& f = m.frames[i];
    if (proxy.gmm_floor(f.ee, m.phase) && y(r) != 0) {
      const auto gi = std::size_t(m.mixture[i]);
      Mat3d hc;  // d2(-log p_i)/dc2
      if (stored) {
        hc = d.gmm_hessians[gi];
      } else {
        Vec3d grad;
        neg_log_density(*proxy.gmm(f.ee), d.gmm[gi], f, c, &grad, &hc);
      }
      H.template block<3, 3>(0, 0) -= y(r) * hc;
    }
    r += m.proxy_rows[i];
  }
}

}  // namespace ocp
}  // namespace proxima

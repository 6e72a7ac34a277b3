// proxima/ocp/problem.hxx: the bodies of CentroidalOcp (problem.hpp).
#pragma once

#include <algorithm>
#include <cmath>

namespace proxima {
namespace ocp {

inline CentroidalOcp::CentroidalOcp(const ContactSequence& seq, double mass, Proxy proxy,
                                    const BoundaryConditions& bc, const OcpOptions& opt)
    : seq_(seq), mass_(mass), proxy_(std::move(proxy)), bc_(bc), opt_(opt), grid_(seq, opt.dt) {
  force_scale_ = opt.force_scale > 0 ? opt.force_scale : mass * opt.gravity.norm();
  PROXIMA_CHECK(std::isfinite(force_scale_) && force_scale_ > 0, ValueError,
                "CentroidalOcp: force_scale: expected a finite value > 0, got " << force_scale_);
  PROXIMA_CHECK(std::isfinite(mass) && mass > 0, ValueError,
                "CentroidalOcp: mass: expected > 0, got " << mass);
  PROXIMA_CHECK(std::isfinite(opt.wx) && opt.wx >= 0, ValueError,
                "CentroidalOcp: wx: expected a finite value >= 0, got " << opt.wx);
  PROXIMA_CHECK(std::isfinite(opt.wu) && opt.wu >= 0, ValueError,
                "CentroidalOcp: wu: expected a finite value >= 0, got " << opt.wu);
  PROXIMA_CHECK(std::isfinite(opt.wi) && opt.wi >= 0, ValueError,
                "CentroidalOcp: wi: expected a finite value >= 0, got " << opt.wi);
  PROXIMA_CHECK(std::isfinite(opt.wh) && opt.wh >= 0, ValueError,
                "CentroidalOcp: wh: expected a finite value >= 0, got " << opt.wh);
  PROXIMA_CHECK(opt.rk4_substeps >= 1, ValueError,
                "CentroidalOcp: rk4_substeps: expected >= 1, got " << opt.rk4_substeps);
  PROXIMA_CHECK(bc.c_initial.allFinite() && bc.c_final.allFinite(), ValueError,
                "CentroidalOcp: the boundary CoM positions are not finite");
  for (Index s = 0; s < seq.size(); ++s) {
    PROXIMA_CHECK(seq.phase(s).num_points() <= kMaxContactPoints, ValueError,
                  "CentroidalOcp: phases[" << s << "] has " << seq.phase(s).num_points()
                                           << " contact points, at most " << kMaxContactPoints);
    for (const auto& c : seq.phase(s).contacts)
      PROXIMA_CHECK(proxy_.has(c.ee), ValueError,
                    "CentroidalOcp: the " << to_string(proxy_.kind()) << " proxy has no model for "
                                          << to_string(c.ee) << ", in contact in phases[" << s << "]");
  }
  if (const auto* g = std::get_if<GmmProxy>(&proxy_.variant()))
    for (EndEffector e : ee::all) {
      const double tau = g->floors[std::size_t(index(e))];
      PROXIMA_CHECK(std::isnan(tau) || std::isfinite(tau), ValueError,
                    "CentroidalOcp: the gmm floor of " << to_string(e) << " is " << tau
                                                       << "; expected a finite log-density or NaN (none)");
      has_floors_ = has_floors_ || proxy_.gmm_floor(e) != nullptr;
    }
  if (const auto* g = std::get_if<GmmProxy>(&proxy_.variant()))
    PROXIMA_CHECK(g->floor_phases.empty() || Index(g->floor_phases.size()) == seq.size(), DimensionError,
                  "CentroidalOcp: the gmm proxy's floor_phases has " << g->floor_phases.size()
                                                                     << " entries for " << seq.size()
                                                                     << " phases (empty: every phase)");
  build_stages();
  build_patterns();
}

inline void CentroidalOcp::build_stages() {
  const Index N = grid_.num_intervals();
  std::vector<Index> nu(static_cast<std::size_t>(N));
  stages_.reserve(std::size_t(N));
  const double g = opt_.gravity.norm();
  const double weight = mass_ * (g > 0 ? g : 1.0);  // N; the force regularisations' unit
  std::vector<std::shared_ptr<const MatXd>> projectors(std::size_t(seq_.size()));  // one per phase
  // each phase's points and cones, computed once (a phase spans tens of intervals)
  std::vector<Mat3X<double>> phase_points(std::size_t(seq_.size()));
  std::vector<std::vector<FrictionConed>> phase_cones(std::size_t(seq_.size()));
  for (Index s = 0; s < seq_.size(); ++s) {
    phase_points[std::size_t(s)] = seq_.world_points(s);
    phase_cones[std::size_t(s)] = seq_.cones(s);
  }
  for (Index k = 0; k < N; ++k) {
    const Interval& iv = grid_.interval(k);
    const Phase& ph = seq_.phase(iv.phase);
    StageModel m;
    m.interval = k;
    m.phase = iv.phase;
    m.h = iv.h;
    m.wx = opt_.wx;
    m.wu = opt_.wu / (weight * weight);  // |f / (m |g|)|^2 (OcpOptions::wu)
    m.wi = opt_.wi / (weight * weight);
    m.wl = opt_.wl / (mass_ * mass_);  // |Ldot / m|^2 (OcpOptions::wl)
    m.wh = opt_.wh;
    m.substeps = opt_.rk4_substeps;
    m.dynamics = Dynamics(mass_, phase_points[std::size_t(iv.phase)], opt_.gravity);
    if (m.wi > 0) {
      auto& P = projectors[std::size_t(iv.phase)];
      if (!P) P = std::make_shared<const MatXd>(internal_force_projector(m.dynamics.points));
      m.internal = P;
    }
    m.force_scale = force_scale_;
    const std::vector<FrictionConed>& cones = phase_cones[std::size_t(iv.phase)];
    m.cones.reserve(cones.size());
    m.cone_rows.reserve(cones.size());
    for (const auto& cone : cones)  // the cones of u = f / s_f
      m.cones.emplace_back(FrictionConed(cone.mu(), cone.normal(), cone.tangent1(), cone.spec(),
                                         cone.max_normal_force() / force_scale_),
                           opt_.cone_form, opt_.min_normal_force / force_scale_);
    for (const auto& cone : m.cones) {
      m.cone_rows.push_back(cone.rows());
      m.num_cone_rows += cone.rows();
    }
    int mixtures = 0;  // StageData makes one mixture workspace per frame with a mixture, in this order
    for (const auto& c : ph.contacts) {
      m.frames.push_back(ContactFrame{c.ee, c.placement.R, c.placement.p});
      m.mixture.push_back(proxy_.gmm(c.ee) ? mixtures++ : -1);
      m.proxy_rows.push_back(proxy_.rows(c.ee, iv.phase));
      m.num_proxy_rows += m.proxy_rows.back();
    }
    nu[std::size_t(k)] = m.nu();
    stages_.push_back(std::move(m));
  }
  layout_ = std::make_unique<solver::MultipleShootingLayout>(N, nx, nu);
  data_.reserve(std::size_t(N));
  for (const auto& m : stages_) data_.emplace_back(m, proxy_);
  const Index nz = nx + 3 * kMaxContactPoints;
  H_.resize(nz, nz);
  Jrows_.resize(std::max(kMaxHullFacets, kMaxConeRows), 3);
}

inline void CentroidalOcp::build_patterns() {
  const Index N = grid_.num_intervals(), n = layout_->num_variables();
  rows_ = std::make_unique<solver::MultipleShootingRows>(N + 1);
  defect_row_.resize(std::size_t(N));
  ineq_off_.resize(std::size_t(N));
  initial_row_ = rows_->add_equality(0, nx);
  for (Index k = 0; k < N; ++k) defect_row_[std::size_t(k)] = rows_->add_equality(k, nx);
  terminal_acc_row_ = rows_->add_equality(N - 1, 6);
  terminal_state_row_ = rows_->add_equality(N, nx);
  for (Index k = 0; k < N; ++k)
    ineq_off_[std::size_t(k)] = rows_->add_inequality(k, stages_[std::size_t(k)].num_ineq());
  dims_ = solver::NlpDims{n, rows_->num_equality(), rows_->num_inequality()};
  jac_eq_ = solver::SparsityPattern(dims_.m_eq, n);
  jac_in_ = solver::SparsityPattern(dims_.m_ineq, n);
  hess_ = solver::SparsityPattern(n, n);
  off_.resize(std::size_t(N));
  Index nnz_eq = 2 * nx + 6 * stages_.back().nu(), nnz_in = 0, nnz_h = nx;
  for (const StageModel& m : stages_) {
    const Index nz = nx + m.nu();
    nnz_eq += nx * (nz + 1);
    nnz_in += 3 * m.num_ineq();
    nnz_h += nz * (nz + 1) / 2;
  }
  jac_eq_.reserve(nnz_eq);
  jac_in_.reserve(nnz_in);
  hess_.reserve(nnz_h);
  jac_eq_.add_diagonal(initial_row_, layout_->x_offset(0), nx);
  for (Index k = 0; k < N; ++k) {
    StageOffsets& o = off_[std::size_t(k)];
    const StageModel& m = stages_[std::size_t(k)];
    o.defect = layout_->add_defect_pattern(jac_eq_, defect_row(k), k);
    if (k == N - 1)
      terminal_acc_jac_ = jac_eq_.add_block(terminal_acceleration_row(), layout_->u_offset(k), 6, m.nu());
    o.hessian = layout_->add_stage_hessian_pattern(hess_, k);
    Index r = ineq_row(k);
    for (Index j = 0; j < m.num_points(); ++j) {
      const int nr = m.cone_rows[std::size_t(j)];
      o.cone_jac.push_back(jac_in_.add_block(r, layout_->u_offset(k) + 3 * j, nr, 3));
      r += nr;
    }
    for (std::size_t i = 0; i < m.frames.size(); ++i) {
      o.proxy_jac.push_back(m.proxy_rows[i] ? jac_in_.add_block(r, layout_->x_offset(k), m.proxy_rows[i], 3)
                                            : 0);
      r += m.proxy_rows[i];
    }
  }
  terminal_state_jac_ = jac_eq_.add_diagonal(terminal_state_row(), layout_->x_offset(N), nx);
  last_hessian_ = hess_.add_diagonal(layout_->x_offset(N), layout_->x_offset(N), nx);
}

inline void CentroidalOcp::initial_guess(VecRef w) const {
  const Index S = seq_.size(), N = grid_.num_intervals();
  std::vector<Vec3d> centroid(static_cast<std::size_t>(S));
  std::vector<double> mid(static_cast<std::size_t>(S));
  for (Index s = 0; s < S; ++s) {
    const Mat3X<double> P = seq_.world_points(s);
    Vec3d sum = Vec3d::Zero();
    Index cnt = 0;
    const Phase& ph = seq_.phase(s);
    Index col = 0;
    const bool has_foot =
        std::any_of(ph.contacts.begin(), ph.contacts.end(), [](const Contact& c) { return is_foot(c.ee); });
    for (const auto& c : ph.contacts)
      for (Index j = 0; j < c.num_points(); ++j, ++col)
        if (!has_foot || is_foot(c.ee)) {
          sum += P.col(col);
          ++cnt;
        }
    centroid[std::size_t(s)] = sum / double(cnt);
    mid[std::size_t(s)] = 0.5 * (seq_.start_time(s) + seq_.end_time(s));
  }
  const double height = bc_.c_initial.z() - centroid[0].z();
  auto com_at = [&](double t) -> Vec3d {
    if (t <= mid[0]) return centroid[0];
    for (Index s = 0; s + 1 < S; ++s)
      if (t <= mid[std::size_t(s + 1)]) {
        const double a = (t - mid[std::size_t(s)]) / (mid[std::size_t(s + 1)] - mid[std::size_t(s)]);
        return (1 - a) * centroid[std::size_t(s)] + a * centroid[std::size_t(s + 1)];
      }
    return centroid[std::size_t(S - 1)];
  };
  for (Index k = 0; k <= N; ++k) {
    auto x = w.segment(layout_->x_offset(k), nx);
    x.setZero();
    x.head<3>() = com_at(grid_.node_time(k)) + Vec3d(0, 0, height);
    if (k == N) break;
    const StageModel& m = stages_[std::size_t(k)];
    auto u = w.segment(layout_->u_offset(k), m.nu());
    // the weight shared among the feet's points (all points if no foot is in contact), plus a push
    // along each point's normal that keeps its normal force above f0 (a gripper's points squeeze the
    // rail: their normals sum to zero)
    const Phase& ph = seq_.phase(m.phase);
    Index carriers = 0;
    const bool feet =
        std::any_of(ph.contacts.begin(), ph.contacts.end(), [](const Contact& c) { return is_foot(c.ee); });
    for (const auto& c : ph.contacts)
      if (!feet || is_foot(c.ee)) carriers += c.num_points();
    const double weight = mass_ * opt_.gravity.norm() / force_scale_;
    const double f0 = 2 * opt_.min_normal_force / force_scale_ + 0.01 * weight / double(m.num_points());
    const Vec3d up = -opt_.gravity.normalized();
    Index j = 0;
    for (const auto& c : ph.contacts)
      for (Index p = 0; p < c.num_points(); ++p, ++j) {
        const Vec3d share = (!feet || is_foot(c.ee)) ? Vec3d(weight / double(carriers) * up) : Vec3d::Zero();
        const Vec3d n = m.cones[std::size_t(j)].cone().normal();
        u.segment<3>(3 * j) = share + std::max(0.0, f0 - n.dot(share)) * n;
      }
  }
}

inline bool CentroidalOcp::objective(const VecCRef& w, double& f) {
  f = 0;
  for (Index k = 0; k < grid_.num_intervals(); ++k)
    f += stage_cost(stages_[std::size_t(k)], data_[std::size_t(k)], proxy_, x_of(w, k), u_of(w, k));
  return std::isfinite(f);
}

inline bool CentroidalOcp::gradient(const VecCRef& w, VecRef grad) {
  const Index N = grid_.num_intervals();
  // The solvers ask for the Hessian at every point whose gradient they ask for: the log-densities'
  // Hessians come out of the gradient's evaluation of the mixtures (one pass over their components).
  const bool store = !opt_.gmm_convex;
  for (Index k = 0; k < N; ++k) {
    const StageModel& m = stages_[std::size_t(k)];
    gu_.resize(m.nu());  // fixed capacity: no allocation
    stage_cost(m, data_[std::size_t(k)], proxy_, x_of(w, k), u_of(w, k), &gx_, &gu_, store);
    grad.segment<nx>(layout_->x_offset(k)) = gx_;
    grad.segment(layout_->u_offset(k), m.nu()) = gu_;
  }
  grad.segment<nx>(layout_->x_offset(N)).setZero();
  const bool ok = grad.allFinite();
  gmm_hessians_stored_ = store && ok;
  return ok;
}

inline bool CentroidalOcp::constraints_eq(const VecCRef& w, VecRef c) {
  const Index N = grid_.num_intervals();
  c.segment<3>(initial_row_) = x_of(w, 0).head<3>() - bc_.c_initial;
  c.segment<6>(initial_row_ + 3) = x_of(w, 0).tail<6>();
  for (Index k = 0; k < N; ++k) {
    const StageModel& m = stages_[std::size_t(k)];
    StageData& d = data_[std::size_t(k)];
    d.u = force_scale_ * u_of(w, k);
    rk4_step(m.dynamics, d.rk4, Vec9d(x_of(w, k)), d.u, m.h, m.substeps);
    c.segment<nx>(defect_row(k)) = x_of(w, k + 1) - d.rk4.xnext;
  }
  {
    const StageModel& m = stages_[std::size_t(N - 1)];
    const auto u = u_of(w, N - 1);
    Vec3d F = Vec3d::Zero(), tau = Vec3d::Zero();
    for (Index j = 0; j < m.num_points(); ++j) {
      F += u.segment<3>(3 * j);
      tau += (m.dynamics.points.col(j) - bc_.c_final).cross(u.segment<3>(3 * j));
    }
    c.segment<3>(terminal_acceleration_row()) = F + (mass_ / force_scale_) * opt_.gravity;
    c.segment<3>(terminal_acceleration_row() + 3) = tau;
  }
  c.segment<3>(terminal_state_row()) = x_of(w, N).head<3>() - bc_.c_final;
  c.segment<6>(terminal_state_row() + 3) = x_of(w, N).tail<6>();
  return c.allFinite();
}

inline bool CentroidalOcp::constraints_ineq(const VecCRef& w, VecRef g) {
  for (Index k = 0; k < grid_.num_intervals(); ++k) {
    const StageModel& m = stages_[std::size_t(k)];
    if (!stage_ineq(m, data_[std::size_t(k)], proxy_, x_of(w, k), u_of(w, k),
                    g.segment(ineq_row(k), m.num_ineq())))
      return false;
  }
  return g.allFinite();
}

inline bool CentroidalOcp::jacobian_eq(const VecCRef& w, VecRef v) {
  const Index N = grid_.num_intervals();
  v.head<nx>().setOnes();
  for (Index k = 0; k < N; ++k) {
    const StageModel& m = stages_[std::size_t(k)];
    StageData& d = data_[std::size_t(k)];
    const StageOffsets& o = off_[std::size_t(k)];
    d.u = force_scale_ * u_of(w, k);
    rk4_step_diff(m.dynamics, d.rk4, Vec9d(x_of(w, k)), d.u, m.h, m.substeps);
    solver::write_block(v, o.defect.dx, -d.rk4.dxnext_dx);
    solver::write_block(v, o.defect.du, -force_scale_ * d.rk4.dxnext_du);
    v.segment<nx>(o.defect.dnext).setOnes();
  }
  const StageModel& m = stages_[std::size_t(N - 1)];
  Eigen::Map<MatXd> J(v.data() + terminal_acc_jac_, 6, m.nu());
  for (Index j = 0; j < m.num_points(); ++j) {
    J.block<3, 3>(0, 3 * j).setIdentity();
    J.block<3, 3>(3, 3 * j) = skew(Vec3d(m.dynamics.points.col(j) - bc_.c_final));
  }
  v.segment<nx>(terminal_state_jac_).setOnes();
  return v.allFinite();
}

inline bool CentroidalOcp::jacobian_ineq(const VecCRef& w, VecRef v) {
  for (Index k = 0; k < grid_.num_intervals(); ++k) {
    const StageModel& m = stages_[std::size_t(k)];
    const StageOffsets& o = off_[std::size_t(k)];
    const auto u = u_of(w, k);
    for (Index j = 0; j < m.num_points(); ++j) {
      const int nr = m.cone_rows[std::size_t(j)];
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 3>> J(v.data() + o.cone_jac[std::size_t(j)], nr, 3);
      m.cones[std::size_t(j)].calc_diff(u.segment<3>(3 * j), J);
    }
    for (std::size_t i = 0; i < m.frames.size(); ++i) {
      const int nr = m.proxy_rows[i];
      if (!nr) continue;
      auto Jr = Jrows_.topRows(nr);
      if (proxy_.gmm_floor(m.frames[i].ee, m.phase))
        Jr = stage_floor_jacobian(m, data_[std::size_t(k)], proxy_, i, Vec3d(x_of(w, k).head<3>()));
      else
        proxy_.rows_jacobian(m.frames[i], Jr);
      solver::write_block(v, o.proxy_jac[i], Jr);
    }
  }
  return v.allFinite();
}

inline bool CentroidalOcp::hessian(const VecCRef& w, double sigma, const VecCRef& y_eq, const VecCRef& y_ineq,
                                   VecRef v) {
  const Index N = grid_.num_intervals();
  for (Index k = 0; k < N; ++k) {
    const StageModel& m = stages_[std::size_t(k)];
    const Index nz = nx + m.nu();
    auto H = H_.topLeftCorner(nz, nz);
    H.setZero();
    stage_cost_hessian(m, data_[std::size_t(k)], proxy_, x_of(w, k), u_of(w, k), sigma, H,
                       opt_.hessian == HessianMode::GaussNewton, opt_.gmm_convex, gmm_hessians_stored_);
    if (opt_.hessian == HessianMode::Exact) {
      stage_defect_hessian(m, Vec9d(y_eq.segment<nx>(defect_row(k))), H);
    }
    H.rightCols(m.nu()) *= force_scale_;  // from (x, f) to (x, u = f / s_f)
    H.bottomRows(m.nu()) *= force_scale_;
    if (opt_.hessian != HessianMode::CostOnly) {
      stage_cone_hessian(m, u_of(w, k), y_ineq.segment(ineq_row(k), m.num_cone_rows), H);
      if (has_floors_)
        stage_floor_hessian(m, data_[std::size_t(k)], proxy_, Vec3d(x_of(w, k).head<3>()),
                            y_ineq.segment(ineq_row(k) + m.num_cone_rows, m.num_proxy_rows),
                            gmm_hessians_stored_ && !opt_.gmm_convex, H);
    }
    solver::write_lower_block(v, off_[std::size_t(k)].hessian, H);
  }
  v.segment<nx>(last_hessian_).setZero();
  return v.allFinite();
}

}  // namespace ocp
}  // namespace proxima

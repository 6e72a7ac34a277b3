// benchmarks/ms_ocp.hpp: MsOcp, the synthetic multiple-shooting NLP of bench_solver and
// solver_convergence, with the centroidal OCP's pattern: w = (x_0, u_0, ..., x_N), dense 33 x 33
// (x_k, u_k) Hessian blocks, defects x_{k+1} - F(x_k, u_k) with dense 9 x 9 and 9 x 24 Jacobian blocks
// (F = x + h (A x + B u + eps sin x), nonlinear), initial and terminal equalities, and 8 contact points
// per stage with 4 linear friction-pyramid facets each (32 inequality rows per stage).
#pragma once

#include <cmath>

#include "proxima/core/random.hpp"
#include "proxima/solver/nlp.hpp"

namespace proxima {
namespace bench {

class MsOcp : public solver::Nlp {
 public:
  using Mat = Eigen::MatrixXd;
  using Vec = solver::Vec;
  using VecCRef = solver::VecCRef;
  using VecRef = solver::VecRef;
  static constexpr int nx = 9, nu = 24, npts = 8, nfacets = 4;
  static constexpr int nz = nx + nu;

  explicit MsOcp(int N) : N_(N), L_(N, nx, nu) {
    Rng rng(42);
    A_ = Mat::Zero(nx, nx);
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < nx; ++j) A_(i, j) = 0.3 * rng.normal();
    B_ = Mat(nx, nu);
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < nu; ++j) B_(i, j) = 0.1 * rng.normal();
    Mat M(nz, nz);
    for (int i = 0; i < nz; ++i)
      for (int j = 0; j < nz; ++j) M(i, j) = rng.normal();
    W_ = M * M.transpose() / nz + 0.1 * Mat::Identity(nz, nz);  // dense SPD stage weight
    xbar_ = Vec::Zero(nx);
    xterm_ = Vec::Constant(nx, 0.1);
    Fx_ = Mat(nx, nx);
    tz_ = Vec(nz);
    ez_ = Vec(nz);
    tx_ = Vec(nx);
  }
  const solver::MultipleShootingLayout& layout() const { return L_; }

  solver::NlpDims dims() const override {
    return {L_.num_variables(), Index(nx) * (N_ + 2), Index(npts * nfacets) * N_};
  }
  std::vector<Index> variable_stages() const override { return L_.variable_stages(); }
  std::vector<solver::VariableBlock> control_blocks() const override { return L_.control_blocks(); }
  void hessian_pattern(solver::SparsityPattern& s) const override {
    s = solver::SparsityPattern(L_.num_variables(), L_.num_variables());
    for (int k = 0; k <= N_; ++k) L_.add_stage_hessian_pattern(s, k);
  }
  void jacobian_eq_pattern(solver::SparsityPattern& s) const override {
    s = solver::SparsityPattern(dims().m_eq, L_.num_variables());
    s.add_diagonal(0, 0, nx);
    for (int k = 0; k < N_; ++k) L_.add_defect_pattern(s, nx * (k + 1), k);
    s.add_diagonal(nx * (N_ + 1), L_.x_offset(N_), nx);
  }
  void jacobian_ineq_pattern(solver::SparsityPattern& s) const override {
    s = solver::SparsityPattern(dims().m_ineq, L_.num_variables());
    for (int k = 0; k < N_; ++k)
      for (int p = 0; p < npts; ++p) {
        const Index r0 = Index(k * npts + p) * nfacets, f = L_.u_offset(k) + 3 * p;
        for (int q = 0; q < nfacets; ++q) {
          s.add(r0 + q, f + q / 2);  // fx or fy
          s.add(r0 + q, f + 2);      // fz
        }
      }
  }
  void initial_point(VecRef w) const override {
    w.setZero();
    for (int k = 0; k < N_; ++k)
      for (int p = 0; p < npts; ++p) w(L_.u_offset(k) + 3 * p + 2) = 1.0;
  }
  bool objective(const VecCRef& w, double& f) override {
    f = 0;
    for (int k = 0; k < N_; ++k) {
      ez_ = w.segment(L_.x_offset(k), nz);
      tz_.noalias() = W_ * ez_;
      f += 0.5 * ez_.dot(tz_);
    }
    f += 0.5 * w.segment(L_.x_offset(N_), nx).squaredNorm();
    return true;
  }
  bool gradient(const VecCRef& w, VecRef g) override {
    for (int k = 0; k < N_; ++k) g.segment(L_.x_offset(k), nz).noalias() = W_ * w.segment(L_.x_offset(k), nz);
    g.segment(L_.x_offset(N_), nx) = w.segment(L_.x_offset(N_), nx);
    return true;
  }
  bool constraints_eq(const VecCRef& w, VecRef c) override {
    c.head(nx) = w.head(nx) - xbar_;
    for (int k = 0; k < N_; ++k) {
      const auto x = w.segment(L_.x_offset(k), nx);
      auto ck = c.segment(nx * (k + 1), nx);
      tx_.noalias() = A_ * x;
      tx_.noalias() += B_ * w.segment(L_.u_offset(k), nu);
      for (int i = 0; i < nx; ++i) tx_(i) += eps_ * std::sin(x(i));
      ck = w.segment(L_.x_offset(k + 1), nx) - x - h_ * tx_;
    }
    c.tail(nx) = w.segment(L_.x_offset(N_), nx) - xterm_;
    return true;
  }
  bool constraints_ineq(const VecCRef& w, VecRef g) override {
    for (int k = 0; k < N_; ++k)
      for (int p = 0; p < npts; ++p) {
        const Index r0 = Index(k * npts + p) * nfacets, f = L_.u_offset(k) + 3 * p;
        g(r0 + 0) = mu_ * w(f + 2) - w(f);
        g(r0 + 1) = mu_ * w(f + 2) + w(f);
        g(r0 + 2) = mu_ * w(f + 2) - w(f + 1);
        g(r0 + 3) = mu_ * w(f + 2) + w(f + 1);
      }
    return true;
  }
  bool jacobian_eq(const VecCRef& w, VecRef v) override {
    Index off = 0;
    v.head(nx).setOnes();
    off += nx;
    for (int k = 0; k < N_; ++k) {
      const auto x = w.segment(L_.x_offset(k), nx);
      Fx_ = -h_ * A_;
      Fx_.diagonal().array() -= 1.0;
      for (int i = 0; i < nx; ++i) Fx_(i, i) -= h_ * eps_ * std::cos(x(i));
      Eigen::Map<Mat>(v.data() + off, nx, nx) = Fx_;
      off += nx * nx;
      Eigen::Map<Mat>(v.data() + off, nx, nu) = -h_ * B_;
      off += nx * nu;
      v.segment(off, nx).setOnes();
      off += nx;
    }
    v.segment(off, nx).setOnes();
    return true;
  }
  bool jacobian_ineq(const VecCRef&, VecRef v) override {
    for (Index r = 0; r < dims().m_ineq; ++r) {
      const int q = int(r % nfacets);
      v(2 * r) = (q % 2 == 0) ? -1.0 : 1.0;
      v(2 * r + 1) = mu_;
    }
    return true;
  }
  bool hessian(const VecCRef& w, double s, const VecCRef& ye, const VecCRef&, VecRef v) override {
    Index off = 0;
    for (int k = 0; k < N_; ++k) {
      const auto x = w.segment(L_.x_offset(k), nx);
      for (int j = 0; j < nz; ++j)
        for (int i = j; i < nz; ++i) {
          double val = s * W_(i, j);
          if (i == j && i < nx) val += ye(nx * (k + 1) + i) * h_ * eps_ * std::sin(x(i));  // -(-sin) of -F
          v(off++) = val;
        }
    }
    for (int j = 0; j < nx; ++j)
      for (int i = j; i < nx; ++i) v(off++) = i == j ? s : 0.0;
    return true;
  }

 private:
  int N_;
  solver::MultipleShootingLayout L_;
  Mat A_, B_, W_, Fx_;
  Vec xbar_, xterm_, tz_, ez_, tx_;
  double h_ = 0.05, eps_ = 0.1, mu_ = 0.3;
};

}  // namespace bench
}  // namespace proxima

// tests/solver/test_problems.hpp: small test NLPs with exact derivatives, written for these tests.
//
// Hock-Schittkowski problems (W. Hock, K. Schittkowski, "Test Examples for Nonlinear Programming
// Codes", Lecture Notes in Economics and Mathematical Systems 187, Springer 1981): the problem
// functions, the standard starting points and the published optimal values and points are transcribed
// from that collection. The derivatives below are ours (and are checked against central differences in
// test_nlp.cpp).
//
// A DenseProblem holds dense callbacks; DenseNlp exposes it through the sparse Nlp interface with
// dense patterns (these problems have at most 9 variables). Evaluations allocate: the no-malloc test
// uses its own allocation-free problem.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "proxima/core/config.hpp"
#include "proxima/core/random.hpp"
#include "proxima/solver/nlp.hpp"

namespace proxima {
namespace test {

using solver::Vec;
using Mat = Eigen::MatrixXd;

struct DenseProblem {
  std::string name;
  int n = 0, me = 0, mi = 0;
  Vec x0, xl, xu;
  double f_star = 0;
  Vec x_star;  ///< published optimal point (empty if not used)
  double x_tol =
      1e-6;  ///< tolerance on |x - x_star|_inf (looser only where the problem or the publication says why)
  std::function<double(const Vec&)> f;
  std::function<Vec(const Vec&)> grad;
  std::function<Vec(const Vec&)> c;   ///< me
  std::function<Mat(const Vec&)> jc;  ///< me x n
  std::function<Vec(const Vec&)> g;   ///< mi, g >= 0
  std::function<Mat(const Vec&)> jg;  ///< mi x n
  /// full symmetric Hessian of sigma f + y_eq^T c + y_ineq^T g
  std::function<Mat(const Vec&, double, const Vec&, const Vec&)> hess;
};

class DenseNlp : public solver::Nlp {
 public:
  explicit DenseNlp(DenseProblem p) : p_(std::move(p)) {}
  const DenseProblem& problem() const { return p_; }

  solver::NlpDims dims() const override { return {p_.n, p_.me, p_.mi}; }
  void jacobian_eq_pattern(solver::SparsityPattern& s) const override {
    s = solver::SparsityPattern(p_.me, p_.n);
    s.add_block(0, 0, p_.me, p_.n);
  }
  void jacobian_ineq_pattern(solver::SparsityPattern& s) const override {
    s = solver::SparsityPattern(p_.mi, p_.n);
    s.add_block(0, 0, p_.mi, p_.n);
  }
  void hessian_pattern(solver::SparsityPattern& s) const override {
    s = solver::SparsityPattern(p_.n, p_.n);
    s.add_lower_block(0, p_.n);
  }
  void bounds(solver::VecRef l, solver::VecRef u) const override {
    l = p_.xl;
    u = p_.xu;
  }
  void initial_point(solver::VecRef w) const override { w = p_.x0; }

  bool objective(const solver::VecCRef& w, double& f) override {
    f = p_.f(w);
    return true;
  }
  bool gradient(const solver::VecCRef& w, solver::VecRef gr) override {
    gr = p_.grad(w);
    return true;
  }
  bool constraints_eq(const solver::VecCRef& w, solver::VecRef c) override {
    if (p_.me) c = p_.c(w);
    return true;
  }
  bool constraints_ineq(const solver::VecCRef& w, solver::VecRef g) override {
    if (p_.mi) g = p_.g(w);
    return true;
  }
  bool jacobian_eq(const solver::VecCRef& w, solver::VecRef v) override {
    if (p_.me) solver::write_block(v, 0, p_.jc(w));
    return true;
  }
  bool jacobian_ineq(const solver::VecCRef& w, solver::VecRef v) override {
    if (p_.mi) solver::write_block(v, 0, p_.jg(w));
    return true;
  }
  bool hessian(const solver::VecCRef& w, double sigma, const solver::VecCRef& ye, const solver::VecCRef& yi,
               solver::VecRef v) override {
    solver::write_lower_block(v, 0, p_.hess(w, sigma, ye, yi));
    return true;
  }

 private:
  DenseProblem p_;
};

inline Vec vec(std::initializer_list<double> l) {
  Vec v(Eigen::Index(l.size()));
  Eigen::Index i = 0;
  for (double x : l) v(i++) = x;
  return v;
}

inline Vec inf_vec(int n, double sign) {
  return Vec::Constant(n, sign * std::numeric_limits<double>::infinity());
}

inline DenseProblem make_base(const std::string& name, int n, int me, int mi) {
  DenseProblem p;
  p.name = name;
  p.n = n;
  p.me = me;
  p.mi = mi;
  p.xl = inf_vec(n, -1);
  p.xu = inf_vec(n, +1);
  p.c = [](const Vec&) { return Vec(0); };
  p.jc = [n](const Vec&) { return Mat(0, n); };
  p.g = [](const Vec&) { return Vec(0); };
  p.jg = [n](const Vec&) { return Mat(0, n); };
  return p;
}

// ----------------------------------------------------------------------------------------------------
// Hock-Schittkowski problems
// ----------------------------------------------------------------------------------------------------

inline DenseProblem hs001() {  // Rosenbrock with a bound
  DenseProblem p = make_base("HS1", 2, 0, 0);
  p.x0 = vec({-2, 1});
  p.xl(1) = -1.5;
  p.f_star = 0;
  p.x_star = vec({1, 1});
  p.f = [](const Vec& x) { return 100 * std::pow(x(1) - x(0) * x(0), 2) + std::pow(1 - x(0), 2); };
  p.grad = [](const Vec& x) {
    return vec({-400 * x(0) * (x(1) - x(0) * x(0)) - 2 * (1 - x(0)), 200 * (x(1) - x(0) * x(0))});
  };
  p.hess = [](const Vec& x, double s, const Vec&, const Vec&) {
    Mat H(2, 2);
    H << 1200 * x(0) * x(0) - 400 * x(1) + 2, -400 * x(0), -400 * x(0), 200;
    return Mat(s * H);
  };
  return p;
}

inline DenseProblem hs006() {
  DenseProblem p = make_base("HS6", 2, 1, 0);
  p.x0 = vec({-1.2, 1});
  p.f_star = 0;
  p.x_star = vec({1, 1});
  p.f = [](const Vec& x) { return std::pow(1 - x(0), 2); };
  p.grad = [](const Vec& x) { return vec({-2 * (1 - x(0)), 0}); };
  p.c = [](const Vec& x) { return vec({10 * (x(1) - x(0) * x(0))}); };
  p.jc = [](const Vec& x) {
    Mat J(1, 2);
    J << -20 * x(0), 10;
    return J;
  };
  p.hess = [](const Vec&, double s, const Vec& y, const Vec&) {
    Mat H = Mat::Zero(2, 2);
    H(0, 0) = 2 * s - 20 * y(0);
    return H;
  };
  return p;
}

inline DenseProblem hs007() {
  DenseProblem p = make_base("HS7", 2, 1, 0);
  p.x0 = vec({2, 2});
  p.f_star = -std::sqrt(3.0);
  p.x_star = vec({0, std::sqrt(3.0)});
  p.f = [](const Vec& x) { return std::log(1 + x(0) * x(0)) - x(1); };
  p.grad = [](const Vec& x) { return vec({2 * x(0) / (1 + x(0) * x(0)), -1}); };
  p.c = [](const Vec& x) { return vec({std::pow(1 + x(0) * x(0), 2) + x(1) * x(1) - 4}); };
  p.jc = [](const Vec& x) {
    Mat J(1, 2);
    J << 4 * x(0) * (1 + x(0) * x(0)), 2 * x(1);
    return J;
  };
  p.hess = [](const Vec& x, double s, const Vec& y, const Vec&) {
    const double q = 1 + x(0) * x(0);
    Mat H = Mat::Zero(2, 2);
    H(0, 0) = s * 2 * (1 - x(0) * x(0)) / (q * q) + y(0) * (4 + 12 * x(0) * x(0));
    H(1, 1) = 2 * y(0);
    return H;
  };
  return p;
}

inline DenseProblem hs010() {
  DenseProblem p = make_base("HS10", 2, 0, 1);
  p.x0 = vec({-10, 10});
  p.f_star = -1;
  p.x_star = vec({0, 1});
  p.f = [](const Vec& x) { return x(0) - x(1); };
  p.grad = [](const Vec&) { return vec({1, -1}); };
  p.g = [](const Vec& x) { return vec({-3 * x(0) * x(0) + 2 * x(0) * x(1) - x(1) * x(1) + 1}); };
  p.jg = [](const Vec& x) {
    Mat J(1, 2);
    J << -6 * x(0) + 2 * x(1), 2 * x(0) - 2 * x(1);
    return J;
  };
  p.hess = [](const Vec&, double, const Vec&, const Vec& y) {
    Mat H(2, 2);
    H << -6, 2, 2, -2;
    return Mat(y(0) * H);
  };
  return p;
}

inline DenseProblem hs011() {
  DenseProblem p = make_base("HS11", 2, 0, 1);
  p.x0 = vec({4.9, 0.1});
  p.f_star = -8.498464223;
  // x* solves x2 = x1^2, 2 x1^3 + x1 - 5 = 0 (the constraint is active): computed by Newton's method
  double t = 1.2;
  for (int i = 0; i < 50; ++i) t -= (2 * t * t * t + t - 5) / (6 * t * t + 1);
  p.x_star = vec({t, t * t});
  p.f = [](const Vec& x) { return std::pow(x(0) - 5, 2) + x(1) * x(1) - 25; };
  p.grad = [](const Vec& x) { return vec({2 * (x(0) - 5), 2 * x(1)}); };
  p.g = [](const Vec& x) { return vec({-x(0) * x(0) + x(1)}); };
  p.jg = [](const Vec& x) {
    Mat J(1, 2);
    J << -2 * x(0), 1;
    return J;
  };
  p.hess = [](const Vec&, double s, const Vec&, const Vec& y) {
    Mat H = Mat::Zero(2, 2);
    H(0, 0) = 2 * s - 2 * y(0);
    H(1, 1) = 2 * s;
    return H;
  };
  return p;
}

inline DenseProblem hs012() {
  DenseProblem p = make_base("HS12", 2, 0, 1);
  p.x0 = vec({0, 0});
  p.f_star = -30;
  p.x_star = vec({2, 3});
  p.f = [](const Vec& x) { return 0.5 * x(0) * x(0) + x(1) * x(1) - x(0) * x(1) - 7 * x(0) - 7 * x(1); };
  p.grad = [](const Vec& x) { return vec({x(0) - x(1) - 7, 2 * x(1) - x(0) - 7}); };
  p.g = [](const Vec& x) { return vec({25 - 4 * x(0) * x(0) - x(1) * x(1)}); };
  p.jg = [](const Vec& x) {
    Mat J(1, 2);
    J << -8 * x(0), -2 * x(1);
    return J;
  };
  p.hess = [](const Vec&, double s, const Vec&, const Vec& y) {
    Mat H(2, 2);
    H << s - 8 * y(0), -s, -s, 2 * s - 2 * y(0);
    return H;
  };
  return p;
}

inline DenseProblem hs014() {
  DenseProblem p = make_base("HS14", 2, 1, 1);
  p.x0 = vec({2, 2});
  const double r7 = std::sqrt(7.0);
  p.f_star = 9 - 2.875 * r7;
  p.x_star = vec({0.5 * (r7 - 1), 0.25 * (r7 + 1)});
  p.f = [](const Vec& x) { return std::pow(x(0) - 2, 2) + std::pow(x(1) - 1, 2); };
  p.grad = [](const Vec& x) { return vec({2 * (x(0) - 2), 2 * (x(1) - 1)}); };
  p.c = [](const Vec& x) { return vec({x(0) - 2 * x(1) + 1}); };
  p.jc = [](const Vec&) {
    Mat J(1, 2);
    J << 1, -2;
    return J;
  };
  p.g = [](const Vec& x) { return vec({-0.25 * x(0) * x(0) - x(1) * x(1) + 1}); };
  p.jg = [](const Vec& x) {
    Mat J(1, 2);
    J << -0.5 * x(0), -2 * x(1);
    return J;
  };
  p.hess = [](const Vec&, double s, const Vec&, const Vec& y) {
    Mat H = Mat::Zero(2, 2);
    H(0, 0) = 2 * s - 0.5 * y(0);
    H(1, 1) = 2 * s - 2 * y(0);
    return H;
  };
  return p;
}

inline DenseProblem hs021() {
  DenseProblem p = make_base("HS21", 2, 0, 1);
  p.x0 = vec({-1, -1});
  p.xl = vec({2, -50});
  p.xu = vec({50, 50});
  p.f_star = -99.96;
  p.x_star = vec({2, 0});
  p.f = [](const Vec& x) { return 0.01 * x(0) * x(0) + x(1) * x(1) - 100; };
  p.grad = [](const Vec& x) { return vec({0.02 * x(0), 2 * x(1)}); };
  p.g = [](const Vec& x) { return vec({10 * x(0) - x(1) - 10}); };
  p.jg = [](const Vec&) {
    Mat J(1, 2);
    J << 10, -1;
    return J;
  };
  p.hess = [](const Vec&, double s, const Vec&, const Vec&) {
    Mat H = Mat::Zero(2, 2);
    H(0, 0) = 0.02 * s;
    H(1, 1) = 2 * s;
    return H;
  };
  return p;
}

inline DenseProblem hs035() {
  DenseProblem p = make_base("HS35", 3, 0, 1);
  p.x0 = vec({0.5, 0.5, 0.5});
  p.xl = Vec::Zero(3);
  p.f_star = 1.0 / 9.0;
  p.x_star = vec({4.0 / 3, 7.0 / 9, 4.0 / 9});
  p.f = [](const Vec& x) {
    return 9 - 8 * x(0) - 6 * x(1) - 4 * x(2) + 2 * x(0) * x(0) + 2 * x(1) * x(1) + x(2) * x(2) +
           2 * x(0) * x(1) + 2 * x(0) * x(2);
  };
  p.grad = [](const Vec& x) {
    return vec({-8 + 4 * x(0) + 2 * x(1) + 2 * x(2), -6 + 4 * x(1) + 2 * x(0), -4 + 2 * x(2) + 2 * x(0)});
  };
  p.g = [](const Vec& x) { return vec({3 - x(0) - x(1) - 2 * x(2)}); };
  p.jg = [](const Vec&) {
    Mat J(1, 3);
    J << -1, -1, -2;
    return J;
  };
  p.hess = [](const Vec&, double s, const Vec&, const Vec&) {
    Mat H(3, 3);
    H << 4, 2, 2, 2, 4, 0, 2, 0, 2;
    return Mat(s * H);
  };
  return p;
}

inline DenseProblem hs039() {
  DenseProblem p = make_base("HS39", 4, 2, 0);
  p.x0 = vec({2, 2, 2, 2});
  p.f_star = -1;
  p.x_star = vec({1, 1, 0, 0});
  p.f = [](const Vec& x) { return -x(0); };
  p.grad = [](const Vec&) { return vec({-1, 0, 0, 0}); };
  p.c = [](const Vec& x) {
    return vec({x(1) - std::pow(x(0), 3) - x(2) * x(2), x(0) * x(0) - x(1) - x(3) * x(3)});
  };
  p.jc = [](const Vec& x) {
    Mat J(2, 4);
    J << -3 * x(0) * x(0), 1, -2 * x(2), 0, 2 * x(0), -1, 0, -2 * x(3);
    return J;
  };
  p.hess = [](const Vec& x, double, const Vec& y, const Vec&) {
    Mat H = Mat::Zero(4, 4);
    H(0, 0) = -6 * x(0) * y(0) + 2 * y(1);
    H(2, 2) = -2 * y(0);
    H(3, 3) = -2 * y(1);
    return H;
  };
  return p;
}

inline DenseProblem hs040() {
  DenseProblem p = make_base("HS40", 4, 3, 0);
  p.x0 = vec({0.8, 0.8, 0.8, 0.8});
  p.f_star = -0.25;
  p.x_star =
      vec({std::pow(2.0, -1.0 / 3), std::pow(2.0, -0.5), std::pow(2.0, -11.0 / 12), std::pow(2.0, -0.25)});
  p.f = [](const Vec& x) { return -x(0) * x(1) * x(2) * x(3); };
  p.grad = [](const Vec& x) {
    return vec({-x(1) * x(2) * x(3), -x(0) * x(2) * x(3), -x(0) * x(1) * x(3), -x(0) * x(1) * x(2)});
  };
  p.c = [](const Vec& x) {
    return vec({std::pow(x(0), 3) + x(1) * x(1) - 1, x(0) * x(0) * x(3) - x(2), x(3) * x(3) - x(1)});
  };
  p.jc = [](const Vec& x) {
    Mat J(3, 4);
    J << 3 * x(0) * x(0), 2 * x(1), 0, 0, 2 * x(0) * x(3), 0, -1, x(0) * x(0), 0, -1, 0, 2 * x(3);
    return J;
  };
  p.hess = [](const Vec& x, double s, const Vec& y, const Vec&) {
    Mat H = Mat::Zero(4, 4);
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        if (i != j) {
          double prod = 1;
          for (int k = 0; k < 4; ++k)
            if (k != i && k != j) prod *= x(k);
          H(i, j) = -s * prod;
        }
    H(0, 0) += 6 * x(0) * y(0) + 2 * x(3) * y(1);
    H(1, 1) += 2 * y(0);
    H(0, 3) += 2 * x(0) * y(1);
    H(3, 0) += 2 * x(0) * y(1);
    H(3, 3) += 2 * y(2);
    return H;
  };
  return p;
}

inline DenseProblem hs043() {  // Rosen-Suzuki
  DenseProblem p = make_base("HS43", 4, 0, 3);
  p.x0 = Vec::Zero(4);
  p.f_star = -44;
  p.x_star = vec({0, 1, 2, -1});
  p.f = [](const Vec& x) {
    return x(0) * x(0) + x(1) * x(1) + 2 * x(2) * x(2) + x(3) * x(3) - 5 * x(0) - 5 * x(1) - 21 * x(2) +
           7 * x(3);
  };
  p.grad = [](const Vec& x) { return vec({2 * x(0) - 5, 2 * x(1) - 5, 4 * x(2) - 21, 2 * x(3) + 7}); };
  p.g = [](const Vec& x) {
    return vec({8 - x(0) * x(0) - x(1) * x(1) - x(2) * x(2) - x(3) * x(3) - x(0) + x(1) - x(2) + x(3),
                10 - x(0) * x(0) - 2 * x(1) * x(1) - x(2) * x(2) - 2 * x(3) * x(3) + x(0) + x(3),
                5 - 2 * x(0) * x(0) - x(1) * x(1) - x(2) * x(2) - 2 * x(0) + x(1) + x(3)});
  };
  p.jg = [](const Vec& x) {
    Mat J(3, 4);
    J << -2 * x(0) - 1, -2 * x(1) + 1, -2 * x(2) - 1, -2 * x(3) + 1,  //
        -2 * x(0) + 1, -4 * x(1), -2 * x(2), -4 * x(3) + 1,           //
        -4 * x(0) - 2, -2 * x(1) + 1, -2 * x(2), 1;
    return J;
  };
  p.hess = [](const Vec&, double s, const Vec&, const Vec& y) {
    Vec d = s * vec({2, 2, 4, 2}) + y(0) * vec({-2, -2, -2, -2}) + y(1) * vec({-2, -4, -2, -4}) +
            y(2) * vec({-4, -2, -2, 0});
    return Mat(d.asDiagonal());
  };
  return p;
}

inline DenseProblem hs048() {
  DenseProblem p = make_base("HS48", 5, 2, 0);
  p.x0 = vec({3, 5, -3, 2, -2});
  p.f_star = 0;
  p.x_star = Vec::Ones(5);
  p.f = [](const Vec& x) {
    return std::pow(x(0) - 1, 2) + std::pow(x(1) - x(2), 2) + std::pow(x(3) - x(4), 2);
  };
  p.grad = [](const Vec& x) {
    return vec(
        {2 * (x(0) - 1), 2 * (x(1) - x(2)), -2 * (x(1) - x(2)), 2 * (x(3) - x(4)), -2 * (x(3) - x(4))});
  };
  p.c = [](const Vec& x) { return vec({x.sum() - 5, x(2) - 2 * (x(3) + x(4)) + 3}); };
  p.jc = [](const Vec&) {
    Mat J(2, 5);
    J << 1, 1, 1, 1, 1, 0, 0, 1, -2, -2;
    return J;
  };
  p.hess = [](const Vec&, double s, const Vec&, const Vec&) {
    Mat H = Mat::Zero(5, 5);
    H(0, 0) = 2;
    H.block(1, 1, 2, 2) << 2, -2, -2, 2;
    H.block(3, 3, 2, 2) << 2, -2, -2, 2;
    return Mat(s * H);
  };
  return p;
}

inline DenseProblem hs065() {
  DenseProblem p = make_base("HS65", 3, 0, 1);
  p.x0 = vec({-5, 5, 0});
  p.xl = vec({-4.5, -4.5, -5});
  p.xu = vec({4.5, 4.5, 5});
  p.f_star = 0.9535288567;
  p.x_star = vec({3.650461821, 3.65046168, 4.6204170507});
  p.f = [](const Vec& x) {
    return std::pow(x(0) - x(1), 2) + std::pow(x(0) + x(1) - 10, 2) / 9 + std::pow(x(2) - 5, 2);
  };
  p.grad = [](const Vec& x) {
    const double a = 2 * (x(0) - x(1)), b = 2 * (x(0) + x(1) - 10) / 9;
    return vec({a + b, -a + b, 2 * (x(2) - 5)});
  };
  p.g = [](const Vec& x) { return vec({48 - x.squaredNorm()}); };
  p.jg = [](const Vec& x) { return Mat(-2 * x.transpose()); };
  p.hess = [](const Vec&, double s, const Vec&, const Vec& y) {
    Mat H(3, 3);
    H << 2 + 2.0 / 9, -2 + 2.0 / 9, 0, -2 + 2.0 / 9, 2 + 2.0 / 9, 0, 0, 0, 2;
    return Mat(s * H - 2 * y(0) * Mat::Identity(3, 3));
  };
  return p;
}

inline DenseProblem hs071() {
  DenseProblem p = make_base("HS71", 4, 1, 1);
  p.x0 = vec({1, 5, 5, 1});
  p.xl = Vec::Constant(4, 1);
  p.xu = Vec::Constant(4, 5);
  p.f_star = 17.0140173;
  p.x_star = vec({1, 4.7429994, 3.8211503, 1.3794082});
  p.f = [](const Vec& x) { return x(0) * x(3) * (x(0) + x(1) + x(2)) + x(2); };
  p.grad = [](const Vec& x) {
    return vec({2 * x(0) * x(3) + x(1) * x(3) + x(2) * x(3), x(0) * x(3), x(0) * x(3) + 1,
                x(0) * (x(0) + x(1) + x(2))});
  };
  p.c = [](const Vec& x) { return vec({x.squaredNorm() - 40}); };
  p.jc = [](const Vec& x) { return Mat(2 * x.transpose()); };
  p.g = [](const Vec& x) { return vec({x.prod() - 25}); };
  p.jg = [](const Vec& x) {
    Mat J(1, 4);
    J << x(1) * x(2) * x(3), x(0) * x(2) * x(3), x(0) * x(1) * x(3), x(0) * x(1) * x(2);
    return J;
  };
  p.hess = [](const Vec& x, double s, const Vec& ye, const Vec& yi) {
    Mat H = Mat::Zero(4, 4);
    H(0, 0) = 2 * x(3);
    H(0, 1) = H(1, 0) = x(3);
    H(0, 2) = H(2, 0) = x(3);
    H(0, 3) = H(3, 0) = 2 * x(0) + x(1) + x(2);
    H(1, 3) = H(3, 1) = x(0);
    H(2, 3) = H(3, 2) = x(0);
    H *= s;
    H += 2 * ye(0) * Mat::Identity(4, 4);
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        if (i != j) {
          double prod = 1;
          for (int k = 0; k < 4; ++k)
            if (k != i && k != j) prod *= x(k);
          H(i, j) += yi(0) * prod;
        }
    return H;
  };
  return p;
}

inline DenseProblem hs076() {
  DenseProblem p = make_base("HS76", 4, 0, 3);
  p.x0 = Vec::Constant(4, 0.5);
  p.xl = Vec::Zero(4);
  p.f_star = -4.681818181;
  p.x_star = vec({3.0 / 11, 23.0 / 11, 0, 6.0 / 11});  // published: 0.2727273, 2.090909, 0, 0.5454545
  p.f = [](const Vec& x) {
    return x(0) * x(0) + 0.5 * x(1) * x(1) + x(2) * x(2) + 0.5 * x(3) * x(3) - x(0) * x(2) + x(2) * x(3) -
           x(0) - 3 * x(1) + x(2) - x(3);
  };
  p.grad = [](const Vec& x) {
    return vec({2 * x(0) - x(2) - 1, x(1) - 3, 2 * x(2) - x(0) + x(3) + 1, x(3) + x(2) - 1});
  };
  p.g = [](const Vec& x) {
    return vec(
        {5 - x(0) - 2 * x(1) - x(2) - x(3), 4 - 3 * x(0) - x(1) - 2 * x(2) + x(3), x(1) + 4 * x(2) - 1.5});
  };
  p.jg = [](const Vec&) {
    Mat J(3, 4);
    J << -1, -2, -1, -1, -3, -1, -2, 1, 0, 1, 4, 0;
    return J;
  };
  p.hess = [](const Vec&, double s, const Vec&, const Vec&) {
    Mat H(4, 4);
    H << 2, 0, -1, 0, 0, 1, 0, 0, -1, 0, 2, 1, 0, 0, 1, 1;
    return Mat(s * H);
  };
  return p;
}

inline DenseProblem hs079() {
  DenseProblem p = make_base("HS79", 5, 3, 0);
  p.x0 = Vec::Constant(5, 2);
  p.f_star = 0.0787768209;
  p.x_star = vec({1.191127, 1.362603, 1.472818, 1.635017, 1.679081});
  const double r2 = std::sqrt(2.0);
  p.f = [](const Vec& x) {
    return std::pow(x(0) - 1, 2) + std::pow(x(0) - x(1), 2) + std::pow(x(1) - x(2), 2) +
           std::pow(x(2) - x(3), 4) + std::pow(x(3) - x(4), 4);
  };
  p.grad = [](const Vec& x) {
    const double a = x(2) - x(3), b = x(3) - x(4);
    return vec({2 * (x(0) - 1) + 2 * (x(0) - x(1)), -2 * (x(0) - x(1)) + 2 * (x(1) - x(2)),
                -2 * (x(1) - x(2)) + 4 * a * a * a, -4 * a * a * a + 4 * b * b * b, -4 * b * b * b});
  };
  p.c = [r2](const Vec& x) {
    return vec({x(0) + x(1) * x(1) + std::pow(x(2), 3) - 2 - 3 * r2, x(1) - x(2) * x(2) + x(3) + 2 - 2 * r2,
                x(0) * x(4) - 2});
  };
  p.jc = [](const Vec& x) {
    Mat J(3, 5);
    J << 1, 2 * x(1), 3 * x(2) * x(2), 0, 0, 0, 1, -2 * x(2), 1, 0, x(4), 0, 0, 0, x(0);
    return J;
  };
  p.hess = [](const Vec& x, double s, const Vec& y, const Vec&) {
    const double a2 = 12 * std::pow(x(2) - x(3), 2), b2 = 12 * std::pow(x(3) - x(4), 2);
    Mat H = Mat::Zero(5, 5);
    H(0, 0) = 4;
    H(0, 1) = H(1, 0) = -2;
    H(1, 1) = 4;
    H(1, 2) = H(2, 1) = -2;
    H(2, 2) = 2 + a2;
    H(2, 3) = H(3, 2) = -a2;
    H(3, 3) = a2 + b2;
    H(3, 4) = H(4, 3) = -b2;
    H(4, 4) = b2;
    H *= s;
    H(1, 1) += 2 * y(0);
    H(2, 2) += 6 * x(2) * y(0) - 2 * y(1);
    H(0, 4) += y(2);
    H(4, 0) += y(2);
    return H;
  };
  return p;
}

// --- more of the collection ---------------------------------------------------------------------------

inline Vec rosenbrock_grad(const Vec& x) {
  return vec({-400 * x(0) * (x(1) - x(0) * x(0)) - 2 * (1 - x(0)), 200 * (x(1) - x(0) * x(0))});
}
inline Mat rosenbrock_hess(const Vec& x) {
  Mat H(2, 2);
  H << 1200 * x(0) * x(0) - 400 * x(1) + 2, -400 * x(0), -400 * x(0), 200;
  return H;
}
inline double rosenbrock(const Vec& x) {
  return 100 * std::pow(x(1) - x(0) * x(0), 2) + std::pow(1 - x(0), 2);
}

/// Two inequalities with constant Hessians Hg0, Hg1 (2 variables), objective Rosenbrock.
inline void set_rosenbrock(DenseProblem& p) {
  p.f = rosenbrock;
  p.grad = rosenbrock_grad;
}

inline DenseProblem hs003() {
  DenseProblem p = make_base("HS3", 2, 0, 0);
  p.x0 = vec({10, 1});
  p.xl(1) = 0;
  p.f_star = 0;  // x* = (0, 0); x1 is determined only through the 1e-5 term: not compared
  p.f = [](const Vec& x) { return x(1) + 1e-5 * std::pow(x(1) - x(0), 2); };
  p.grad = [](const Vec& x) { return vec({-2e-5 * (x(1) - x(0)), 1 + 2e-5 * (x(1) - x(0))}); };
  p.hess = [](const Vec&, double s, const Vec&, const Vec&) {
    Mat H(2, 2);
    H << 2e-5, -2e-5, -2e-5, 2e-5;
    return Mat(s * H);
  };
  return p;
}

inline DenseProblem hs004() {
  DenseProblem p = make_base("HS4", 2, 0, 0);
  p.x0 = vec({1.125, 0.125});
  p.xl = vec({1, 0});
  p.f_star = 8.0 / 3.0;
  p.x_star = vec({1, 0});
  p.f = [](const Vec& x) { return std::pow(x(0) + 1, 3) / 3 + x(1); };
  p.grad = [](const Vec& x) { return vec({std::pow(x(0) + 1, 2), 1}); };
  p.hess = [](const Vec& x, double s, const Vec&, const Vec&) {
    Mat H = Mat::Zero(2, 2);
    H(0, 0) = s * 2 * (x(0) + 1);
    return H;
  };
  return p;
}

inline DenseProblem hs005() {
  DenseProblem p = make_base("HS5", 2, 0, 0);
  p.x0 = vec({0, 0});
  p.xl = vec({-1.5, -3});
  p.xu = vec({4, 3});
  p.f_star = -std::sqrt(3.0) / 2 - kPi / 3;
  p.x_star = vec({-kPi / 3 + 0.5, -kPi / 3 - 0.5});
  p.f = [](const Vec& x) {
    return std::sin(x(0) + x(1)) + std::pow(x(0) - x(1), 2) - 1.5 * x(0) + 2.5 * x(1) + 1;
  };
  p.grad = [](const Vec& x) {
    const double c = std::cos(x(0) + x(1)), d = 2 * (x(0) - x(1));
    return vec({c + d - 1.5, c - d + 2.5});
  };
  p.hess = [](const Vec& x, double s, const Vec&, const Vec&) {
    const double sn = std::sin(x(0) + x(1));
    Mat H(2, 2);
    H << -sn + 2, -sn - 2, -sn - 2, -sn + 2;
    return Mat(s * H);
  };
  return p;
}

inline DenseProblem two_ineq_rosenbrock(const std::string& name, std::function<Vec(const Vec&)> g,
                                        std::function<Mat(const Vec&)> jg, Mat hg0, Mat hg1) {
  DenseProblem p = make_base(name, 2, 0, 2);
  set_rosenbrock(p);
  p.g = std::move(g);
  p.jg = std::move(jg);
  p.hess = [hg0, hg1](const Vec& x, double s, const Vec&, const Vec& y) {
    return Mat(s * rosenbrock_hess(x) + y(0) * hg0 + y(1) * hg1);
  };
  return p;
}

inline Mat mat2(double a, double b, double c, double d) {
  Mat M(2, 2);
  M << a, b, c, d;
  return M;
}

inline DenseProblem hs015() {
  DenseProblem p = two_ineq_rosenbrock(
      "HS15",
      [](const Vec& x) {
        return vec({x(0) * x(1) - 1, x(0) + x(1) * x(1)});
      },
      [](const Vec& x) { return Mat(mat2(x(1), x(0), 1, 2 * x(1))); }, mat2(0, 1, 1, 0), mat2(0, 0, 0, 2));
  p.x0 = vec({-2, 1});
  p.xu(0) = 0.5;
  p.f_star = 306.5;
  p.x_star = vec({0.5, 2});
  return p;
}

inline DenseProblem hs016() {
  DenseProblem p = two_ineq_rosenbrock(
      "HS16",
      [](const Vec& x) {
        return vec({x(0) + x(1) * x(1), x(0) * x(0) + x(1)});
      },
      [](const Vec& x) { return Mat(mat2(1, 2 * x(1), 2 * x(0), 1)); }, mat2(0, 0, 0, 2), mat2(2, 0, 0, 0));
  p.x0 = vec({-2, 1});
  p.xl(0) = -0.5;
  p.xu = vec({0.5, 1});
  p.f_star = 0.25;
  p.x_star = vec({0.5, 0.25});
  return p;
}

inline DenseProblem hs017() {
  DenseProblem p = two_ineq_rosenbrock(
      "HS17",
      [](const Vec& x) {
        return vec({x(1) * x(1) - x(0), x(0) * x(0) - x(1)});
      },
      [](const Vec& x) { return Mat(mat2(-1, 2 * x(1), 2 * x(0), -1)); }, mat2(0, 0, 0, 2), mat2(2, 0, 0, 0));
  p.x0 = vec({-2, 1});
  p.xl(0) = -0.5;
  p.xu = vec({0.5, 1});
  p.f_star = 1;
  p.x_star = vec({0, 0});
  // degenerate: x1^2 - x2 >= 0 is active with a zero multiplier (no strict complementarity), so x2 is
  // only determined to ~sqrt(mu) by an interior-point method (mu ends near 1e-9: ~3e-5)
  p.x_tol = 5e-5;
  return p;
}

inline DenseProblem hs018() {
  DenseProblem p = make_base("HS18", 2, 0, 2);
  p.x0 = vec({2, 2});
  p.xl = vec({2, 0});
  p.xu = vec({50, 50});
  p.f_star = 5;
  p.x_star = vec({std::sqrt(250.0), std::sqrt(2.5)});
  p.f = [](const Vec& x) { return 0.01 * x(0) * x(0) + x(1) * x(1); };
  p.grad = [](const Vec& x) { return vec({0.02 * x(0), 2 * x(1)}); };
  p.g = [](const Vec& x) { return vec({x(0) * x(1) - 25, x(0) * x(0) + x(1) * x(1) - 25}); };
  p.jg = [](const Vec& x) { return Mat(mat2(x(1), x(0), 2 * x(0), 2 * x(1))); };
  p.hess = [](const Vec&, double s, const Vec&, const Vec& y) {
    return Mat(s * mat2(0.02, 0, 0, 2) + y(0) * mat2(0, 1, 1, 0) + y(1) * mat2(2, 0, 0, 2));
  };
  return p;
}

inline DenseProblem hs019() {
  DenseProblem p = make_base("HS19", 2, 0, 2);
  p.x0 = vec({20.1, 5.84});
  p.xl = vec({13, 0});
  p.xu = vec({100, 100});
  p.f_star = -6961.81381;
  // both constraints active: x1 = 14.095 exactly, x2 = 5 - sqrt(100 - 9.095^2)
  p.x_star = vec({14.095, 5 - std::sqrt(100 - 9.095 * 9.095)});
  p.f = [](const Vec& x) { return std::pow(x(0) - 10, 3) + std::pow(x(1) - 20, 3); };
  p.grad = [](const Vec& x) { return vec({3 * std::pow(x(0) - 10, 2), 3 * std::pow(x(1) - 20, 2)}); };
  p.g = [](const Vec& x) {
    return vec({std::pow(x(0) - 5, 2) + std::pow(x(1) - 5, 2) - 100,
                -std::pow(x(1) - 5, 2) - std::pow(x(0) - 6, 2) + 82.81});
  };
  p.jg = [](const Vec& x) {
    return Mat(mat2(2 * (x(0) - 5), 2 * (x(1) - 5), -2 * (x(0) - 6), -2 * (x(1) - 5)));
  };
  p.hess = [](const Vec& x, double s, const Vec&, const Vec& y) {
    return Mat(s * mat2(6 * (x(0) - 10), 0, 0, 6 * (x(1) - 20)) + y(0) * mat2(2, 0, 0, 2) +
               y(1) * mat2(-2, 0, 0, -2));
  };
  return p;
}

inline DenseProblem hs022() {
  DenseProblem p = make_base("HS22", 2, 0, 2);
  p.x0 = vec({2, 2});
  p.f_star = 1;
  p.x_star = vec({1, 1});
  p.f = [](const Vec& x) { return std::pow(x(0) - 2, 2) + std::pow(x(1) - 1, 2); };
  p.grad = [](const Vec& x) { return vec({2 * (x(0) - 2), 2 * (x(1) - 1)}); };
  p.g = [](const Vec& x) { return vec({-x(0) - x(1) + 2, -x(0) * x(0) + x(1)}); };
  p.jg = [](const Vec& x) { return Mat(mat2(-1, -1, -2 * x(0), 1)); };
  p.hess = [](const Vec&, double s, const Vec&, const Vec& y) {
    return Mat(s * mat2(2, 0, 0, 2) + y(1) * mat2(-2, 0, 0, 0));
  };
  return p;
}

inline DenseProblem hs023() {
  DenseProblem p = make_base("HS23", 2, 0, 5);
  p.x0 = vec({3, 1});
  p.xl = Vec::Constant(2, -50);
  p.xu = Vec::Constant(2, 50);
  p.f_star = 2;
  p.x_star = vec({1, 1});
  p.f = [](const Vec& x) { return x.squaredNorm(); };
  p.grad = [](const Vec& x) { return Vec(2 * x); };
  p.g = [](const Vec& x) {
    return vec({x(0) + x(1) - 1, x.squaredNorm() - 1, 9 * x(0) * x(0) + x(1) * x(1) - 9, x(0) * x(0) - x(1),
                x(1) * x(1) - x(0)});
  };
  p.jg = [](const Vec& x) {
    Mat J(5, 2);
    J << 1, 1, 2 * x(0), 2 * x(1), 18 * x(0), 2 * x(1), 2 * x(0), -1, -1, 2 * x(1);
    return J;
  };
  p.hess = [](const Vec&, double s, const Vec&, const Vec& y) {
    return Mat(s * mat2(2, 0, 0, 2) + y(1) * mat2(2, 0, 0, 2) + y(2) * mat2(18, 0, 0, 2) +
               y(3) * mat2(2, 0, 0, 0) + y(4) * mat2(0, 0, 0, 2));
  };
  return p;
}

inline DenseProblem hs027() {
  DenseProblem p = make_base("HS27", 3, 1, 0);
  p.x0 = vec({2, 2, 2});
  p.f_star = 0.04;
  p.x_star = vec({-1, 1, 0});
  p.f = [](const Vec& x) { return 0.01 * std::pow(x(0) - 1, 2) + std::pow(x(1) - x(0) * x(0), 2); };
  p.grad = [](const Vec& x) {
    return vec({0.02 * (x(0) - 1) - 4 * x(0) * (x(1) - x(0) * x(0)), 2 * (x(1) - x(0) * x(0)), 0});
  };
  p.c = [](const Vec& x) { return vec({x(0) + x(2) * x(2) + 1}); };
  p.jc = [](const Vec& x) {
    Mat J(1, 3);
    J << 1, 0, 2 * x(2);
    return J;
  };
  p.hess = [](const Vec& x, double s, const Vec& y, const Vec&) {
    Mat H = Mat::Zero(3, 3);
    H(0, 0) = 0.02 - 4 * x(1) + 12 * x(0) * x(0);
    H(0, 1) = H(1, 0) = -4 * x(0);
    H(1, 1) = 2;
    H *= s;
    H(2, 2) += 2 * y(0);
    return H;
  };
  return p;
}

inline DenseProblem hs028() {
  DenseProblem p = make_base("HS28", 3, 1, 0);
  p.x0 = vec({-4, 1, 1});
  p.f_star = 0;
  p.x_star = vec({0.5, -0.5, 0.5});
  p.f = [](const Vec& x) { return std::pow(x(0) + x(1), 2) + std::pow(x(1) + x(2), 2); };
  p.grad = [](const Vec& x) {
    return vec({2 * (x(0) + x(1)), 2 * (x(0) + x(1)) + 2 * (x(1) + x(2)), 2 * (x(1) + x(2))});
  };
  p.c = [](const Vec& x) { return vec({x(0) + 2 * x(1) + 3 * x(2) - 1}); };
  p.jc = [](const Vec&) {
    Mat J(1, 3);
    J << 1, 2, 3;
    return J;
  };
  p.hess = [](const Vec&, double s, const Vec&, const Vec&) {
    Mat H(3, 3);
    H << 2, 2, 0, 2, 4, 2, 0, 2, 2;
    return Mat(s * H);
  };
  return p;
}

inline DenseProblem hs050() {
  DenseProblem p = make_base("HS50", 5, 3, 0);
  p.x0 = vec({35, -31, 11, 5, -5});
  p.f_star = 0;
  p.x_star = Vec::Ones(5);
  p.f = [](const Vec& x) {
    return std::pow(x(0) - x(1), 2) + std::pow(x(1) - x(2), 2) + std::pow(x(2) - x(3), 4) +
           std::pow(x(3) - x(4), 2);
  };
  p.grad = [](const Vec& x) {
    const double a = 2 * (x(0) - x(1)), b = 2 * (x(1) - x(2)), c = 4 * std::pow(x(2) - x(3), 3),
                 d = 2 * (x(3) - x(4));
    return vec({a, -a + b, -b + c, -c + d, -d});
  };
  p.c = [](const Vec& x) {
    return vec(
        {x(0) + 2 * x(1) + 3 * x(2) - 6, x(1) + 2 * x(2) + 3 * x(3) - 6, x(2) + 2 * x(3) + 3 * x(4) - 6});
  };
  p.jc = [](const Vec&) {
    Mat J(3, 5);
    J << 1, 2, 3, 0, 0, 0, 1, 2, 3, 0, 0, 0, 1, 2, 3;
    return J;
  };
  p.hess = [](const Vec& x, double s, const Vec&, const Vec&) {
    const double q = 12 * std::pow(x(2) - x(3), 2);
    Mat H = Mat::Zero(5, 5);
    H(0, 0) = 2;
    H(0, 1) = H(1, 0) = -2;
    H(1, 1) = 4;
    H(1, 2) = H(2, 1) = -2;
    H(2, 2) = 2 + q;
    H(2, 3) = H(3, 2) = -q;
    H(3, 3) = q + 2;
    H(3, 4) = H(4, 3) = -2;
    H(4, 4) = 2;
    return Mat(s * H);
  };
  return p;
}

inline DenseProblem hs051() {
  DenseProblem p = make_base("HS51", 5, 3, 0);
  p.x0 = vec({2.5, 0.5, 2, -1, 0.5});
  p.f_star = 0;
  p.x_star = Vec::Ones(5);
  p.f = [](const Vec& x) {
    return std::pow(x(0) - x(1), 2) + std::pow(x(1) + x(2) - 2, 2) + std::pow(x(3) - 1, 2) +
           std::pow(x(4) - 1, 2);
  };
  p.grad = [](const Vec& x) {
    const double a = 2 * (x(0) - x(1)), b = 2 * (x(1) + x(2) - 2);
    return vec({a, -a + b, b, 2 * (x(3) - 1), 2 * (x(4) - 1)});
  };
  p.c = [](const Vec& x) { return vec({x(0) + 3 * x(1) - 4, x(2) + x(3) - 2 * x(4), x(1) - x(4)}); };
  p.jc = [](const Vec&) {
    Mat J(3, 5);
    J << 1, 3, 0, 0, 0, 0, 0, 1, 1, -2, 0, 1, 0, 0, -1;
    return J;
  };
  p.hess = [](const Vec&, double s, const Vec&, const Vec&) {
    Mat H = Mat::Zero(5, 5);
    H(0, 0) = 2;
    H(0, 1) = H(1, 0) = -2;
    H(1, 1) = 4;
    H(1, 2) = H(2, 1) = 2;
    H(2, 2) = 2;
    H(3, 3) = 2;
    H(4, 4) = 2;
    return Mat(s * H);
  };
  return p;
}

inline DenseProblem hs060() {
  DenseProblem p = make_base("HS60", 3, 1, 0);
  p.x0 = vec({2, 2, 2});
  p.xl = Vec::Constant(3, -10);
  p.xu = Vec::Constant(3, 10);
  p.f_star = 0.0325682003;
  p.x_star = vec({1.10485902, 1.19667419, 1.53526226});
  const double r2 = std::sqrt(2.0);
  p.f = [](const Vec& x) {
    return std::pow(x(0) - 1, 2) + std::pow(x(0) - x(1), 2) + std::pow(x(1) - x(2), 4);
  };
  p.grad = [](const Vec& x) {
    const double a = 2 * (x(0) - x(1)), c = 4 * std::pow(x(1) - x(2), 3);
    return vec({2 * (x(0) - 1) + a, -a + c, -c});
  };
  p.c = [r2](const Vec& x) { return vec({x(0) * (1 + x(1) * x(1)) + std::pow(x(2), 4) - 4 - 3 * r2}); };
  p.jc = [](const Vec& x) {
    Mat J(1, 3);
    J << 1 + x(1) * x(1), 2 * x(0) * x(1), 4 * std::pow(x(2), 3);
    return J;
  };
  p.hess = [](const Vec& x, double s, const Vec& y, const Vec&) {
    const double q = 12 * std::pow(x(1) - x(2), 2);
    Mat H = Mat::Zero(3, 3);
    H(0, 0) = 4;
    H(0, 1) = H(1, 0) = -2;
    H(1, 1) = 2 + q;
    H(1, 2) = H(2, 1) = -q;
    H(2, 2) = q;
    H *= s;
    H(0, 1) += 2 * x(1) * y(0);
    H(1, 0) += 2 * x(1) * y(0);
    H(1, 1) += 2 * x(0) * y(0);
    H(2, 2) += 12 * x(2) * x(2) * y(0);
    return H;
  };
  return p;
}

/// HS78 (objective prod x) and HS80 (objective exp(prod x), with bounds) share their constraints.
inline DenseProblem hs078_080(bool exp_objective) {
  DenseProblem p = make_base(exp_objective ? "HS80" : "HS78", 5, 3, 0);
  p.x0 = exp_objective ? vec({-2, 2, 2, -1, -1}) : vec({-2, 1.5, 2, -1, -1});
  if (exp_objective) {
    p.xl = vec({-2.3, -2.3, -3.2, -3.2, -3.2});
    p.xu = vec({2.3, 2.3, 3.2, 3.2, 3.2});
  }
  p.f_star = exp_objective ? 0.0539498478 : -2.91970041;
  p.x_star = vec({-1.717143, 1.595709, 1.827247, -0.7636413, -0.7636450});
  p.x_tol = 5e-6;  // the problem is symmetric in (x4, x5), the published x4, x5 differ by 3.7e-6
  auto dprod = [](const Vec& x) {  // gradient and Hessian of prod x
    Vec g(5);
    Mat H = Mat::Zero(5, 5);
    for (int i = 0; i < 5; ++i) {
      double gi = 1;
      for (int k = 0; k < 5; ++k)
        if (k != i) gi *= x(k);
      g(i) = gi;
      for (int j = 0; j < 5; ++j)
        if (j != i) {
          double h = 1;
          for (int k = 0; k < 5; ++k)
            if (k != i && k != j) h *= x(k);
          H(i, j) = h;
        }
    }
    return std::make_pair(g, H);
  };
  if (exp_objective) {
    p.f = [](const Vec& x) { return std::exp(x.prod()); };
    p.grad = [dprod](const Vec& x) { return Vec(std::exp(x.prod()) * dprod(x).first); };
  } else {
    p.f = [](const Vec& x) { return x.prod(); };
    p.grad = [dprod](const Vec& x) { return dprod(x).first; };
  }
  p.c = [](const Vec& x) {
    return vec(
        {x.squaredNorm() - 10, x(1) * x(2) - 5 * x(3) * x(4), std::pow(x(0), 3) + std::pow(x(1), 3) + 1});
  };
  p.jc = [](const Vec& x) {
    Mat J(3, 5);
    J << 2 * x(0), 2 * x(1), 2 * x(2), 2 * x(3), 2 * x(4),  //
        0, x(2), x(1), -5 * x(4), -5 * x(3),                //
        3 * x(0) * x(0), 3 * x(1) * x(1), 0, 0, 0;
    return J;
  };
  p.hess = [dprod, exp_objective](const Vec& x, double s, const Vec& y, const Vec&) {
    const auto d = dprod(x);
    Mat H = exp_objective ? Mat(std::exp(x.prod()) * (d.first * d.first.transpose() + d.second)) : d.second;
    H *= s;
    H.diagonal().array() += 2 * y(0);
    H(1, 2) += y(1);
    H(2, 1) += y(1);
    H(3, 4) -= 5 * y(1);
    H(4, 3) -= 5 * y(1);
    H(0, 0) += 6 * x(0) * y(2);
    H(1, 1) += 6 * x(1) * y(2);
    return H;
  };
  return p;
}

/// The problems run from their standard starting points to their published optima. HS16 is not in the
/// set: from its standard start this solver stops at the local minimiser (-0.5, sqrt(1/2)) on the bound
/// (tested separately in test_sqp.cpp), while the published optimum is (0.5, 0.25).
inline std::vector<DenseProblem> hock_schittkowski_set() {
  return {hs001(), hs003(), hs004(), hs005(),          hs006(), hs007(),        hs010(), hs011(), hs012(),
          hs014(), hs015(), hs017(), hs018(),          hs019(), hs021(),        hs022(), hs023(), hs027(),
          hs028(), hs035(), hs039(), hs040(),          hs043(), hs048(),        hs050(), hs051(), hs060(),
          hs065(), hs071(), hs076(), hs078_080(false), hs079(), hs078_080(true)};
}

// --- HS109, kept out of hock_schittkowski_set() ---------------------------------------------------------
// HS109 (9 variables, 4 inequalities, 6 equalities, bounds): a cubic cost, and six equalities whose terms are
// products x_i x_j of two of x5, x6, x7 times the sine or cosine of an angle linear in (x3, x4):
//
//   f   = 3 x1 + 1e-6 x1^3 + 2 x2 + 0.522074e-6 x2^3
//   g1  = x4 - x3 + 0.55 >= 0,   g2 = x3 - x4 + 0.55 >= 0,
//   g3  = 2250000 - x1^2 - x8^2 >= 0,   g4 = 2250000 - x2^2 - x9^2 >= 0,
//   c1  = x5 x6 sin(-x3 - 1/4) + x5 x7 sin(-x4 - 1/4) + 2 b x5^2 - a x1 + 400 a
//   c2  = x5 x6 sin(x3 - 1/4) + x6 x7 sin(x3 - x4 - 1/4) + 2 b x6^2 - a x2 + 400 a
//   c3  = x5 x7 sin(x4 - 1/4) + x6 x7 sin(x4 - x3 - 1/4) + 2 b x7^2 + 881.779 a
//   c4  = a x8 + x5 x6 cos(-x3 - 1/4) + x5 x7 cos(-x4 - 1/4) - 200 a + (0.7533e-3 a - 2 c) x5^2
//   c5  = a x9 + x5 x6 cos(x3 - 1/4) + x6 x7 cos(x3 - x4 - 1/4) - 200 a + (0.7533e-3 a - 2 c) x6^2
//   c6  = x5 x7 cos(x4 - 1/4) + x6 x7 cos(x4 - x3 - 1/4) - 22.938 a + (0.7533e-3 a - 2 c) x7^2
//
// a = 50.176, b = sin(1/4), c = cos(1/4); 0 <= x1, x2; |x3|, |x4| <= 0.55; 196 <= x5, x6, x7 <= 252;
// -400 <= x8, x9 <= 800; start x0 = 0 (outside the bounds of x5, x6, x7); f* = 5362.06928.
// Transcriptions differ in the constant of c6: CUTEst's HS109.SIF (ralna/SIF) and
// OptimizationProblems.jl (src/PureJuMP/hs109.jl) write -22.938 a, as above, and the SIF gives the
// published f* = 5362.06928; the HS109 test of the old JuMP test suite writes +22.938 a and expects
// f = 5326.85131 (another problem). The published x* is not asserted (only f*).
//
// Not in the set: the set's iteration counts are relied on elsewhere, and HS109 is a regression test
// of the scaling at the user's start (test_sqp_regressions.cpp).

/// One term x_i x_j phi(k3 x3 + k4 x4 - 1/4) of an HS109 equality, phi = sin or cos (0-based indices).
struct Hs109Term {
  int i, j;
  double k3, k4;
  bool cosine;
};

/// One HS109 equality: two terms, q x_v^2, lin x_l (l < 0: none), and a constant.
struct Hs109Row {
  Hs109Term t[2];
  int v;
  double q;
  int l;
  double lin, constant;
};

inline std::vector<Hs109Row> hs109_rows() {
  const double a = 50.176, b = std::sin(0.25), c = std::cos(0.25), qc = 0.7533e-3 * a - 2 * c;
  const Hs109Term s56m{4, 5, -1, 0, false}, s57m{4, 6, 0, -1, false}, s56p{4, 5, 1, 0, false},
      s67p{5, 6, 1, -1, false}, s57p{4, 6, 0, 1, false}, s67m{5, 6, -1, 1, false};
  auto cos_of = [](Hs109Term t) {
    t.cosine = true;
    return t;
  };
  return {{{s56m, s57m}, 4, 2 * b, 0, -a, 400 * a},
          {{s56p, s67p}, 5, 2 * b, 1, -a, 400 * a},
          {{s57p, s67m}, 6, 2 * b, -1, 0, 881.779 * a},
          {{cos_of(s56m), cos_of(s57m)}, 4, qc, 7, a, -200 * a},
          {{cos_of(s56p), cos_of(s67p)}, 5, qc, 8, a, -200 * a},
          {{cos_of(s57p), cos_of(s67m)}, 6, qc, -1, 0, -22.938 * a}};
}

/// phi, phi' and phi'' at the term's angle.
inline void hs109_phi(const Hs109Term& t, const Vec& x, double& p0, double& p1, double& p2) {
  const double theta = t.k3 * x(2) + t.k4 * x(3) - 0.25, s = std::sin(theta), co = std::cos(theta);
  if (t.cosine) {
    p0 = co, p1 = -s, p2 = -co;
  } else {
    p0 = s, p1 = co, p2 = -s;
  }
}

inline DenseProblem hs109() {
  DenseProblem p = make_base("HS109", 9, 6, 4);
  p.x0 = Vec::Zero(9);
  p.xl = vec({0, 0, -0.55, -0.55, 196, 196, 196, -400, -400});
  const double inf = std::numeric_limits<double>::infinity();
  p.xu = vec({inf, inf, 0.55, 0.55, 252, 252, 252, 800, 800});
  p.f_star = 5362.06928;
  const double k2 = 0.522074e-6;
  p.f = [k2](const Vec& x) {
    return 3 * x(0) + 1e-6 * std::pow(x(0), 3) + 2 * x(1) + k2 * std::pow(x(1), 3);
  };
  p.grad = [k2](const Vec& x) {
    Vec gr = Vec::Zero(9);
    gr(0) = 3 + 3e-6 * x(0) * x(0);
    gr(1) = 2 + 3 * k2 * x(1) * x(1);
    return gr;
  };
  p.g = [](const Vec& x) {
    return vec({x(3) - x(2) + 0.55, x(2) - x(3) + 0.55, 2250000 - x(0) * x(0) - x(7) * x(7),
                2250000 - x(1) * x(1) - x(8) * x(8)});
  };
  p.jg = [](const Vec& x) {
    Mat J = Mat::Zero(4, 9);
    J(0, 3) = 1, J(0, 2) = -1;
    J(1, 2) = 1, J(1, 3) = -1;
    J(2, 0) = -2 * x(0), J(2, 7) = -2 * x(7);
    J(3, 1) = -2 * x(1), J(3, 8) = -2 * x(8);
    return J;
  };
  const std::vector<Hs109Row> rows = hs109_rows();
  p.c = [rows](const Vec& x) {
    Vec c(6);
    for (int r = 0; r < 6; ++r) {
      const Hs109Row& row = rows[std::size_t(r)];
      double v = row.q * x(row.v) * x(row.v) + row.constant + (row.l >= 0 ? row.lin * x(row.l) : 0.0);
      for (const Hs109Term& t : row.t) {
        double p0, p1, p2;
        hs109_phi(t, x, p0, p1, p2);
        v += x(t.i) * x(t.j) * p0;
      }
      c(r) = v;
    }
    return c;
  };
  p.jc = [rows](const Vec& x) {
    Mat J = Mat::Zero(6, 9);
    for (int r = 0; r < 6; ++r) {
      const Hs109Row& row = rows[std::size_t(r)];
      J(r, row.v) += 2 * row.q * x(row.v);
      if (row.l >= 0) J(r, row.l) += row.lin;
      for (const Hs109Term& t : row.t) {
        double p0, p1, p2;
        hs109_phi(t, x, p0, p1, p2);
        const double xij = x(t.i) * x(t.j);
        J(r, t.i) += x(t.j) * p0;
        J(r, t.j) += x(t.i) * p0;
        J(r, 2) += t.k3 * xij * p1;
        J(r, 3) += t.k4 * xij * p1;
      }
    }
    return J;
  };
  p.hess = [rows, k2](const Vec& x, double s, const Vec& ye, const Vec& yi) {
    Mat H = Mat::Zero(9, 9);
    H(0, 0) = s * 6e-6 * x(0) - 2 * yi(2);
    H(1, 1) = s * 6 * k2 * x(1) - 2 * yi(3);
    H(7, 7) = -2 * yi(2);
    H(8, 8) = -2 * yi(3);
    auto add_sym = [&H](int i, int j, double v) {
      H(i, j) += v;
      if (i != j) H(j, i) += v;
    };
    for (int r = 0; r < 6; ++r) {
      const Hs109Row& row = rows[std::size_t(r)];
      const double y = ye(r);
      H(row.v, row.v) += 2 * row.q * y;
      for (const Hs109Term& t : row.t) {
        double p0, p1, p2;
        hs109_phi(t, x, p0, p1, p2);
        const double xij = x(t.i) * x(t.j);
        add_sym(t.i, t.j, y * p0);  // i != j in every term
        add_sym(t.i, 2, y * t.k3 * x(t.j) * p1);
        add_sym(t.i, 3, y * t.k4 * x(t.j) * p1);
        add_sym(t.j, 2, y * t.k3 * x(t.i) * p1);
        add_sym(t.j, 3, y * t.k4 * x(t.i) * p1);
        add_sym(2, 2, y * t.k3 * t.k3 * xij * p2);
        add_sym(2, 3, y * t.k3 * t.k4 * xij * p2);
        add_sym(3, 3, y * t.k4 * t.k4 * xij * p2);
      }
    }
    return H;
  };
  return p;
}

// ----------------------------------------------------------------------------------------------------
// Other small problems
// ----------------------------------------------------------------------------------------------------

/// Infeasible: x1^2 + x2^2 = 1 and x1 + x2 >= 3 (the disc's largest x1 + x2 is sqrt 2).
inline DenseProblem infeasible_circle() {
  DenseProblem p = make_base("infeasible circle", 2, 1, 1);
  p.x0 = vec({0.5, 0.2});
  p.f = [](const Vec& x) { return x(0) * x(0) + 2 * x(1) * x(1); };
  p.grad = [](const Vec& x) { return vec({2 * x(0), 4 * x(1)}); };
  p.c = [](const Vec& x) { return vec({x.squaredNorm() - 1}); };
  p.jc = [](const Vec& x) { return Mat(2 * x.transpose()); };
  p.g = [](const Vec& x) { return vec({x(0) + x(1) - 3}); };
  p.jg = [](const Vec&) { return Mat::Ones(1, 2); };
  p.hess = [](const Vec&, double s, const Vec& y, const Vec&) {
    Mat H = Mat::Zero(2, 2);
    H(0, 0) = 2 * s + 2 * y(0);
    H(1, 1) = 4 * s + 2 * y(0);
    return H;
  };
  return p;
}

/// Infeasible linear system: x1 + x2 = 1 with x1 >= 2, x2 >= 0 (bounds).
inline DenseProblem infeasible_linear() {
  DenseProblem p = make_base("infeasible linear", 2, 1, 0);
  p.x0 = vec({3, 1});
  p.xl = vec({2, 0});
  p.f = [](const Vec& x) { return x(0) + x(1) * x(1); };
  p.grad = [](const Vec& x) { return vec({1, 2 * x(1)}); };
  p.c = [](const Vec& x) { return vec({x(0) + x(1) - 1}); };
  p.jc = [](const Vec&) { return Mat::Ones(1, 2); };
  p.hess = [](const Vec&, double s, const Vec&, const Vec&) {
    Mat H = Mat::Zero(2, 2);
    H(1, 1) = 2 * s;
    return H;
  };
  return p;
}

// ----------------------------------------------------------------------------------------------------
// Sparse convex QP: min 1/2 x^T P x + q^T x  s.t.  A x = b,  G x >= h,  lo <= x <= hi
// ----------------------------------------------------------------------------------------------------
using SpMat = Eigen::SparseMatrix<double, Eigen::ColMajor>;

class QpNlp : public solver::Nlp {
 public:
  QpNlp(SpMat P, Vec q, SpMat A, Vec b, SpMat G, Vec h, Vec lo, Vec hi)
      : P_(std::move(P)),
        A_(std::move(A)),
        G_(std::move(G)),
        q_(std::move(q)),
        b_(std::move(b)),
        h_(std::move(h)),
        lo_(std::move(lo)),
        hi_(std::move(hi)) {
    Pl_ = P_.triangularView<Eigen::Lower>();
  }
  solver::NlpDims dims() const override { return {P_.cols(), A_.rows(), G_.rows()}; }
  static void pattern_of(const SpMat& M, solver::SparsityPattern& s) {
    s = solver::SparsityPattern(M.rows(), M.cols());
    for (Eigen::Index j = 0; j < M.outerSize(); ++j)
      for (SpMat::InnerIterator it(M, j); it; ++it) s.add(it.row(), it.col());
  }
  static void values_of(const SpMat& M, solver::VecRef v) {
    Eigen::Index k = 0;
    for (Eigen::Index j = 0; j < M.outerSize(); ++j)
      for (SpMat::InnerIterator it(M, j); it; ++it) v(k++) = it.value();
  }
  void hessian_pattern(solver::SparsityPattern& s) const override { pattern_of(Pl_, s); }
  void jacobian_eq_pattern(solver::SparsityPattern& s) const override { pattern_of(A_, s); }
  void jacobian_ineq_pattern(solver::SparsityPattern& s) const override { pattern_of(G_, s); }
  void bounds(solver::VecRef l, solver::VecRef u) const override {
    l = lo_;
    u = hi_;
  }
  bool objective(const solver::VecCRef& x, double& f) override {
    f = 0.5 * x.dot(P_ * x) + q_.dot(x);
    return true;
  }
  bool gradient(const solver::VecCRef& x, solver::VecRef g) override {
    g = P_ * x + q_;
    return true;
  }
  bool constraints_eq(const solver::VecCRef& x, solver::VecRef c) override {
    c = A_ * x - b_;
    return true;
  }
  bool constraints_ineq(const solver::VecCRef& x, solver::VecRef g) override {
    g = G_ * x - h_;
    return true;
  }
  bool jacobian_eq(const solver::VecCRef&, solver::VecRef v) override {
    values_of(A_, v);
    return true;
  }
  bool jacobian_ineq(const solver::VecCRef&, solver::VecRef v) override {
    values_of(G_, v);
    return true;
  }
  bool hessian(const solver::VecCRef&, double s, const solver::VecCRef&, const solver::VecCRef&,
               solver::VecRef v) override {
    values_of(Pl_, v);
    v *= s;
    return true;
  }
  const SpMat& P() const { return P_; }
  const SpMat& A() const { return A_; }
  const SpMat& G() const { return G_; }
  const Vec& q() const { return q_; }
  const Vec& b() const { return b_; }

 private:
  SpMat P_, A_, G_, Pl_;
  Vec q_, b_, h_, lo_, hi_;
};

/// A random sparse matrix with about `per_col` nonzeros per column, values N(0, 1).
inline SpMat random_sparse(Eigen::Index rows, Eigen::Index cols, int per_col, Rng& rng) {
  std::vector<Eigen::Triplet<double>> t;
  for (Eigen::Index j = 0; j < cols; ++j)
    for (int k = 0; k < per_col; ++k)
      t.emplace_back(Eigen::Index(rng.index(std::uint64_t(rows))), j, rng.normal());
  SpMat M(rows, cols);
  M.setFromTriplets(t.begin(), t.end());
  return M;
}

// ----------------------------------------------------------------------------------------------------
// Linear-quadratic optimal control, multiple shooting, allocation-free evaluations:
//   min sum_k 1/2 (x_k^T Q x_k + u_k^T R u_k) + 1/2 x_N^T Qf x_N
//   s.t. x_0 = xbar,  x_{k+1} = A x_k + B u_k,  optional |u_k|_inf <= umax (bounds) and
//        optional x_k(0) >= xmin (inequality rows, k = 1..N)
// ----------------------------------------------------------------------------------------------------
class LqOcp : public solver::Nlp {
 public:
  LqOcp(int N, int nx, int nu, std::uint64_t seed, double umax = std::numeric_limits<double>::infinity(),
        double xmin = -std::numeric_limits<double>::infinity())
      : layout_(N, nx, nu), N_(N), nx_(nx), nu_(nu), umax_(umax), xmin_(xmin) {
    Rng rng(seed);
    A_ = Mat::Identity(nx, nx);
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < nx; ++j) A_(i, j) += 0.1 * rng.normal();
    B_.resize(nx, nu);
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < nu; ++j) B_(i, j) = 0.5 * rng.normal();
    Mat M(nx, nx);
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < nx; ++j) M(i, j) = rng.normal();
    Q_ = M * M.transpose() / nx + 0.1 * Mat::Identity(nx, nx);
    Qf_ = 2 * Q_;
    R_ = Mat::Identity(nu, nu) * 0.5;
    xbar_.resize(nx);
    for (int i = 0; i < nx; ++i) xbar_(i) = rng.uniform(-1, 1);
    has_ineq_ = std::isfinite(xmin);
    tx_.resize(nx);
    tu_.resize(nu);
  }
  const solver::MultipleShootingLayout& layout() const { return layout_; }
  const Mat& A() const { return A_; }
  const Mat& B() const { return B_; }
  const Mat& Q() const { return Q_; }
  const Mat& Qf() const { return Qf_; }
  const Mat& R() const { return R_; }
  const Vec& xbar() const { return xbar_; }

  solver::NlpDims dims() const override {
    return {layout_.num_variables(), Eigen::Index(nx_) * (N_ + 1), has_ineq_ ? Eigen::Index(N_) : 0};
  }
  std::vector<Eigen::Index> variable_stages() const override { return layout_.variable_stages(); }
  std::vector<solver::VariableBlock> control_blocks() const override { return layout_.control_blocks(); }
  void hessian_pattern(solver::SparsityPattern& s) const override {
    s = solver::SparsityPattern(layout_.num_variables(), layout_.num_variables());
    for (int k = 0; k <= N_; ++k) layout_.add_stage_hessian_pattern(s, k);
  }
  void jacobian_eq_pattern(solver::SparsityPattern& s) const override {
    s = solver::SparsityPattern(dims().m_eq, layout_.num_variables());
    s.add_diagonal(0, 0, nx_);
    for (int k = 0; k < N_; ++k) layout_.add_defect_pattern(s, nx_ * (k + 1), k);
  }
  void jacobian_ineq_pattern(solver::SparsityPattern& s) const override {
    s = solver::SparsityPattern(dims().m_ineq, layout_.num_variables());
    if (has_ineq_)
      for (int k = 1; k <= N_; ++k) s.add(k - 1, layout_.x_offset(k));
  }
  void bounds(solver::VecRef l, solver::VecRef u) const override {
    l.setConstant(-std::numeric_limits<double>::infinity());
    u.setConstant(std::numeric_limits<double>::infinity());
    if (std::isfinite(umax_))
      for (int k = 0; k < N_; ++k) {
        l.segment(layout_.u_offset(k), nu_).setConstant(-umax_);
        u.segment(layout_.u_offset(k), nu_).setConstant(umax_);
      }
  }
  bool objective(const solver::VecCRef& w, double& f) override {
    f = 0;
    for (int k = 0; k < N_; ++k) {
      const auto x = w.segment(layout_.x_offset(k), nx_);
      const auto u = w.segment(layout_.u_offset(k), nu_);
      tx_.noalias() = Q_ * x;
      tu_.noalias() = R_ * u;
      f += 0.5 * x.dot(tx_) + 0.5 * u.dot(tu_);
    }
    const auto xN = w.segment(layout_.x_offset(N_), nx_);
    tx_.noalias() = Qf_ * xN;
    f += 0.5 * xN.dot(tx_);
    return true;
  }
  bool gradient(const solver::VecCRef& w, solver::VecRef g) override {
    for (int k = 0; k < N_; ++k) {
      g.segment(layout_.x_offset(k), nx_).noalias() = Q_ * w.segment(layout_.x_offset(k), nx_);
      g.segment(layout_.u_offset(k), nu_).noalias() = R_ * w.segment(layout_.u_offset(k), nu_);
    }
    g.segment(layout_.x_offset(N_), nx_).noalias() = Qf_ * w.segment(layout_.x_offset(N_), nx_);
    return true;
  }
  bool constraints_eq(const solver::VecCRef& w, solver::VecRef c) override {
    c.head(nx_) = w.head(nx_) - xbar_;
    for (int k = 0; k < N_; ++k) {
      auto ck = c.segment(nx_ * (k + 1), nx_);
      ck = w.segment(layout_.x_offset(k + 1), nx_);
      ck.noalias() -= A_ * w.segment(layout_.x_offset(k), nx_);
      ck.noalias() -= B_ * w.segment(layout_.u_offset(k), nu_);
    }
    return true;
  }
  bool constraints_ineq(const solver::VecCRef& w, solver::VecRef g) override {
    for (int k = 1; k <= N_ && has_ineq_; ++k) g(k - 1) = w(layout_.x_offset(k)) - xmin_;
    return true;
  }
  bool jacobian_eq(const solver::VecCRef&, solver::VecRef v) override {
    Eigen::Index off = 0;
    v.head(nx_).setOnes();
    off += nx_;
    for (int k = 0; k < N_; ++k) {
      Eigen::Map<Mat>(v.data() + off, nx_, nx_) = -A_;
      off += nx_ * nx_;
      Eigen::Map<Mat>(v.data() + off, nx_, nu_) = -B_;
      off += nx_ * nu_;
      v.segment(off, nx_).setOnes();
      off += nx_;
    }
    return true;
  }
  bool jacobian_ineq(const solver::VecCRef&, solver::VecRef v) override {
    v.setOnes();
    return true;
  }
  bool hessian(const solver::VecCRef&, double s, const solver::VecCRef&, const solver::VecCRef&,
               solver::VecRef v) override {
    Eigen::Index off = 0;
    auto put_lower = [&](const Mat& M, Eigen::Index r0, Eigen::Index len) {  // block-diagonal (x, u) stage
      for (Eigen::Index j = 0; j < len; ++j)
        for (Eigen::Index i = j; i < len; ++i) {
          double val = 0;
          if (i < nx_ && j < nx_)
            val = M(i, j);
          else if (i >= nx_ && j >= nx_)
            val = R_(i - nx_, j - nx_);
          v(off++) = s * val;
        }
      (void)r0;
    };
    for (int k = 0; k < N_; ++k) put_lower(Q_, layout_.x_offset(k), nx_ + nu_);
    put_lower(Qf_, layout_.x_offset(N_), nx_);
    return true;
  }

 private:
  solver::MultipleShootingLayout layout_;
  int N_, nx_, nu_;
  double umax_, xmin_;
  bool has_ineq_ = false;
  Mat A_, B_, Q_, Qf_, R_;
  Vec xbar_, tx_, tu_;
};

// ----------------------------------------------------------------------------------------------------
// Pendulum swing-up, multiple shooting, non-convex (allocation-free evaluations):
//   x = (theta, omega), u = torque, x_{k+1} = x_k + h (omega, u - sin theta)  (explicit Euler)
//   min sum_k h u_k^2  s.t.  x_0 = (0, 0),  x_N = (pi, 0),  |u_k| <= umax
// The defects' second derivative -h sin(theta) makes the Lagrangian Hessian indefinite.
// ----------------------------------------------------------------------------------------------------
class PendulumOcp : public solver::Nlp {
 public:
  PendulumOcp(int N, double T, double umax) : layout_(N, 2, 1), N_(N), h_(T / N), umax_(umax) {}
  const solver::MultipleShootingLayout& layout() const { return layout_; }
  double umax() const { return umax_; }

  solver::NlpDims dims() const override { return {layout_.num_variables(), Eigen::Index(2 * (N_ + 2)), 0}; }
  std::vector<Eigen::Index> variable_stages() const override { return layout_.variable_stages(); }
  std::vector<solver::VariableBlock> control_blocks() const override { return layout_.control_blocks(); }
  void hessian_pattern(solver::SparsityPattern& s) const override {
    s = solver::SparsityPattern(layout_.num_variables(), layout_.num_variables());
    for (int k = 0; k < N_; ++k) {
      s.add(layout_.x_offset(k), layout_.x_offset(k));  // theta_k
      s.add(layout_.u_offset(k), layout_.u_offset(k));  // u_k
    }
  }
  void jacobian_eq_pattern(solver::SparsityPattern& s) const override {
    s = solver::SparsityPattern(dims().m_eq, layout_.num_variables());
    s.add_diagonal(0, 0, 2);
    for (int k = 0; k < N_; ++k) layout_.add_defect_pattern(s, 2 * (k + 1), k);
    s.add_diagonal(2 * (N_ + 1), layout_.x_offset(N_), 2);
  }
  void bounds(solver::VecRef l, solver::VecRef u) const override {
    l.setConstant(-std::numeric_limits<double>::infinity());
    u.setConstant(std::numeric_limits<double>::infinity());
    for (int k = 0; k < N_; ++k) {
      l(layout_.u_offset(k)) = -umax_;
      u(layout_.u_offset(k)) = umax_;
    }
  }
  bool objective(const solver::VecCRef& w, double& f) override {
    f = 0;
    for (int k = 0; k < N_; ++k) f += h_ * std::pow(w(layout_.u_offset(k)), 2);
    return true;
  }
  bool gradient(const solver::VecCRef& w, solver::VecRef g) override {
    g.setZero();
    for (int k = 0; k < N_; ++k) g(layout_.u_offset(k)) = 2 * h_ * w(layout_.u_offset(k));
    return true;
  }
  bool constraints_eq(const solver::VecCRef& w, solver::VecRef c) override {
    c(0) = w(0);
    c(1) = w(1);
    for (int k = 0; k < N_; ++k) {
      const Eigen::Index xk = layout_.x_offset(k), xn = layout_.x_offset(k + 1);
      const double th = w(xk), om = w(xk + 1), u = w(layout_.u_offset(k));
      c(2 * (k + 1)) = w(xn) - (th + h_ * om);
      c(2 * (k + 1) + 1) = w(xn + 1) - (om + h_ * (u - std::sin(th)));
    }
    c(2 * (N_ + 1)) = w(layout_.x_offset(N_)) - kPi;
    c(2 * (N_ + 1) + 1) = w(layout_.x_offset(N_) + 1);
    return true;
  }
  bool jacobian_eq(const solver::VecCRef& w, solver::VecRef v) override {
    Eigen::Index off = 0;
    v(off++) = 1;
    v(off++) = 1;
    for (int k = 0; k < N_; ++k) {
      const double th = w(layout_.x_offset(k));
      // -dF/dx, column-major 2 x 2: [[-1, -h], [h cos th, -1]]
      v(off++) = -1;
      v(off++) = h_ * std::cos(th);
      v(off++) = -h_;
      v(off++) = -1;
      // -dF/du: (0, -h)
      v(off++) = 0;
      v(off++) = -h_;
      v(off++) = 1;
      v(off++) = 1;
    }
    v(off++) = 1;
    v(off++) = 1;
    return true;
  }
  bool hessian(const solver::VecCRef& w, double s, const solver::VecCRef& y, const solver::VecCRef&,
               solver::VecRef v) override {
    for (int k = 0; k < N_; ++k) {
      const double th = w(layout_.x_offset(k));
      v(2 * k) = -y(2 * (k + 1) + 1) * h_ * std::sin(th);  // d2/dtheta2 of -(omega + h (u - sin theta))
      v(2 * k + 1) = 2 * h_ * s;
    }
    return true;
  }

 private:
  solver::MultipleShootingLayout layout_;
  int N_;
  double h_, umax_;
};

// ----------------------------------------------------------------------------------------------------
// Multiple shooting whose controls couple beyond their own block (allocation-free evaluations):
//   min sum_k [ 1/2 x_k^T Q x_k + u_k^T S x_k + 1/2 u_k^T (R - beta I) u_k ] + 1/2 x_N^T Q x_N
//   s.t. x_0 = xbar,
//        x_{k+1} = A x_k + B u_k + eps sin(x_k)                 (elementwise sine: curvature in x)
//        x_N(0) + u_{N-1}(nu - 1) = target                        (a terminal row on the last control)
//        x_k(0) + u_k(0) >= xlow,  k = 1..N-1                     (inequality rows mixing x_k and u_k)
//        |u_k|_inf <= umax                                        (bounds)
// beta > 0 makes the control Hessian block R - beta I indefinite (non-convex in u).
// ----------------------------------------------------------------------------------------------------
class CoupledOcp : public solver::Nlp {
 public:
  CoupledOcp(int N, int nx, int nu, std::uint64_t seed, double beta = 0, double umax = 1.0)
      : layout_(N, nx, nu), N_(N), nx_(nx), nu_(nu), beta_(beta), umax_(umax) {
    Rng rng(seed);
    A_ = Mat::Identity(nx, nx);
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < nx; ++j) A_(i, j) += 0.1 * rng.normal();
    B_.resize(nx, nu);
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < nu; ++j) B_(i, j) = 0.5 * rng.normal();
    Mat M(nx, nx);
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < nx; ++j) M(i, j) = rng.normal();
    Q_ = M * M.transpose() / nx + 0.5 * Mat::Identity(nx, nx);
    S_.resize(nu, nx);
    for (int i = 0; i < nu; ++i)
      for (int j = 0; j < nx; ++j) S_(i, j) = 0.1 * rng.normal();
    R_ = Mat::Identity(nu, nu);
    xbar_.resize(nx);
    for (int i = 0; i < nx; ++i) xbar_(i) = rng.uniform(-0.5, 0.5);
    tx_.resize(nx);
    tu_.resize(nu);
  }
  const solver::MultipleShootingLayout& layout() const { return layout_; }
  double umax() const { return umax_; }
  double xlow() const { return xlow_; }

  solver::NlpDims dims() const override {
    return {layout_.num_variables(), Eigen::Index(nx_) * (N_ + 1) + 1, Eigen::Index(N_ - 1)};
  }
  std::vector<Eigen::Index> variable_stages() const override { return layout_.variable_stages(); }
  std::vector<solver::VariableBlock> control_blocks() const override { return layout_.control_blocks(); }
  void hessian_pattern(solver::SparsityPattern& s) const override {
    s = solver::SparsityPattern(layout_.num_variables(), layout_.num_variables());
    for (int k = 0; k <= N_; ++k) layout_.add_stage_hessian_pattern(s, k);
  }
  void jacobian_eq_pattern(solver::SparsityPattern& s) const override {
    s = solver::SparsityPattern(dims().m_eq, layout_.num_variables());
    s.add_diagonal(0, 0, nx_);
    for (int k = 0; k < N_; ++k) layout_.add_defect_pattern(s, nx_ * (k + 1), k);
    const Eigen::Index rt = Eigen::Index(nx_) * (N_ + 1);
    s.add(rt, layout_.x_offset(N_));
    s.add(rt, layout_.u_offset(N_ - 1) + nu_ - 1);
  }
  void jacobian_ineq_pattern(solver::SparsityPattern& s) const override {
    s = solver::SparsityPattern(dims().m_ineq, layout_.num_variables());
    for (int k = 1; k < N_; ++k) {
      s.add(k - 1, layout_.x_offset(k));
      s.add(k - 1, layout_.u_offset(k));
    }
  }
  void bounds(solver::VecRef l, solver::VecRef u) const override {
    l.setConstant(-std::numeric_limits<double>::infinity());
    u.setConstant(std::numeric_limits<double>::infinity());
    for (int k = 0; k < N_; ++k) {
      l.segment(layout_.u_offset(k), nu_).setConstant(-umax_);
      u.segment(layout_.u_offset(k), nu_).setConstant(umax_);
    }
  }
  bool objective(const solver::VecCRef& w, double& f) override {
    f = 0;
    for (int k = 0; k < N_; ++k) {
      const auto x = w.segment(layout_.x_offset(k), nx_);
      const auto u = w.segment(layout_.u_offset(k), nu_);
      tx_.noalias() = Q_ * x;
      tu_.noalias() = R_ * u;
      f += 0.5 * x.dot(tx_) + 0.5 * u.dot(tu_) - 0.5 * beta_ * u.squaredNorm();
      tu_.noalias() = S_ * x;
      f += u.dot(tu_);
    }
    const auto xN = w.segment(layout_.x_offset(N_), nx_);
    tx_.noalias() = Q_ * xN;
    f += 0.5 * xN.dot(tx_);
    return true;
  }
  bool gradient(const solver::VecCRef& w, solver::VecRef g) override {
    for (int k = 0; k < N_; ++k) {
      const auto x = w.segment(layout_.x_offset(k), nx_);
      const auto u = w.segment(layout_.u_offset(k), nu_);
      auto gx = g.segment(layout_.x_offset(k), nx_);
      auto gu = g.segment(layout_.u_offset(k), nu_);
      gx.noalias() = Q_ * x;
      gx.noalias() += S_.transpose() * u;
      gu.noalias() = R_ * u;
      gu -= beta_ * u;
      gu.noalias() += S_ * x;
    }
    g.segment(layout_.x_offset(N_), nx_).noalias() = Q_ * w.segment(layout_.x_offset(N_), nx_);
    return true;
  }
  bool constraints_eq(const solver::VecCRef& w, solver::VecRef c) override {
    c.head(nx_) = w.head(nx_) - xbar_;
    for (int k = 0; k < N_; ++k) {
      const auto x = w.segment(layout_.x_offset(k), nx_);
      auto ck = c.segment(nx_ * (k + 1), nx_);
      ck = w.segment(layout_.x_offset(k + 1), nx_);
      ck.noalias() -= A_ * x;
      ck.noalias() -= B_ * w.segment(layout_.u_offset(k), nu_);
      for (int i = 0; i < nx_; ++i) ck(i) -= eps_ * std::sin(x(i));
    }
    c(Eigen::Index(nx_) * (N_ + 1)) =
        w(layout_.x_offset(N_)) + w(layout_.u_offset(N_ - 1) + nu_ - 1) - target_;
    return true;
  }
  bool constraints_ineq(const solver::VecCRef& w, solver::VecRef g) override {
    for (int k = 1; k < N_; ++k) g(k - 1) = w(layout_.x_offset(k)) + w(layout_.u_offset(k)) - xlow_;
    return true;
  }
  bool jacobian_eq(const solver::VecCRef& w, solver::VecRef v) override {
    Eigen::Index off = 0;
    v.head(nx_).setOnes();
    off += nx_;
    for (int k = 0; k < N_; ++k) {
      Eigen::Map<Mat> dx(v.data() + off, nx_, nx_);
      dx = -A_;
      for (int i = 0; i < nx_; ++i) dx(i, i) -= eps_ * std::cos(w(layout_.x_offset(k) + i));
      off += nx_ * nx_;
      Eigen::Map<Mat>(v.data() + off, nx_, nu_) = -B_;
      off += nx_ * nu_;
      v.segment(off, nx_).setOnes();
      off += nx_;
    }
    v(off++) = 1;
    v(off++) = 1;
    return true;
  }
  bool jacobian_ineq(const solver::VecCRef&, solver::VecRef v) override {
    v.setOnes();
    return true;
  }
  bool hessian(const solver::VecCRef& w, double s, const solver::VecCRef& y, const solver::VecCRef&,
               solver::VecRef v) override {
    Eigen::Index off = 0;
    for (int k = 0; k <= N_; ++k) {
      const Eigen::Index len = nx_ + (k < N_ ? nu_ : 0);
      for (Eigen::Index j = 0; j < len; ++j)
        for (Eigen::Index i = j; i < len; ++i) {
          double val;
          if (j < nx_ && i < nx_)
            val = s * Q_(i, j);
          else if (j < nx_)
            val = s * S_(i - nx_, j);  // row u, column x
          else
            val = s * (R_(i - nx_, j - nx_) - (i == j ? beta_ : 0.0));
          if (i == j && i < nx_ && k < N_)  // d2/dx2 of -eps sin(x) in the defect of interval k
            val += y(nx_ * (k + 1) + i) * eps_ * std::sin(w(layout_.x_offset(k) + i));
          v(off++) = val;
        }
    }
    return true;
  }

 private:
  solver::MultipleShootingLayout layout_;
  int N_, nx_, nu_;
  double beta_, umax_;
  double eps_ = 0.2, target_ = 0.3, xlow_ = 0.1;
  Mat A_, B_, Q_, S_, R_;
  Vec xbar_, tx_, tu_;
};

/// Another Nlp behind a check of the new-point contract (Nlp::new_point): counts the signals, the
/// signals that repeat the point already signalled, the evaluations, and the evaluations at any point
/// other than the last signalled one (bit for bit; before any signal, every evaluation is one).
class SignalCheckingNlp : public solver::Nlp {
 public:
  explicit SignalCheckingNlp(solver::Nlp& inner) : inner_(inner) {}

  int signals = 0, repeated_signals = 0, evaluations = 0, off_point = 0;

  solver::NlpDims dims() const override { return inner_.dims(); }
  void jacobian_eq_pattern(solver::SparsityPattern& p) const override { inner_.jacobian_eq_pattern(p); }
  void jacobian_ineq_pattern(solver::SparsityPattern& p) const override { inner_.jacobian_ineq_pattern(p); }
  void hessian_pattern(solver::SparsityPattern& p) const override { inner_.hessian_pattern(p); }
  void bounds(solver::VecRef l, solver::VecRef u) const override { inner_.bounds(l, u); }
  void initial_point(solver::VecRef w) const override { inner_.initial_point(w); }
  std::vector<Index> variable_stages() const override { return inner_.variable_stages(); }
  std::vector<solver::VariableBlock> control_blocks() const override { return inner_.control_blocks(); }

  void new_point(const solver::VecCRef& w) override {
    if (has_point_ && same(w)) ++repeated_signals;
    point_ = w;
    has_point_ = true;
    ++signals;
    inner_.new_point(w);
  }
  bool objective(const solver::VecCRef& w, double& f) override { return at(w) && inner_.objective(w, f); }
  bool gradient(const solver::VecCRef& w, solver::VecRef g) override {
    return at(w) && inner_.gradient(w, g);
  }
  bool constraints_eq(const solver::VecCRef& w, solver::VecRef c) override {
    return at(w) && inner_.constraints_eq(w, c);
  }
  bool constraints_ineq(const solver::VecCRef& w, solver::VecRef g) override {
    return at(w) && inner_.constraints_ineq(w, g);
  }
  bool jacobian_eq(const solver::VecCRef& w, solver::VecRef v) override {
    return at(w) && inner_.jacobian_eq(w, v);
  }
  bool jacobian_ineq(const solver::VecCRef& w, solver::VecRef v) override {
    return at(w) && inner_.jacobian_ineq(w, v);
  }
  bool hessian(const solver::VecCRef& w, double sigma, const solver::VecCRef& ye, const solver::VecCRef& yi,
               solver::VecRef v) override {
    return at(w) && inner_.hessian(w, sigma, ye, yi, v);
  }

 private:
  bool same(const solver::VecCRef& w) const {
    return w.size() == point_.size() && std::equal(w.data(), w.data() + w.size(), point_.data());
  }
  bool at(const solver::VecCRef& w) {
    ++evaluations;
    if (!has_point_ || !same(w)) ++off_point;
    return true;
  }

  solver::Nlp& inner_;
  Vec point_;
  bool has_point_ = false;
};

}  // namespace test
}  // namespace proxima

// solve_hs71: the smallest complete use of proxima's NLP solver, on Hock-Schittkowski problem 71
// (the classic test of interior-point codes):
//
//   min  x1 x4 (x1 + x2 + x3) + x3
//   s.t. x1 x2 x3 x4 >= 25,   x1^2 + x2^2 + x3^2 + x4^2 = 40,   1 <= xi <= 5,   from x = (1, 5, 5, 1);
//   published optimum f* = 17.0140173 at x* = (1, 4.7429994, 3.8211503, 1.3794082).
//
// It shows the three parts of every problem: an Nlp (dimensions, sparsity patterns fixed once, values
// written by the callbacks in pattern order), a check of its derivatives against finite differences
// (solver/derivative_check.hpp), and a solve with the SQP's iteration log (IPOPT's columns).
//
//   build/examples/solve_hs71 [--quiet]
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>

#include "proxima/solver/derivative_check.hpp"
#include "proxima/solver/sqp.hpp"

using proxima::Index;
using proxima::solver::SparsityPattern;
using proxima::solver::Vec;
using proxima::solver::VecCRef;
using proxima::solver::VecRef;

class Hs71 : public proxima::solver::Nlp {
 public:
  // n = 4 variables, one equality c(x) = 0, one inequality g(x) >= 0
  proxima::solver::NlpDims dims() const override { return {4, 1, 1}; }
  void bounds(VecRef lower, VecRef upper) const override {
    lower.setConstant(1.0);
    upper.setConstant(5.0);
  }
  void initial_point(VecRef x) const override { x << 1, 5, 5, 1; }

  // Patterns: both Jacobians are dense 1 x 4 rows; the Hessian of the Lagrangian is dense, so its
  // whole lower triangle (10 entries, column by column) is declared.
  void jacobian_eq_pattern(SparsityPattern& p) const override {
    p = SparsityPattern(1, 4);
    p.add_block(0, 0, 1, 4);
  }
  void jacobian_ineq_pattern(SparsityPattern& p) const override {
    p = SparsityPattern(1, 4);
    p.add_block(0, 0, 1, 4);
  }
  void hessian_pattern(SparsityPattern& p) const override {
    p = SparsityPattern(4, 4);
    p.add_lower_block(0, 4);
  }

  bool objective(const VecCRef& x, double& f) override {
    f = x(0) * x(3) * (x(0) + x(1) + x(2)) + x(2);
    return true;
  }
  bool gradient(const VecCRef& x, VecRef g) override {
    const double s = x(0) + x(1) + x(2);
    g << x(3) * (s + x(0)), x(0) * x(3), x(0) * x(3) + 1, x(0) * s;
    return true;
  }
  bool constraints_eq(const VecCRef& x, VecRef c) override {
    c(0) = x.squaredNorm() - 40;
    return true;
  }
  bool constraints_ineq(const VecCRef& x, VecRef g) override {
    g(0) = x.prod() - 25;
    return true;
  }
  bool jacobian_eq(const VecCRef& x, VecRef v) override {
    v = 2 * x;
    return true;
  }
  bool jacobian_ineq(const VecCRef& x, VecRef v) override {
    v << x(1) * x(2) * x(3), x(0) * x(2) * x(3), x(0) * x(1) * x(3), x(0) * x(1) * x(2);
    return true;
  }
  // Lower triangle of sigma H_f + y_eq H_c + y_ineq H_g, in the order of add_lower_block:
  // (0,0) (1,0) (2,0) (3,0) (1,1) (2,1) (3,1) (2,2) (3,2) (3,3).
  bool hessian(const VecCRef& x, double sigma, const VecCRef& y_eq, const VecCRef& y_ineq,
               VecRef v) override {
    const double s = sigma, e = y_eq(0), q = y_ineq(0);
    v << 2 * s * x(3) + 2 * e,                           // (0,0)
        s * x(3) + q * x(2) * x(3),                      // (1,0)
        s * x(3) + q * x(1) * x(3),                      // (2,0)
        s * (2 * x(0) + x(1) + x(2)) + q * x(1) * x(2),  // (3,0)
        2 * e,                                           // (1,1)
        q * x(0) * x(3),                                 // (2,1)
        s * x(0) + q * x(0) * x(2),                      // (3,1)
        2 * e,                                           // (2,2)
        s * x(0) + q * x(0) * x(1),                      // (3,2)
        2 * e;                                           // (3,3)
    return true;
  }
};

int main(int argc, char** argv) {
  CLI::App app{"Hock-Schittkowski 71 with proxima's SQP: derivative check, solve, iteration log"};
  bool quiet = false;
  app.add_flag("--quiet", quiet, "no iteration log");
  CLI11_PARSE(app, argc, argv);

  Hs71 nlp;
  // 1. derivatives against central finite differences, at the start and random multipliers
  Vec x0(4), y_eq(1), y_ineq(1);
  nlp.initial_point(x0);
  y_eq << 0.7;
  y_ineq << -1.3;
  const proxima::solver::DerivativeErrors err =
      proxima::solver::check_derivatives(nlp, x0, 1.0, y_eq, y_ineq);
  std::printf("derivative check (relative errors): gradient %.1e, J_eq %.1e, J_ineq %.1e, Hessian %.1e\n",
              err.gradient, err.jacobian_eq, err.jacobian_ineq, err.hessian);
  if (err.max() > 1e-6) {
    std::fprintf(stderr, "solve_hs71: a derivative disagrees with finite differences\n");
    return 1;
  }
  // 2. the solve
  proxima::solver::SqpOptions opt;
  opt.print_level = quiet ? 0 : 1;
  proxima::solver::SqpSolver solver(nlp, opt);
  const proxima::solver::SqpResult r = solver.solve();
  std::printf(
      "status %s after %d iterations: f = %.7f (published 17.0140173), x = (%.7f, %.7f, %.7f, %.7f)\n",
      proxima::to_string(r.status), r.stats.iterations, r.objective, r.w(0), r.w(1), r.w(2), r.w(3));
  std::printf(
      "multipliers (L = f + y_eq c + y_ineq g): y_eq = %.7f, y_ineq = %.7f; bound multipliers z_L(0) = "
      "%.7f\n",
      r.y_eq(0), r.y_ineq(0), r.z_lower(0));
  return r.status == proxima::SolveStatus::Converged && std::fabs(r.objective - 17.0140173) < 1e-6 ? 0 : 1;
}

// proxima/solver/ipopt_adapter.hpp: solves an Nlp (nlp.hpp) with IPOPT, for side-by-side benchmarks and
// cross-checks of SqpSolver. IPOPT's form is
//
//   min f(w)  s.t.  g_L <= G(w) <= g_U,  w_L <= w <= w_U,    G = (c, g),  g_L = (0, 0),  g_U = (0, +inf),
//
// and its Lagrangian sigma f + lambda^T G is the one of Nlp::hessian, so the multipliers map one to one
// (lambda = (y_eq, y_ineq)). IPOPT is optional: this header needs the IPOPT headers and library (Debian
// coinor-libipopt-dev; in proxima's build tree link proxima::ipopt, which defines PROXIMA_HAVE_IPOPT).
#pragma once

#ifndef PROXIMA_HAVE_IPOPT
#error "proxima/solver/ipopt_adapter.hpp needs IPOPT: link proxima::ipopt (or define PROXIMA_HAVE_IPOPT)"
#endif

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <chrono>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "proxima/core/exception.hpp"
#include "proxima/core/status.hpp"
#include "proxima/solver/nlp.hpp"

namespace proxima {
namespace solver {

struct IpoptOptions {
  double tol = 1e-8;
  double constr_viol_tol = 1e-8;
  double dual_inf_tol = 1e-6;
  double compl_inf_tol = 1e-8;
  int max_iter = 3000;
  int print_level = 0;
  std::string linear_solver = "mumps";
  std::string mu_strategy = "monotone";
  std::vector<std::pair<std::string, std::string>> string_options;
  std::vector<std::pair<std::string, double>> numeric_options;
  std::vector<std::pair<std::string, int>> integer_options;
};

/// One line of IPOPT's iteration log, as its intermediate callback reports it. inf_pr and inf_du are
/// IPOPT's own measures (of its internally scaled problem; in restoration, of the restoration problem).
struct IpoptIteration {
  int iter = 0;
  double objective = 0;
  double inf_pr = 0, inf_du = 0;
  double mu = 0;
  double step_norm = 0;  ///< ||d||_inf
  double alpha_du = 0, alpha_pr = 0;
  bool restoration = false;
  double time = 0;  ///< seconds since solve_with_ipopt started IPOPT (the same clock as time_total)
};

struct IpoptResult {
  SolveStatus status = SolveStatus::InvalidProblem;
  int ipopt_status = 0;  ///< Ipopt::ApplicationReturnStatus
  Vec w, y_eq, y_ineq, z_lower, z_upper;
  double objective = 0;
  int iterations = 0;
  double time_total = 0;                ///< seconds
  std::vector<IpoptIteration> history;  ///< iterations 0 (the starting point) to `iterations`
};

inline SolveStatus to_solve_status(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
      return SolveStatus::Converged;
    case Ipopt::Solved_To_Acceptable_Level:
      return SolveStatus::Acceptable;
    case Ipopt::Infeasible_Problem_Detected:
      return SolveStatus::Infeasible;
    case Ipopt::Maximum_Iterations_Exceeded:
      return SolveStatus::IterationLimit;
    case Ipopt::Maximum_CpuTime_Exceeded:
      return SolveStatus::TimeLimit;
    case Ipopt::Invalid_Number_Detected:
      return SolveStatus::NonFiniteValue;
    case Ipopt::Invalid_Problem_Definition:
    case Ipopt::Invalid_Option:
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return SolveStatus::InvalidProblem;
    default:
      return SolveStatus::NumericalFailure;
  }
}

namespace detail {

/// The TNLP view of an Nlp. Patterns are read once, in the constructor.
class IpoptTnlp : public Ipopt::TNLP {
 public:
  IpoptTnlp(Nlp& nlp, const Vec& w0, IpoptResult& out) : nlp_(nlp), w0_(w0), out_(out) {
    const NlpDims d = nlp.dims();
    n_ = d.n;
    me_ = d.m_eq;
    mi_ = d.m_ineq;
    NlpPatterns pat = read_patterns(nlp, d, "IpoptTnlp");
    hp_ = std::move(pat.hessian);
    jcp_ = std::move(pat.jacobian_eq);
    jgp_ = std::move(pat.jacobian_ineq);
    ye_.resize(me_);
    yi_.resize(mi_);
  }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = Ipopt::Index(n_);
    m = Ipopt::Index(me_ + mi_);
    nnz_jac = Ipopt::Index(jcp_.nnz() + jgp_.nnz());
    nnz_h = Ipopt::Index(hp_.nnz());
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* xl, Ipopt::Number* xu, Ipopt::Index m,
                       Ipopt::Number* gl, Ipopt::Number* gu) override {
    Eigen::Map<Vec> l(xl, n), u(xu, n);
    nlp_.bounds(l, u);
    const double inf = 2e19;  // IPOPT's default nlp_upper_bound_inf is 1e19
    for (Ipopt::Index i = 0; i < n; ++i) {
      if (!(l(i) > -inf)) l(i) = -inf;
      if (!(u(i) < inf)) u(i) = inf;
    }
    for (Ipopt::Index r = 0; r < m; ++r) {
      gl[r] = 0;
      gu[r] = r < me_ ? 0.0 : inf;
    }
    return true;
  }
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool, Ipopt::Number*, Ipopt::Number*,
                          Ipopt::Index, bool, Ipopt::Number*) override {
    if (init_x) Eigen::Map<Vec>(x, n) = w0_;
    return true;
  }
  // IPOPT's new_x is our Nlp::new_point: forwarded as it comes.
  void signal(Ipopt::Index n, const Ipopt::Number* x, bool new_x) {
    if (new_x) nlp_.new_point(Eigen::Map<const Vec>(x, n));
  }
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number& f) override {
    signal(n, x, new_x);
    return nlp_.objective(Eigen::Map<const Vec>(x, n), f);
  }
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number* g) override {
    signal(n, x, new_x);
    Eigen::Map<Vec> gm(g, n);
    return nlp_.gradient(Eigen::Map<const Vec>(x, n), gm);
  }
  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index, Ipopt::Number* g) override {
    signal(n, x, new_x);
    Eigen::Map<const Vec> xm(x, n);
    Eigen::Map<Vec> c(g, me_), gi(g + me_, mi_);
    return nlp_.constraints_eq(xm, c) && nlp_.constraints_ineq(xm, gi);
  }
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index, Ipopt::Index,
                  Ipopt::Index* irow, Ipopt::Index* jcol, Ipopt::Number* values) override {
    if (!values) {
      Index k = 0;
      for (Index t = 0; t < jcp_.nnz(); ++t, ++k) {
        irow[k] = Ipopt::Index(jcp_.rows[std::size_t(t)]);
        jcol[k] = Ipopt::Index(jcp_.cols[std::size_t(t)]);
      }
      for (Index t = 0; t < jgp_.nnz(); ++t, ++k) {
        irow[k] = Ipopt::Index(me_ + jgp_.rows[std::size_t(t)]);
        jcol[k] = Ipopt::Index(jgp_.cols[std::size_t(t)]);
      }
      return true;
    }
    signal(n, x, new_x);
    Eigen::Map<const Vec> xm(x, n);
    Eigen::Map<Vec> vc(values, jcp_.nnz()), vg(values + jcp_.nnz(), jgp_.nnz());
    return nlp_.jacobian_eq(xm, vc) && nlp_.jacobian_ineq(xm, vg);
  }
  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number sigma, Ipopt::Index,
              const Ipopt::Number* lambda, bool, Ipopt::Index, Ipopt::Index* irow, Ipopt::Index* jcol,
              Ipopt::Number* values) override {
    if (!values) {
      for (Index t = 0; t < hp_.nnz(); ++t) {
        irow[t] = Ipopt::Index(hp_.rows[std::size_t(t)]);
        jcol[t] = Ipopt::Index(hp_.cols[std::size_t(t)]);
      }
      return true;
    }
    signal(n, x, new_x);
    for (Index r = 0; r < me_; ++r) ye_(r) = lambda[r];
    for (Index r = 0; r < mi_; ++r) yi_(r) = lambda[me_ + r];
    Eigen::Map<Vec> v(values, hp_.nnz());
    return nlp_.hessian(Eigen::Map<const Vec>(x, n), sigma, ye_, yi_, v);
  }
  bool intermediate_callback(Ipopt::AlgorithmMode mode, Ipopt::Index iter, Ipopt::Number obj_value,
                             Ipopt::Number inf_pr, Ipopt::Number inf_du, Ipopt::Number mu,
                             Ipopt::Number d_norm, Ipopt::Number, Ipopt::Number alpha_du,
                             Ipopt::Number alpha_pr, Ipopt::Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    IpoptIteration it;
    it.iter = int(iter);
    it.objective = obj_value;
    it.inf_pr = inf_pr;
    it.inf_du = inf_du;
    it.mu = mu;
    it.step_norm = d_norm;
    it.alpha_du = alpha_du;
    it.alpha_pr = alpha_pr;
    it.restoration = mode == Ipopt::RestorationPhaseMode;
    it.time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    out_.history.push_back(it);
    return true;
  }
  void set_start(std::chrono::steady_clock::time_point t) { start_ = t; }
  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x, const Ipopt::Number* zl,
                         const Ipopt::Number* zu, Ipopt::Index, const Ipopt::Number*,
                         const Ipopt::Number* lambda, Ipopt::Number f, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    out_.w = Eigen::Map<const Vec>(x, n);
    out_.z_lower = Eigen::Map<const Vec>(zl, n);
    out_.z_upper = Eigen::Map<const Vec>(zu, n);
    out_.y_eq = Eigen::Map<const Vec>(lambda, me_);
    out_.y_ineq = Eigen::Map<const Vec>(lambda + me_, mi_);
    out_.objective = f;
  }

 private:
  Nlp& nlp_;
  Vec w0_;
  IpoptResult& out_;
  Index n_ = 0, me_ = 0, mi_ = 0;
  SparsityPattern hp_, jcp_, jgp_;
  Vec ye_, yi_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace detail

/// Solves `nlp` with IPOPT from w0 (Nlp::initial_point() if w0 is empty).
inline IpoptResult solve_with_ipopt(Nlp& nlp, const IpoptOptions& opt = IpoptOptions(),
                                    const Vec& w0 = Vec()) {
  IpoptResult res;
  Vec start = w0;
  if (start.size() == 0) {
    start.resize(nlp.dims().n);
    nlp.initial_point(start);
  }
  PROXIMA_CHECK(start.size() == nlp.dims().n, DimensionError,
                "solve_with_ipopt: w0 has size " << start.size() << ", expected n = " << nlp.dims().n);
  detail::IpoptTnlp* view = new detail::IpoptTnlp(nlp, start, res);
  Ipopt::SmartPtr<Ipopt::TNLP> tnlp = view;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetNumericValue("tol", opt.tol);
  app->Options()->SetNumericValue("constr_viol_tol", opt.constr_viol_tol);
  app->Options()->SetNumericValue("dual_inf_tol", opt.dual_inf_tol);
  app->Options()->SetNumericValue("compl_inf_tol", opt.compl_inf_tol);
  app->Options()->SetIntegerValue("max_iter", opt.max_iter);
  app->Options()->SetIntegerValue("print_level", opt.print_level);
  app->Options()->SetStringValue("linear_solver", opt.linear_solver);
  app->Options()->SetStringValue("mu_strategy", opt.mu_strategy);
  app->Options()->SetStringValue("sb", "yes");  // no banner
  for (const auto& o : opt.string_options) app->Options()->SetStringValue(o.first, o.second);
  for (const auto& o : opt.numeric_options) app->Options()->SetNumericValue(o.first, o.second);
  for (const auto& o : opt.integer_options) app->Options()->SetIntegerValue(o.first, o.second);
  const auto t0 = std::chrono::steady_clock::now();
  view->set_start(t0);
  Ipopt::ApplicationReturnStatus st = app->Initialize();
  if (st == Ipopt::Solve_Succeeded) st = app->OptimizeTNLP(tnlp);
  res.time_total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.ipopt_status = int(st);
  res.status = to_solve_status(st);
  if (Ipopt::IsValid(app->Statistics())) res.iterations = app->Statistics()->IterationCount();
  return res;
}

}  // namespace solver
}  // namespace proxima

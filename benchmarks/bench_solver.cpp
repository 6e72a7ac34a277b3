// bench_solver: the sparse KKT factorisation and the SQP iteration on the structure of the centroidal
// multiple-shooting OCP (issue 5's goals: numeric factorisation + solve of the 500-stage KKT with
// nx = 9, nu = 24 in <= 5 ms; the rest of one SQP iteration at most half of that), on the full KKT
// and with the control blocks eliminated (KktOptions::eliminate_controls, the default). Figures in
// docs/benchmarks.md#solver; time the CPU (other builds share the machine), e.g.
// bench_solver --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// The synthetic OCP is MsOcp (ms_ocp.hpp), with the centroidal OCP's pattern; its 16 000 friction
// rows are condensed into the u blocks with the interior-point weights.
#include <benchmark/benchmark.h>
#include <cholmod.h>

#include <Eigen/SparseCore>
#include <chrono>
#include <cmath>
#include <ctime>
#include <memory>

#include "ms_ocp.hpp"
#include "proxima/core/random.hpp"
#include "proxima/solver/kkt.hpp"
#include "proxima/solver/sqp.hpp"
#ifdef PROXIMA_HAVE_IPOPT
#include "proxima/solver/ipopt_adapter.hpp"
#endif

namespace {

using proxima::Index;
using proxima::solver::Vec;
using proxima::solver::VecCRef;
using proxima::solver::VecRef;
using Mat = Eigen::MatrixXd;

using proxima::bench::MsOcp;

proxima::solver::Ordering ordering_of(int64_t a) {
  return a == 0 ? proxima::solver::Ordering::Natural
                : (a == 1 ? proxima::solver::Ordering::Amd : proxima::solver::Ordering::Metis);
}

/// The KKT of MsOcp at its starting point, with interior-point weights, assembled once.
struct KktFixture {
  MsOcp ocp;
  proxima::solver::SparsityPattern H, Jc, Jg;
  std::unique_ptr<proxima::solver::KktSystem> kkt;
  Vec h, jc, jg, w_ineq, pd, dd, rhs, sol;

  KktFixture(int N, proxima::solver::Ordering o, bool eliminate = false) : ocp(N) {
    ocp.hessian_pattern(H);
    ocp.jacobian_eq_pattern(Jc);
    ocp.jacobian_ineq_pattern(Jg);
    proxima::solver::KktOptions opt;
    opt.ordering = o;
    opt.eliminate_controls = eliminate;
    kkt.reset(new proxima::solver::KktSystem(H, Jc, Jg, ocp.variable_stages(), ocp.control_blocks(), opt));
    const auto d = ocp.dims();
    Vec w(d.n);
    ocp.initial_point(w);
    h.resize(H.nnz());
    jc.resize(Jc.nnz());
    jg.resize(Jg.nnz());
    proxima::Rng rng(1);
    Vec ye(d.m_eq), yi(d.m_ineq);
    for (Index i = 0; i < ye.size(); ++i) ye(i) = rng.normal();
    yi.setZero();
    ocp.hessian(w, 1.0, ye, yi, h);
    ocp.jacobian_eq(w, jc);
    ocp.jacobian_ineq(w, jg);
    w_ineq.resize(d.m_ineq);
    for (Index i = 0; i < w_ineq.size(); ++i) w_ineq(i) = std::exp(rng.uniform(-4, 4));  // Sigma_s
    pd = Vec::Zero(d.n);
    dd = Vec::Zero(d.m_eq);
    rhs.resize(d.n + d.m_eq);
    for (Index i = 0; i < rhs.size(); ++i) rhs(i) = rng.normal();
    sol.resize(rhs.size());
    kkt->assemble(h.data(), 1.0, jc.data(), jg.data(), w_ineq.data(), pd.data(), dd.data());
  }
};

void add_info(benchmark::State& st, const proxima::solver::KktSystem& kkt) {
  st.counters["dim"] = double(kkt.dim());
  st.counters["nnz_K"] = double(kkt.info().nnz);
  st.counters["nnz_L"] = kkt.info().lnz;
  st.counters["Mflop"] = kkt.info().flops * 1e-6;
  if (kkt.eliminates()) {
    st.counters["dim_S"] = double(kkt.info().reduced_dim);
    st.counters["nnz_S"] = double(kkt.info().reduced_nnz);
    st.counters["dense_Mflop"] = kkt.info().dense_flops * 1e-6;
  }
}

// Numeric LDL^T only. Arg: N, ordering (0 natural/stage, 1 AMD, 2 METIS).
void BM_KktFactorize(benchmark::State& st) {
  KktFixture f(int(st.range(0)), ordering_of(st.range(1)));
  for (auto _ : st) {
    const bool ok = f.kkt->factorize(0.0, 0.0);
    benchmark::DoNotOptimize(ok);
  }
  if (!f.kkt->inertia_is_correct()) st.SkipWithError("wrong inertia");
  add_info(st, *f.kkt);
}
BENCHMARK(BM_KktFactorize)->Args({500, 0})->Args({500, 1})->Args({500, 2})->Unit(benchmark::kMillisecond);

// The acceptance figure: numeric factorisation + solve (with iterative refinement to the default
// KktOptions::refinement_tol, ||b - K x||_inf <= 1e-11 ||b||_inf).
void BM_KktFactorizeSolve(benchmark::State& st) {
  KktFixture f(int(st.range(0)), ordering_of(st.range(1)));
  double res = 0;
  for (auto _ : st) {
    f.kkt->factorize(0.0, 0.0);
    res = f.kkt->solve(f.rhs, f.sol);
    benchmark::DoNotOptimize(f.sol.data());
  }
  st.counters["rel_residual"] = res;
  st.counters["unrefined_residual"] = f.kkt->last_unrefined_residual();
  st.counters["refinement_steps"] = f.kkt->last_refinement_steps();
  add_info(st, *f.kkt);
}
BENCHMARK(BM_KktFactorizeSolve)
    ->Args({500, 0})
    ->Args({500, 1})
    ->Args({500, 2})
    ->Unit(benchmark::kMillisecond);

// The same with the control blocks eliminated (KktOptions::eliminate_controls). Arg: N, ordering of S.
void BM_KktCondensedFactorizeSolve(benchmark::State& st) {
  KktFixture f(int(st.range(0)), ordering_of(st.range(1)), true);
  double res = 0;
  for (auto _ : st) {
    f.kkt->factorize(0.0, 0.0);
    res = f.kkt->solve(f.rhs, f.sol);
    benchmark::DoNotOptimize(f.sol.data());
  }
  if (!f.kkt->inertia_is_correct()) st.SkipWithError("wrong inertia");
  st.counters["rel_residual"] = res;
  st.counters["unrefined_residual"] = f.kkt->last_unrefined_residual();
  st.counters["refinement_steps"] = f.kkt->last_refinement_steps();
  add_info(st, *f.kkt);
}
BENCHMARK(BM_KktCondensedFactorizeSolve)->Args({500, 0})->Args({500, 1})->Unit(benchmark::kMillisecond);

void BM_KktCondensedFactorize(benchmark::State& st) {
  KktFixture f(int(st.range(0)), ordering_of(st.range(1)), true);
  for (auto _ : st) {
    const bool ok = f.kkt->factorize(0.0, 0.0);
    benchmark::DoNotOptimize(ok);
  }
  if (!f.kkt->inertia_is_correct()) st.SkipWithError("wrong inertia");
  add_info(st, *f.kkt);
}
BENCHMARK(BM_KktCondensedFactorize)->Args({500, 0})->Unit(benchmark::kMillisecond);

void BM_KktCondensedSolve(benchmark::State& st) {
  KktFixture f(int(st.range(0)), ordering_of(st.range(1)), true);
  f.kkt->factorize(0.0, 0.0);
  for (auto _ : st) {
    const double r = f.kkt->solve(f.rhs, f.sol);
    benchmark::DoNotOptimize(r);
  }
  add_info(st, *f.kkt);
}
BENCHMARK(BM_KktCondensedSolve)->Args({500, 0})->Unit(benchmark::kMillisecond);

// Solve with refinement only (the factorisation done once).
void BM_KktSolve(benchmark::State& st) {
  KktFixture f(int(st.range(0)), ordering_of(st.range(1)));
  f.kkt->factorize(0.0, 0.0);
  for (auto _ : st) {
    const double r = f.kkt->solve(f.rhs, f.sol);
    benchmark::DoNotOptimize(r);
  }
  add_info(st, *f.kkt);
}
BENCHMARK(BM_KktSolve)->Args({500, 0})->Args({500, 1})->Unit(benchmark::kMillisecond);

// One forward/diagonal/backward substitution with the factor (no refinement).
void BM_LdltTriangularSolves(benchmark::State& st) {
  KktFixture f(int(st.range(0)), ordering_of(st.range(1)));
  f.kkt->factorize(0.0, 0.0);
  for (auto _ : st) {
    f.kkt->ldlt().solve(f.rhs.data(), f.sol.data());
    benchmark::DoNotOptimize(f.sol.data());
  }
  add_info(st, *f.kkt);
}
BENCHMARK(BM_LdltTriangularSolves)->Args({500, 0})->Unit(benchmark::kMillisecond);

// Assembly through the value maps (Hessian, Jacobian, condensed friction rows, diagonals). Args: N,
// eliminate_controls.
void BM_KktAssemble(benchmark::State& st) {
  KktFixture f(int(st.range(0)), proxima::solver::Ordering::Natural, st.range(1) != 0);
  for (auto _ : st) {
    f.kkt->assemble(f.h.data(), 1.0, f.jc.data(), f.jg.data(), f.w_ineq.data(), f.pd.data(), f.dd.data());
    benchmark::ClobberMemory();
  }
  st.counters["pair_terms"] = double(f.kkt->info().pair_terms);
}
BENCHMARK(BM_KktAssemble)->Args({500, 0})->Args({500, 1})->Unit(benchmark::kMillisecond);

// The alternative that was measured and rejected: the positive-definite penalty form of the same step,
// P = W + J_g^T Sigma J_g + J_c^T J_c / delta (inertia of K correct <=> P positive definite), factorised
// by CHOLMOD's LL^T, simplicial (Arg 0) or supernodal with BLAS-3 (Arg 1), natural ordering.
void BM_PenaltyCholesky(benchmark::State& st) {
  KktFixture f(500, proxima::solver::Ordering::Natural);
  const Index n = f.ocp.dims().n, m = f.ocp.dims().m_eq;
  using Sp = Eigen::SparseMatrix<double>;
  std::vector<Eigen::Triplet<double>> th, tj, tg;
  for (Index k = 0; k < f.H.nnz(); ++k) {
    th.emplace_back(f.H.rows[std::size_t(k)], f.H.cols[std::size_t(k)], f.h(k));
    if (f.H.rows[std::size_t(k)] != f.H.cols[std::size_t(k)])
      th.emplace_back(f.H.cols[std::size_t(k)], f.H.rows[std::size_t(k)], f.h(k));
  }
  for (Index k = 0; k < f.Jc.nnz(); ++k)
    tj.emplace_back(f.Jc.rows[std::size_t(k)], f.Jc.cols[std::size_t(k)], f.jc(k));
  for (Index k = 0; k < f.Jg.nnz(); ++k)
    tg.emplace_back(f.Jg.rows[std::size_t(k)], f.Jg.cols[std::size_t(k)], f.jg(k));
  Sp H(n, n), J(m, n), G(f.Jg.nrows, n);
  H.setFromTriplets(th.begin(), th.end());
  J.setFromTriplets(tj.begin(), tj.end());
  G.setFromTriplets(tg.begin(), tg.end());
  Sp P = H + Sp(G.transpose() * f.w_ineq.asDiagonal() * G) + Sp(J.transpose() * J) * 1e6;
  Sp Pu = P.triangularView<Eigen::Upper>();
  Pu.makeCompressed();
  cholmod_common c;
  cholmod_start(&c);
  c.supernodal = st.range(0) ? CHOLMOD_SUPERNODAL : CHOLMOD_SIMPLICIAL;
  c.nmethods = 1;
  c.method[0].ordering = CHOLMOD_NATURAL;
  c.postorder = 0;
  cholmod_sparse A;
  A.nrow = A.ncol = std::size_t(n);
  A.nzmax = std::size_t(Pu.nonZeros());
  A.p = Pu.outerIndexPtr();
  A.i = Pu.innerIndexPtr();
  A.nz = nullptr;
  A.x = Pu.valuePtr();
  A.z = nullptr;
  A.stype = 1;
  A.itype = CHOLMOD_INT;
  A.xtype = CHOLMOD_REAL;
  A.dtype = CHOLMOD_DOUBLE;
  A.sorted = 1;
  A.packed = 1;
  cholmod_factor* L = cholmod_analyze(&A, &c);
  cholmod_factorize(&A, L, &c);
  for (auto _ : st) {
    cholmod_factorize(&A, L, &c);
    benchmark::DoNotOptimize(L->x);
  }
  if (c.status != CHOLMOD_OK) st.SkipWithError("penalty matrix not positive definite");
  st.counters["Mflop"] = c.fl * 1e-6;
  cholmod_free_factor(&L, &c);
  cholmod_finish(&c);
}
BENCHMARK(BM_PenaltyCholesky)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

double thread_cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// One SQP iteration on MsOcp (barrier update, assembly, inertia-checked factorisation, step, filter
// line search, evaluations); the counters split it into the factorisation and the rest, in thread CPU
// time. Args: N, ordering, eliminate_controls (0/1). With elimination, "factorisation" is all of
// KktSystem::factorize: the dense block Cholesky factors, the Schur complement and CHOLMOD's LDL^T.
void BM_SqpIteration(benchmark::State& st) {
  MsOcp ocp(int(st.range(0)));
  proxima::solver::SqpOptions opt;
  opt.kkt.ordering = ordering_of(st.range(1));
  opt.kkt.eliminate_controls = st.range(2) != 0;
  opt.cpu_time_statistics = true;
  proxima::solver::SqpSolver solver(ocp, opt);
  Vec w0(ocp.dims().n);
  ocp.initial_point(w0);
  solver.start(w0, nullptr);
  double fact = 0, evals = 0, la = 0, total = 0, assembly = 0, solve = 0;
  int iters = 0, facts = 0;
  for (auto _ : st) {
    if (solver.finished()) {
      st.PauseTiming();
      solver.start(w0, nullptr);
      st.ResumeTiming();
    }
    const proxima::solver::SqpStatistics s0 = solver.statistics();
    const double t0 = thread_cpu_seconds();
    solver.iterate();
    total += thread_cpu_seconds() - t0;
    const proxima::solver::SqpStatistics& s1 = solver.statistics();
    fact += s1.time_factorization - s0.time_factorization;
    evals += s1.time_evaluations - s0.time_evaluations;
    la += s1.time_linear_algebra - s0.time_linear_algebra;
    assembly += s1.time_assembly - s0.time_assembly;
    solve += s1.time_solve - s0.time_solve;
    facts += s1.factorizations - s0.factorizations;
    ++iters;
  }
  st.counters["factorization_ms"] = 1e3 * fact / iters;
  st.counters["rest_ms"] = 1e3 * (total - fact) / iters;
  st.counters["rest_over_fact"] = (total - fact) / fact;
  st.counters["evaluations_ms"] = 1e3 * evals / iters;
  st.counters["linalg_other_ms"] = 1e3 * (la - fact) / iters;
  st.counters["assembly_ms"] = 1e3 * assembly / iters;
  st.counters["solve_ms"] = 1e3 * solve / iters;
  // the iteration without the factorisation and the solve (the unit of BM_KktCondensedFactorizeSolve)
  st.counters["rest_excl_solve_ms"] = 1e3 * (total - fact - solve) / iters;
  st.counters["factorizations"] = double(facts) / iters;
}
BENCHMARK(BM_SqpIteration)
    ->Args({500, 0, 0})
    ->Args({500, 1, 0})
    ->Args({500, 0, 1})
    ->Unit(benchmark::kMillisecond);

// A full solve of MsOcp from its starting point.
void BM_SqpSolve(benchmark::State& st) {
  MsOcp ocp(int(st.range(0)));
  proxima::solver::SqpSolver solver(ocp);
  Vec w0(ocp.dims().n);
  ocp.initial_point(w0);
  proxima::solver::SqpResult r;
  for (auto _ : st) r = solver.solve(w0);
  if (r.status != proxima::SolveStatus::Converged) st.SkipWithError("SQP did not converge");
  st.counters["iterations"] = r.stats.iterations;
  st.counters["objective"] = r.objective;
  st.counters["factorizations"] = r.stats.factorizations;
  st.counters["full_factorizations"] = r.stats.full_factorizations;  // fallbacks (indefinite control block)
  st.counters["eliminated_blocks"] = double(solver.kkt().info().eliminated_blocks);
  st.counters["soc_steps"] = r.stats.soc_steps;
  st.counters["refinement_steps"] = r.stats.refinement_steps;
  st.counters["factorization_ms"] = 1e3 * r.stats.time_factorization;
  st.counters["linear_algebra_ms"] = 1e3 * r.stats.time_linear_algebra;
  st.counters["evaluations_ms"] = 1e3 * r.stats.time_evaluations;
}
BENCHMARK(BM_SqpSolve)->Arg(500)->Unit(benchmark::kMillisecond);

#ifdef PROXIMA_HAVE_IPOPT
// The same solve with IPOPT (MUMPS), side by side.
void BM_IpoptSolve(benchmark::State& st) {
  MsOcp ocp(int(st.range(0)));
  Vec w0(ocp.dims().n);
  ocp.initial_point(w0);
  proxima::solver::IpoptResult r;
  for (auto _ : st) r = proxima::solver::solve_with_ipopt(ocp, {}, w0);
  if (r.status != proxima::SolveStatus::Converged) st.SkipWithError("IPOPT did not converge");
  st.counters["iterations"] = r.iterations;
  st.counters["objective"] = r.objective;
}
BENCHMARK(BM_IpoptSolve)->Arg(500)->Unit(benchmark::kMillisecond);
#endif

}  // namespace

BENCHMARK_MAIN();

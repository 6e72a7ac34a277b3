// bench_ocp: the centroidal OCP of the paper's three experiments (issue 12's goals): for each example,
// the set-up (reading the scenario and proxies, building the NLP and the solver), one SQP iteration,
// the full solve, the whole plan as the example runs it (read to written solution), and IPOPT (MUMPS) on
// the same NLP from the same start with the same tolerances, its set-up included. Figures in
// docs/benchmarks.md#ocp, e.g.
//   bench_ocp --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
// Arguments: the experiment (0: stairs_hrp2, 1: stairs_hrp2_handrail, 2: stairs_talos_handrail) and the
// proxy (0 none, 1 gmm, 2 box, 3 hull). As the examples, it first prepares the process's heap
// (core/heap.hpp) unless given --default_heap; the context line "heap" says which.
#include <benchmark/benchmark.h>

#include <cstring>
#include <filesystem>
#include <memory>

#include "proxima/core/heap.hpp"
#include "proxima/ocp/report.hpp"
#ifdef PROXIMA_HAVE_IPOPT
#include "proxima/solver/ipopt_adapter.hpp"
#endif

namespace {

using namespace proxima;

const char* kScenarios[] = {"hrp2_stairs_10cm.json", "hrp2_handrail_15cm.json", "talos_handrail_15cm.json"};
const ocp::ProxyKind kProxies[] = {ocp::ProxyKind::None, ocp::ProxyKind::Gmm, ocp::ProxyKind::Box,
                                   ocp::ProxyKind::Hull};

ocp::PlanRequest request(const benchmark::State& st) {
  ocp::PlanRequest r;
  r.scenario_path = std::string(PROXIMA_SOURCE_DIR) + "/examples/scenarios/" + kScenarios[st.range(0)];
  r.data_dir = std::string(PROXIMA_SOURCE_DIR) + "/data";
  r.proxy = kProxies[st.range(1)];
  return r;
}

void label(benchmark::State& st) {
  st.SetLabel(std::string(kScenarios[st.range(0)]) + " proxy " + ocp::to_string(kProxies[st.range(1)]));
}

void BM_OcpSetup(benchmark::State& st) {
  const auto r = request(st);
  for (auto _ : st) {
    ocp::Plan p = ocp::prepare_plan(r);
    benchmark::DoNotOptimize(p.problem.get());
  }
  label(st);
}

void BM_OcpIteration(benchmark::State& st) {
  ocp::Plan p = ocp::prepare_plan(request(st));
  solver::Vec w0(p.problem->dims().n);
  p.problem->initial_guess(w0);
  p.solver->start(w0, nullptr);
  for (auto _ : st) {
    if (!p.solver->iterate()) {
      st.PauseTiming();
      p.solver->start(w0, nullptr);
      st.ResumeTiming();
    }
  }
  label(st);
}

// The solve as solve_plan runs it (with gmm: the floor's check, and where a node goes below its floor,
// the rows added and the warm start, ocp/floor.hpp), without the read and the first set-up.
void BM_OcpSolve(benchmark::State& st) {
  const auto r = request(st);
  ocp::Plan p;
  int iterations = 0;
  for (auto _ : st) {
    st.PauseTiming();
    p.solver.reset();  // before the problem it refers to
    p = ocp::prepare_plan(r);
    st.ResumeTiming();
    ocp::solve_plan(p);
    iterations = p.result.stats.iterations;
  }
  st.counters["iterations"] = iterations;
  st.counters["converged"] = p.result.status == SolveStatus::Converged;
  label(st);
}

// What the example does, from reading the scenario to the written solution.json (and report.json).
void BM_OcpPlan(benchmark::State& st) {
  const auto r = request(st);
  const std::string out = (std::filesystem::temp_directory_path() / "proxima_bench_ocp").string();
  int iterations = 0;
  for (auto _ : st) {
    ocp::Plan p = ocp::prepare_plan(r);
    ocp::solve_plan(p);
    ocp::write_plan(p, out);
    iterations = p.result.stats.iterations;
  }
  st.counters["iterations"] = iterations;
  label(st);
}

#ifdef PROXIMA_HAVE_IPOPT
// IPOPT on the NLP the plan ends with (its own set-up: the TNLP, the patterns, MUMPS's analysis,
// inside), from that NLP's initial guess: with gmm, its floor rows where the plan added them (told in
// advance where they are needed, which the SQP had to find out), and none where it added none.
void BM_OcpIpopt(benchmark::State& st) {
  ocp::Plan p = ocp::prepare_plan(request(st));
  ocp::solve_plan(p);  // for its final NLP
  solver::IpoptOptions io;
  io.max_iter = 3000;
  int iterations = 0;
  double objective = 0;
  for (auto _ : st) {
    const auto res = solver::solve_with_ipopt(*p.problem, io);
    iterations = res.iterations;
    objective = res.objective;
  }
  st.counters["iterations"] = iterations;
  st.counters["objective"] = objective;
  label(st);
}
#endif

void experiments(benchmark::internal::Benchmark* b) {
  for (int e = 0; e < 3; ++e)
    for (int p = 0; p < 4; ++p) b->Args({e, p});
}
void gmm_only(benchmark::internal::Benchmark* b) {
  for (int e = 0; e < 3; ++e) b->Args({e, 1});
}

BENCHMARK(BM_OcpSetup)->Apply(gmm_only)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OcpIteration)->Apply(gmm_only)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OcpSolve)->Apply(experiments)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_OcpPlan)->Apply(gmm_only)->Unit(benchmark::kMillisecond);
#ifdef PROXIMA_HAVE_IPOPT
BENCHMARK(BM_OcpIpopt)->Apply(gmm_only)->Unit(benchmark::kMillisecond)->Iterations(1);
#endif

}  // namespace

int main(int argc, char** argv) {
  bool default_heap = false;
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--default_heap") == 0)
      default_heap = true;
    else
      argv[kept++] = argv[i];
  }
  argc = kept;
  std::string heap = "glibc's default (--default_heap)";
  if (!default_heap) {
    const HeapPreparation h = prepare_heap();
    heap =
        h.note.empty() ? "prepared: huge pages advised, no unmapping (core/heap.hpp)" : "as it is: " + h.note;
  }
  benchmark::AddCustomContext("heap", heap);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

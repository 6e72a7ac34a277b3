// bench_wholebody: the whole-body check of issue 13 (wholebody/track.hpp): the IK replay of each
// experiment's gmm plan at 100 Hz (experiment 1: 2 501 instants; goal <= 1 s on one core), and one
// instant's solve from the previous instant's solution. The plans are solved once, outside the timing.
// Figures in docs/benchmarks.md#wholebody, e.g.
//   bench_wholebody --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
// Argument: the experiment (0: stairs_hrp2, 1: stairs_hrp2_handrail, 2: stairs_talos_handrail).
#include <benchmark/benchmark.h>

#include <map>

#include "proxima/wholebody/check.hpp"

namespace {

using namespace proxima;

const char* kScenarios[] = {"hrp2_stairs_10cm.json", "hrp2_handrail_15cm.json", "talos_handrail_15cm.json"};

/// The solved gmm plan of experiment e (solved at the first call).
const ocp::Plan& plan(int e) {
  static std::map<int, ocp::Plan> plans;
  auto it = plans.find(e);
  if (it == plans.end()) {
    ocp::PlanRequest r;
    r.scenario_path = std::string(PROXIMA_SOURCE_DIR) + "/examples/scenarios/" + kScenarios[e];
    r.data_dir = std::string(PROXIMA_SOURCE_DIR) + "/data";
    r.sqp.print_level = 0;
    ocp::Plan p = ocp::prepare_plan(r);
    ocp::solve_plan(p);
    it = plans.emplace(e, std::move(p)).first;
  }
  return it->second;
}

void BM_WholeBodyReplay(benchmark::State& st) {
  const ocp::Plan& p = plan(int(st.range(0)));
  wholebody::IkSummary s;
  for (auto _ : st) {
    const wholebody::PlanCheck c = wholebody::check_plan(p);
    s = c.summary;
    benchmark::DoNotOptimize(s.reachable);
  }
  st.counters["instants"] = s.instants;
  st.counters["reachable_fraction"] = s.reachable_fraction;
  st.counters["evaluations_per_instant"] = double(s.evaluations) / s.instants;
  st.counters["us_per_instant"] =
      benchmark::Counter(double(s.instants) * double(st.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  st.SetLabel(kScenarios[st.range(0)]);
}

/// One instant: the solve of instant i from instant i-1's solution, for the instants of experiment 1
/// in turn (the measured time is the mean over them).
void BM_IkInstant(benchmark::State& st) {
  const ocp::Plan& p = plan(0);
  const auto& model = robots::hrp2();
  const auto m = wholebody::track_plan(model, p.trajectory, p.sequence);
  wholebody::InverseKinematics<robots::Hrp2Structure> ik(model);
  std::vector<wholebody::IkTarget> targets;
  for (double t : m.t) targets.push_back(wholebody::plan_target(p.trajectory, p.sequence, t));
  std::size_t i = 1;
  long evaluations = 0;
  for (auto _ : st) {
    auto q = m.q[i - 1];
    evaluations += ik.solve(targets[i], q).evaluations;
    i = i + 1 < m.t.size() ? i + 1 : 1;
  }
  st.counters["evaluations"] = double(evaluations) / double(st.iterations());
}

}  // namespace

BENCHMARK(BM_WholeBodyReplay)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_IkInstant)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();

// bench_centroidal: the centroidal dynamics and one RK4 step with sensitivities (issue 4's goal: one
// RK4 step with sensitivities, 8 contact points, M = 1, <= 300 ns).
#include <benchmark/benchmark.h>

#include "proxima/centroidal/dynamics.hpp"
#include "proxima/centroidal/rk4.hpp"
#include "proxima/core/random.hpp"

namespace {

using Model = proxima::CentroidalModeld;

// A double support: two 0.24 x 0.14 soles, 4 vertices each, CoM 0.8 m above them.
Model make_model(int npoints) {
  Model::Points P(3, npoints);
  proxima::Rng rng(7);
  for (int k = 0; k < npoints; ++k) P.col(k) << rng.uniform(-0.15, 0.15), rng.uniform(-0.2, 0.2), 0.0;
  return Model(56.037, P);
}

void fill(const Model& model, Model::State& x, Model::Control& u) {
  proxima::Rng rng(11);
  x << 0.02, -0.01, 0.8, 0.1, 0.0, 0.05, 0.3, -0.2, 0.1;
  u.resize(model.nu());
  for (int k = 0; k < model.num_points(); ++k)
    u.segment<3>(3 * k) << rng.uniform(-10, 10), rng.uniform(-10, 10), 56.037 * 9.81 / model.num_points();
}

void BM_Dynamics(benchmark::State& st) {
  const Model model = make_model(int(st.range(0)));
  Model::Data data(model);
  Model::State x, xdot;
  Model::Control u;
  fill(model, x, u);
  for (auto _ : st) {
    model.calc(data, x, u, xdot);
    benchmark::DoNotOptimize(xdot.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Dynamics)->Arg(4)->Arg(8)->Arg(12);

void BM_Rk4Step(benchmark::State& st) {
  const Model model = make_model(int(st.range(0)));
  proxima::Rk4Data<Model> data(model);
  Model::State x;
  Model::Control u;
  fill(model, x, u);
  for (auto _ : st) {
    proxima::rk4_step(model, data, x, u, 0.05, 1);
    benchmark::DoNotOptimize(data.xnext.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Rk4Step)->Arg(8);

// The acceptance figure: one RK4 step with dxnext_dx and dxnext_du; Args: points, sub-steps M.
void BM_Rk4StepDiff(benchmark::State& st) {
  const Model model = make_model(int(st.range(0)));
  const int M = int(st.range(1));
  proxima::Rk4Data<Model> data(model);
  Model::State x;
  Model::Control u;
  fill(model, x, u);
  for (auto _ : st) {
    proxima::rk4_step_diff(model, data, x, u, 0.05, M);
    benchmark::DoNotOptimize(data.dxnext_du.data());
    benchmark::DoNotOptimize(data.dxnext_dx.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Rk4StepDiff)->Args({8, 1})->Args({4, 1})->Args({12, 1})->Args({8, 4});

// The same step through the generic matrix policies, for comparison.
template <class Policy>
void BM_Rk4StepDiffPolicy(benchmark::State& st) {
  const Model model = make_model(int(st.range(0)));
  proxima::Rk4Data<Model, Policy> data(model);
  Model::State x;
  Model::Control u;
  fill(model, x, u);
  for (auto _ : st) {
    proxima::rk4_step_diff(model, data, x, u, 0.05, 1);
    benchmark::DoNotOptimize(data.dxnext_du.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK_TEMPLATE(BM_Rk4StepDiffPolicy, proxima::StructuredTangent<Model>)->Arg(8);
BENCHMARK_TEMPLATE(BM_Rk4StepDiffPolicy, proxima::DenseTangent<Model>)->Arg(8);

}  // namespace

BENCHMARK_MAIN();

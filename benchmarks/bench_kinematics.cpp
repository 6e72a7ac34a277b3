// bench_kinematics: forward kinematics + whole-body CoM in the 4 end-effector frames, the CoM
// Jacobian and the self-collision test, for TALOS and HRP-2. Each iteration uses the next of 1024
// random configurations inside the joint limits (so branch predictors and caches see real variety).
#include <benchmark/benchmark.h>

#include <vector>

#include "proxima/kinematics/collision.hpp"
#include "proxima/kinematics/com.hpp"
#include "proxima/kinematics/configuration.hpp"
#include "proxima/robots/hrp2.hpp"
#include "proxima/robots/talos.hpp"

namespace {

using namespace proxima;

template <class Model>
std::vector<typename Model::ConfigVector> configurations(const Model& model) {
  Rng rng(42);
  std::vector<typename Model::ConfigVector> qs;
  for (int k = 0; k < 1024; ++k) qs.push_back(random_configuration(model, rng));
  return qs;
}

template <class Model>
void bench_fk_com_frames(benchmark::State& state, const Model& model) {
  TreeData<double, typename Model::Structure> data(model);
  const auto qs = configurations(model);
  std::size_t k = 0;
  for (auto _ : state) {
    com_in_end_effectors(model, data, qs[k++ & 1023]);
    benchmark::DoNotOptimize(data.com_in_end_effector);
  }
}

template <class Model>
void bench_fk(benchmark::State& state, const Model& model) {
  TreeData<double, typename Model::Structure> data(model);
  const auto qs = configurations(model);
  std::size_t k = 0;
  for (auto _ : state) {
    forward_kinematics(model, data, qs[k++ & 1023]);
    benchmark::DoNotOptimize(data.p);
  }
}

template <class Model>
void bench_com_jacobian(benchmark::State& state, const Model& model) {
  TreeData<double, typename Model::Structure> data(model);
  const auto qs = configurations(model);
  std::size_t k = 0;
  for (auto _ : state) {
    center_of_mass(model, data, qs[k++ & 1023]);
    com_jacobian(model, data);
    benchmark::DoNotOptimize(data.com_jacobian);
  }
  state.SetLabel("FK + CoM + 3 x nv Jacobian");
}

template <class Model>
void bench_com_in_frame_jacobians(benchmark::State& state, const Model& model) {
  TreeData<double, typename Model::Structure> data(model);
  const auto qs = configurations(model);
  std::size_t k = 0;
  for (auto _ : state) {
    com_in_end_effectors(model, data, qs[k++ & 1023]);
    com_in_end_effector_jacobians(model, data);
    benchmark::DoNotOptimize(data.com_in_end_effector_jacobian);
  }
  state.SetLabel("FK + CoM + 4 x (3 x nj)");
}

template <class Model>
void bench_self_collision(benchmark::State& state, const Model& model) {
  TreeData<double, typename Model::Structure> data(model);
  const auto qs = configurations(model);
  // Pre-compute the placements: this measures the collision test alone.
  std::vector<TreeData<double, typename Model::Structure>> datas(1024, data);
  int colliding = 0;
  for (int k = 0; k < 1024; ++k) {
    forward_kinematics(model, datas[k], qs[k]);
    colliding += self_collision(model, datas[k]);
  }
  std::size_t k = 0;
  for (auto _ : state) {
    auto& d = datas[k++ & 1023];
    benchmark::DoNotOptimize(self_collision(model, d));
  }
  state.counters["pairs"] = double(model.collision_pairs.size());
  state.counters["colliding_fraction"] = colliding / 1024.0;
}

#define PROXIMA_ROBOT_BENCH(fn, robot) \
  BENCHMARK_CAPTURE(fn, robot, proxima::robots::robot<double>())->Unit(benchmark::kNanosecond)

PROXIMA_ROBOT_BENCH(bench_fk_com_frames, talos);
PROXIMA_ROBOT_BENCH(bench_fk_com_frames, hrp2);
PROXIMA_ROBOT_BENCH(bench_fk, talos);
PROXIMA_ROBOT_BENCH(bench_fk, hrp2);
PROXIMA_ROBOT_BENCH(bench_com_jacobian, talos);
PROXIMA_ROBOT_BENCH(bench_com_jacobian, hrp2);
PROXIMA_ROBOT_BENCH(bench_com_in_frame_jacobians, talos);
PROXIMA_ROBOT_BENCH(bench_com_in_frame_jacobians, hrp2);
PROXIMA_ROBOT_BENCH(bench_self_collision, talos);
PROXIMA_ROBOT_BENCH(bench_self_collision, hrp2);

}  // namespace

BENCHMARK_MAIN();

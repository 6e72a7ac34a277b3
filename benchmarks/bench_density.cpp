// bench_density: the learned proxy's hot paths and the learning pipeline's stages, on real data (the
// CoM of 20000 collision-free TALOS configurations in its right-sole frame, seed 1):
//   GMM (K = 7 fitted to that cloud): log p, + gradient, + Hessian at one point (the cloud's points
//     in turn), also 1 km away; K = 1, 14, 20;
//   KDE of the 20000 points: log p and gradient at one query;
//   EM: one iteration (E + M) on 20000 x 3, K = 7 and 14; a full fit;
//   the sampler: 20000 accepted samples of TALOS and HRP-2 on 1 and 2 threads.
// Goals (docs/benchmarks.md#density): log p + gradient <= 40 ns, + Hessian <= 70 ns; KDE <= 20 us per
// query; EM <= 3 ms per iteration; sampler <= 100 ms on 2 cores.
#include <benchmark/benchmark.h>

#include <map>

#include "proxima/density/em.hpp"
#include "proxima/density/gmm.hpp"
#include "proxima/density/kde.hpp"
#include "proxima/density/kl.hpp"
#include "proxima/robots/hrp2.hpp"
#include "proxima/robots/talos.hpp"
#include "proxima/sampling/config_sampler.hpp"

namespace {

using namespace proxima;

const Mat3X<double>& talos_rf_cloud() {
  static const Mat3X<double> X = [] {
    SamplerOptions o;
    o.samples = 20000;
    o.seed = 1;
    o.threads = 2;
    return sample_com(robots::talos(), o).com[std::size_t(index(EndEffector::RF))];
  }();
  return X;
}

const GmmModel3d& fitted(int K) {
  static std::map<int, GmmModel3d> cache;
  auto it = cache.find(K);
  if (it == cache.end()) {
    EmOptions o;
    o.components = K;
    o.seed = 1;
    it = cache.emplace(K, fit_gmm<double, 3>(talos_rf_cloud(), o).model).first;
  }
  return it->second;
}

void BM_GmmLogPdf(benchmark::State& state) {
  const auto& m = fitted(int(state.range(0)));
  GmmData3d d(m);
  const auto& X = talos_rf_cloud();
  Index k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(log_pdf(m, d, X.col(k)));
    if (++k == X.cols()) k = 0;
  }
  state.SetLabel("log p, one point");
}

void BM_GmmLogPdfGradient(benchmark::State& state) {
  const auto& m = fitted(int(state.range(0)));
  GmmData3d d(m);
  const auto& X = talos_rf_cloud();
  Eigen::Vector3d g;
  Index k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(log_pdf_gradient(m, d, X.col(k), g));
    benchmark::DoNotOptimize(g);
    if (++k == X.cols()) k = 0;
  }
  state.SetLabel("log p + gradient, one point");
}

void BM_GmmLogPdfHessian(benchmark::State& state) {
  const auto& m = fitted(int(state.range(0)));
  GmmData3d d(m);
  const auto& X = talos_rf_cloud();
  Eigen::Vector3d g;
  Eigen::Matrix3d H;
  Index k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(log_pdf_hessian(m, d, X.col(k), g, H));
    benchmark::DoNotOptimize(H);
    if (++k == X.cols()) k = 0;
  }
  state.SetLabel("log p + gradient + Hessian, one point");
}

void BM_GmmLogPdfHessianFar(benchmark::State& state) {
  const auto& m = fitted(7);
  GmmData3d d(m);
  const auto& X = talos_rf_cloud();
  Eigen::Vector3d g;
  Eigen::Matrix3d H;
  Index k = 0;
  for (auto _ : state) {
    const Eigen::Vector3d x = X.col(k) + Eigen::Vector3d(1000.0, 0.0, 0.0);
    benchmark::DoNotOptimize(log_pdf_hessian(m, d, x, g, H));
    benchmark::DoNotOptimize(H);
    if (++k == X.cols()) k = 0;
  }
  state.SetLabel("1 km away: the shifted log-sum-exp path");
}

void BM_GmmLogPdfBatch(benchmark::State& state) {
  const auto& m = fitted(7);
  GmmData3d d(m);
  const auto& X = talos_rf_cloud();
  Eigen::VectorXd out(X.cols());
  for (auto _ : state) {
    log_pdf(m, d, X, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * X.cols());
  state.SetLabel("20000 points (compare scikit-learn's score_samples)");
}

void BM_KdeLogPdf(benchmark::State& state) {
  const auto& X = talos_rf_cloud();
  const KdeModel3d kde(X);
  KdeData3d d(kde);
  Index k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(log_pdf(kde, d, X.col(k)));
    k = (k + 7919) % X.cols();
  }
  state.SetLabel("KDE of 20000 points, one query");
}

void BM_KdeLogPdfGradient(benchmark::State& state) {
  const auto& X = talos_rf_cloud();
  const KdeModel3d kde(X);
  KdeData3d d(kde);
  Eigen::Vector3d g;
  Index k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(log_pdf_gradient(kde, d, X.col(k), g));
    benchmark::DoNotOptimize(g);
    k = (k + 7919) % X.cols();
  }
  state.SetLabel("KDE of 20000 points, log p + gradient");
}

void BM_EmIteration(benchmark::State& state) {
  const auto& X = talos_rf_cloud();
  const int K = int(state.range(0));
  detail::EmWorkspace<double, 3> w(X, K);
  Rng rng(1);
  detail::em_initialise(w, rng, 10, 1e-6);
  for (auto _ : state) {
    detail::em_prepare(w);
    benchmark::DoNotOptimize(detail::em_e_step(w));
    detail::em_m_step(w, 1e-6);
  }
  state.SetLabel("one EM iteration (factorise, E, M), 20000 x 3, one thread");
}

void BM_EmFit(benchmark::State& state) {
  const auto& X = talos_rf_cloud();
  EmOptions o;
  o.components = int(state.range(0));
  o.seed = 1;
  int iterations = 0;
  for (auto _ : state) {
    const auto r = fit_gmm<double, 3>(X, o);
    iterations = r.iterations;
    benchmark::DoNotOptimize(r.mean_log_likelihood);
  }
  state.counters["iterations"] = iterations;
  state.SetLabel("k-means++ start + EM to tolerance 1e-6, 20000 x 3");
}

template <class Model>
void bench_sampler(benchmark::State& state, const Model& model) {
  SamplerOptions o;
  o.samples = 20000;
  o.seed = 1;
  o.threads = int(state.range(0));
  double rate = 0;
  for (auto _ : state) {
    const auto s = sample_com(model, o);
    rate = s.acceptance_rate();
    benchmark::DoNotOptimize(s.com[0].data());
  }
  state.counters["acceptance"] = rate;
  state.SetLabel("20000 accepted samples");
}
void BM_SamplerTalos(benchmark::State& state) {
  bench_sampler(state, robots::talos());
}
void BM_SamplerHrp2(benchmark::State& state) {
  bench_sampler(state, robots::hrp2());
}

}  // namespace

BENCHMARK(BM_GmmLogPdf)->Arg(1)->Arg(7)->Arg(14)->Arg(20);
BENCHMARK(BM_GmmLogPdfGradient)->Arg(1)->Arg(7)->Arg(14)->Arg(20);
BENCHMARK(BM_GmmLogPdfHessian)->Arg(1)->Arg(7)->Arg(14)->Arg(20);
BENCHMARK(BM_GmmLogPdfHessianFar);
BENCHMARK(BM_GmmLogPdfBatch)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_KdeLogPdf)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_KdeLogPdfGradient)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_EmIteration)->Arg(7)->Arg(14)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EmFit)->Arg(7)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_SamplerTalos)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SamplerHrp2)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();

// proxima/density/kl.hpp: Monte-Carlo KL divergence KL(p || q) and the choice of the number of
// components K of a GMM by KL(KDE || GMM).
//
//   KL(p || q) = E_p[log p(x) - log q(x)] ~ (1/M) sum_m d_m,   d_m = log p(x_m) - log q(x_m),  x_m ~ p
//   standard error  se = sd(d) / sqrt(M)     (sd with the 1/(M - 1) normalisation)
// (Hershey & Olsen 2007, "Approximating the Kullback Leibler divergence between Gaussian mixture
// models", the Monte-Carlo estimator, which converges to the true KL as M grows.) Here p is the KDE
// (the ground truth) and q a GMM. The draws x_m and log p(x_m) do not depend on the GMM: a KlReference
// holds them, computed once per end-effector, and every candidate K is scored on the same draws
// (common random numbers: the differences between candidates are much more precise than each se).
// Closed form for two Gaussians (tests, sanity checks):
//   KL(N0 || N1) = 1/2 [ tr(S1^-1 S0) + (m1 - m0)^T S1^-1 (m1 - m0) - D + log(|S1| / |S0|) ].
//
// Choice of K (select_components):
//   Scan:       fit K = 1..kmax, score each; `best` = the K of smallest KL; choose the smallest K whose KL
//               is within se_factor (default 1) standard errors of the best: KL_K <= KL_best + se_best
//               (the one-standard-error rule of Breiman et al., CART, 1984: prefer the simplest model
//               the noise of the estimate cannot tell from the best).
//   Bisection:  the paper's dichotomy, assuming KL non-increasing in K: score kmax; lo = 1, hi = kmax;
//               while lo < hi: mid = (lo + hi) / 2, score it; the reference is the best KL scored so far;
//               if KL_mid <= KL_ref + se_factor se_ref then hi = mid else lo = mid + 1. ~log2(kmax) + 1
//               fits instead of kmax; when the curve is not monotone it may choose another K than the scan.
// The EM fit of each K draws from its own stream (seed from (options.seed, K)), so every K's GMM is the
// same whether it was fitted in a scan or a bisection, and whatever the number of threads.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "proxima/core/exception.hpp"
#include "proxima/core/fwd.hpp"
#include "proxima/core/random.hpp"
#include "proxima/core/thread_pool.hpp"
#include "proxima/density/em.hpp"
#include "proxima/density/gmm_evaluation.hpp"
#include "proxima/density/gmm_model.hpp"
#include "proxima/density/kde.hpp"
#include "proxima/kinematics/fwd.hpp"

namespace proxima {

template <class S>
struct KlEstimate {
  S kl = S(0);              ///< (1/M) sum_m (log p - log q)
  S standard_error = S(0);  ///< sd / sqrt(M)
  Index samples = 0;        ///< M
};

/// Draws x_m ~ p (D x M) and log p(x_m) (M): what every KL(p || q) estimate against p needs.
template <class S, int D>
struct KlReference {
  Eigen::Matrix<S, D, Eigen::Dynamic> draws;
  Eigen::Matrix<S, Eigen::Dynamic, 1> log_p;
  Index size() const { return draws.cols(); }
};

/// M draws from the KDE (drawn sequentially from Rng(seed)) and the KDE's log-density at each, evaluated
/// on `threads` threads (each point independently: the result does not depend on the thread count).
template <class S, int D>
KlReference<S, D> make_kl_reference(const KdeModel<S, D>& kde, Index M, std::uint64_t seed, int threads = 1) {
  PROXIMA_CHECK(M >= 2, ValueError, "make_kl_reference: M = " << M << " draws, expected >= 2");
  KlReference<S, D> ref;
  Rng rng(seed);
  ref.draws = draw(kde, rng, M);
  ref.log_p.resize(M);
  const int T = resolve_threads(threads);
  const KdeData<S, D> proto(kde);
  std::vector<KdeData<S, D>> datas(static_cast<std::size_t>(T), proto);
  constexpr Index block = 256;
  parallel_for((M + block - 1) / block, T, [&](Index b, int t) {
    const Index end = std::min(M, (b + 1) * block);
    for (Index m = b * block; m < end; ++m)
      ref.log_p(m) = log_pdf(kde, datas[std::size_t(t)], ref.draws.col(m));
  });
  return ref;
}

/// M draws from a GMM and its log-density at each (for tests against closed forms).
template <class S, int D>
KlReference<S, D> make_kl_reference(const GmmModel<S, D>& p, Index M, std::uint64_t seed) {
  PROXIMA_CHECK(M >= 2, ValueError, "make_kl_reference: M = " << M << " draws, expected >= 2");
  KlReference<S, D> ref;
  Rng rng(seed);
  ref.draws = draw(p, rng, M);
  ref.log_p.resize(M);
  GmmData<S, D> data(p);
  log_pdf(p, data, ref.draws, ref.log_p);
  return ref;
}

/// KL(p || q) from a reference of p and the values log q(x_m), with its standard error.
template <class S, int D>
KlEstimate<S> kl_divergence(const KlReference<S, D>& ref, const Eigen::Matrix<S, Eigen::Dynamic, 1>& log_q) {
  using std::sqrt;
  const Index M = ref.size();
  PROXIMA_CHECK(
      M >= 2 && log_q.size() == M, DimensionError,
      "kl_divergence: " << log_q.size() << " values of log q for " << M << " draws (expected >= 2, equal)");
  const Eigen::Array<S, Eigen::Dynamic, 1> d = ref.log_p.array() - log_q.array();
  KlEstimate<S> e;
  e.samples = M;
  e.kl = d.mean();
  const S var = (d - e.kl).square().sum() / S(M - 1);
  e.standard_error = sqrt(var / S(M));
  return e;
}

/// KL(p || gmm) on the draws of a reference of p.
template <class S, int D>
KlEstimate<S> kl_divergence(const KlReference<S, D>& ref, const GmmModel<S, D>& q) {
  Eigen::Matrix<S, Eigen::Dynamic, 1> log_q(ref.size());
  GmmData<S, D> data(q);
  log_pdf(q, data, ref.draws, log_q);
  return kl_divergence(ref, log_q);
}

/// Closed-form KL(N(m0, S0) || N(m1, S1)).
template <class S, int D>
S gaussian_kl(const Eigen::Matrix<S, D, 1>& m0, const Eigen::Matrix<S, D, D>& S0,
              const Eigen::Matrix<S, D, 1>& m1, const Eigen::Matrix<S, D, D>& S1) {
  using std::log;
  Eigen::LLT<Eigen::Matrix<S, D, D>> l0(S0), l1(S1);
  PROXIMA_CHECK(l0.info() == Eigen::Success && l1.info() == Eigen::Success, ValueError,
                "gaussian_kl: a covariance is not positive definite");
  const Eigen::Matrix<S, D, 1> dm = m1 - m0;
  const S trace = l1.solve(S0).trace();
  const S maha = dm.dot(l1.solve(dm));
  S logdet0(0), logdet1(0);
  for (int i = 0; i < D; ++i) {
    logdet0 += S(2) * log(S(l0.matrixL()(i, i)));
    logdet1 += S(2) * log(S(l1.matrixL()(i, i)));
  }
  return S(0.5) * (trace + maha - S(D) + logdet1 - logdet0);
}

enum class KSelectionMethod { Scan, Bisection };

inline const char* to_string(KSelectionMethod m) {
  return m == KSelectionMethod::Scan ? "scan" : "bisection";
}

/// Parses "scan" or "bisection"; throws ValueError otherwise.
inline KSelectionMethod k_selection_method_from_string(const std::string& s) {
  if (s == "scan") return KSelectionMethod::Scan;
  if (s == "bisection") return KSelectionMethod::Bisection;
  PROXIMA_THROW(ValueError, "unknown selection method '" << s << "', expected scan or bisection");
}

struct KSelectionOptions {
  int kmax = 20;  ///< largest K tried (>= 1)
  KSelectionMethod method = KSelectionMethod::Scan;
  double se_factor = 1.0;  ///< the rule's number of standard errors (>= 0)
  EmOptions em;            ///< EM settings; components and seed are set per K
  std::uint64_t seed = 1;  ///< EM seeds derive from it and K
  int threads = 1;         ///< fits of different K in parallel (scan)
};

template <class S, int D>
struct KCandidate {
  int components = 0;
  KlEstimate<S> kl;
  EmResult<S, D> fit;
};

template <class S, int D>
struct KSelection {
  std::vector<KCandidate<S, D>> candidates;  ///< every K scored, in increasing K
  int chosen_components = 0;                 ///< the K chosen by the rule
  int best_components = 0;                   ///< the K of smallest KL among those scored
  const KCandidate<S, D>& chosen() const {
    for (const auto& c : candidates)
      if (c.components == chosen_components) return c;
    PROXIMA_THROW(ValueError, "KSelection: no candidate with K = " << chosen_components);
  }
};

/// Random streams of one seed (the sampler's candidates use streams 0, 1, 2, ...): the EM fit with K
/// components starts from stream 2^63 + 0x4B00 + K, the KL reference of end-effector e draws from
/// stream 2^63 + 0x4B4C + e. Both are kept as the shipped GMMs were learnt with them, so K is limited
/// to kMaxScanComponents (K = 76 would share end-effector 0's stream).
constexpr int kMaxScanComponents = 0x4B;

/// The EM seed of the fit with K components (1 <= K <= kMaxScanComponents): the first output of stream
/// 2^63 + 0x4B00 + K of the seed.
inline std::uint64_t em_seed_for(std::uint64_t seed, int K) {
  PROXIMA_CHECK(K >= 1 && K <= kMaxScanComponents, ValueError,
                "em_seed_for: K = " << K << ", expected 1 <= K <= " << kMaxScanComponents
                                    << " (larger K would share the KL references' random streams)");
  return Rng(seed, (std::uint64_t(1) << 63) + 0x4B00u + std::uint64_t(K))();
}

/// The seed of the KL reference draws of end-effector e (0 <= e < kNumEndEffectors): the first output of
/// stream 2^63 + 0x4B4C + e of the seed.
inline std::uint64_t kl_seed_for(std::uint64_t seed, int e) {
  PROXIMA_CHECK(e >= 0 && e < kNumEndEffectors, ValueError,
                "kl_seed_for: end-effector index " << e << ", expected 0.." << kNumEndEffectors - 1);
  return Rng(seed, (std::uint64_t(1) << 63) + 0x4B4Cu + std::uint64_t(e))();
}

/// Fits GMMs of K components to the columns of X (D x N), scores them by KL(p || GMM) on `ref` (the
/// reference of the KDE p of X) and chooses K by the rule of options.method (header comment).
template <class S, int D, class DX>
KSelection<S, D> select_components(const Eigen::MatrixBase<DX>& X, const KlReference<S, D>& ref,
                                   const KSelectionOptions& options) {
  PROXIMA_CHECK(options.kmax >= 1 && Index(options.kmax) <= X.cols() && options.kmax <= kMaxScanComponents,
                ValueError,
                "select_components: kmax = " << options.kmax << ", expected 1 <= kmax <= min(N = " << X.cols()
                                             << ", " << kMaxScanComponents << ")");
  PROXIMA_CHECK(options.se_factor >= 0 && std::isfinite(options.se_factor), ValueError,
                "select_components: se_factor = " << options.se_factor << ", expected a finite number >= 0");
  PROXIMA_CHECK(ref.size() >= 2, ValueError,
                "select_components: the KL reference has " << ref.size() << " draws");
  std::map<int, KCandidate<S, D>> scored;
  auto fit_all = [&](const std::vector<int>& Ks) {
    std::vector<KCandidate<S, D>> out(Ks.size());
    // Largest K first: they take longest, so the threads finish together.
    std::vector<std::size_t> order(Ks.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return Ks[a] > Ks[b]; });
    EmOptions em = options.em;
    em.threads = Ks.size() == 1 ? options.threads : 1;  // one fit: its restarts in parallel
    parallel_for(Index(Ks.size()), options.threads, [&](Index j, int) {
      const std::size_t i = order[std::size_t(j)];
      EmOptions o = em;
      o.components = Ks[i];
      o.seed = em_seed_for(options.seed, Ks[i]);
      KCandidate<S, D> c;
      c.components = Ks[i];
      c.fit = fit_gmm<S, D>(X, o);
      c.kl = kl_divergence(ref, c.fit.model);
      out[i] = std::move(c);
    });
    for (auto& c : out) scored[c.components] = std::move(c);
  };
  auto best_of = [&]() {
    const KCandidate<S, D>* best = nullptr;
    for (const auto& [K, c] : scored)
      if (!best || c.kl.kl < best->kl.kl) best = &c;
    return best;
  };

  KSelection<S, D> sel;
  if (options.method == KSelectionMethod::Scan) {
    std::vector<int> Ks;
    for (int K = 1; K <= options.kmax; ++K) Ks.push_back(K);
    fit_all(Ks);
    const KCandidate<S, D>* best = best_of();
    const S threshold = best->kl.kl + S(options.se_factor) * best->kl.standard_error;
    sel.chosen_components = best->components;
    for (const auto& [K, c] : scored)
      if (c.kl.kl <= threshold) {
        sel.chosen_components = K;
        break;
      }
  } else {
    fit_all({options.kmax});
    int lo = 1, hi = options.kmax;
    while (lo < hi) {
      const int mid = (lo + hi) / 2;
      if (!scored.count(mid)) fit_all({mid});
      const KCandidate<S, D>* best = best_of();
      if (scored[mid].kl.kl <= best->kl.kl + S(options.se_factor) * best->kl.standard_error)
        hi = mid;
      else
        lo = mid + 1;
    }
    if (!scored.count(hi)) fit_all({hi});
    sel.chosen_components = hi;
  }
  sel.best_components = best_of()->components;
  for (auto& [K, c] : scored) sel.candidates.push_back(std::move(c));
  return sel;
}

}  // namespace proxima

// learn_proxy: learns the CoM feasibility proxy of a robot (paper, section IV): samples configurations,
// builds the KDE of the CoM in each end-effector frame, fits GMMs by EM for K = 1..kmax, scores them by
// KL(KDE || GMM) and keeps, per end-effector, the K chosen by the one-standard-error rule.
//
//   build/examples/learn_proxy --robot talos|hrp2 --out DIR [--samples 20000] [--seed 1] [--kmax 20]
//       [--select scan|bisection] [--threads 0] [--restarts 1] [--kl-samples 20000]
//       [--bandwidth scott|silverman|<metres>] [--tolerance 1e-6] [--max-iterations 1000]
//       [--covariance-floor 1e-6] [--quiet]
//
// Writes DIR/samples.csv, DIR/gmm_{rf,lf,rh,lh}.json (with the training samples' log-density
// percentiles), DIR/box_{..}.json and DIR/hull_{..}.json (the set-membership proxies of the same samples,
// docs/ocp.md), DIR/kl.csv, DIR/summary.json (docs/learning.md).
// With the default arguments it regenerates data/<robot>/ exactly (tests/density: learning.regenerate_*).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "proxima/density/box.hpp"
#include "proxima/density/hull_fit.hpp"
#include "proxima/density/io.hpp"
#include "proxima/density/kde.hpp"
#include "proxima/density/kl.hpp"
#include "proxima/density/proxy_io.hpp"
#include "proxima/robots/hrp2.hpp"
#include "proxima/robots/talos.hpp"
#include "proxima/sampling/config_sampler.hpp"

using namespace proxima;

namespace {

struct Args {
  std::string robot;
  std::string out;
  long long samples = 20000;
  std::uint64_t seed = 1;
  int kmax = 20;
  std::string select = "scan";
  int threads = 0;
  int restarts = 1;
  long long kl_samples = 20000;
  std::string bandwidth = "scott";
  double tolerance = 1e-6;
  int max_iterations = 1000;
  double covariance_floor = 1e-6;
  bool quiet = false;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

template <class Model>
int learn(const Model& model, const Args& a) {
  namespace fs = std::filesystem;
  const auto t_total = std::chrono::steady_clock::now();
  fs::create_directories(a.out);
  const int threads = resolve_threads(a.threads);
  auto say = [&](const char* fmt, auto... xs) {
    if (!a.quiet) {
      std::fprintf(stdout, fmt, xs...);
      std::fflush(stdout);
    }
  };

  // 1. Sampling.
  SamplerOptions so;
  so.samples = Index(a.samples);
  so.seed = a.seed;
  so.threads = threads;
  // A progress line on stderr, rewritten in place, once the run has lasted a second.
  bool progress_shown = false;
  if (!a.quiet)
    so.progress = [&](const SamplerProgress& p) {
      if (p.seconds < 1.0) return;
      const double ev = double(p.evaluated), acc = double(p.accepted), el = p.seconds;
      const double left = acc > 0 ? (double(p.samples) - acc) / (acc / el) : 0.0;
      std::fprintf(stderr,
                   "\r[sampler %s] %.0f / %lld accepted (%.1f %% of %.0f candidates), %.3g candidates/s, "
                   "%.1f s left   ",
                   model.name.c_str(), std::min(acc, double(p.samples)), static_cast<long long>(p.samples),
                   ev > 0 ? 100.0 * acc / ev : 0.0, ev, ev / el, left > 0 ? left : 0.0);
      progress_shown = true;
    };
  const auto samples = sample_com(model, so);
  if (progress_shown) std::fprintf(stderr, "\n");
  PROXIMA_CHECK(samples.status == SolveStatus::Converged, ValueError,
                "learn_proxy: only " << samples.size() << " collision-free configurations in "
                                     << samples.candidates << " candidates; expected " << a.samples);
  say("%s: %lld samples from %lld candidates (acceptance %.2f %%) in %.3f s on %d threads\n",
      model.name.c_str(), static_cast<long long>(samples.size()), static_cast<long long>(samples.candidates),
      100.0 * samples.acceptance_rate(), samples.seconds, threads);
  auto t = std::chrono::steady_clock::now();
  write_samples_csv((fs::path(a.out) / "samples.csv").string(), samples);
  const double t_csv = seconds_since(t);

  // 2. Per end-effector: KDE, KL reference, GMMs for K = 1..kmax, choice of K.
  KSelectionOptions ko;
  ko.kmax = a.kmax;
  ko.method = k_selection_method_from_string(a.select);
  ko.seed = a.seed;
  ko.threads = threads;
  ko.em.restarts = a.restarts;
  ko.em.tolerance = a.tolerance;
  ko.em.max_iterations = a.max_iterations;
  ko.em.covariance_floor = a.covariance_floor;

  nlohmann::ordered_json summary;
  summary["robot"] = model.name;
  summary["samples"] = samples.size();
  summary["seed"] = a.seed;
  summary["threads"] = threads;
  summary["candidates"] = samples.candidates;
  summary["acceptance_rate"] = samples.acceptance_rate();
  nlohmann::ordered_json opts;
  opts["kmax"] = a.kmax;
  opts["select"] = a.select;
  opts["rule"] = "smallest K with KL <= KL_best + 1 standard error of KL_best";
  opts["restarts"] = a.restarts;
  opts["kl_samples"] = a.kl_samples;
  opts["bandwidth"] = a.bandwidth;
  opts["tolerance"] = a.tolerance;
  opts["max_iterations"] = a.max_iterations;
  opts["covariance_floor"] = a.covariance_floor;
  summary["options"] = opts;
  nlohmann::ordered_json ees = nlohmann::ordered_json::object();
  nlohmann::ordered_json times;
  times["sampling"] = samples.seconds;
  times["samples_csv"] = t_csv;
  std::string kl_csv = "end_effector,K,kl,stderr\n";
  for (EndEffector e : ee::all) {
    const int i = index(e);
    const Mat3X<double>& X = samples.com[std::size_t(i)];
    t = std::chrono::steady_clock::now();
    const double h = (a.bandwidth == "scott" || a.bandwidth == "silverman")
                         ? KdeModel3d::bandwidth_from_rule(X, bandwidth_rule_from_string(a.bandwidth))
                         : std::stod(a.bandwidth);
    const KdeModel3d kde(X, h);
    const auto ref = make_kl_reference(kde, Index(a.kl_samples), kl_seed_for(a.seed, i), threads);
    const double t_ref = seconds_since(t);
    t = std::chrono::steady_clock::now();
    const auto sel = select_components(X, ref, ko);
    const double t_sel = seconds_since(t);
    const auto& chosen = sel.chosen();
    for (const auto& c : sel.candidates) {
      char line[128];
      std::snprintf(line, sizeof(line), "%s,%d,%.17g,%.17g\n", to_string(e), c.components, c.kl.kl,
                    c.kl.standard_error);
      kl_csv += line;
    }
    GmmFileInfo info;
    info.robot = model.name;
    info.end_effector = to_string(e);
    info.frame = samples.frame_names[std::size_t(i)];
    info.mean_log_likelihood = chosen.fit.mean_log_likelihood;
    info.samples = samples.size();
    info.seed = a.seed;
    {  // where the training samples' log-densities lie: the scale the OCP's report judges a CoM by
      GmmData<double, 3> gd(chosen.fit.model);
      VecXd lp(X.cols());
      log_pdf(chosen.fit.model, gd, X, lp);
      info.log_density_percentiles = percentiles_of(std::vector<double>(lp.data(), lp.data() + lp.size()));
    }
    const std::string ee = to_string(e);
    write_gmm_json((fs::path(a.out) / ("gmm_" + ee + ".json")).string(), chosen.fit.model, info);
    // the set-membership proxies of the same samples (docs/ocp.md): bounding box, convex hull
    t = std::chrono::steady_clock::now();
    write_box_json((fs::path(a.out) / ("box_" + ee + ".json")).string(), fit_box<3>(X), info);
    HullFitInfo hull_info;
    const HullModel hull = fit_hull(X, kMaxHullFacets, &hull_info);
    write_hull_json((fs::path(a.out) / ("hull_" + ee + ".json")).string(), hull, info, hull_info);
    const double t_proxies = seconds_since(t);
    int total_iterations = 0, not_converged = 0;
    for (const auto& c : sel.candidates) {
      total_iterations += c.fit.iterations;
      not_converged += c.fit.status != SolveStatus::Converged;
    }
    nlohmann::ordered_json je;
    je["frame"] = info.frame;
    je["bandwidth"] = h;
    je["chosen_K"] = sel.chosen_components;
    je["best_K"] = sel.best_components;
    je["kl"] = chosen.kl.kl;
    je["kl_stderr"] = chosen.kl.standard_error;
    je["mean_log_likelihood"] = chosen.fit.mean_log_likelihood;
    je["em_iterations"] = chosen.fit.iterations;
    je["em_status"] = to_string(chosen.fit.status);
    je["fits"] = sel.candidates.size();
    je["em_iterations_all_fits"] = total_iterations;
    je["fits_not_converged"] = not_converged;
    ees[to_string(e)] = je;
    times[std::string("kde_reference_") + to_string(e)] = t_ref;
    times[std::string("selection_") + to_string(e)] = t_sel;
    times[std::string("box_hull_") + to_string(e)] = t_proxies;
    je["hull_facets"] = hull_info.hull_facets;
    je["hull_volume"] = hull_info.hull_volume;
    je["log_density_p5"] = info.log_density_percentiles[5];
    say("  %s (%s): h = %.4f m, K = %d (best %d), KL = %.4f +- %.4f, mean log-likelihood %.4f; %.2f s + %.2f "
        "s\n",
        to_string(e), info.frame.c_str(), h, sel.chosen_components, sel.best_components, chosen.kl.kl,
        chosen.kl.standard_error, chosen.fit.mean_log_likelihood, t_ref, t_sel);
  }
  {
    std::ofstream f(fs::path(a.out) / "kl.csv", std::ios::binary);
    f << kl_csv;
    PROXIMA_CHECK(f.good(), IoError, "learn_proxy: cannot write " << (fs::path(a.out) / "kl.csv").string());
  }
  summary["end_effectors"] = ees;
  times["total"] = seconds_since(t_total);
  summary["seconds"] = times;
  {
    std::ofstream f(fs::path(a.out) / "summary.json", std::ios::binary);
    f << summary.dump(2) << "\n";
    PROXIMA_CHECK(f.good(), IoError,
                  "learn_proxy: cannot write " << (fs::path(a.out) / "summary.json").string());
  }
  say("wrote %s/{samples.csv, gmm_*.json, box_*.json, hull_*.json, kl.csv, summary.json} in "
      "%.2f s\n",
      a.out.c_str(), times["total"].get<double>());
  return 0;
}

/// A validator: an integer >= lo (and <= hi if given), with a message saying so.
CLI::Validator integer_at_least(long long lo, long long hi = std::numeric_limits<long long>::max()) {
  const bool bounded = hi != std::numeric_limits<long long>::max();
  const std::string range =
      bounded ? "in " + std::to_string(lo) + ".." + std::to_string(hi) : ">= " + std::to_string(lo);
  return CLI::Validator(
      [lo, hi, range](std::string& s) -> std::string {
        try {
          std::size_t used = 0;
          const long long v = std::stoll(s, &used);
          if (used == s.size() && v >= lo && v <= hi) return "";
        } catch (...) {
        }
        return "expected an integer " + range + ", got '" + s + "'";
      },
      bounded ? "INT in " + std::to_string(lo) + ".." + std::to_string(hi) : "INT>=" + std::to_string(lo));
}

/// A validator: a finite number >= 0 (or > 0 when strict).
CLI::Validator number_at_least_zero(bool strict) {
  return CLI::Validator(
      [strict](std::string& s) -> std::string {
        try {
          std::size_t used = 0;
          const double v = std::stod(s, &used);
          if (used == s.size() && std::isfinite(v) && (strict ? v > 0 : v >= 0)) return "";
        } catch (...) {
        }
        return std::string("expected a finite number ") + (strict ? "> 0" : ">= 0") + ", got '" + s + "'";
      },
      strict ? "NUMBER>0" : "NUMBER>=0");
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  CLI::App app{
      "learn_proxy: sample a robot's configurations and learn the GMM of its CoM in each end-effector frame"};
  app.add_option("--robot", a.robot, "talos or hrp2")->required()->check(CLI::IsMember({"talos", "hrp2"}));
  app.add_option("--out", a.out, "output directory (created if missing)")->required();
  app.add_option("--samples", a.samples, "collision-free configurations to sample (> 0)")
      ->check(integer_at_least(1))
      ->capture_default_str();
  app.add_option("--seed", a.seed, "seed of the sampler, the KL draws and the EM fits")
      ->capture_default_str();
  app.add_option("--kmax", a.kmax, "largest number of Gaussians tried (1..75, <= samples)")
      ->check(integer_at_least(1, kMaxScanComponents))
      ->capture_default_str();
  app.add_option("--select", a.select, "scan (K = 1..kmax) or bisection")
      ->check(CLI::IsMember({"scan", "bisection"}))
      ->capture_default_str();
  app.add_option("--threads", a.threads, "threads (0: all cores)")
      ->check(integer_at_least(0))
      ->capture_default_str();
  app.add_option("--restarts", a.restarts, "EM initialisations per K (>= 1)")
      ->check(integer_at_least(1))
      ->capture_default_str();
  app.add_option("--kl-samples", a.kl_samples, "Monte-Carlo draws of the KL estimate (>= 2)")
      ->check(integer_at_least(2))
      ->capture_default_str();
  app.add_option("--bandwidth", a.bandwidth, "KDE bandwidth: scott, silverman or a value in metres")
      ->check([](const std::string& s) -> std::string {
        if (s == "scott" || s == "silverman") return "";
        try {
          std::size_t used = 0;
          const double h = std::stod(s, &used);
          if (used == s.size() && h > 0 && std::isfinite(h)) return "";
        } catch (...) {
        }
        return "expected scott, silverman or a bandwidth > 0 in metres, got '" + s + "'";
      })
      ->capture_default_str();
  app.add_option("--tolerance", a.tolerance, "EM stops when the mean log-likelihood gains less")
      ->check(number_at_least_zero(false))
      ->capture_default_str();
  app.add_option("--max-iterations", a.max_iterations, "EM iteration cap")
      ->check(integer_at_least(1))
      ->capture_default_str();
  app.add_option("--covariance-floor", a.covariance_floor, "smallest covariance eigenvalue, m^2 (> 0)")
      ->check(number_at_least_zero(true))
      ->capture_default_str();
  app.add_flag("--quiet", a.quiet, "no progress output");
  CLI11_PARSE(app, argc, argv);
  if (a.kmax > a.samples) {
    std::fprintf(stderr, "learn_proxy: --kmax %d is larger than --samples %lld\n", a.kmax, a.samples);
    return 2;
  }
  try {
    if (a.robot == "talos") return learn(robots::talos(), a);
    return learn(robots::hrp2(), a);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "learn_proxy: %s\n", e.what());
    return 1;
  }
}

// fit_gmm: one EM fit on the CoM cloud of one end-effector read from a learn_proxy samples.csv, timed;
// prints a JSON line (for benchmarks/compare_sklearn.py).
//
//   build/examples/fit_gmm --csv DIR/samples.csv --ee rf --components 7 [--seed 1] [--restarts 1]
//       [--tolerance 1e-6] [--max-iterations 1000] [--covariance-floor 1e-6] [--repeat 3] [--out gmm.json]
//
// The EM seed is the one learn_proxy uses for K components (em_seed_for(seed, K), density/kl.hpp), so
// with learn_proxy's defaults the fit is the one learn_proxy scored for that K.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "proxima/density/em.hpp"
#include "proxima/density/io.hpp"
#include "proxima/density/kl.hpp"

using namespace proxima;

namespace {

/// Columns <ee>_x, <ee>_y, <ee>_z of a learn_proxy samples.csv, as a 3 x N matrix.
Mat3X<double> read_cloud(const std::string& path, const std::string& ee) {
  std::ifstream f(path);
  PROXIMA_CHECK(f.good(), IoError, "fit_gmm: cannot open '" << path << "'");
  std::string line;
  PROXIMA_CHECK(bool(std::getline(f, line)), ParseError, path << ": empty file");
  std::vector<std::string> header;
  {
    std::istringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) header.push_back(cell);
  }
  int col[3] = {-1, -1, -1};
  const char* axes[3] = {"_x", "_y", "_z"};
  for (int i = 0; i < 3; ++i) {
    const auto it = std::find(header.begin(), header.end(), ee + axes[i]);
    PROXIMA_CHECK(it != header.end(), ParseError,
                  path << ": no column '" << ee << axes[i] << "' in the header");
    col[i] = int(it - header.begin());
  }
  std::vector<double> values;
  std::size_t row = 1;
  while (std::getline(f, line)) {
    ++row;
    std::istringstream ls(line);
    std::string cell;
    int c = 0;
    double v[3] = {0, 0, 0};
    int found = 0;
    while (std::getline(ls, cell, ',')) {
      for (int i = 0; i < 3; ++i)
        if (c == col[i]) {
          std::size_t used = 0;
          try {
            v[i] = std::stod(cell, &used);
          } catch (...) {
            used = 0;
          }
          PROXIMA_CHECK(used > 0 && used == cell.size() && std::isfinite(v[i]), ParseError,
                        path << ": row " << row << ", column '" << header[std::size_t(c)]
                             << "': not a finite number ('" << cell << "')");
          ++found;
        }
      ++c;
    }
    PROXIMA_CHECK(found == 3, ParseError,
                  path << ": row " << row << " has " << c << " columns, expected " << header.size());
    values.insert(values.end(), v, v + 3);
  }
  return Eigen::Map<const Mat3X<double>>(values.data(), 3, Index(values.size() / 3));
}

}  // namespace

int main(int argc, char** argv) {
  std::string csv, ee = "rf", out;
  int K = 7, restarts = 1, max_iterations = 1000, repeat = 3;
  std::uint64_t seed = 1;
  double tolerance = 1e-6, floor = 1e-6;
  CLI::App app{"fit_gmm: one timed EM fit on a learn_proxy samples.csv"};
  app.add_option("--csv", csv, "samples.csv written by learn_proxy")->required();
  app.add_option("--ee", ee, "end-effector: rf, lf, rh or lh")
      ->check(CLI::IsMember({"rf", "lf", "rh", "lh"}));
  app.add_option("--components", K, "K")->check(CLI::Range(1, 1000000));
  app.add_option("--seed", seed, "learn_proxy's seed (the EM seed is derived from it and K)");
  app.add_option("--restarts", restarts, "EM initialisations")->check(CLI::Range(1, 1000));
  app.add_option("--tolerance", tolerance, "on the mean log-likelihood")->check(CLI::Range(0.0, 1.0));
  app.add_option("--max-iterations", max_iterations, "EM iteration cap")->check(CLI::Range(1, 100000000));
  app.add_option("--covariance-floor", floor, "smallest covariance eigenvalue, m^2")
      ->check(CLI::Range(1e-300, 1.0));
  app.add_option("--repeat", repeat, "fits timed (the median is printed)")->check(CLI::Range(1, 1000));
  app.add_option("--out", out, "write the GMM as JSON here");
  CLI11_PARSE(app, argc, argv);
  try {
    const Mat3X<double> X = read_cloud(csv, ee);
    EmOptions o;
    o.components = K;
    o.seed = em_seed_for(seed, K);
    o.restarts = restarts;
    o.tolerance = tolerance;
    o.max_iterations = max_iterations;
    o.covariance_floor = floor;
    std::vector<double> times;
    EmResult3d r;
    for (int k = 0; k < repeat; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      r = fit_gmm<double, 3>(X, o);
      times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(times.begin(), times.end());
    if (!out.empty()) {
      GmmFileInfo info;
      info.end_effector = ee;
      info.mean_log_likelihood = r.mean_log_likelihood;
      info.samples = X.cols();
      info.seed = seed;
      write_gmm_json(out, r.model, info);
    }
    std::printf(
        "{\"samples\": %lld, \"components\": %d, \"seconds\": %.9g, \"iterations\": %d, "
        "\"mean_log_likelihood\": %.17g, \"status\": \"%s\"}\n",
        static_cast<long long>(X.cols()), K, times[times.size() / 2], r.iterations, r.mean_log_likelihood,
        to_string(r.status));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fit_gmm: %s\n", e.what());
    return 1;
  }
}

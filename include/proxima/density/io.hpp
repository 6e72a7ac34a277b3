// proxima/density/io.hpp: Gaussian mixtures as JSON files, with their provenance, read and validated.
//
//   {"robot": "talos", "end_effector": "rf", "frame": "right_sole_link", "dim": 3,
//    "weights": [w_1, ..., w_K], "means": [[x, y, z], ...], "covariances": [[[..], [..], [..]], ...],
//    "mean_log_likelihood": L, "samples": N, "seed": s, "log_density_percentiles": [101 values]}
//
// Numbers are written in the shortest form that reads back to the same double (nlohmann-json), so a
// file written, read and written again is byte-identical, and files can be compared exactly. Reading
// (core/json.hpp) validates every field and reports the first problem as a ParseError naming the file
// (or the source name given) and the JSON path ("data/talos/gmm_rf.json: weights[1]: expected a finite
// number > 0, got -0.25"): missing or mistyped fields, dim different from D, a list length different
// from K, a non-finite number, and what GmmModel checks (a weight not > 0, weights not summing to 1
// within 1e-6, a covariance not symmetric within 1e-9 relative or not positive definite). Unknown extra
// fields are ignored. File errors (cannot open, cannot write) are IoError.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "proxima/core/exception.hpp"
#include "proxima/core/file.hpp"
#include "proxima/core/json.hpp"
#include "proxima/density/gmm.hpp"

namespace proxima {

/// Where a mixture comes from.
struct GmmFileInfo {
  std::string robot;         ///< "talos", "hrp2", ...
  std::string end_effector;  ///< "rf", "lf", "rh", "lh" (or empty for other data)
  std::string frame;         ///< the frame the data is expressed in (URDF link name)
  double mean_log_likelihood = std::numeric_limits<double>::quiet_NaN();  ///< on the training data
  std::int64_t samples = 0;                                               ///< training samples
  std::uint64_t seed = 0;  ///< seed of the sampler and of the fit
  /// log p at the 0th, 1st, ..., 100th percentiles of the training samples (101 values,
  /// non-decreasing; empty if not computed): where a CoM's log-density ranks among the samples'
  /// (log_density_percentile()).
  std::vector<double> log_density_percentiles;
};

/// The percentile (0 to 100) of log-density v among the training samples, interpolated linearly between
/// the stored percentiles (0 below the smallest, 100 above the largest); NaN if none are stored.
inline double log_density_percentile(const GmmFileInfo& info, double v) {
  const auto& P = info.log_density_percentiles;
  if (P.size() < 2) return std::numeric_limits<double>::quiet_NaN();
  if (!(v > P.front())) return 0;
  if (v >= P.back()) return 100;
  const double step = 100.0 / double(P.size() - 1);
  for (std::size_t i = 1; i < P.size(); ++i)
    if (v < P[i])
      return step * (double(i - 1) + (P[i] > P[i - 1] ? (v - P[i - 1]) / (P[i] - P[i - 1]) : 0.0));
  return 100;
}

/// The log-density at percentile q (0 to 100) of the training samples, interpolated linearly between the
/// stored percentiles (the inverse of log_density_percentile); NaN if none are stored or q is outside
/// [0, 100].
inline double log_density_at_percentile(const GmmFileInfo& info, double q) {
  const auto& P = info.log_density_percentiles;
  if (P.size() < 2 || !(q >= 0 && q <= 100)) return std::numeric_limits<double>::quiet_NaN();
  const double pos = q / 100.0 * double(P.size() - 1);
  const std::size_t lo = std::min(std::size_t(pos), P.size() - 2);
  return P[lo] + (pos - double(lo)) * (P[lo + 1] - P[lo]);
}

/// The 101 percentiles of log-densities (any order): value i is the i-th percentile (linear
/// interpolation between order statistics).
inline std::vector<double> percentiles_of(std::vector<double> values) {
  PROXIMA_CHECK(!values.empty(), ValueError, "percentiles_of: no values");
  std::sort(values.begin(), values.end());
  std::vector<double> out(101);
  const double last = double(values.size() - 1);
  for (int i = 0; i <= 100; ++i) {
    const double pos = last * i / 100.0;
    const std::size_t lo = std::size_t(pos);
    const std::size_t hi = std::min(lo + 1, values.size() - 1);
    out[std::size_t(i)] = values[lo] + (pos - double(lo)) * (values[hi] - values[lo]);
  }
  return out;
}

template <int D = 3>
struct GmmFile {
  GmmModel<double, D> model;
  GmmFileInfo info;
};

/// The JSON text of a mixture and its provenance (2-space indentation, trailing newline).
template <int D>
std::string gmm_to_json(const GmmModel<double, D>& model, const GmmFileInfo& info) {
  PROXIMA_CHECK(model.num_components() >= 1, ValueError, "gmm_to_json: the mixture has no components");
  nlohmann::ordered_json j;
  j["robot"] = info.robot;
  j["end_effector"] = info.end_effector;
  j["frame"] = info.frame;
  j["dim"] = D;
  using J = nlohmann::ordered_json;
  J w = J::array(), m = J::array(), c = J::array();
  for (const auto& comp : model.components()) {
    w.push_back(comp.weight);
    m.push_back(json_array<J>(comp.mean));
    c.push_back(json_rows<J>(comp.covariance));
  }
  j["weights"] = w;
  j["means"] = m;
  j["covariances"] = c;
  if (std::isfinite(info.mean_log_likelihood))
    j["mean_log_likelihood"] = info.mean_log_likelihood;
  else
    j["mean_log_likelihood"] = nullptr;
  j["samples"] = info.samples;
  j["seed"] = info.seed;
  if (!info.log_density_percentiles.empty()) j["log_density_percentiles"] = info.log_density_percentiles;
  return j.dump(2) + "\n";
}

/// Writes gmm_to_json(model, info) to `path`; IoError if the file cannot be written.
template <int D>
void write_gmm_json(const std::string& path, const GmmModel<double, D>& model, const GmmFileInfo& info) {
  const std::string text = gmm_to_json(model, info);
  std::ofstream f(path, std::ios::binary);
  PROXIMA_CHECK(f.good(), IoError, "write_gmm_json: cannot open '" << path << "' for writing");
  f << text;
  f.close();
  PROXIMA_CHECK(!f.fail(), IoError, "write_gmm_json: writing '" << path << "' failed");
}

/// The mixture of a file's "dim", "weights", "means" and "covariances": the reader checks the shapes,
/// GmmModel the values (its FieldError is reported at the JSON path).
template <int D>
void from_json(const JsonCursor& c, GmmModel<double, D>& model) {
  const JsonCursor dim = c["dim"];
  if (dim.integer() != D)
    dim.fail("expected " + std::to_string(D) + ", got " + std::to_string(dim.integer()));
  const auto weights = c["weights"].get<std::vector<double>>();
  if (weights.empty()) c.fail("weights", "expected at least one component, got none");
  auto list = [&](const char* key) {  // an array of one entry per component
    const JsonCursor l = c[key];
    if (l.array_size() != weights.size())
      l.fail("expected " + std::to_string(weights.size()) + " entries (one per weight), got " +
             std::to_string(l.array_size()));
    return l;
  };
  const auto means = list("means").template get<std::vector<Eigen::Matrix<double, D, 1>>>();
  const JsonCursor jc = list("covariances");
  std::vector<Eigen::Matrix<double, D, D>> covariances;
  for (std::size_t k = 0; k < weights.size(); ++k) covariances.push_back(matrix_from_json<D, D>(jc.at(k)));
  c.check([&] { model = GmmModel<double, D>(weights, means, covariances); });
}

namespace detail {

/// The provenance fields "robot", "end_effector" and "frame" (GMM, box and hull files).
inline void read_source_fields(const JsonCursor& c, GmmFileInfo& info) {
  info.robot = c["robot"].string();
  info.end_effector = c["end_effector"].string();
  info.frame = c["frame"].string();
}

/// The provenance fields "samples" and "seed" (GMM, box and hull files).
inline void read_sample_fields(const JsonCursor& c, GmmFileInfo& info) {
  const JsonCursor n = c["samples"], seed = c["seed"];
  if (!n.json().is_number_integer() || n.json().get<std::int64_t>() < 0)
    n.fail("expected an integer >= 0, got " + n.json().dump());
  info.samples = n.json().get<std::int64_t>();
  if (!seed.json().is_number_unsigned() &&
      !(seed.json().is_number_integer() && seed.json().get<std::int64_t>() >= 0))
    seed.fail("expected an integer >= 0, got " + seed.json().dump());
  info.seed = seed.json().get<std::uint64_t>();
}

}  // namespace detail

/// A file's provenance fields.
inline void from_json(const JsonCursor& c, GmmFileInfo& info) {
  detail::read_source_fields(c, info);
  const JsonCursor mll = c["mean_log_likelihood"];
  info.mean_log_likelihood = mll.json().is_null() ? std::numeric_limits<double>::quiet_NaN() : mll.number();
  detail::read_sample_fields(c, info);
  info.log_density_percentiles.clear();
  if (auto p = c.find("log_density_percentiles")) {
    info.log_density_percentiles = p->get<std::vector<double>>();
    if (info.log_density_percentiles.size() != 101) p->fail("expected 101 numbers (percentiles 0 to 100)");
    for (std::size_t i = 1; i < 101; ++i)
      if (info.log_density_percentiles[i] < info.log_density_percentiles[i - 1])
        p->at(i).fail("the percentiles decrease");
  }
}

template <int D>
void from_json(const JsonCursor& c, GmmFile<D>& file) {
  c.object();
  from_json(c, file.info);
  from_json(c, file.model);
}

/// Parses and validates a mixture from JSON text; `source` names it in the error messages (the path).
template <int D = 3>
GmmFile<D> parse_gmm_json(const std::string& text, const std::string& source = "<string>") {
  const Json doc = JsonCursor::parse(text, source);
  return JsonCursor(doc, source).get<GmmFile<D>>();
}

/// Reads and validates a mixture file; IoError if it cannot be read, ParseError naming the file and
/// the field if it is invalid.
template <int D = 3>
GmmFile<D> read_gmm_json(const std::string& path) {
  const auto text = read_file(path);
  PROXIMA_CHECK(text, IoError, "read_gmm_json: cannot open '" << path << "'");
  return parse_gmm_json<D>(*text, path);
}

}  // namespace proxima

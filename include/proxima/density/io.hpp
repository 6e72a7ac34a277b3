// proxima/density/io.hpp: Gaussian mixtures as JSON files, with their provenance, read and validated.
//
//   {"robot": "talos", "end_effector": "rf", "frame": "right_sole_link", "dim": 3,
//    "weights": [w_1, ..., w_K], "means": [[x, y, z], ...], "covariances": [[[..], [..], [..]], ...],
//    "mean_log_likelihood": L, "samples": N, "seed": s}
//
// Numbers are written in the shortest form that reads back to the same double (nlohmann-json), so a
// file written, read and written again is byte-identical, and files can be compared exactly. Reading
// validates every field and reports the first problem as a ParseError naming the file (or the source
// name given) and the field: missing or mistyped fields, dim different from D, a list length different
// from K, a weight not > 0, weights not summing to 1 (within 1e-6), a non-finite number, a covariance
// not symmetric (within 1e-9 relative) or not positive definite. Unknown extra fields are ignored.
// File errors (cannot open, cannot write) are IoError.
#pragma once

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "proxima/core/exception.hpp"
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
};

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
  nlohmann::ordered_json w = nlohmann::ordered_json::array(), m = nlohmann::ordered_json::array(),
                         c = nlohmann::ordered_json::array();
  for (const auto& comp : model.components()) {
    w.push_back(comp.weight);
    nlohmann::ordered_json mu = nlohmann::ordered_json::array();
    for (int i = 0; i < D; ++i) mu.push_back(comp.mean(i));
    m.push_back(mu);
    nlohmann::ordered_json cov = nlohmann::ordered_json::array();
    for (int i = 0; i < D; ++i) {
      nlohmann::ordered_json row = nlohmann::ordered_json::array();
      for (int k = 0; k < D; ++k) row.push_back(comp.covariance(i, k));
      cov.push_back(row);
    }
    c.push_back(cov);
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

namespace detail {

inline const char* json_type_name(const nlohmann::json& v) {
  return v.type_name();
}

inline const nlohmann::json& json_field(const nlohmann::json& j, const char* name, const std::string& src) {
  PROXIMA_CHECK(j.contains(name), ParseError, src << ": missing field '" << name << "'");
  return j.at(name);
}

inline double json_number(const nlohmann::json& v, const std::string& field, const std::string& src) {
  PROXIMA_CHECK(v.is_number(), ParseError,
                src << ": field '" << field << "': expected a number, got " << json_type_name(v));
  const double x = v.get<double>();
  PROXIMA_CHECK(std::isfinite(x), ParseError, src << ": field '" << field << "': " << x << " is not finite");
  return x;
}

inline const nlohmann::json& json_array(const nlohmann::json& v, const std::string& field,
                                        const std::string& src, std::size_t expected_size = std::size_t(-1)) {
  PROXIMA_CHECK(v.is_array(), ParseError,
                src << ": field '" << field << "': expected an array, got " << json_type_name(v));
  if (expected_size != std::size_t(-1))
    PROXIMA_CHECK(
        v.size() == expected_size, ParseError,
        src << ": field '" << field << "' has " << v.size() << " entries, expected " << expected_size);
  return v;
}

inline std::string json_string(const nlohmann::json& j, const char* name, const std::string& src) {
  const auto& v = json_field(j, name, src);
  PROXIMA_CHECK(v.is_string(), ParseError,
                src << ": field '" << name << "': expected a string, got " << json_type_name(v));
  return v.get<std::string>();
}

}  // namespace detail

/// Parses and validates a mixture from JSON text; `source` names it in the error messages (the path).
template <int D = 3>
GmmFile<D> parse_gmm_json(const std::string& text, const std::string& source = "<string>") {
  using detail::json_array;
  using detail::json_field;
  using detail::json_number;
  const std::string& src = source;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    PROXIMA_THROW(ParseError, src << ": invalid JSON: " << e.what());
  }
  PROXIMA_CHECK(j.is_object(), ParseError, src << ": expected a JSON object, got " << j.type_name());
  GmmFile<D> out;
  out.info.robot = detail::json_string(j, "robot", src);
  out.info.end_effector = detail::json_string(j, "end_effector", src);
  out.info.frame = detail::json_string(j, "frame", src);
  {
    const auto& v = json_field(j, "dim", src);
    PROXIMA_CHECK(v.is_number_integer(), ParseError,
                  src << ": field 'dim': expected an integer, got " << detail::json_type_name(v));
    PROXIMA_CHECK(v.get<std::int64_t>() == D, ParseError,
                  src << ": field 'dim' = " << v.get<std::int64_t>() << ", expected " << D);
  }
  const auto& jw = json_array(json_field(j, "weights", src), "weights", src);
  const std::size_t K = jw.size();
  PROXIMA_CHECK(K >= 1, ParseError, src << ": field 'weights' is empty, expected at least one component");
  std::vector<double> weights(K);
  double sum = 0.0;
  for (std::size_t k = 0; k < K; ++k) {
    const std::string f = "weights[" + std::to_string(k) + "]";
    weights[k] = json_number(jw[k], f, src);
    PROXIMA_CHECK(weights[k] > 0.0, ParseError,
                  src << ": field '" << f << "' = " << weights[k] << ", expected > 0");
    sum += weights[k];
  }
  PROXIMA_CHECK(std::abs(sum - 1.0) <= 1e-6, ParseError,
                src << ": field 'weights': the weights sum to " << sum << ", expected 1 (within 1e-6)");
  const auto& jm = json_array(json_field(j, "means", src), "means", src, K);
  std::vector<Eigen::Matrix<double, D, 1>> means(K);
  for (std::size_t k = 0; k < K; ++k) {
    const std::string f = "means[" + std::to_string(k) + "]";
    const auto& row = json_array(jm[k], f, src, D);
    for (int i = 0; i < D; ++i)
      means[k](i) = json_number(row[std::size_t(i)], f + "[" + std::to_string(i) + "]", src);
  }
  const auto& jc = json_array(json_field(j, "covariances", src), "covariances", src, K);
  std::vector<Eigen::Matrix<double, D, D>> covs(K);
  for (std::size_t k = 0; k < K; ++k) {
    const std::string f = "covariances[" + std::to_string(k) + "]";
    const auto& mat = json_array(jc[k], f, src, D);
    double scale = 0.0;
    for (int i = 0; i < D; ++i) {
      const std::string fi = f + "[" + std::to_string(i) + "]";
      const auto& row = json_array(mat[std::size_t(i)], fi, src, D);
      for (int c = 0; c < D; ++c) {
        covs[k](i, c) = json_number(row[std::size_t(c)], fi + "[" + std::to_string(c) + "]", src);
        scale = std::max(scale, std::abs(covs[k](i, c)));
      }
    }
    for (int i = 0; i < D; ++i)
      for (int c = i + 1; c < D; ++c)
        PROXIMA_CHECK(std::abs(covs[k](i, c) - covs[k](c, i)) <= 1e-9 * scale, ParseError,
                      src << ": field '" << f << "' is not symmetric: [" << i << "][" << c
                          << "] = " << covs[k](i, c) << ", [" << c << "][" << i << "] = " << covs[k](c, i));
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, D, D>> es(covs[k], Eigen::EigenvaluesOnly);
    Eigen::LLT<Eigen::Matrix<double, D, D>> llt(covs[k]);
    PROXIMA_CHECK(llt.info() == Eigen::Success && es.eigenvalues().minCoeff() > 0.0, ParseError,
                  src << ": field '" << f << "' is not positive definite (smallest eigenvalue "
                      << es.eigenvalues().minCoeff() << ")");
  }
  {
    const auto& v = json_field(j, "mean_log_likelihood", src);
    if (v.is_null())
      out.info.mean_log_likelihood = std::numeric_limits<double>::quiet_NaN();
    else
      out.info.mean_log_likelihood = json_number(v, "mean_log_likelihood", src);
  }
  {
    const auto& v = json_field(j, "samples", src);
    PROXIMA_CHECK(v.is_number_integer() && v.get<std::int64_t>() >= 0, ParseError,
                  src << ": field 'samples': expected an integer >= 0, got " << v.dump());
    out.info.samples = v.get<std::int64_t>();
  }
  {
    const auto& v = json_field(j, "seed", src);
    PROXIMA_CHECK(v.is_number_unsigned() || (v.is_number_integer() && v.get<std::int64_t>() >= 0), ParseError,
                  src << ": field 'seed': expected an integer >= 0, got " << v.dump());
    out.info.seed = v.get<std::uint64_t>();
  }
  try {
    out.model = GmmModel<double, D>(weights, means, covs);
  } catch (const Error& e) {  // validated above; this only reports what the model checks beyond
    PROXIMA_THROW(ParseError, src << ": " << e.what());
  }
  return out;
}

/// Reads and validates a mixture file; IoError if it cannot be read, ParseError naming the file and
/// the field if it is invalid.
template <int D = 3>
GmmFile<D> read_gmm_json(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  PROXIMA_CHECK(f.good(), IoError, "read_gmm_json: cannot open '" << path << "'");
  std::ostringstream ss;
  ss << f.rdbuf();
  return parse_gmm_json<D>(ss.str(), path);
}

}  // namespace proxima

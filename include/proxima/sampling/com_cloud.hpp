// proxima/sampling/com_cloud.hpp: the accepted configurations of a sampling run and the CoM clouds
// they give in the end-effector frames, with the provenance (robot, seed) and the counts.
//
// For accepted sample n: joints.col(n) = q_a (the actuated joints, model order) and, for each
// end-effector i in (RF, LF, RH, LH), com[i].col(n) = c_i(q) = R_i^T (c(q) - p_i), in metres.
// write_samples_csv writes one row per sample: the joint names as header, then rf_x, rf_y, rf_z, lf_x, ...
// lh_z; numbers in the shortest form that reads back to the same double.
#pragma once

#include <array>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <string>
#include <system_error>
#include <vector>

#include "proxima/core/exception.hpp"
#include "proxima/core/fwd.hpp"
#include "proxima/core/status.hpp"
#include "proxima/robots/end_effectors.hpp"

namespace proxima {

template <class S>
struct ComSamples {
  std::string robot;
  std::uint64_t seed = 0;
  std::vector<std::string> joint_names;                   ///< actuated joints, model order (URDF names)
  std::array<std::string, kNumEndEffectors> frame_names;  ///< URDF frame of RF, LF, RH, LH
  MatX<S> joints;                                         ///< nj x N, the accepted configurations q_a
  std::array<Mat3X<S>, kNumEndEffectors> com;             ///< per end-effector (EndEffector order), 3 x N
  Index candidates = 0;  ///< candidates up to and including the N-th accepted one (defines the rate)
  Index evaluated = 0;   ///< candidates the threads evaluated (>= candidates: the last blocks overrun)
  int threads = 1;
  double seconds = 0.0;                              ///< wall-clock time of the run
  SolveStatus status = SolveStatus::InvalidProblem;  ///< Converged: N samples; IterationLimit: fewer
                                                     ///< (max_candidates reached)

  Index size() const { return joints.cols(); }
  /// Accepted / candidates (the fraction of uniform configurations free of self-collision).
  double acceptance_rate() const { return candidates > 0 ? double(size()) / double(candidates) : 0.0; }
  const Mat3X<S>& cloud(EndEffector e) const { return com[std::size_t(index(e))]; }
};

namespace detail {

inline void append_double(std::string& out, double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), x);
  out.append(buf, r.ptr);
}

}  // namespace detail

/// The CSV text of a sample set (see the header comment).
template <class S>
std::string samples_csv(const ComSamples<S>& s) {
  std::string out;
  out.reserve(std::size_t(s.size()) * std::size_t(s.joints.rows() + 3 * kNumEndEffectors) * 20 + 1024);
  for (const auto& n : s.joint_names) {
    out += n;
    out += ',';
  }
  const char* axes[3] = {"_x", "_y", "_z"};
  for (EndEffector e : ee::all)
    for (int i = 0; i < 3; ++i) {
      out += to_string(e);
      out += axes[i];
      out += (e == EndEffector::LH && i == 2) ? '\n' : ',';
    }
  for (Index n = 0; n < s.size(); ++n) {
    for (Index j = 0; j < s.joints.rows(); ++j) {
      detail::append_double(out, double(s.joints(j, n)));
      out += ',';
    }
    for (int e = 0; e < kNumEndEffectors; ++e)
      for (int i = 0; i < 3; ++i) {
        detail::append_double(out, double(s.com[std::size_t(e)](i, n)));
        out += (e == kNumEndEffectors - 1 && i == 2) ? '\n' : ',';
      }
  }
  return out;
}

/// Writes samples_csv(s) to `path`; IoError if it cannot be written.
template <class S>
void write_samples_csv(const std::string& path, const ComSamples<S>& s) {
  const std::string text = samples_csv(s);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  PROXIMA_CHECK(f != nullptr, IoError, "write_samples_csv: cannot open '" << path << "' for writing");
  const std::size_t written = std::fwrite(text.data(), 1, text.size(), f);
  const int closed = std::fclose(f);
  PROXIMA_CHECK(written == text.size() && closed == 0, IoError,
                "write_samples_csv: writing '" << path << "' failed");
}

}  // namespace proxima

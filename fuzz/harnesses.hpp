// fuzz/harnesses.hpp: what each fuzz target does with one input (docs/reliability.md#fuzzing).
//
// A reader of outside data must answer any input with a value or with one of proxima's exceptions
// (proxima::Error: ParseError, ValueError, ... naming the source and the field); anything else (another
// exception type, a crash, a sanitizer report, a hang) is a bug. Each harness also checks what an
// accepted input promises:
//   gmm_json       parse_gmm_json<3>: the mixture evaluates to a finite log-density and gradient at
//                  its first mean (weights > 0, covariances positive definite, all finite);
//   proxy_json     parse_box_json, then parse_hull_json, of the same text: an accepted box holds its
//                  centre; an accepted hull has finite normals and offsets;
//   scenario_json  scenario_from_json, then the contact sequence (to_contact_sequence, with the
//                  robot's geometry for hrp2 and talos, the file's otherwise): phases of positive,
//                  finite duration; and writing the scenario and reading it back gives it again;
//   urdf           urdf2hpp's parse_urdf and parse_srdf (examples/urdf2hpp/urdf.hpp) of the same text.
// Each returns 0 (libFuzzer's convention) and aborts, with a message on stderr, on a broken promise or
// an exception that is not a proxima::Error.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "proxima/contact/sequence.hpp"
#include "proxima/core/exception.hpp"
#include "proxima/density/gmm.hpp"
#include "proxima/density/io.hpp"
#include "proxima/density/proxy_io.hpp"
#include "proxima/robots/hrp2.hpp"
#include "proxima/robots/talos.hpp"
#include "proxima/scenarios/scenario.hpp"
#include "proxima/scenarios/scenario_io.hpp"

namespace proxima {
namespace fuzz {

inline std::string text_of(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

[[noreturn]] inline void broken(const char* target, const std::string& what) {
  std::fprintf(stderr, "fuzz %s: %s\n", target, what.c_str());
  std::fflush(stderr);
  std::abort();
}

/// Runs f; a proxima::Error is an accepted answer to bad input, any other exception a bug.
template <class F>
int guarded(const char* target, F&& f) {
  try {
    f();
  } catch (const Error&) {
  } catch (const std::exception& e) {
    broken(target, std::string("an exception that is not a proxima::Error: ") + e.what());
  }
  return 0;
}

inline int gmm_json(const std::uint8_t* data, std::size_t size) {
  return guarded("gmm_json", [&] {
    const GmmFile<3> file = parse_gmm_json<3>(text_of(data, size), "fuzz.json");
    const GmmModel<double, 3>& m = file.model;
    if (m.num_components() < 1) broken("gmm_json", "an accepted mixture with no component");
    GmmData<double, 3> d(m);
    const Eigen::Vector3d x = m.means().front();
    const double lp = log_pdf(m, d, x);
    if (!std::isfinite(lp))
      broken("gmm_json", "log p at the first mean is not finite: " + std::to_string(lp));
    Eigen::Vector3d g, gh;
    Eigen::Matrix3d h;
    const double lp1 = log_pdf_gradient(m, d, x, g);
    const double lp2 = log_pdf_hessian(m, d, x, gh, h);
    const double tol = 1e-9 * std::max(1.0, std::abs(lp));
    if (!(std::abs(lp1 - lp) <= tol && std::abs(lp2 - lp) <= tol))
      broken("gmm_json", "log p differs between the orders of evaluation");
    if (!g.allFinite() || !h.allFinite())
      broken("gmm_json", "the gradient or Hessian at the first mean is not finite");
  });
}

inline int proxy_json(const std::uint8_t* data, std::size_t size) {
  const std::string text = text_of(data, size);
  guarded("proxy_json", [&] {
    const BoxFile f = parse_box_json(text, "fuzz_box.json");
    const Eigen::Vector3d centre = 0.5 * f.model.lower + 0.5 * f.model.upper;
    if (!f.model.contains(centre)) broken("proxy_json", "an accepted box does not hold its centre");
  });
  return guarded("proxy_json", [&] {
    const HullFile f = parse_hull_json(text, "fuzz_hull.json");
    if (!f.model.A.allFinite() || !f.model.b.allFinite())
      broken("proxy_json", "an accepted hull has non-finite normals or offsets");
  });
}

inline int scenario_json(const std::uint8_t* data, std::size_t size) {
  return guarded("scenario_json", [&] {
    const Scenario s = scenario_from_json(text_of(data, size), "fuzz.json");
    // what the writer makes of an accepted scenario, the reader takes back as it was
    const Scenario again = scenario_from_json(scenario_to_json(s), "fuzz.json (written back)");
    if (!(again == s))
      broken("scenario_json", "the scenario written and read back differs:\n" + scenario_to_json(s));
    const ContactSequence seq = s.robot == "hrp2" ? to_contact_sequence(s, robots::hrp2_contact_geometry())
                                : s.robot == "talos"
                                    ? to_contact_sequence(s, robots::talos_contact_geometry())
                                    : to_contact_sequence(s);
    if (seq.size() < 1) broken("scenario_json", "an accepted sequence with no phase");
    for (const Phase& ph : seq.phases())
      if (!(std::isfinite(ph.duration) && ph.duration > 0))
        broken("scenario_json", "an accepted phase of duration " + std::to_string(ph.duration));
  });
}

}  // namespace fuzz
}  // namespace proxima

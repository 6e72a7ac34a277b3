// fuzz/urdf_harness.hpp: the URDF target (fuzz/harnesses.hpp says what the targets check): urdf2hpp's
// parse_urdf and parse_srdf (examples/urdf2hpp/urdf.hpp, over urdfdom and tinyxml2) of the same text.
// An accepted URDF has a root and as many links and joints as the file.
#pragma once

#include "fuzz/harnesses.hpp"
#include "urdf2hpp/urdf.hpp"

namespace proxima {
namespace fuzz {

inline int urdf(const std::uint8_t* data, std::size_t size) {
  const std::string text = text_of(data, size);
  guarded("urdf", [&] {
    const urdf2hpp::Urdf u = urdf2hpp::parse_urdf(text, "fuzz.urdf");
    if (u.root.empty()) broken("urdf", "an accepted URDF without a root link");
    if (u.links.size() != u.model->links_.size() || u.joints.size() != u.model->joints_.size())
      broken("urdf", "an accepted URDF whose links or joints were not all read");
  });
  return guarded("urdf", [&] { (void)urdf2hpp::parse_srdf(text, "fuzz.srdf", "half_sitting"); });
}

}  // namespace fuzz
}  // namespace proxima

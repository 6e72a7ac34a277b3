// examples/urdf2hpp/text.hpp: reading a description file's text and checking it before an XML parser
// sees it (urdf2hpp's URDF and SRDF readers, urdf2hpp/urdf.hpp).
#pragma once

#include <cstddef>
#include <string>
#include <utility>

#include "proxima/core/exception.hpp"
#include "proxima/core/file.hpp"

namespace urdf2hpp {

using proxima::IoError;
using proxima::ParseError;

/// A file's whole text; IoError naming it (and `what` it is: "URDF", "SRDF") when it cannot be read.
inline std::string read_file_text(const std::string& file, const char* what) {
  auto text = proxima::read_file(file);
  PROXIMA_CHECK(text, IoError, "cannot read " << what << " '" << file << "': cannot open the file");
  return std::move(*text);
}

/// ParseError naming `what` ("URDF"), the file and the byte unless `text` is valid UTF-8. urdfdom's XML
/// parser (TinyXML 2.6) trusts a multi-byte sequence's lead byte and reads past the end of the text when
/// the sequence is cut short (an AddressSanitizer report found by the fuzz target urdf).
inline void check_utf8(const std::string& text, const char* what, const std::string& file) {
  const auto* p = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned char c = p[i];
    const std::size_t len = c < 0x80           ? 1
                            : (c >> 5) == 0x6  ? 2
                            : (c >> 4) == 0xE  ? 3
                            : (c >> 3) == 0x1E ? 4
                                               : 0;
    bool ok = len > 0 && i + len <= n;
    for (std::size_t k = 1; ok && k < len; ++k) ok = (p[i + k] & 0xC0) == 0x80;
    PROXIMA_CHECK(ok, ParseError,
                  "cannot read " << what << " '" << file << "': byte " << i << " is not valid UTF-8");
    i += len;
  }
}

}  // namespace urdf2hpp

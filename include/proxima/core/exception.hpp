// proxima/core/exception.hpp: the error hierarchy and the one checking macro.
//
// Broken contracts at API boundaries (sizes, values, files) throw a proxima::Error subclass whose
// what() says where (header and line), what was expected and what was received:
//
//   PROXIMA_CHECK(q.size() == model.nq, DimensionError,
//                 "forward_kinematics: q has size " << q.size() << ", expected model.nq = " << model.nq);
//   what(): "proxima::DimensionError at kinematics/tree.hpp:142: forward_kinematics: q has size 30, ..."
//
// Numerical results (non-convergence, a singular KKT matrix) are reported as a status, never thrown.
#pragma once

#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>

namespace proxima {

/// Base of every exception thrown by proxima.
struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};
/// An argument has the wrong size.
struct DimensionError : Error {
  using Error::Error;
};
/// An argument has a wrong value (out of range, not finite, inconsistent with others).
struct ValueError : Error {
  using Error::Error;
};
/// A file or string could not be parsed or validated; the message names the file and the field.
struct ParseError : Error {
  using Error::Error;
};
/// A file could not be opened, read or written.
struct IoError : Error {
  using Error::Error;
};

namespace detail {

/// Shortens __FILE__ to the part after ".../include/proxima/" (or the last two components).
inline const char* short_file(const char* file) {
  const char* key = "include/proxima/";
  if (const char* p = std::strstr(file, key)) return p + std::strlen(key);
  const char* last = nullptr;
  const char* before = nullptr;
  for (const char* p = file; *p; ++p) {
    if (*p == '/') {
      before = last;
      last = p;
    }
  }
  return before ? before + 1 : file;
}

inline std::string format_error(const char* type, const char* file, int line, const std::string& msg) {
  std::ostringstream os;
  os << "proxima::" << type << " at " << short_file(file) << ':' << line << ": " << msg;
  return os.str();
}

}  // namespace detail
}  // namespace proxima

/// Throws `Type` (a proxima::Error subclass, unqualified) with a streamed message unless `cond` holds.
#define PROXIMA_CHECK(cond, Type, msg)                                                                 \
  do {                                                                                                 \
    if (!(cond)) {                                                                                     \
      std::ostringstream proxima_check_os_;                                                            \
      proxima_check_os_ << msg;                                                                        \
      throw ::proxima::Type(::proxima::detail::format_error(#Type, __FILE__, __LINE__,                \
                                                            proxima_check_os_.str()));                 \
    }                                                                                                  \
  } while (false)

/// Throws `Type` unconditionally, with the same message format as PROXIMA_CHECK.
#define PROXIMA_THROW(Type, msg) PROXIMA_CHECK(false, Type, msg)

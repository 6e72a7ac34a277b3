// proxima/core/exception.hpp: the error hierarchy and the checking macros.
//
// Broken contracts at API boundaries (sizes, values, files) throw a proxima::Error subclass whose
// what() says where (header and line), what was expected and what was received:
//
//   PROXIMA_CHECK(q.size() == model.nq, DimensionError,
//                 "forward_kinematics: q has size " << q.size() << ", expected model.nq = " << model.nq);
//   what(): "proxima::DimensionError at kinematics/tree.hpp:142: forward_kinematics: q has size 30, ..."
//
// message() is the text after the location, for a caller that reports the error in its own context.
// A check of one named value of an input throws FieldError, which keeps the field's name apart from
// the problem, so that a caller who knows where the value came from (a file reader and its JSON path)
// can name it in its own terms:
//
//   PROXIMA_CHECK_FIELD(g.steps >= 1, field_path(field, "steps"), "expected >= 1, got " << g.steps);
//   what(): "proxima::ValueError at scenarios/stairs.hpp:144: stairs.steps: expected >= 1, got 0"
//
// (STYLE.md asks for one macro, PROXIMA_CHECK; PROXIMA_CHECK_FIELD is the same check for a named
// value, which a message string could not keep apart. check_positive is the commonest such check.)
//
// Numerical results (non-convergence, a singular KKT matrix) are reported as a status, never thrown.
#pragma once

#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace proxima {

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

/// Base of every exception thrown by proxima.
class Error : public std::runtime_error {
 public:
  /// what() and message() are `message`.
  explicit Error(const std::string& message) : std::runtime_error(message), message_(message) {}
  /// what() is "proxima::<type> at <file>:<line>: <message>" (what PROXIMA_CHECK throws).
  Error(const char* type, const char* file, int line, const std::string& message)
      : std::runtime_error(detail::format_error(type, file, line, message)), message_(message) {}
  /// The message without the type and location.
  const std::string& message() const noexcept { return message_; }

 private:
  std::string message_;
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

/// `child` inside `parent`: ("stairs", "tread") -> "stairs.tread", ("weights", "[1]") -> "weights[1]";
/// an empty side is left out.
inline std::string field_path(std::string_view parent, std::string_view child) {
  std::string out(parent);
  if (!parent.empty() && !child.empty() && child.front() != '[') out += '.';
  out += child;
  return out;
}

/// A ValueError about one named value of an input. field() names it as the checking code knows it
/// ("stairs.tread", "weights[1]"; empty for the value checked itself, e.g. the string an enum is parsed
/// from), problem() says what is wrong ("expected > 0, got 0"); message() is "<field>: <problem>".
class FieldError : public ValueError {
 public:
  FieldError(const char* file, int line, std::string field, std::string problem)
      : ValueError("ValueError", file, line, field.empty() ? problem : field + ": " + problem),
        field_(std::move(field)),
        problem_(std::move(problem)) {}
  const std::string& field() const noexcept { return field_; }
  const std::string& problem() const noexcept { return problem_; }

 private:
  std::string field_;
  std::string problem_;
};

}  // namespace proxima

/// Throws `Type` (a proxima::Error subclass, unqualified) with a streamed message unless `cond` holds.
#define PROXIMA_CHECK(cond, Type, msg)                                           \
  do {                                                                           \
    if (!(cond)) {                                                               \
      std::ostringstream proxima_check_os_;                                      \
      proxima_check_os_ << msg;                                                  \
      throw ::proxima::Type(#Type, __FILE__, __LINE__, proxima_check_os_.str()); \
    }                                                                            \
  } while (false)

/// Throws `Type` unconditionally, with the same message format as PROXIMA_CHECK.
#define PROXIMA_THROW(Type, msg) PROXIMA_CHECK(false, Type, msg)

/// Throws FieldError naming `field` (a string, string_view or C string) with the streamed problem
/// `msg` unless `cond` holds.
#define PROXIMA_CHECK_FIELD(cond, field, msg)                                                       \
  do {                                                                                              \
    if (!(cond)) {                                                                                  \
      std::ostringstream proxima_check_os_;                                                         \
      proxima_check_os_ << msg;                                                                     \
      throw ::proxima::FieldError(__FILE__, __LINE__, std::string(field), proxima_check_os_.str()); \
    }                                                                                               \
  } while (false)

/// Throws FieldError unconditionally.
#define PROXIMA_THROW_FIELD(field, msg) PROXIMA_CHECK_FIELD(false, field, msg)

namespace proxima {

/// Throws FieldError unless `v` is finite and > 0 (a length, a duration, a mass...).
inline void check_positive(double v, std::string_view field) {
  PROXIMA_CHECK_FIELD(v > 0 && std::isfinite(v), field, "expected > 0, got " << v);
}

}  // namespace proxima

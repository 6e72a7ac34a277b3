// proxima/core/json.hpp: reading JSON documents (nlohmann-json) with the path of every value.
//
// A JsonCursor is a value of a parsed document together with the document's name and the path from
// the root to the value ("phases[3].contacts[1].mu"). Its reads check the JSON type and throw
// ParseError "<document>: <path>: <problem>", e.g.
//   "scenario 'x.json': phases[3].contacts[1].mu: expected a number, got a string"
// Ranges are not checked here: the code that uses a value (a builder, a constructor) checks it once
// and throws FieldError naming the field; JsonCursor::check runs such a check while reading and reports
// its problem at the cursor's path followed by the field:
//   c["swing"].check([&] { check_swing_options(opt, ""); });   // -> "...: swing.lift_fraction: ..."
//
// A type T is read by a free function from_json(const JsonCursor&, T&), found by argument-dependent
// lookup from JsonCursor::get<T>(). This header has those of double, int (|v| <= 1000000, the
// counts proxima reads), std::string, std::vector<T> and fixed-size Eigen vectors, and
// matrix_from_json (an array of rows). Writing needs no path: to_json(Json&, const T&) per type, as
// nlohmann-json defines it, json_array() for vectors and json_rows() for matrices.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "proxima/core/exception.hpp"

namespace proxima {

using Json = nlohmann::json;

class JsonCursor {
 public:
  /// The root of `doc` (which must outlive the cursor); `source` names the document in messages:
  /// a file name, or e.g. "scenario 'x.json'".
  JsonCursor(const Json& doc, std::string source) : json_(&doc), source_(std::move(source)) {}

  /// Parses `text`; ParseError "<source>: invalid JSON: ..." if it is not JSON.
  static Json parse(const std::string& text, const std::string& source) {
    try {
      return Json::parse(text);
    } catch (const Json::exception& e) {  // parse_error, or out_of_range for a number like 1e999
      PROXIMA_THROW(ParseError, source << ": invalid JSON: " << e.what());
    }
  }

  const Json& json() const { return *json_; }
  const std::string& source() const { return source_; }
  const std::string& path() const { return path_; }

  /// Throws ParseError "<source>: <path>: <problem>".
  [[noreturn]] void fail(const std::string& problem) const {
    PROXIMA_THROW(ParseError, source_ << ": " << (path_.empty() ? "" : path_ + ": ") << problem);
  }

  /// Throws ParseError "<source>: <path>.<field>: <problem>" (e.g. for a field that is absent).
  [[noreturn]] void fail(std::string_view field, const std::string& problem) const {
    child(*json_, field_path(path_, field)).fail(problem);
  }

  /// "null", "a boolean", "a number", "a string", "an array" or "an object", for messages.
  static std::string kind(const Json& j) {
    if (j.is_null()) return "null";
    if (j.is_boolean()) return "a boolean";
    if (j.is_number()) return "a number";
    if (j.is_string()) return "a string";
    if (j.is_array()) return "an array";
    return "an object";
  }

  // --- objects ---------------------------------------------------------------------------------
  /// Checks that the value is an object.
  const JsonCursor& object() const {
    if (!json_->is_object()) fail("expected an object, got " + kind(*json_));
    return *this;
  }
  /// Checks that the value is an object whose keys are all in `allowed` (an unknown key is an error,
  /// so that a misspelt optional field is not silently ignored).
  const JsonCursor& object(std::initializer_list<const char*> allowed) const {
    object();
    const std::set<std::string> keys(allowed.begin(), allowed.end());
    for (auto it = json_->begin(); it != json_->end(); ++it)
      if (!keys.count(it.key())) {
        std::string list;
        for (const auto& k : keys) list += (list.empty() ? "" : ", ") + k;
        fail(it.key(), "unknown field (expected one of " + list + ")");
      }
    return *this;
  }
  /// Whether the object has member `key`.
  bool has(const char* key) const { return json_->is_object() && json_->contains(key); }
  /// Member `key`, or nothing if absent.
  std::optional<JsonCursor> find(const char* key) const {
    object();
    const auto it = json_->find(key);
    if (it == json_->end()) return std::nullopt;
    return child(*it, field_path(path_, key));
  }
  /// Member `key`, required.
  JsonCursor operator[](const char* key) const {
    if (auto c = find(key)) return *c;
    fail(key, "missing (required)");
  }

  // --- arrays ----------------------------------------------------------------------------------
  /// Checks that the value is an array and returns its size.
  std::size_t array_size() const {
    if (!json_->is_array()) fail("expected an array, got " + kind(*json_));
    return json_->size();
  }
  /// Checks that the value is an array of `n` entries ("expected an array of <n> <entries>, got ...").
  const JsonCursor& array_of(std::size_t n, const std::string& entries) const {
    if (!json_->is_array() || json_->size() != n)
      fail("expected an array of " + std::to_string(n) + " " + entries + ", got " + kind(*json_) +
           (json_->is_array() ? " of size " + std::to_string(json_->size()) : ""));
    return *this;
  }
  /// Entry i of an array (array_size() > i).
  JsonCursor at(std::size_t i) const { return child((*json_)[i], path_ + "[" + std::to_string(i) + "]"); }

  // --- values ----------------------------------------------------------------------------------
  /// A finite number.
  double number() const {
    if (!json_->is_number()) fail("expected a number, got " + kind(*json_));
    const double v = json_->get<double>();
    if (!std::isfinite(v)) fail("expected a finite number");
    return v;
  }
  /// A (signed) integer.
  std::int64_t integer() const {
    if (!json_->is_number_integer()) fail("expected an integer, got " + kind(*json_));
    return json_->get<std::int64_t>();
  }
  std::string string() const {
    if (!json_->is_string()) fail("expected a string, got " + kind(*json_));
    return json_->get<std::string>();
  }
  /// A string converted by `from_string` (e.g. end_effector_from_string), whose FieldError for an
  /// unknown string is reported here.
  template <class F>
  auto enumeration(F&& from_string) const -> decltype(from_string(std::string())) {
    const std::string s = string();
    decltype(from_string(s)) value{};
    check([&] { value = from_string(s); });
    return value;
  }

  /// The value as a T, by from_json(const JsonCursor&, T&).
  template <class T>
  T get() const {
    T value{};
    from_json(*this, value);
    return value;
  }
  /// Member `key` into `value` if present; `value` keeps its default otherwise.
  template <class T>
  void read(const char* key, T& value) const {
    if (auto c = find(key)) value = c->get<T>();
  }
  template <class T>
  void read(const char* key, std::optional<T>& value) const {
    if (auto c = find(key)) value = c->get<T>();
  }

  /// Runs `f` (which validates what was read, e.g. a builder's check); a FieldError it throws is
  /// reported as ParseError at this path followed by the error's field.
  template <class F>
  void check(F&& f) const {
    try {
      f();
    } catch (const FieldError& e) {
      fail(e.field(), e.problem());
    }
  }

 private:
  JsonCursor child(const Json& j, std::string path) const {
    JsonCursor c(j, source_);
    c.path_ = std::move(path);
    return c;
  }

  const Json* json_;
  std::string source_;
  std::string path_;
};

inline void from_json(const JsonCursor& c, double& v) {
  v = c.number();
}
inline void from_json(const JsonCursor& c, std::string& v) {
  v = c.string();
}
/// An integer in [-1000000, 1000000]: the counts proxima reads (steps, facets...); a larger one is
/// taken for a typo.
inline void from_json(const JsonCursor& c, int& v) {
  const std::int64_t x = c.integer();
  if (x < -1000000 || x > 1000000)
    c.fail("expected an integer in [-1000000, 1000000], got " + std::to_string(x));
  v = int(x);
}
template <class T>
void from_json(const JsonCursor& c, std::vector<T>& v) {
  const std::size_t n = c.array_size();
  v.clear();
  for (std::size_t i = 0; i < n; ++i) v.push_back(c.at(i).template get<T>());
}
/// A fixed-size vector: [x, y, ...].
template <int N>
void from_json(const JsonCursor& c, Eigen::Matrix<double, N, 1>& v) {
  static_assert(N > 0, "fixed-size vectors only");
  c.array_of(N, "numbers");
  for (int i = 0; i < N; ++i) v(i) = c.at(std::size_t(i)).number();
}

/// A fixed-size matrix as an array of R rows of C numbers.
template <int R, int C>
Eigen::Matrix<double, R, C> matrix_from_json(const JsonCursor& c) {
  c.array_of(R, "rows of " + std::to_string(C) + " numbers");
  Eigen::Matrix<double, R, C> m;
  for (int i = 0; i < R; ++i) m.row(i) = c.at(std::size_t(i)).get<Eigen::Matrix<double, C, 1>>().transpose();
  return m;
}

/// A vector as [x, y, ...] (J: nlohmann::json or ordered_json).
template <class J = Json, class Derived>
J json_array(const Eigen::MatrixBase<Derived>& v) {
  static_assert(Derived::ColsAtCompileTime == 1, "a vector; json_rows for a matrix");
  J out = J::array();
  for (Eigen::Index i = 0; i < v.rows(); ++i) out.push_back(double(v(i)));
  return out;
}
/// A list of vectors as an array of arrays.
template <class J = Json, class T>
J json_array(const std::vector<T>& list) {
  J out = J::array();
  for (const auto& x : list) out.push_back(json_array<J>(x));
  return out;
}
/// A matrix as an array of rows.
template <class J = Json, class Derived>
J json_rows(const Eigen::MatrixBase<Derived>& m) {
  J out = J::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) out.push_back(json_array<J>(m.row(i).transpose()));
  return out;
}

}  // namespace proxima

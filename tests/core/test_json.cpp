// Tests of core/json.hpp: reads name the document and the JSON path in their errors; a FieldError of a
// check run through JsonCursor::check is reported at the path followed by its field.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "proxima/core/exception.hpp"
#include "proxima/core/fwd.hpp"
#include "proxima/core/json.hpp"

namespace proxima {
namespace {

const Json kDoc = Json::parse(R"({"a": {"b": [1, 2.5, "x"], "n": 3, "s": "hi"}, "v": [1, 2, 3],
                                  "m": [[1, 2], [3, 4]], "big": 2000000})");

/// The message of the ParseError `f` throws, without its location.
template <class F>
std::string parse_error(F&& f) {
  try {
    f();
  } catch (const ParseError& e) {
    return e.message();
  }
  return "no ParseError";
}

TEST(FieldError, KeepsTheFieldApartFromTheProblem) {
  try {
    PROXIMA_CHECK_FIELD(false, field_path("stairs", "tread"), "expected > 0, got " << 0);
    FAIL() << "no throw";
  } catch (const ValueError& e) {  // a FieldError is a ValueError
    const auto& f = dynamic_cast<const FieldError&>(e);
    EXPECT_EQ(f.field(), "stairs.tread");
    EXPECT_EQ(f.problem(), "expected > 0, got 0");
    EXPECT_EQ(f.message(), "stairs.tread: expected > 0, got 0");
    EXPECT_NE(std::string(f.what()).find("proxima::ValueError at "), std::string::npos) << f.what();
    EXPECT_NE(std::string(f.what()).find("test_json.cpp:"), std::string::npos) << f.what();
  }
  EXPECT_EQ(field_path("", "a"), "a");
  EXPECT_EQ(field_path("a", ""), "a");
  EXPECT_EQ(field_path("w", "[2]"), "w[2]");
  EXPECT_EQ(field_path("p[1]", "c"), "p[1].c");
}

TEST(JsonCursor, ReadsValuesAndNamesThePathInErrors) {
  const JsonCursor doc(kDoc, "f.json");
  EXPECT_EQ(doc["a"]["n"].get<int>(), 3);
  EXPECT_EQ(doc["a"]["s"].string(), "hi");
  EXPECT_EQ(doc["a"]["b"].at(1).number(), 2.5);
  EXPECT_EQ(doc["a"]["b"].at(1).path(), "a.b[1]");
  EXPECT_EQ(doc["v"].get<Vec3d>(), Vec3d(1, 2, 3));
  EXPECT_EQ(doc["v"].get<std::vector<double>>().size(), 3u);
  EXPECT_EQ((matrix_from_json<2, 2>(doc["m"])(1, 0)), 3.0);
  EXPECT_FALSE(doc.find("none").has_value());
  double x = 7;
  doc.read("none", x);
  EXPECT_EQ(x, 7);
  EXPECT_EQ(parse_error([&] { doc["a"]["b"].at(2).number(); }),
            "f.json: a.b[2]: expected a number, got a string");
  EXPECT_EQ(parse_error([&] { doc["a"]["zz"]; }), "f.json: a.zz: missing (required)");
  EXPECT_EQ(parse_error([&] {
              doc["a"].object({"b", "n"});
            }),
            "f.json: a.s: unknown field (expected one of b, n)");
  EXPECT_EQ(parse_error([&] { doc["a"]["b"].get<Vec3d>(); }),
            "f.json: a.b[2]: expected a number, got a string");
  EXPECT_EQ(parse_error([&] { doc["m"].get<Vec3d>(); }),
            "f.json: m: expected an array of 3 numbers, got an array of size 2");
  EXPECT_EQ(parse_error([&] { matrix_from_json<2, 3>(doc["m"]); }),
            "f.json: m[0]: expected an array of 3 numbers, got an array of size 2");
  EXPECT_EQ(parse_error([&] { doc["a"]["n"].string(); }), "f.json: a.n: expected a string, got a number");
  EXPECT_EQ(parse_error([&] { doc["a"]["b"].at(1).integer(); }),
            "f.json: a.b[1]: expected an integer, got a number");
  EXPECT_EQ(parse_error([&] { doc["big"].get<int>(); }),
            "f.json: big: expected an integer in [-1000000, 1000000], got 2000000");
  EXPECT_EQ(parse_error([&] { doc["v"].object(); }), "f.json: v: expected an object, got an array");
  EXPECT_EQ(parse_error([&] { JsonCursor(kDoc["v"], "f.json").object(); }),
            "f.json: expected an object, got an array");
  EXPECT_EQ(parse_error([&] { JsonCursor::parse("{\"a\": ", "g.json"); }).rfind("g.json: invalid JSON: ", 0),
            0u);
  EXPECT_EQ(parse_error([&] { JsonCursor::parse("[1e999]", "g.json"); }).rfind("g.json: invalid JSON: ", 0),
            0u);
}

TEST(JsonCursor, ReportsAChecksFieldErrorAtItsPath) {
  const JsonCursor a = JsonCursor(kDoc, "f.json")["a"];
  const int n = a["n"].get<int>();
  EXPECT_EQ(
      parse_error([&] { a.check([&] { PROXIMA_CHECK_FIELD(n > 5, "n", "expected > 5, got " << n); }); }),
      "f.json: a.n: expected > 5, got 3");
  // a field-less FieldError (a string that names no known value) is reported at the cursor's path
  auto parse_colour = [](const std::string& s) -> int {
    if (s == "red") return 1;
    PROXIMA_THROW_FIELD("", "unknown colour '" << s << "'");
  };
  EXPECT_EQ(parse_error([&] { a["s"].enumeration(parse_colour); }), "f.json: a.s: unknown colour 'hi'");
  // other errors pass through
  EXPECT_THROW(a.check([] { PROXIMA_THROW(DimensionError, "x"); }), DimensionError);
}

}  // namespace
}  // namespace proxima

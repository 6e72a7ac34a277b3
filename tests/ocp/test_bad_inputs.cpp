// Tests of ocp/planner.hpp and report.hpp on bad input: each gives a clear error (naming the file and
// the field) or ends with a solver status, within a bounded time, and never writes a NaN to a file.
//   60-cm steps, a contact 2 m from the others, a zero-length phase, mu = 0, NaN in the file, a
//   missing GMM file, a GMM of another robot or end-effector.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <regex>

#include "ocp/ocp_fixtures.hpp"
#include "proxima/ocp/report.hpp"

namespace proxima {
namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() /
           ("proxima_ocp_bad_" + std::to_string(::getpid()) + "_" + std::to_string(counter()++));
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  static int& counter() {
    static int c = 0;
    return c;
  }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path / name) << text;
    return (path / name).string();
  }
};

std::string read(const std::string& path) {
  std::ifstream f(path);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// The stairs scenario of experiment 1 with `edit` applied to its JSON.
template <class F>
std::string edited_scenario(const TempDir& dir, F&& edit) {
  Json j = Json::parse(read(test::source_path("examples/scenarios/hrp2_stairs_10cm.json")));
  edit(j);
  return dir.write("scenario.json", j.dump(2));
}

// An explicit two-foot scenario of HRP-2 (rest, right step, rest), `rf_x` the landing abscissa.
std::string explicit_scenario(const TempDir& dir, double rf_x, double step_duration = 1.4) {
  const std::string text =
      R"({"format": "proxima.scenario", "version": 1, "name": "explicit", "robot": {"name": "hrp2"},
    "phases": [
      {"duration": 1.0, "contacts": [{"ee": "rf", "position": [0, -0.095, 0]}, {"ee": "lf", "position": [0, 0.095, 0]}]},
      {"duration": )" +
      std::to_string(step_duration) + R"(, "contacts": [{"ee": "lf", "position": [0, 0.095, 0]}]},
      {"duration": 1.0, "contacts": [{"ee": "rf", "position": [)" +
      std::to_string(rf_x) + R"(, -0.095, 0]}, {"ee": "lf", "position": [0, 0.095, 0]}]}]})";
  return dir.write("explicit.json", text);
}

ocp::PlanRequest request(const std::string& scenario, const std::string& data = test::source_path("data")) {
  ocp::PlanRequest r;
  r.scenario_path = scenario;
  r.data_dir = data;
  r.ocp.min_normal_force = 5;
  r.sqp.max_iterations = 400;
  r.sqp.max_wall_time = 60;
  return r;
}

void expect_error(const ocp::PlanRequest& r, const std::string& pattern) {
  try {
    ocp::Plan p = ocp::prepare_plan(r);
    ADD_FAILURE() << "no error; expected one matching " << pattern;
  } catch (const Error& e) {
    EXPECT_TRUE(std::regex_search(std::string(e.what()), std::regex(pattern))) << e.what();
  }
}

// Solves and writes; the files hold no NaN, whatever the status.
void expect_status_and_clean_files(const ocp::PlanRequest& r, const TempDir& dir) {
  ocp::Plan p = ocp::prepare_plan(r);
  ocp::solve_plan(p);
  ocp::write_plan(p, (dir.path / "out").string());
  for (const char* f : {"solution.json", "report.json"}) {
    const std::string text = read((dir.path / "out" / f).string());
    ASSERT_TRUE(Json::accept(text)) << f;
    // nlohmann-json writes a NaN or an infinity as null: no null but where the report allows one
    std::function<void(const Json&, const std::string&)> walk = [&](const Json& j, const std::string& key) {
      if (j.is_null()) {
        EXPECT_TRUE(key == "min_log_density_percentile" || key == "training_log_density_p5")
            << f << ": " << key;
      }
      if (j.is_number()) {
        EXPECT_TRUE(std::isfinite(j.get<double>())) << f << ": " << key;
      }
      if (j.is_object())
        for (auto it = j.begin(); it != j.end(); ++it) walk(*it, it.key());
      if (j.is_array())
        for (const auto& v : j) walk(v, key);
    };
    walk(Json::parse(text), "");
  }
  std::printf("status %s after %d iterations\n", to_string(p.result.status), p.result.stats.iterations);
  EXPECT_LE(p.result.stats.iterations, r.sqp.max_iterations);
}

TEST(BadInputs, SixtyCentimetreStepsEndWithAStatus) {
  TempDir dir;
  const auto s = edited_scenario(dir, [](Json& j) { j["stairs"]["riser"] = 0.6; });
  expect_status_and_clean_files(request(s), dir);
}

TEST(BadInputs, AContactTwoMetresAwayEndsWithAStatus) {
  TempDir dir;
  expect_status_and_clean_files(request(explicit_scenario(dir, 2.0)), dir);
}

TEST(BadInputs, AZeroLengthPhaseIsAnErrorNamingIt) {
  TempDir dir;
  expect_error(request(explicit_scenario(dir, 0.3, 0.0)), "phases\\[1\\]\\.duration.*> 0");
}

TEST(BadInputs, ZeroFrictionIsAnErrorNamingIt) {
  TempDir dir;
  const auto s = edited_scenario(dir, [](Json& j) { j["contact"]["mu"] = 0.0; });
  expect_error(request(s), "contact\\.mu.*> 0");
}

TEST(BadInputs, NanInTheFileIsAParseError) {
  TempDir dir;
  std::string text = read(test::source_path("examples/scenarios/hrp2_stairs_10cm.json"));
  text = std::regex_replace(text, std::regex("\"riser\": 0.1"), "\"riser\": NaN");
  expect_error(request(dir.write("nan.json", text)), "nan\\.json.*invalid JSON");
}

TEST(BadInputs, AMissingGmmFileIsAnIoErrorNamingIt) {
  TempDir dir;
  fs::create_directories(dir.path / "data" / "hrp2");
  fs::copy_file(test::source_path("data/hrp2/gmm_lf.json"), dir.path / "data" / "hrp2" / "gmm_lf.json");
  expect_error(
      request(test::source_path("examples/scenarios/hrp2_stairs_10cm.json"), (dir.path / "data").string()),
      "IoError.*gmm_rf\\.json");
}

TEST(BadInputs, AGmmOfAnotherRobotOrEndEffectorIsRefused) {
  TempDir dir;
  fs::create_directories(dir.path / "data" / "hrp2");
  fs::copy_file(test::source_path("data/talos/gmm_rf.json"), dir.path / "data" / "hrp2" / "gmm_rf.json");
  fs::copy_file(test::source_path("data/hrp2/gmm_lf.json"), dir.path / "data" / "hrp2" / "gmm_lf.json");
  const std::string scenario = test::source_path("examples/scenarios/hrp2_stairs_10cm.json");
  expect_error(request(scenario, (dir.path / "data").string()),
               "gmm_rf\\.json.*robot 'talos'.*expected robot 'hrp2'");
  fs::copy_file(test::source_path("data/hrp2/gmm_lf.json"), dir.path / "data" / "hrp2" / "gmm_rf.json",
                fs::copy_options::overwrite_existing);
  expect_error(request(scenario, (dir.path / "data").string()),
               "gmm_rf\\.json.*end-effector 'lf'.*end-effector 'rf'");
}

}  // namespace
}  // namespace proxima

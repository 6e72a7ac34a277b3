// GMM JSON files: exact round trip, and a clear ParseError naming the file and the field for each
// kind of invalid file.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "density_fixtures.hpp"
#include "proxima/density/io.hpp"

namespace proxima {
namespace {

GmmFileInfo info() {
  GmmFileInfo i;
  i.robot = "talos";
  i.end_effector = "rf";
  i.frame = "right_sole_link";
  i.mean_log_likelihood = 1.2345678901234567;
  i.samples = 20000;
  i.seed = 1;
  return i;
}

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "proxima_test_io_" + name;
}

TEST(DensityIo, RoundTripIsExact) {
  Rng rng(1);
  const auto m = test::random_gmm<3>(7, rng);
  const std::string path = temp_path("roundtrip.json");
  write_gmm_json(path, m, info());
  const auto f = read_gmm_json<3>(path);
  ASSERT_EQ(f.model.num_components(), 7);
  for (Index k = 0; k < 7; ++k) {
    EXPECT_EQ(f.model.component(k).weight, m.component(k).weight);
    EXPECT_EQ(f.model.component(k).mean, m.component(k).mean);
    EXPECT_EQ(f.model.component(k).covariance, m.component(k).covariance);
  }
  EXPECT_EQ(f.info.robot, "talos");
  EXPECT_EQ(f.info.end_effector, "rf");
  EXPECT_EQ(f.info.frame, "right_sole_link");
  EXPECT_EQ(f.info.mean_log_likelihood, 1.2345678901234567);
  EXPECT_EQ(f.info.samples, 20000);
  EXPECT_EQ(f.info.seed, 1u);
  // Written again: the same bytes.
  EXPECT_EQ(gmm_to_json(f.model, f.info), gmm_to_json(m, info()));
  // The fields of the format, in order.
  const auto j = nlohmann::ordered_json::parse(gmm_to_json(m, info()));
  std::vector<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"robot", "end_effector", "frame", "dim", "weights", "means",
                                            "covariances", "mean_log_likelihood", "samples", "seed"}));
  std::remove(path.c_str());
}

/// A valid file as a JSON object, to be broken field by field.
nlohmann::json valid() {
  Rng rng(2);
  return nlohmann::json::parse(gmm_to_json(test::random_gmm<3>(3, rng), info()));
}

void expect_parse_error(const nlohmann::json& j, const std::string& part) {
  try {
    parse_gmm_json<3>(j.dump(), "data/talos/gmm_rf.json");
    ADD_FAILURE() << "no exception, expected one containing: " << part;
  } catch (const ParseError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("data/talos/gmm_rf.json: "), std::string::npos) << what;
    EXPECT_NE(what.find(part), std::string::npos) << what;
  }
}

TEST(DensityIo, InvalidFilesAreRejectedWithTheField) {
  EXPECT_NO_THROW(parse_gmm_json<3>(valid().dump(), "x"));
  {
    auto j = valid();
    j.erase("weights");
    expect_parse_error(j, "weights: missing (required)");
  }
  {
    auto j = valid();
    j["dim"] = 2;
    expect_parse_error(j, "dim: expected 3, got 2");
  }
  {
    auto j = valid();
    j["dim"] = "three";
    expect_parse_error(j, "dim: expected an integer, got a string");
  }
  {
    auto j = valid();
    j["weights"][1] = -0.25;
    expect_parse_error(j, "weights[1]: expected a finite number > 0, got -0.25");
  }
  {
    auto j = valid();
    j["weights"][0] = j["weights"][0].get<double>() + 0.1;
    expect_parse_error(j, "weights: the weights sum to");
  }
  {
    auto j = valid();
    j["weights"][2] = "nan";
    expect_parse_error(j, "weights[2]: expected a number, got a string");
  }
  {
    auto j = valid();
    j["means"].erase(1);
    expect_parse_error(j, "means: expected 3 entries (one per weight), got 2");
  }
  {
    auto j = valid();
    j["means"][0] = {0.1, 0.2};
    expect_parse_error(j, "means[0]: expected an array of 3 numbers, got an array of size 2");
  }
  {
    auto j = valid();
    j["covariances"][1] = {{1.0, 0.0, 0.0}, {0.0, -1.0, 0.0}, {0.0, 0.0, 1.0}};
    expect_parse_error(j, "covariances[1]: not positive definite (smallest eigenvalue -1)");
  }
  {
    auto j = valid();
    j["covariances"][2] = {{1.0, 0.5, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}};
    expect_parse_error(j, "covariances[2]: not symmetric");
  }
  {
    auto j = valid();
    j["covariances"][0][1] = {0.0, 1.0};
    expect_parse_error(j, "covariances[0][1]: expected an array of 3 numbers, got an array of size 2");
  }
  {
    auto j = valid();
    j["samples"] = -3;
    expect_parse_error(j, "samples: expected an integer >= 0, got -3");
  }
  {
    auto j = valid();
    j["robot"] = 7;
    expect_parse_error(j, "robot: expected a string, got a number");
  }
  {
    auto j = valid();
    j["weights"] = nlohmann::json::array();
    expect_parse_error(j, "weights: expected at least one component, got none");
  }
  try {
    parse_gmm_json<3>("{\"robot\": ", "broken.json");
    ADD_FAILURE() << "no exception";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.json: invalid JSON"), std::string::npos) << e.what();
  }
  try {
    read_gmm_json<3>("/nonexistent/gmm_rf.json");
    ADD_FAILURE() << "no exception";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open '/nonexistent/gmm_rf.json'"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(
      write_gmm_json("/nonexistent/dir/gmm.json",
                     GmmModel3d({1.0}, {Eigen::Vector3d::Zero()}, {Eigen::Matrix3d::Identity()}), info()),
      IoError);
}

TEST(DensityIo, ShippedFilesAreValid) {
  // The GMMs the OCP examples load: valid, and with the provenance they claim.
  for (const char* robot : {"talos", "hrp2"})
    for (const char* ee : {"rf", "lf", "rh", "lh"}) {
      const std::string path = std::string(PROXIMA_SOURCE_DIR) + "/data/" + robot + "/gmm_" + ee + ".json";
      const auto f = read_gmm_json<3>(path);
      EXPECT_EQ(f.info.robot, robot) << path;
      EXPECT_EQ(f.info.end_effector, ee) << path;
      EXPECT_EQ(f.info.samples, 20000) << path;
      EXPECT_GE(f.model.num_components(), 1) << path;
      EXPECT_TRUE(std::isfinite(f.info.mean_log_likelihood)) << path;
    }
}

}  // namespace
}  // namespace proxima

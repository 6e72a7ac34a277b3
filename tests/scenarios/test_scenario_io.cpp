// Tests of scenarios/scenario_io.hpp: the three example files read and give the paper's sequences;
// write/read round-trips exactly (generated and explicit scenarios); errors name the file and field.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <variant>

#include "proxima/scenarios/scenario_io.hpp"

namespace proxima {
namespace {

std::string example(const std::string& name) {
  return std::string(PROXIMA_SOURCE_DIR) + "/examples/scenarios/" + name;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string parse_error(const std::string& text) {
  try {
    scenario_from_json(text, "x.json");
  } catch (const ParseError& e) {
    return e.what();
  }
  return "";
}

// A small explicit scenario: two feet, a rotated contact, custom points and normals, optional fields.
const char* kExplicit = R"({
  "format": "proxima.scenario", "version": 1, "name": "explicit",
  "robot": {"name": "talos", "mass": 90.272,
            "feet": {"rf": [[0.1, 0.06, 0], [0.1, -0.06, 0], [-0.1, -0.06, 0], [-0.1, 0.06, 0]],
                     "lf": [[0.1, 0.06, 0], [0.1, -0.06, 0], [-0.1, -0.06, 0], [-0.1, 0.06, 0]]}},
  "contact": {"mu": 0.3, "cone": "pyramid", "facets": 8},
  "phases": [
    {"duration": 1.0, "contacts": [{"ee": "rf", "position": [0, -0.1, 0]},
                                   {"ee": "lf", "position": [0, 0.1, 0], "rpy": [0, 0, 0.2]}]},
    {"duration": 0.7, "contacts": [{"ee": "lf", "position": [0, 0.1, 0], "rpy": [0, 0, 0.2]},
                                   {"ee": "rh", "position": [0.4, -0.4, 1.0], "quaternion": [0.9, 0.1, 0.3, 0.2],
                                    "points": [[0, 0.02, 0], [0, -0.02, 0], [0, 0, 0.02]],
                                    "normals": [[0, 1, 0], [0, -1, 0], [0, 0, 1]], "mu": 0.5,
                                    "max_normal_force": 120}]},
    {"duration": 1.3, "contacts": [{"ee": "rf", "position": [0.3, -0.1, 0], "cone": "quadratic"},
                                   {"ee": "lf", "position": [0, 0.1, 0], "rpy": [0, 0, 0.2]}]}
  ]
})";

TEST(ScenarioIo, ExamplesGiveThePapersSequences) {
  const Scenario a = read_scenario(example("hrp2_stairs_10cm.json"));
  EXPECT_EQ(a.robot, "hrp2");
  const ContactSequence sa = to_contact_sequence(a);
  EXPECT_NEAR(sa.duration(), 25.0, 1e-9);
  int single = 0;
  for (const auto& ph : sa.phases()) single += ph.contacts.size() == 1;
  EXPECT_EQ(single, 12);
  for (const char* f : {"hrp2_handrail_15cm.json", "talos_handrail_15cm.json"}) {
    const Scenario b = read_scenario(example(f));
    EXPECT_EQ(b.plan.gait, StairsGait::Handrail);
    ASSERT_TRUE(b.stairs.has_value());
    EXPECT_EQ(b.stairs->steps, 4);
    EXPECT_EQ(b.stairs->riser, 0.15);
    const ContactSequence sb = to_contact_sequence(b);
    for (const auto& ph : sb.phases()) {
      if (ph.contacts.size() == 3) {
        EXPECT_EQ(ph.duration, 0.4) << f;
      } else {
        EXPECT_EQ(ph.duration, 1.8) << f;
      }
      EXPECT_LE(ph.num_points(), 12);
    }
  }
  EXPECT_EQ(read_scenario(example("talos_handrail_15cm.json")).robot_mass, 90.272);
}

TEST(ScenarioIo, WriteThenReadIsExact) {
  for (const char* f : {"hrp2_stairs_10cm.json", "hrp2_handrail_15cm.json", "talos_handrail_15cm.json"}) {
    const Scenario s = read_scenario(example(f));
    const std::string text = scenario_to_json(s);
    const Scenario back = scenario_from_json(text, "written");
    EXPECT_TRUE(back == s) << f;
    EXPECT_EQ(scenario_to_json(back), text) << f;  // a fixed point
    EXPECT_TRUE(to_contact_sequence(back) == to_contact_sequence(s)) << f;
  }
  const Scenario e = scenario_from_json(kExplicit, "explicit");
  ASSERT_TRUE(std::holds_alternative<ExplicitPhases>(e.sequence));
  const ExplicitPhases& phases = std::get<ExplicitPhases>(e.sequence);
  ASSERT_EQ(phases.size(), 3u);
  EXPECT_FALSE(phases[0].contacts[0].points.has_value());
  EXPECT_EQ(phases[1].contacts[1].mu, 0.5);
  const std::string path = testing::TempDir() + "proxima_explicit_scenario.json";
  write_scenario(e, path);
  const Scenario back = read_scenario(path);
  std::remove(path.c_str());
  EXPECT_TRUE(back == e);
  EXPECT_EQ(scenario_to_json(back), scenario_to_json(e));
  // a rotation that is not the identity survives exactly (written as a matrix)
  EXPECT_EQ(std::get<ExplicitPhases>(back.sequence)[1].contacts[1].placement.R,
            phases[1].contacts[1].placement.R);
  // defaults resolved: rf takes the robot's sole, rh its own points, cones per contact
  const ContactSequence seq = to_contact_sequence(back);
  EXPECT_EQ(seq.phase(0).contacts[0].points.size(), 4u);
  EXPECT_EQ(seq.phase(0).contacts[0].cone.model, ConeModel::Pyramid);
  EXPECT_EQ(seq.phase(0).contacts[0].cone.facets, 8);
  EXPECT_EQ(seq.phase(1).contacts[1].max_normal_force, 120.0);
  EXPECT_EQ(seq.phase(2).contacts[0].cone.model, ConeModel::Quadratic);
  EXPECT_EQ(seq.swings().size(), 1u);  // rf between phases 0 and 2; rh has a single contact, lf never leaves
}

TEST(ScenarioIo, TheWriterGivesTheRecordedText) {
  // tests/scenarios/written/: what the writer gave for the example files when the reader was rewritten
  for (const char* f : {"hrp2_stairs_10cm.json", "hrp2_handrail_15cm.json", "talos_handrail_15cm.json"}) {
    const std::string written = std::string(PROXIMA_SOURCE_DIR) + "/tests/scenarios/written/" + f;
    EXPECT_EQ(scenario_to_json(read_scenario(example(f))), slurp(written)) << f;
  }
}

TEST(ScenarioIo, ErrorsNameTheFileAndTheField) {
  std::string bad = kExplicit;
  bad.replace(bad.find("\"duration\": 1.3"), 15, "\"duration\": -1");
  EXPECT_NE(parse_error(bad).find("scenario 'x.json': phases[2].duration: expected > 0, got -1"),
            std::string::npos)
      << parse_error(bad);
  bad = kExplicit;
  bad.replace(bad.find("\"mu\": 0.5"), 9, "\"mu\": \"high\"");
  EXPECT_NE(parse_error(bad).find("phases[1].contacts[1].mu: expected a number, got a string"),
            std::string::npos)
      << parse_error(bad);
  bad = kExplicit;
  bad.replace(bad.find("\"rpy\": [0, 0, 0.2]"), 18, "\"rpy\": [0, 0]");
  EXPECT_NE(parse_error(bad).find("phases[0].contacts[1].rpy: expected an array of 3 numbers"),
            std::string::npos)
      << parse_error(bad);
  bad = kExplicit;
  bad.replace(bad.find("\"rpy\": [0, 0, 0.2]"), 18, "\"quaternion\": [0.3, 0, 0, 0]");
  EXPECT_NE(parse_error(bad).find("phases[0].contacts[1].quaternion: expected a quaternion of norm near 1 "
                                  "(0.5 to 2; it is normalised), got norm 0.3"),
            std::string::npos)
      << parse_error(bad);
  bad = kExplicit;
  bad.replace(bad.find("\"ee\": \"rh\""), 10, "\"ee\": \"rg\"");
  EXPECT_NE(parse_error(bad).find("phases[1].contacts[1].ee: unknown end-effector 'rg'"), std::string::npos)
      << parse_error(bad);
  bad = kExplicit;
  bad.replace(bad.find("\"cone\": \"pyramid\""), 17, "\"cnoe\": \"pyramid\"");
  EXPECT_NE(parse_error(bad).find("contact.cnoe: unknown field"), std::string::npos) << parse_error(bad);
  EXPECT_NE(parse_error("{\"format\": \"proxima.scenario\", \"version\": 1").find("invalid JSON"),
            std::string::npos);
  EXPECT_NE(parse_error(R"({"format": "proxima.scenario", "version": 2})").find("version: expected 1"),
            std::string::npos);
  EXPECT_NE(
      parse_error(R"({"format": "proxima.scenario", "version": 1, "name": "n"})").find("robot: missing"),
      std::string::npos);
  const std::string gen = slurp(example("hrp2_stairs_10cm.json"));
  std::string g2 = gen;
  g2.replace(g2.find("\"single_support\": 1.4"), 21, "\"single_support\": 0");
  EXPECT_NE(parse_error(g2).find("sequence.timing.single_support: expected > 0, got 0"), std::string::npos)
      << parse_error(g2);
  g2 = gen;
  g2.replace(g2.find("\"steps\": 6"), 10, "\"steps\": 2.5");
  EXPECT_NE(parse_error(g2).find("stairs.steps: expected an integer"), std::string::npos) << parse_error(g2);
  EXPECT_THROW(read_scenario("/nonexistent/proxima.json"), IoError);
}

TEST(ScenarioIo, BrokenExplicitSequencesAreRejectedNamingThePhase) {
  std::string moved = kExplicit;
  // lf moves between phases 1 and 2 while it stays active
  const auto pos = moved.rfind("\"position\": [0, 0.1, 0]");
  moved.replace(pos, 23, "\"position\": [0, 0.12, 0]");
  const Scenario s = scenario_from_json(moved, "moved.json");
  try {
    to_contact_sequence(s);
    FAIL() << "no throw";
  } catch (const ValueError& e) {
    EXPECT_NE(
        std::string(e.what()).find("phases[2].contacts[1] (lf): lf is active in phases[1] and phases[2]"),
        std::string::npos)
        << e.what();
  }
  // a generated scenario's builder error names the scenario and the field, without the inner prefix
  Scenario tight = read_scenario(example("hrp2_stairs_10cm.json"));
  tight.stairs->tread = 0.25;
  try {
    to_contact_sequence(tight);
    FAIL() << "no throw";
  } catch (const ValueError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("scenario 'hrp2_stairs_10cm': stairs.tread: 0.25 m cannot hold"), std::string::npos)
        << w;
    EXPECT_EQ(w.find("stairs.hpp"), std::string::npos) << w;
  }
  // the robot geometry must be the scenario's robot
  ContactGeometry other = contact_geometry(s);
  other.robot = "hrp2";
  EXPECT_THROW(to_contact_sequence(s, other), ValueError);
  // without an embedded geometry, the caller must give one
  Scenario bare = scenario_from_json(kExplicit, "bare");
  bare.robot_mass.reset();
  EXPECT_THROW(to_contact_sequence(bare), ParseError);
}

TEST(ScenarioIo, TheDocumentedExampleBuilds) {
  // docs/scenarios.md's example, with the TALOS soles passed as a ContactGeometry
  const char* doc = R"({
  "format": "proxima.scenario", "version": 1, "name": "one_step",
  "robot": {"name": "talos"},
  "contact": {"mu": 0.3, "cone": "quadratic"},
  "stairs": {"steps": 1, "riser": 0.1, "tread": 0.3},
  "phases": [
    {"duration": 1.0, "contacts": [{"ee": "rf", "position": [0, -0.1, 0]}, {"ee": "lf", "position": [0, 0.1, 0]}]},
    {"duration": 1.4, "contacts": [{"ee": "lf", "position": [0, 0.1, 0]}]},
    {"duration": 1.0, "contacts": [{"ee": "rf", "position": [0.455, -0.1, 0.1]}, {"ee": "lf", "position": [0, 0.1, 0]}]}
  ]
})";
  ContactGeometry talos;
  talos.robot = "talos";
  talos.mass = 90.272;
  for (EndEffector f : {EndEffector::RF, EndEffector::LF})
    talos.points[index(f)] = {Vec3d(0.1046, 0.0672, 0), Vec3d(0.1046, -0.0672, 0), Vec3d(-0.1163, -0.0672, 0),
                              Vec3d(-0.1163, 0.0672, 0)};
  const ContactSequence seq = to_contact_sequence(scenario_from_json(doc, "doc"), talos);
  EXPECT_DOUBLE_EQ(seq.duration(), 3.4);
  ASSERT_EQ(seq.swings().size(), 1u);
  EXPECT_NEAR(seq.swings()[0].spline.q_top(), 0.1 + 0.05, 1e-15);
}

}  // namespace
}  // namespace proxima

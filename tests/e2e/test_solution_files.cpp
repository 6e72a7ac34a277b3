// End-to-end checks of what the stairs examples wrote (tests/e2e/CMakeLists.txt runs them first), from
// the files alone: solution.json has the interface's fields; the dynamics defects, recomputed here
// from the exact flow of the centroidal dynamics under the written forces, mass and gravity, and the
// exact friction cones hold to 1e-8; the solver converged; with the gmm proxy, the CoM's log-density
// lies above the training samples' 5th percentile at every node, for every end-effector in contact.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "proxima/core/file.hpp"
#include "proxima/density/io.hpp"
#include "proxima/ocp/trajectory.hpp"
#include "proxima/robots/end_effectors.hpp"
#include "proxima/robots/hrp2.hpp"
#include "proxima/robots/talos.hpp"
#include "proxima/wholebody/track.hpp"

namespace proxima {
namespace {

using Json = nlohmann::json;

Json read_json(const std::string& path) {
  std::ifstream f(path);
  if (!f.good()) ADD_FAILURE() << "cannot open " << path;
  return Json::parse(f);
}

Vec3d vec3(const Json& j) {
  return Vec3d(j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>());
}

struct Case {
  std::string example, proxy;
};

class SolutionFiles : public ::testing::TestWithParam<Case> {
 protected:
  std::string dir() const {
    return std::string(PROXIMA_E2E_DIR) + "/" + GetParam().example + "/" + GetParam().proxy;
  }
};

TEST_P(SolutionFiles, SatisfyDynamicsAndConesFromTheirOwnNumbers) {
  const Json s = read_json(dir() + "/solution.json");
  for (const char* key : {"robot", "scenario", "proxy", "mass", "gravity", "rk4_substeps", "status",
                          "iterations", "solve_time_s", "setup_time_s", "objective", "nodes"})
    EXPECT_TRUE(s.contains(key)) << key;
  EXPECT_EQ(s["proxy"], GetParam().proxy);
  EXPECT_EQ(s["status"], "converged");
  const double m = s["mass"];
  const Vec3d g = vec3(s["gravity"]);
  const auto& nodes = s["nodes"];
  ASSERT_GE(nodes.size(), 2u);
  double worst_defect = 0, worst_cone = 0;
  for (std::size_t k = 0; k + 1 < nodes.size(); ++k) {
    const auto& a = nodes[k];
    const double h = nodes[k + 1]["t"].get<double>() - a["t"].get<double>();
    ASSERT_GT(h, 0);
    Vec3d F = Vec3d::Zero(), tau = Vec3d::Zero();
    for (const auto& c : a["contacts"]) {
      ASSERT_EQ(c["points"].size(), c["forces"].size());
      const double mu = c["mu"];
      for (std::size_t p = 0; p < c["forces"].size(); ++p) {
        const Vec3d f = vec3(c["forces"][p]), pt = vec3(c["points"][p]), n = vec3(c["normals"][p]);
        F += f;
        tau += pt.cross(f);
        const double fn = n.dot(f);
        worst_cone = std::max({worst_cone, (f - fn * n).norm() - mu * fn, -fn});
        if (c.contains("max_normal_force"))
          worst_cone = std::max(worst_cone, fn - c["max_normal_force"].get<double>());
      }
    }
    Eigen::Matrix<double, 9, 1> x, next;
    for (int i = 0; i < 9; ++i) {
      x(i) = a["x"][std::size_t(i)];
      next(i) = nodes[k + 1]["x"][std::size_t(i)];
    }
    // exact flow: c(s) = c + s v + s^2/2 acc, L' = tau - c(s) x F
    const Vec3d c = x.head<3>(), v = x.segment<3>(3), L = x.tail<3>(), acc = F / m + g;
    const Vec3d c_int = h * c + h * h / 2 * v + h * h * h / 6 * acc;
    worst_defect =
        std::max({worst_defect, (next.head<3>() - (c + h * v + h * h / 2 * acc)).cwiseAbs().maxCoeff(),
                  (next.segment<3>(3) - (v + h * acc)).cwiseAbs().maxCoeff(),
                  (next.tail<3>() - (L + h * tau - c_int.cross(F))).cwiseAbs().maxCoeff()});
  }
  EXPECT_LE(worst_defect, 1e-8);
  EXPECT_LE(worst_cone, 1e-8);
  for (const auto& c : nodes.back()["contacts"]) EXPECT_TRUE(c["forces"].empty());
}

// The forces are those of a robot, not of a vice: at every node the contacts' resultants add up to at
// most three body weights. The dynamics see only the net wrench, so nothing but the OCP's internal-force
// regularisation (OcpOptions::wi) bounds the squeeze between contacts; without it the handrail plans
// reached 13 000 body weights at the gripper.
TEST_P(SolutionFiles, ContactForcesStayWithinThreeBodyWeights) {
  const Json s = read_json(dir() + "/solution.json");
  const double weight = s["mass"].get<double>() * vec3(s["gravity"]).norm();
  double worst = 0;
  double worst_t = 0;
  for (const auto& n : s["nodes"]) {
    double sum = 0;
    for (const auto& c : n["contacts"]) {
      Vec3d r = Vec3d::Zero();
      for (const auto& f : c["forces"]) r += vec3(f);
      sum += r.norm();
    }
    if (sum > worst) {
      worst = sum;
      worst_t = n["t"].get<double>();
    }
  }
  EXPECT_LE(worst, 3 * weight) << "at t = " << worst_t << " s";
}

TEST_P(SolutionFiles, WithTheGmmTheComStaysAboveTheFifthPercentile) {
  constexpr double kOnTheFloor = 1e-7;  // the floor rows hold to the solver's tolerance (1e-8, scaled)
  const Json s = read_json(dir() + "/solution.json");
  const std::string robot = s["robot"];
  int checked = 0, below = 0;
  double worst_percentile = 100;
  for (EndEffector e : ee::all) {
    const std::string path =
        std::string(PROXIMA_SOURCE_DIR) + "/data/" + robot + "/gmm_" + to_string(e) + ".json";
    const auto file = read_gmm_json<3>(path);
    ASSERT_EQ(file.info.log_density_percentiles.size(), 101u) << path;
    GmmData<double, 3> data(file.model);
    for (const auto& n : s["nodes"])
      for (const auto& c : n["contacts"]) {
        if (c["end_effector"] != to_string(e)) continue;
        Mat3d R;
        for (int i = 0; i < 3; ++i) R.row(i) = vec3(c["placement"]["rotation"][std::size_t(i)]).transpose();
        const Vec3d p = vec3(c["placement"]["translation"]);
        const Vec3d com(n["x"][0].get<double>(), n["x"][1].get<double>(), n["x"][2].get<double>());
        const double lp = log_pdf(file.model, data, Vec3d(R.transpose() * (com - p)));
        ++checked;
        below += !(lp >= file.info.log_density_percentiles[5] - kOnTheFloor);
        worst_percentile = std::min(worst_percentile, log_density_percentile(file.info, lp));
      }
  }
  EXPECT_GT(checked, 0);
  std::printf("%s %s: %d contact nodes, %d below the 5th percentile, lowest percentile %.2f\n",
              GetParam().example.c_str(), GetParam().proxy.c_str(), checked, below, worst_percentile);
  // With the gmm proxy the examples keep a floor at the 5th percentile (docs/ocp.md#log-density-floor):
  // at or above it at every node, a node on the floor within the solver's tolerance counting as on it.
  // Without the floor, 9 of experiment 2's right-hand nodes lay below it, the lowest at the 3.2th.
  if (GetParam().proxy == "gmm") {
    EXPECT_EQ(below, 0);
  }
  // report.json says where the floor is: with gmm at the 5th percentile, its rows added where a node
  // went below (ocp/floor.hpp); none for the other proxies
  const Json report = read_json(dir() + "/report.json");
  if (GetParam().proxy != "gmm") {
    EXPECT_TRUE(report["log_density_floor"].is_null());
    return;
  }
  const Json& fl = report["log_density_floor"];
  EXPECT_EQ(fl["percentile"].get<double>(), 5.0);
  EXPECT_EQ(fl["placement"], "adaptive");
  EXPECT_GT(fl["check_iteration"].get<int>(), 0);
  EXPECT_LE(fl["check_iteration"].get<int>(), report["iterations"].get<int>());
  EXPECT_EQ(fl["restarts"].get<int>() > 0, !fl["added"].empty());
  for (const auto& a : fl["added"]) {
    EXPECT_GT(a["nodes_below"].get<int>(), 0);
    EXPECT_TRUE(s["nodes"].size() > 0 &&
                report["end_effectors"].contains(a["end_effector"].get<std::string>()));
  }
}

std::vector<Case> cases() {
  std::vector<Case> c;
  for (const char* e : {"stairs_hrp2", "stairs_hrp2_handrail", "stairs_talos_handrail"})
    for (const char* p : {"gmm", "none", "box", "hull"}) c.push_back({e, p});
  return c;
}

std::vector<std::vector<double>> read_csv(const std::string& path, std::vector<std::string>& header) {
  std::ifstream f(path);
  if (!f.good()) ADD_FAILURE() << "cannot open " << path;
  std::vector<std::vector<double>> rows;
  std::string line;
  bool first = true;
  while (std::getline(f, line)) {
    std::istringstream ls(line);
    std::string cell;
    std::vector<double> row;
    while (std::getline(ls, cell, ',')) {
      if (first)
        header.push_back(cell);
      else
        row.push_back(std::stod(cell));
    }
    if (!first) rows.push_back(row);
    first = false;
  }
  return rows;
}

/// wholebody.csv (the gmm runs, which run the whole-body check) replayed through the library's
/// forward kinematics: the CoM of every row against the plan's (solution.json's exact flow), equal to
/// the error reachability.csv reports for the instant; within 1 mm at every reachable instant, every
/// instant of experiment 1 reachable and 99 % of experiments 2 and 3's.
template <class Model>
void replay(const Model& model, const std::string& dir, const std::string& example) {
  const ocp::SolutionFile sol = ocp::read_solution_json(dir + "/solution.json");
  std::vector<std::string> header, rheader;
  const auto rows = read_csv(dir + "/wholebody.csv", header);
  const auto reach = read_csv(dir + "/reachability.csv", rheader);
  ASSERT_EQ(header.size(), std::size_t(1 + Model::nq));
  for (int j = 0; j < Model::nj; ++j)
    EXPECT_EQ(header[std::size_t(8 + j)], model.joint_names[std::size_t(j)]);
  ASSERT_EQ(rows.size(), reach.size());
  ASSERT_EQ(rheader[4], "com_error");
  TreeData<double, typename Model::Structure> data(model);
  std::size_t node = 0, reachable = 0;
  double worst_reachable = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    typename Model::ConfigVector q;
    for (int k = 0; k < Model::nq; ++k) q(k) = rows[i][std::size_t(1 + k)];
    center_of_mass(model, data, q);
    const double t = rows[i][0];
    ASSERT_EQ(reach[i][0], t);
    const double err = (data.com - wholebody::plan_com(sol.trajectory, t)).norm();
    EXPECT_NEAR(err, reach[i][4], 1e-9) << "t = " << t;
    const bool ok = reach[i][1] == 1;
    if (ok) {
      ++reachable;
      worst_reachable = std::max(worst_reachable, err);
    }
    if (node < sol.trajectory.nodes.size() && sol.trajectory.nodes[node].t == t) {
      if (ok) {
        EXPECT_LT((data.com - sol.trajectory.nodes[node].x.head<3>()).norm(), 1e-3) << t;
      }
      ++node;
    }
  }
  EXPECT_EQ(node, sol.trajectory.nodes.size());  // every node time is a row
  EXPECT_LE(worst_reachable, 1e-3);
  const Json report = read_json(dir + "/report.json");
  EXPECT_DOUBLE_EQ(report["ik"]["reachable_fraction"].get<double>(), double(reachable) / double(rows.size()));
  std::printf("%s gmm: %zu of %zu instants reachable\n", example.c_str(), reachable, rows.size());
  if (example == "stairs_hrp2") {
    EXPECT_EQ(reachable, rows.size());
  }
  if (example != "stairs_hrp2") {
    // every instant on the Zen 5 host of 2026-12-23 (docs/results.md); the IK is a local method whose
    // outcome moves with the host's rounding, hence the margin of 28 instants
    EXPECT_GE(double(reachable), 0.99 * double(rows.size()));
  }
}

/// solution.json without its two wall times: what must not depend on the run.
Json without_times(Json s) {
  s.erase("solve_time_s");
  s.erase("setup_time_s");
  return s;
}

// The same plan, bit for bit, from three runs: the default environment, then 1 and 2 threads for
// OpenMP and OpenBLAS (tests/e2e/CMakeLists.txt). Numbers compare as doubles: the files hold each in
// its shortest round-trip form, so equal doubles are equal bits.
TEST(Determinism, ThePlanDoesNotDependOnTheRunOrTheThreads) {
  const std::string e2e = PROXIMA_E2E_DIR;
  const Json a = without_times(read_json(e2e + "/stairs_hrp2_handrail/gmm/solution.json"));
  const Json one = without_times(read_json(e2e + "/determinism/threads1/solution.json"));
  const Json two = without_times(read_json(e2e + "/determinism/threads2/solution.json"));
  ASSERT_FALSE(a["nodes"].empty());
  EXPECT_TRUE(a == one) << "the default run and the 1-thread run differ";
  EXPECT_TRUE(one == two) << "the 1-thread and 2-thread runs differ";
  // and the comparison sees a change in the last bit of one force
  Json changed = one;
  Json& f = changed["nodes"][0]["contacts"][0]["forces"][0][2];
  f = std::nextafter(f.get<double>(), 1e300);
  EXPECT_FALSE(changed == one);
}

// The randomized campaign (examples/stairs_campaign.cpp, docs/reliability.md#campaign): every run ended
// with a status or a clear rejection, within its time bound; every solved run meets the dynamics and the
// cones; the runs made infeasible on purpose are never reported solved.
TEST(Campaign, EveryRunEndsWithAStatusWithinItsTimeAndTolerances) {
  const Json doc = read_json(std::string(PROXIMA_E2E_DIR) + "/campaign/campaign.json");
  const Json& runs = doc.at("results");
  ASSERT_GE(runs.size(), std::size_t(PROXIMA_CAMPAIGN_RUNS));  // 200 (40 under the sanitizers)
  ASSERT_EQ(runs.size(), doc.at("runs").get<std::size_t>());
  const double time_bound = doc.at("max_time_s").get<double>() + doc.at("time_margin_s").get<double>();
  const std::set<std::string> statuses = {"converged",  "acceptable",      "iteration_limit",
                                          "time_limit", "infeasible",      "numerical_failure",
                                          "rejected",   "non_finite_value"};
  int solved = 0, rejected = 0, on_purpose = 0;
  for (const Json& r : runs) {
    const int i = r.at("index").get<int>();
    const std::string outcome = r.at("outcome").get<std::string>();
    EXPECT_TRUE(statuses.count(outcome))
        << "run " << i << ": outcome '" << outcome << "' " << r.value("message", std::string());
    EXPECT_LE(r.at("wall_time_s").get<double>(), time_bound) << "run " << i;
    EXPECT_FALSE(r.contains("failure")) << "run " << i << ": " << r.value("failure", std::string());
    const bool ok = outcome == "converged" || outcome == "acceptable";
    if (ok) {
      ++solved;
      ASSERT_TRUE(r.at("max_dynamics_defect").is_number()) << "run " << i;
      ASSERT_TRUE(r.at("max_cone_violation").is_number()) << "run " << i;
      // the solver's primal tolerance (1e-8), or its acceptable one (1e-6) for an acceptable point
      const double tol = outcome == "converged" ? 1e-8 : 1e-6;
      EXPECT_LE(r.at("max_dynamics_defect").get<double>(), tol) << "run " << i;
      EXPECT_LE(r.at("max_cone_violation").get<double>(), tol) << "run " << i;
    }
    if (outcome == "rejected") {
      ++rejected;
      // a rejection names the scenario and the field
      const std::string message = r.at("message").get<std::string>();
      EXPECT_NE(message.find("scenario 'campaign_" + std::to_string(i) + "': "), std::string::npos)
          << message;
      EXPECT_NE(message.find("stairs."), std::string::npos) << message;
    }
    if (r.at("infeasible_on_purpose").get<bool>()) {
      ++on_purpose;
      // the friction's bound on the distance from rest to rest, mu g T^2 / 2 (examples/stairs_campaign.cpp),
      // is below the 0.62 m from the first support to the last
      ASSERT_TRUE(r.contains("duration_s")) << "run " << i << " was not planned: " << r.value("message", "");
      const double T = r.at("duration_s").get<double>();
      EXPECT_LT(r.at("mu").get<double>() * 9.81 * T * T / 2, 0.62) << "run " << i;
      EXPECT_FALSE(ok) << "run " << i << " (mu = " << r.at("mu") << ") cannot be feasible";
    }
  }
  // the campaign exercises the solver, not only the readers' checks
  EXPECT_GE(solved, int(runs.size()) / 2);
  EXPECT_GT(rejected, 0);
  EXPECT_GT(on_purpose, 0);
}

std::string file_text(const std::string& path) {
  const auto text = read_file(path);
  if (!text) ADD_FAILURE() << "cannot open " << path;
  return text.value_or("");
}

// The three experiments with their whole-body checks, from the default run and from a 1-thread run:
// the same plan and, byte for byte, the same joint trajectory and reachability report (the handrail
// plans' checks recover instants from drawn postures and approach the rail along a posture path).
TEST(Determinism, TheWholeBodyTrajectoryDoesNotDependOnTheRunOrTheThreads) {
  const std::string e2e = PROXIMA_E2E_DIR;
  for (const auto& [a, b] :
       {std::pair<std::string, std::string>{e2e + "/stairs_hrp2/gmm/",
                                            e2e + "/determinism/stairs_hrp2_threads1/"},
        {e2e + "/stairs_hrp2_handrail/gmm/", e2e + "/determinism/threads1/"},
        {e2e + "/stairs_talos_handrail/gmm/", e2e + "/determinism/stairs_talos_handrail_threads1/"}}) {
    EXPECT_TRUE(without_times(read_json(a + "solution.json")) ==
                without_times(read_json(b + "solution.json")))
        << b;
    for (const char* f : {"wholebody.csv", "reachability.csv"}) {
      const std::string ta = file_text(a + f), tb = file_text(b + f);
      EXPECT_GT(ta.size(), 1000u) << a << f;
      EXPECT_TRUE(ta == tb) << f << " differs between " << a << " and " << b;
    }
  }
}

class WholeBodyFiles : public ::testing::TestWithParam<std::string> {};

TEST_P(WholeBodyFiles, ReplayThePlansComThroughForwardKinematics) {
  const std::string dir = std::string(PROXIMA_E2E_DIR) + "/" + GetParam() + "/gmm";
  if (GetParam() == "stairs_talos_handrail")
    replay(robots::talos(), dir, GetParam());
  else
    replay(robots::hrp2(), dir, GetParam());
}

INSTANTIATE_TEST_SUITE_P(Examples, WholeBodyFiles,
                         ::testing::Values("stairs_hrp2", "stairs_hrp2_handrail", "stairs_talos_handrail"),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });

INSTANTIATE_TEST_SUITE_P(Examples, SolutionFiles, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           return i.param.example + "_" + i.param.proxy;
                         });

}  // namespace
}  // namespace proxima

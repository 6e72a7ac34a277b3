// examples/stairs_campaign.cpp: a randomized campaign of stairs scenarios through the OCP (issue #14,
// docs/reliability.md#campaign). From a seed, perturbs the shipped scenarios (robot, with or without the
// handrail, steps, riser 0-35 cm, tread, phase durations, mu, proxy), writes each as a scenario file's
// JSON text, reads it back (the reader's checks apply), plans it with a bounded solver and records how
// each run ended. Some runs are infeasible on purpose, in two ways: treads drawn down to 0.22 m, shorter
// than a sole with its margins (the builder must refuse them), and a tenth of the runs on two feet with
// mu = 1e-4, too little friction to carry the CoM up the stairs at all. For these, the horizontal
// impulse is bounded: |F_x| <= mu F_z at every instant and the integral of F_z is m g T (at rest at both
// ends), while going a distance D from rest to rest needs an integral of |F_x| of at least 2 m D / T; so
// D <= mu g T^2 / 2 (0.22 m at most over the default campaign's horizons; tests/e2e checks it run by
// run), against D >= 0.62 m (the start distance and one tread at least) from the first support to the
// last.
//
//   build/examples/stairs_campaign [--runs N] [--seed S] [--max-time S] [--max-iterations N]
//       [--out DIR] [--data DIR] [--quiet]
//
// Writes DIR/campaign.json: the options, then one object per run (its parameters, "outcome": converged,
// acceptable, rejected (the scenario's reader or builder refused it, with the message), infeasible,
// iteration_limit, time_limit, numerical_failure, ..., or "error" for an exception that is not one of
// proxima's), the solver's final residuals, the wall time from the scenario's text to the trajectory,
// and for every solved run the largest dynamics defect and cone violation recomputed from the
// trajectory (ocp/trajectory.hpp), then a summary. Exit code 0 when no run is an "error", no run took
// longer than --max-time plus 5 s, and every converged (acceptable) run is within the solver's primal
// tolerance, 1e-8 (its acceptable one, 1e-6), of the dynamics and the cones; 1 otherwise. tests/e2e
// checks the same from the file.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "proxima/core/random.hpp"
#include "proxima/ocp/planner.hpp"

namespace proxima {
namespace {

struct RunSpec {
  int index = 0;
  std::string robot;
  bool handrail = false, infeasible_on_purpose = false;
  int steps = 1;
  double riser = 0, tread = 0, mu = 0, time_scale = 1;
  ocp::ProxyKind proxy = ocp::ProxyKind::Gmm;
};

/// The shipped scenarios the campaign perturbs: HRP-2 on two feet, HRP-2 and TALOS with the handrail.
struct Bases {
  Scenario hrp2_two_feet, hrp2_handrail, talos_handrail;
};

/// Draws the i-th run from its own stream of the seed (runs are independent of each other's draws).
RunSpec draw_run(std::uint64_t seed, int i) {
  Rng rng(seed, std::uint64_t(i));
  RunSpec r;
  r.index = i;
  r.robot = rng.uniform() < 0.6 ? "hrp2" : "talos";
  r.handrail = rng.uniform() < 0.5;
  r.steps = 1 + int(rng.index(3));
  r.riser = rng.uniform(0.0, 0.35);
  r.tread = rng.uniform(0.22, 0.42);  // HRP-2's sole with its margins needs 0.2812 m, TALOS's 0.2442 m
  r.time_scale = rng.uniform(0.5, 1.5);
  r.mu = rng.uniform(0.05, 1.0);
  const double p = rng.uniform();
  r.proxy = p < 0.55
                ? ocp::ProxyKind::Gmm
                : (p < 0.7 ? ocp::ProxyKind::None : (p < 0.85 ? ocp::ProxyKind::Box : ocp::ProxyKind::Hull));
  if (rng.uniform() < 0.1) {  // infeasible on purpose
    r.infeasible_on_purpose = true;
    r.handrail = false;
    r.steps = 2 + int(rng.index(2));
    r.tread = rng.uniform(0.32, 0.42);
    r.mu = 1e-4;
  }
  return r;
}

Scenario make_scenario(const RunSpec& r, const Bases& b) {
  const Scenario& base =
      r.robot == "hrp2" ? (r.handrail ? b.hrp2_handrail : b.hrp2_two_feet) : b.talos_handrail;
  Scenario s = base;
  s.name = "campaign_" + std::to_string(r.index);
  s.description = "stairs_campaign run " + std::to_string(r.index) + ", from " + base.name;
  StairsGeometry& g = *s.stairs;
  g.steps = r.steps;
  g.riser = r.riser;
  g.tread = r.tread;
  s.plan.mu = r.mu;
  StairsTiming t = std::get<StairsTiming>(s.sequence);
  if (!r.handrail) {
    s.plan.gait = StairsGait::TwoFeet;
    g.has_handrail = false;
    t = std::get<StairsTiming>(b.hrp2_two_feet.sequence);  // experiment 1's timing, for either robot
  }
  t.single_support *= r.time_scale;
  t.double_support *= r.time_scale;
  t.triple_support *= r.time_scale;
  t.initial_rest *= r.time_scale;
  t.final_rest *= r.time_scale;
  s.sequence = t;
  return s;
}

/// The status as an identifier: "converged", "iteration_limit", ..., "non_finite_value".
std::string outcome_name(SolveStatus s) {
  if (s == SolveStatus::NonFiniteValue) return "non_finite_value";
  std::string name = to_string(s);
  std::replace(name.begin(), name.end(), ' ', '_');
  return name;
}

}  // namespace
}  // namespace proxima

int main(int argc, char** argv) {
  using namespace proxima;
  int runs = 200, max_iterations = 300;
  std::uint64_t seed = 20261223;
  double max_time = 10;
  std::string out = "out/stairs_campaign", data = std::string(PROXIMA_SOURCE_DIR) + "/data";
  bool quiet = false;
  CLI::App app{"stairs_campaign: randomized stairs scenarios through the OCP (docs/reliability.md)"};
  app.add_option("--runs", runs, "number of scenarios")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--seed", seed, "seed of the draws")->capture_default_str();
  app.add_option("--max-time", max_time, "the solver's wall-time limit per run, s")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--max-iterations", max_iterations, "the solver's iteration limit per run")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--out", out, "output directory")->capture_default_str();
  app.add_option("--data", data, "folder of the learned proxies")->capture_default_str();
  app.add_flag("--quiet", quiet, "no line per run");
  CLI11_PARSE(app, argc, argv);

  const std::string dir = std::string(PROXIMA_SOURCE_DIR) + "/examples/scenarios/";
  Bases bases;
  try {
    bases.hrp2_two_feet = read_scenario(dir + "hrp2_stairs_10cm.json");
    bases.hrp2_handrail = read_scenario(dir + "hrp2_handrail_15cm.json");
    bases.talos_handrail = read_scenario(dir + "talos_handrail_15cm.json");
  } catch (const Error& e) {
    std::fprintf(stderr, "stairs_campaign: %s\n", e.what());
    return 2;
  }
  constexpr double kTimeMargin = 5;
  nlohmann::ordered_json doc;
  doc["format"] = "proxima.campaign";
  doc["version"] = 1;
  doc["seed"] = seed;
  doc["runs"] = runs;
  doc["max_time_s"] = max_time;
  doc["max_iterations"] = max_iterations;
  doc["time_margin_s"] = kTimeMargin;
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  std::map<std::string, int> outcomes;
  int failures = 0;
  const auto campaign_start = std::chrono::steady_clock::now();
  for (int i = 0; i < runs; ++i) {
    const RunSpec r = draw_run(seed, i);
    nlohmann::ordered_json run = {{"index", i},
                                  {"robot", r.robot},
                                  {"handrail", r.handrail},
                                  {"infeasible_on_purpose", r.infeasible_on_purpose},
                                  {"steps", r.steps},
                                  {"riser", r.riser},
                                  {"tread", r.tread},
                                  {"mu", r.mu},
                                  {"time_scale", r.time_scale},
                                  {"proxy", ocp::to_string(r.proxy)}};
    std::string outcome;
    const auto start = std::chrono::steady_clock::now();
    try {
      const std::string text = scenario_to_json(make_scenario(r, bases));
      ocp::PlanRequest req;
      req.data_dir = data;
      req.proxy = r.proxy;
      req.sqp.max_iterations = max_iterations;
      req.sqp.max_wall_time = max_time;
      ocp::Plan plan = ocp::prepare_plan(scenario_from_json(text, "campaign run " + std::to_string(i)), req);
      ocp::solve_plan(plan);
      const auto& res = plan.result;
      outcome = outcome_name(res.status);
      run["duration_s"] = plan.sequence.duration();
      run["intervals"] = plan.problem->num_intervals();
      run["iterations"] = res.stats.iterations;
      run["floor_restarts"] = plan.floor_log.restarts;       // ocp/floor.hpp: warm starts with added rows
      run["floor_additions"] = plan.floor_log.added.size();  // (phase, end-effector) pairs given rows
      run["primal_infeasibility"] = res.primal_infeasibility;
      run["dual_infeasibility"] = res.dual_infeasibility;
      run["complementarity"] = res.complementarity;
      const double defect = ocp::max_dynamics_defect(plan.trajectory);
      const double cone = ocp::max_cone_violation(plan.trajectory);
      run["max_dynamics_defect"] = std::isfinite(defect) ? nlohmann::ordered_json(defect) : nullptr;
      run["max_cone_violation"] = std::isfinite(cone) ? nlohmann::ordered_json(cone) : nullptr;
      // the tolerances of the status: the solver's strict ones, or its acceptable ones
      const bool solved = res.status == SolveStatus::Converged || res.status == SolveStatus::Acceptable;
      const double tol =
          res.status == SolveStatus::Converged ? req.sqp.tol_primal : req.sqp.acceptable_primal;
      run["tolerance"] = tol;
      if (solved && !(defect <= tol && cone <= tol)) {
        run["failure"] = "solved outside the tolerances";
        ++failures;
      }
    } catch (const Error& e) {
      outcome = "rejected";
      run["message"] = e.what();
    } catch (const std::exception& e) {
      outcome = "error";
      run["message"] = e.what();
      ++failures;
    }
    const double wall = ocp::detail::seconds_since(start);
    run["outcome"] = outcome;
    run["wall_time_s"] = wall;
    if (wall > max_time + kTimeMargin) {
      run["failure"] = "over the time bound";
      ++failures;
    }
    ++outcomes[outcome];
    if (!quiet) {
      std::printf("run %3d: %-5s %-8s %d steps riser %.3f tread %.3f mu %.3f x%.2f %-4s -> %s", i,
                  r.robot.c_str(), r.handrail ? "handrail" : "two feet", r.steps, r.riser, r.tread, r.mu,
                  r.time_scale, ocp::to_string(r.proxy), outcome.c_str());
      if (run.contains("iterations"))
        std::printf(" (%d iterations, %.2f s)", run["iterations"].get<int>(), wall);
      else
        std::printf(" (%.2f s)", wall);
      std::printf("\n");
      std::fflush(stdout);
    }
    list.push_back(std::move(run));
  }
  doc["results"] = std::move(list);
  nlohmann::ordered_json summary;
  for (const auto& [name, count] : outcomes) summary["outcomes"][name] = count;
  summary["failures"] = failures;
  summary["wall_time_s"] = ocp::detail::seconds_since(campaign_start);
  doc["summary"] = summary;
  try {
    std::filesystem::create_directories(out);
    std::ofstream f(out + "/campaign.json");
    PROXIMA_CHECK(f.good(), IoError, "'" << out << "/campaign.json': cannot open the file for writing");
    f << doc.dump(2) << "\n";
    PROXIMA_CHECK(f.good(), IoError, "'" << out << "/campaign.json': write failed");
  } catch (const Error& e) {
    std::fprintf(stderr, "stairs_campaign: %s\n", e.what());
    return 2;
  }
  std::printf("stairs_campaign: %d runs in %.1f s:", runs, summary["wall_time_s"].get<double>());
  for (const auto& [name, count] : outcomes) std::printf(" %s %d,", name.c_str(), count);
  std::printf(" failures %d; wrote %s/campaign.json\n", failures, out.c_str());
  return failures == 0 ? 0 : 1;
}

// kinematics_demo: the two robot models at their reference posture, and a timing of forward
// kinematics + CoM in the 4 end-effector frames (what the sampler evaluates per configuration).
//
//   build/examples/kinematics_demo [--robot talos|hrp2|all] [--samples N]
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>

#include "proxima/kinematics/collision.hpp"
#include "proxima/kinematics/com.hpp"
#include "proxima/kinematics/configuration.hpp"
#include "proxima/robots/hrp2.hpp"
#include "proxima/robots/talos.hpp"

using namespace proxima;

template <class Model>
void describe(const Model& model, int samples) {
  TreeData<double, typename Model::Structure> data(model);
  com_in_end_effectors(model, data, model.reference);
  std::printf(
      "%s: %d joints, nq = %d, nv = %d, %zu frames, mass %.3f kg, %zu capsules, %zu collision pairs\n",
      model.name.c_str(), Model::nj, Model::nq, Model::nv, model.frames.size(), double(model.mass),
      model.capsules.size(), model.collision_pairs.size());
  const double sole_z = 0.5 * (data.end_effector_placement[0].p.z() + data.end_effector_placement[1].p.z());
  std::printf("  reference posture: CoM (%.4f, %.4f, %.4f) m, %.4f m above the soles, self-collision: %s\n",
              data.com.x(), data.com.y(), data.com.z(), data.com.z() - sole_z,
              self_collision(model, data) ? "yes" : "no");
  for (EndEffector e : ee::all) {
    const auto& c = data.com_in_end_effector[index(e)];
    std::printf("  CoM in %s frame (%s): (%+.4f, %+.4f, %+.4f) m\n", to_string(e),
                model.frames[model.end_effector_frames[index(e)]].name.c_str(), c.x(), c.y(), c.z());
  }
  Rng rng(1);
  std::vector<typename Model::ConfigVector> qs;
  for (int k = 0; k < 1024; ++k) qs.push_back(random_configuration(model, rng));
  int free_count = 0;
  for (const auto& q : qs) {
    forward_kinematics(model, data, q);
    free_count += !self_collision(model, data);
  }
  const auto t0 = std::chrono::steady_clock::now();
  double sink = 0;
  for (int k = 0; k < samples; ++k) {
    com_in_end_effectors(model, data, qs[k & 1023]);
    sink += data.com_in_end_effector[0].x();
  }
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "  random configurations inside the limits: %.1f %% free of self-collision;\n"
      "  FK + CoM in 4 frames: %.0f ns per configuration (%d samples; checksum %.3g)\n",
      100.0 * free_count / qs.size(), 1e9 * dt / samples, samples, sink);
}

int main(int argc, char** argv) {
  std::string robot = "all";
  int samples = 1000000;
  CLI::App app{"kinematics_demo: the TALOS and HRP-2 models of proxima"};
  app.add_option("--robot", robot, "talos, hrp2 or all")->check(CLI::IsMember({"talos", "hrp2", "all"}));
  app.add_option("--samples", samples, "configurations for the timing")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  if (robot != "hrp2") describe(robots::talos(), samples);
  if (robot != "talos") describe(robots::hrp2(), samples);
  return 0;
}

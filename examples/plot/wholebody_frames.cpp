// wholebody_frames: the robot's capsules at snapshot instants of a whole-body check, for the filmstrip
// figures (examples/plot/result_figures.py).
//
//   build/examples/wholebody_frames --dir out/stairs_hrp2 [--every 1.0] [--out FILE]
//
// Reads DIR/solution.json (for the robot) and DIR/wholebody.csv, places the robot's collision capsules
// by forward kinematics at the first row and then every `every` seconds, and writes FILE (default
// DIR/frames.csv): t, capsule (its index; -1 for the CoM), ax, ay, az, bx, by, bz, radius.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "proxima/kinematics/collision.hpp"
#include "proxima/ocp/trajectory.hpp"
#include "proxima/robots/hrp2.hpp"
#include "proxima/robots/talos.hpp"

namespace {

using namespace proxima;

template <class Model>
int write_frames(const Model& model, const std::string& csv, double every, const std::string& out) {
  std::ifstream in(csv);
  PROXIMA_CHECK(in.good(), IoError, "wholebody_frames: cannot open '" << csv << "'");
  std::ofstream o(out);
  PROXIMA_CHECK(o.good(), IoError, "wholebody_frames: cannot open '" << out << "' for writing");
  o << "t,capsule,ax,ay,az,bx,by,bz,radius\n";
  TreeData<double, typename Model::Structure> data(model);
  std::string line;
  std::getline(in, line);  // header
  double next = -1;
  int row = 0, frames = 0;
  while (std::getline(in, line)) {
    ++row;
    std::istringstream ls(line);
    std::string cell;
    std::vector<double> v;
    while (std::getline(ls, cell, ',')) v.push_back(std::stod(cell));
    PROXIMA_CHECK(v.size() == std::size_t(1 + Model::nq), ValueError,
                  csv << ": row " << row << " has " << v.size() << " values, expected " << 1 + Model::nq);
    const double t = v[0];
    if (next >= 0 && t < next - 1e-9) continue;
    next = (next < 0 ? t : next) + every;
    typename Model::ConfigVector q;
    for (int k = 0; k < Model::nq; ++k) q(k) = v[std::size_t(1 + k)];
    center_of_mass(model, data, q);
    update_capsules(model, data);
    for (std::size_t c = 0; c < model.capsules.size(); ++c) {
      const Vec3d &a = data.capsule_a[c], &b = data.capsule_b[c];
      o << t << ',' << c << ',' << a.x() << ',' << a.y() << ',' << a.z() << ',' << b.x() << ',' << b.y()
        << ',' << b.z() << ',' << model.capsules[c].radius << '\n';
    }
    const Vec3d& com = data.com;
    o << t << ",-1," << com.x() << ',' << com.y() << ',' << com.z() << ',' << com.x() << ',' << com.y() << ','
      << com.z() << ",0\n";
    ++frames;
  }
  std::printf("wholebody_frames: %d snapshots of %zu capsules written to %s\n", frames, model.capsules.size(),
              out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string dir, out;
  double every = 1.0;
  CLI::App app{"wholebody_frames: the capsules of a whole-body check at snapshot instants"};
  app.add_option("--dir", dir, "output folder of a stairs example (solution.json, wholebody.csv)")
      ->required();
  app.add_option("--every", every, "seconds between snapshots")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--out", out, "output CSV (default DIR/frames.csv)");
  CLI11_PARSE(app, argc, argv);
  if (out.empty()) out = dir + "/frames.csv";
  try {
    const ocp::SolutionFile sol = ocp::read_solution_json(dir + "/solution.json");
    if (sol.info.robot == "hrp2") return write_frames(robots::hrp2(), dir + "/wholebody.csv", every, out);
    if (sol.info.robot == "talos") return write_frames(robots::talos(), dir + "/wholebody.csv", every, out);
    std::fprintf(stderr, "wholebody_frames: robot '%s' has no model in proxima\n", sol.info.robot.c_str());
    return 2;
  } catch (const proxima::Error& e) {
    std::fprintf(stderr, "wholebody_frames: %s\n", e.what());
    return 2;
  }
}

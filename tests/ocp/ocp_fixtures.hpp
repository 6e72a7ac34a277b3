// tests/ocp/ocp_fixtures.hpp: the paper's three experiments as the OCP tests build them.
#pragma once

#include <string>

#include "proxima/core/random.hpp"
#include "proxima/density/io.hpp"
#include "proxima/density/proxy_io.hpp"
#include "proxima/ocp/boundary.hpp"
#include "proxima/ocp/problem.hpp"
#include "proxima/robots/hrp2.hpp"
#include "proxima/robots/talos.hpp"
#include "proxima/scenarios/scenario_io.hpp"
#include "proxima/solver/derivative_check.hpp"

namespace proxima {
namespace test {

struct Experiment {
  const char* scenario;  ///< file in examples/scenarios
  const char* robot;
};
inline const Experiment kExperiments[] = {{"hrp2_stairs_10cm.json", "hrp2"},
                                          {"hrp2_handrail_15cm.json", "hrp2"},
                                          {"talos_handrail_15cm.json", "talos"}};

inline std::string source_path(const std::string& rel) {
  return std::string(PROXIMA_SOURCE_DIR) + "/" + rel;
}

inline const ContactGeometry& geometry_of(const std::string& robot) {
  return robot == "hrp2" ? robots::hrp2_contact_geometry() : robots::talos_contact_geometry();
}

inline ContactSequence sequence_of(const Experiment& e) {
  return to_contact_sequence(read_scenario(source_path(std::string("examples/scenarios/") + e.scenario)),
                             geometry_of(e.robot));
}

inline ocp::BoundaryConditions boundary_of(const Experiment& e, const ContactSequence& seq) {
  return std::string(e.robot) == "hrp2" ? ocp::reference_boundary(robots::hrp2(), seq)
                                        : ocp::reference_boundary(robots::talos(), seq);
}

/// The shipped proxies of a robot, of the given kind.
inline ocp::Proxy proxy_of(const std::string& robot, ocp::ProxyKind kind) {
  ocp::GmmProxy g;
  ocp::BoxProxy b;
  ocp::HullProxy h;
  for (EndEffector e : ee::all) {
    const std::string base = source_path("data/" + robot + "/");
    const std::size_t i = std::size_t(index(e));
    if (kind == ocp::ProxyKind::Gmm)
      g.models[i] = read_gmm_json<3>(base + "gmm_" + to_string(e) + ".json").model;
    if (kind == ocp::ProxyKind::Box)
      b.models[i] = read_box_json(base + "box_" + to_string(e) + ".json").model;
    if (kind == ocp::ProxyKind::Hull)
      h.models[i] = read_hull_json(base + "hull_" + to_string(e) + ".json").model;
  }
  switch (kind) {
    case ocp::ProxyKind::Gmm:
      return ocp::Proxy(g);
    case ocp::ProxyKind::Box:
      return ocp::Proxy(b);
    case ocp::ProxyKind::Hull:
      return ocp::Proxy(h);
    default:
      return ocp::Proxy(ocp::NoProxy{});
  }
}

/// The shipped GMMs of a robot with every end-effector's floor at percentile P of its training samples.
inline ocp::GmmProxy floored_gmms(const std::string& robot, double P) {
  ocp::GmmProxy g;
  for (EndEffector x : ee::all) {
    const auto file = read_gmm_json<3>(source_path("data/" + robot + "/gmm_" + to_string(x) + ".json"));
    g.models[std::size_t(index(x))] = file.model;
    g.floors[std::size_t(index(x))] = log_density_at_percentile(file.info, P);
  }
  return g;
}

/// The OCP's derivatives at w against central differences (solver::check_derivatives), the Hessian at
/// sigma = 0.8 and random multipliers: the equalities' in [-1, 1], the inequalities' in [-1, 0].
inline solver::DerivativeErrors derivative_errors(ocp::CentroidalOcp& p, const solver::Vec& w, Rng& rng) {
  const auto d = p.dims();
  solver::Vec ye(d.m_eq), yi(d.m_ineq);
  for (Index i = 0; i < d.m_eq; ++i) ye(i) = rng.uniform(-1, 1);
  for (Index i = 0; i < d.m_ineq; ++i) yi(i) = -rng.uniform(0, 1);
  return solver::check_derivatives(p, w, 0.8, ye, yi);
}

}  // namespace test
}  // namespace proxima

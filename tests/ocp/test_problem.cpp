// Tests of ocp/problem.hpp, boundary.hpp and trajectory.hpp on the paper's three experiments (coarse
// grids so that the dense finite differences stay small): the gradient, both Jacobians and the exact
// Lagrangian Hessian (with the RK4 second-order sensitivities and the cone curvature) against central
// differences at random points, for every proxy kind with shipped files; the boundary states against
// an independent use of the kinematics; the initial guess is not a solution; a solve converges with
// the boundary states, dynamics and cones satisfied.
#include <gtest/gtest.h>

#include <filesystem>

#include "ocp/ocp_fixtures.hpp"
#include "proxima/core/random.hpp"
#include "proxima/kinematics/com.hpp"
#include "proxima/kinematics/forward.hpp"
#include "proxima/ocp/planner.hpp"
#include "proxima/ocp/trajectory.hpp"
#include "proxima/solver/derivative_check.hpp"
#include "proxima/solver/sqp.hpp"

namespace proxima {
namespace {

using ocp::ProxyKind;

std::vector<ProxyKind> kinds_with_files(const std::string& robot) {
  std::vector<ProxyKind> k = {ProxyKind::None, ProxyKind::Gmm};
  if (std::filesystem::exists(test::source_path("data/" + robot + "/box_rf.json")))
    k.push_back(ProxyKind::Box);
  if (std::filesystem::exists(test::source_path("data/" + robot + "/hull_rf.json")))
    k.push_back(ProxyKind::Hull);
  return k;
}

// A random point near the initial guess: states moved by up to 5 cm (0.1 in velocity and momentum),
// forces by up to 10 % of the weight per point, normal forces kept > 0.
solver::Vec random_point(const ocp::CentroidalOcp& p, Rng& rng) {
  solver::Vec w(p.dims().n);
  p.initial_guess(w);
  const auto& L = p.layout();
  for (Index k = 0; k <= p.num_intervals(); ++k) {
    for (int i = 0; i < 9; ++i) w(L.x_offset(k) + i) += rng.uniform(-1, 1) * (i < 3 ? 0.05 : 0.1);
    if (k == p.num_intervals()) break;
    const auto& s = p.stage(k);
    for (Index j = 0; j < s.num_points(); ++j) {
      Vec3d u = w.segment<3>(L.u_offset(k) + 3 * j);
      u += 0.1 / double(s.num_points()) * Vec3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
      const Vec3d n = s.cones[std::size_t(j)].cone().normal();
      if (n.dot(u) < 0.02) u += (0.02 - n.dot(u)) * n;
      w.segment<3>(L.u_offset(k) + 3 * j) = u;
    }
  }
  return w;
}

TEST(CentroidalOcp, DerivativesMatchFiniteDifferencesOnEveryExperiment) {
  Rng rng(21);
  for (const auto& e : test::kExperiments) {
    const ContactSequence seq = test::sequence_of(e);
    for (ProxyKind kind : kinds_with_files(e.robot)) {
      ocp::OcpOptions opt;
      opt.dt = 0.6;
      opt.min_normal_force = 2;
      ocp::CentroidalOcp p(seq, test::geometry_of(e.robot).mass, test::proxy_of(e.robot, kind),
                           test::boundary_of(e, seq), opt);
      const solver::Vec w = random_point(p, rng);
      const auto err = test::derivative_errors(p, w, rng);
      SCOPED_TRACE(std::string(e.scenario) + " proxy " + ocp::to_string(kind));
      EXPECT_LT(err.gradient, 1e-7);
      EXPECT_LT(err.jacobian_eq, 1e-7);
      EXPECT_LT(err.jacobian_ineq, 1e-7);
      EXPECT_LT(err.hessian, 1e-6);
    }
  }
}

// OcpOptions::wh weighs a gripper's -log p_i and nothing else: at the same random point of experiment
// 2, the objective with wh = 3 exceeds the one with wh = 1 by twice the grippers' rectangle-rule sum
// h_k (-log p_i(R_i^T (c_k - p_i))), evaluated here from the mixtures directly; on experiment 1 (feet
// only) the two objectives are equal. A negative or non-finite weight is refused, naming wh.
TEST(CentroidalOcp, GripperWeightScalesOnlyTheGrippersLogDensities) {
  Rng rng(8);
  for (int e : {0, 1}) {
    const auto& ex = test::kExperiments[std::size_t(e)];
    const ContactSequence seq = test::sequence_of(ex);
    auto make = [&](double wh) {
      ocp::OcpOptions opt;
      opt.dt = 0.6;
      opt.wh = wh;
      return ocp::CentroidalOcp(seq, test::geometry_of(ex.robot).mass,
                                test::proxy_of(ex.robot, ProxyKind::Gmm), test::boundary_of(ex, seq), opt);
    };
    ocp::CentroidalOcp p1 = make(1), p3 = make(3);
    const solver::Vec w = random_point(p1, rng);
    double f1 = 0, f3 = 0;
    ASSERT_TRUE(p1.objective(w, f1));
    ASSERT_TRUE(p3.objective(w, f3));
    double grippers = 0;
    int terms = 0;
    for (Index k = 0; k < p1.num_intervals(); ++k) {
      const auto& s = p1.stage(k);
      const Vec3d c = w.segment<3>(p1.layout().x_offset(k));
      for (const auto& f : s.frames) {
        if (is_foot(f.ee)) continue;
        const GmmModel<double, 3>& g = *p1.proxy().gmm(f.ee);
        GmmData<double, 3> gd(g);
        grippers += s.h * -log_pdf(g, gd, Vec3d(f.R.transpose() * (c - f.p)));
        ++terms;
      }
    }
    SCOPED_TRACE(ex.scenario);
    if (e == 0) {
      EXPECT_EQ(terms, 0);
      EXPECT_EQ(f3, f1);
    } else {
      EXPECT_GT(terms, 0);
      EXPECT_GT(std::abs(grippers), 1e-3);
      EXPECT_NEAR(f3 - f1, 2 * grippers, 1e-10 * (1 + std::abs(f1)));
    }
  }
  for (double bad : {-1.0, std::nan(""), HUGE_VAL}) {
    const auto& ex = test::kExperiments[1];
    const ContactSequence seq = test::sequence_of(ex);
    ocp::OcpOptions opt;
    opt.wh = bad;
    try {
      ocp::CentroidalOcp p(seq, test::geometry_of(ex.robot).mass, test::proxy_of(ex.robot, ProxyKind::Gmm),
                           test::boundary_of(ex, seq), opt);
      ADD_FAILURE() << "wh = " << bad << " accepted";
    } catch (const ValueError& e) {
      EXPECT_NE(std::string(e.what()).find("wh"), std::string::npos) << e.what();
    }
  }
}

// The gmm proxy with its floor rows log p_i(c_i) - tau_i >= 0 (tau_i each file's 50th percentile, so
// that some rows are violated and some not at a random point near the initial guess): the rows' values
// against the mixture evaluated independently, their Jacobian and curvature against central differences.
TEST(CentroidalOcp, LogDensityFloorRowsAndTheirDerivativesMatchFiniteDifferences) {
  Rng rng(22);
  for (const auto& e : test::kExperiments) {
    const ContactSequence seq = test::sequence_of(e);
    const ocp::GmmProxy g = test::floored_gmms(e.robot, 50);
    for (EndEffector x : ee::all) ASSERT_TRUE(std::isfinite(g.floors[std::size_t(index(x))]));
    ocp::OcpOptions opt;
    opt.dt = 0.6;
    opt.min_normal_force = 2;
    ocp::CentroidalOcp p(seq, test::geometry_of(e.robot).mass, ocp::Proxy(g), test::boundary_of(e, seq), opt);
    const auto d = p.dims();
    const solver::Vec w = random_point(p, rng);
    // the rows: one per end-effector in contact per interval, after each stage's cone rows
    solver::Vec gv(d.m_ineq);
    ASSERT_TRUE(p.constraints_ineq(w, gv));
    int rows = 0, violated = 0;
    for (Index k = 0; k < p.num_intervals(); ++k) {
      const auto& s = p.stage(k);
      ASSERT_EQ(Index(s.num_proxy_rows), Index(s.frames.size()));
      const Vec3d c = w.segment<3>(p.layout().x_offset(k));
      for (std::size_t i = 0; i < s.frames.size(); ++i) {
        const auto& f = s.frames[i];
        const auto& m = *g.models[std::size_t(index(f.ee))];
        GmmData<double, 3> md(m);
        const double expected =
            log_pdf(m, md, Vec3d(f.R.transpose() * (c - f.p))) - g.floors[std::size_t(index(f.ee))];
        EXPECT_NEAR(gv(p.ineq_row(k) + s.num_cone_rows + Index(i)), expected,
                    1e-12 * (1 + std::abs(expected)));
        ++rows;
        violated += expected < 0;
      }
    }
    SCOPED_TRACE(std::string(e.scenario) + ": " + std::to_string(violated) + " of " + std::to_string(rows) +
                 " floor rows violated");
    EXPECT_GT(violated, 0);  // the derivatives are checked on both sides of the floors
    EXPECT_LT(violated, rows);
    const auto err = test::derivative_errors(p, w, rng);
    EXPECT_LT(err.gradient, 1e-7);
    EXPECT_LT(err.jacobian_ineq, 1e-7);
    EXPECT_LT(err.hessian, 1e-6);
  }
}

// gradient() evaluates the mixtures' Hessians with their gradients and hessian() at the same point uses
// them: the values are bit for bit those of a Hessian evaluated alone, and after a new point (without a
// gradient there) the stored ones are not used.
// The OCP of experiment e with the given proxy, intervals of at most dt, the other options default.
ocp::CentroidalOcp ocp_of(const test::Experiment& e, ProxyKind kind, double dt) {
  const ContactSequence seq = test::sequence_of(e);
  ocp::OcpOptions opt;
  opt.dt = dt;
  return ocp::CentroidalOcp(seq, test::geometry_of(e.robot).mass, test::proxy_of(e.robot, kind),
                            test::boundary_of(e, seq), opt);
}

TEST(CentroidalOcp, HessianReusesTheGradientsMixtureEvaluationOnlyAtTheSamePoint) {
  Rng rng(5);
  // experiment 2: feet and a hand, two or three mixtures per stage
  ocp::CentroidalOcp p = ocp_of(test::kExperiments[1], ProxyKind::Gmm, 0.6);
  const auto d = p.dims();
  const solver::Vec w1 = random_point(p, rng), w2 = random_point(p, rng);
  solver::Vec ye(d.m_eq), yi(d.m_ineq), g(d.n);
  for (Index i = 0; i < d.m_eq; ++i) ye(i) = rng.uniform(-1, 1);
  for (Index i = 0; i < d.m_ineq; ++i) yi(i) = -rng.uniform(0, 1);
  solver::SparsityPattern hp;
  p.hessian_pattern(hp);
  solver::Vec h_after_gradient(hp.nnz()), h_alone(hp.nnz()), h_other(hp.nnz());
  p.new_point(w1);
  ASSERT_TRUE(p.gradient(w1, g));
  ASSERT_TRUE(p.hessian(w1, 0.7, ye, yi, h_after_gradient));
  p.new_point(w1);
  ASSERT_TRUE(p.hessian(w1, 0.7, ye, yi, h_alone));
  EXPECT_EQ((h_after_gradient - h_alone).lpNorm<Eigen::Infinity>(), 0.0);
  p.new_point(w2);
  ASSERT_TRUE(p.hessian(w2, 0.7, ye, yi, h_other));
  EXPECT_GT((h_other - h_alone).lpNorm<Eigen::Infinity>(), 1e-6);  // the points' Hessians differ
  p.new_point(w1);  // w1's gradient stores w1's mixture Hessians; after w2's signal they are not used
  ASSERT_TRUE(p.gradient(w1, g));
  p.new_point(w2);
  ASSERT_TRUE(p.hessian(w2, 0.7, ye, yi, h_after_gradient));
  EXPECT_EQ((h_after_gradient - h_other).lpNorm<Eigen::Infinity>(), 0.0);
}

// The OCP declares each equality row's stage (MultipleShootingRows); on these problems the declared
// stages order the KKT exactly as deriving them from each row's leftmost variable did.
TEST(CentroidalOcp, DeclaredRowStagesGiveTheDerivedStageOrdering) {
  for (const auto& e : test::kExperiments) {
    const ocp::CentroidalOcp p = ocp_of(e, ProxyKind::None, 0.3);
    const auto d = p.dims();
    solver::SparsityPattern jac;
    p.jacobian_eq_pattern(jac);
    std::vector<Index> stages = p.variable_stages();
    const std::vector<Index> derived = solver::detail::natural_order(jac, stages, d.n, d.m_eq);
    const std::vector<Index> rows = p.equality_row_stages();
    ASSERT_EQ(Index(rows.size()), d.m_eq);
    EXPECT_EQ(rows.front(), 0);
    EXPECT_EQ(rows.back(), p.num_intervals());
    stages.insert(stages.end(), rows.begin(), rows.end());
    EXPECT_EQ(solver::detail::natural_order(jac, stages, d.n, d.m_eq), derived) << e.scenario;
    EXPECT_EQ(p.rows().num_inequality(), d.m_ineq);
  }
}

// c0 from the world CoM and the world foot placements of forward kinematics at the reference posture:
// the rigid motion taking the robot's foot frame onto the contact placement, applied to the CoM.
template <class Model>
Vec3d com_standing_on(const Model& model, const Phase& ph) {
  TreeData<double, typename Model::Structure> data(model);
  forward_kinematics(model, data, model.reference);
  update_frame_placements(model, data);
  const Vec3d com = center_of_mass(model, data);
  Vec3d sum = Vec3d::Zero();
  int n = 0;
  for (const auto& c : ph.contacts) {
    if (!is_foot(c.ee)) continue;
    const auto& M = data.frame_placement[std::size_t(model.end_effector_frames[std::size_t(index(c.ee))])];
    sum += c.placement.R * (M.R.transpose() * (com - M.p)) + c.placement.p;
    ++n;
  }
  return sum / n;
}

TEST(CentroidalOcp, BoundaryStatesAreTheReferencePostureOnTheSupports) {
  for (const auto& e : test::kExperiments) {
    const ContactSequence seq = test::sequence_of(e);
    const auto bc = test::boundary_of(e, seq);
    const bool hrp2 = std::string(e.robot) == "hrp2";
    const Vec3d c0 =
        hrp2 ? com_standing_on(robots::hrp2(), seq.phase(0)) : com_standing_on(robots::talos(), seq.phase(0));
    const Vec3d c1 = hrp2 ? com_standing_on(robots::hrp2(), seq.phase(seq.size() - 1))
                          : com_standing_on(robots::talos(), seq.phase(seq.size() - 1));
    EXPECT_LT((bc.c_initial - c0).norm(), 1e-12) << e.scenario;
    EXPECT_LT((bc.c_final - c1).norm(), 1e-12) << e.scenario;
    // the CoM stands above the feet at a humanoid's height
    EXPECT_GT(bc.c_initial.z() - seq.phase(0).contacts[0].placement.p.z(), 0.5);
  }
}

TEST(CentroidalOcp, SolvesACoarseExperimentOne) {
  const auto& e = test::kExperiments[0];
  const ContactSequence seq = test::sequence_of(e);
  const auto bc = test::boundary_of(e, seq);
  ocp::OcpOptions opt;
  opt.dt = 0.2;
  opt.min_normal_force = 5;
  ocp::CentroidalOcp p(seq, test::geometry_of(e.robot).mass, test::proxy_of(e.robot, ProxyKind::Gmm), bc,
                       opt);
  solver::Vec w0(p.dims().n), c(p.dims().m_eq);
  p.initial_guess(w0);
  ASSERT_TRUE(p.constraints_eq(w0, c));
  EXPECT_GT(c.cwiseAbs().maxCoeff(), 1e-2);  // the initial guess is not a solution
  solver::SqpSolver sqp(p);
  const auto r = sqp.solve();
  ASSERT_EQ(r.status, SolveStatus::Converged);
  const auto tr = ocp::extract_trajectory(p, r.w);
  EXPECT_LT(ocp::max_dynamics_defect(tr), 1e-8);
  EXPECT_LT(ocp::max_cone_violation(tr), 1e-8);
  EXPECT_LT((tr.nodes.front().x.head<3>() - bc.c_initial).norm(), 1e-8);
  EXPECT_LT(tr.nodes.front().x.tail<6>().norm(), 1e-8);
  EXPECT_LT((tr.nodes.back().x.head<3>() - bc.c_final).norm(), 1e-8);
  EXPECT_LT(tr.nodes.back().x.tail<6>().norm(), 1e-8);
  Vec3d F = Vec3d::Zero();  // zero CoM acceleration on the last interval
  for (const auto& ct : tr.nodes[tr.nodes.size() - 2].contacts)
    for (const auto& f : ct.forces) F += f;
  EXPECT_LT((F / tr.mass + tr.gravity).norm(), 1e-7);
}

// The planner's floor at the 5th percentile, placed where needed (the default) and everywhere: on a
// coarse experiment 2 (whose gmm plan without the floor has nodes below it, docs/ocp.md#log-density-floor),
// each solve converges with every contact node's log p_i(c_i) at or above the 5th percentile of
// end-effector i's training samples; a percentile outside [0, 100] is refused; the proxies without a
// log-density ignore the floor.
TEST(Planner, LogDensityFloorHoldsAtEveryContactNode) {
  ocp::PlanRequest req;
  req.scenario_path = test::source_path("examples/scenarios/hrp2_handrail_15cm.json");
  req.data_dir = test::source_path("data");
  req.ocp.dt = 0.2;
  req.log_density_floor = 150;
  try {
    ocp::prepare_plan(req);
    ADD_FAILURE() << "a floor at the 150th percentile was accepted";
  } catch (const ValueError& err) {
    EXPECT_NE(std::string(err.what()).find("log_density_floor"), std::string::npos) << err.what();
  }
  req.log_density_floor = 5;
  req.proxy = ProxyKind::Box;
  const ocp::Plan box = ocp::prepare_plan(req);
  EXPECT_TRUE(std::isnan(box.log_density_floor));
  req.log_density_floor = std::numeric_limits<double>::quiet_NaN();
  const ocp::Plan box_without = ocp::prepare_plan(req);
  EXPECT_EQ(box.problem->dims().m_ineq, box_without.problem->dims().m_ineq);  // the same rows
  req.log_density_floor = 5;
  req.proxy = ProxyKind::Gmm;
  for (ocp::FloorPlacement where : {ocp::FloorPlacement::Adaptive, ocp::FloorPlacement::Everywhere}) {
    SCOPED_TRACE(ocp::to_string(where));
    req.floor.placement = where;
    ocp::Plan plan = ocp::prepare_plan(req);
    ocp::solve_plan(plan);
    ASSERT_EQ(plan.result.status, SolveStatus::Converged);
    int checked = 0;
    for (const auto& node : plan.trajectory.nodes) {
      if (node.contacts.empty() || &node == &plan.trajectory.nodes.back()) continue;
      const Vec3d c = node.x.head<3>();
      for (const auto& ct : node.contacts) {
        const auto& file = *plan.gmm[std::size_t(index(ct.ee))];
        GmmData<double, 3> d(file.model);
        const double lp = log_pdf(file.model, d, Vec3d(ct.placement.R.transpose() * (c - ct.placement.p)));
        EXPECT_GE(lp, log_density_at_percentile(file.info, 5) - 1e-7)
            << to_string(ct.ee) << " at t = " << node.t;
        ++checked;
      }
    }
    EXPECT_GT(checked, 100);
  }
}

}  // namespace
}  // namespace proxima

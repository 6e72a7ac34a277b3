// Tracking a plan (wholebody/track.hpp): the instants hold every node time, the CoM target is the
// plan's exact flow, a swaying plan is tracked to the last instant, and wholebody.csv replayed through
// the library's forward kinematics gives back the plan's CoM; an instant the warm start missed is
// recovered from the reference posture or from postures drawn around it, and a stretch the forward
// pass missed is reached backward from the instant after it; a hand reaches its first
// contact along the straight joint-space path of posture_path; solution.json reads back what was
// written.
#include <gtest/gtest.h>

#include <sstream>

#include "proxima/robots/hrp2.hpp"
#include "proxima/wholebody/acceleration.hpp"
#include "proxima/wholebody/outputs.hpp"
#include "proxima/wholebody/track.hpp"

namespace proxima {
namespace {

/// HRP-2 standing on flat ground for `duration` s: one double-support phase.
ContactSequence standing_sequence(double duration) {
  const ContactGeometry& g = robots::hrp2_contact_geometry();
  Phase ph;
  ph.duration = duration;
  for (EndEffector e : {ee::RF, ee::LF}) {
    Contact c;
    c.ee = e;
    c.placement = SE3d(Mat3d::Identity(), Vec3d(0, e == ee::RF ? -0.1 : 0.1, 0));
    for (const Vec3d& p : g.contact_points(e)) c.points.push_back(ContactPoint{p, Vec3d::UnitZ()});
    ph.contacts.push_back(c);
  }
  return ContactSequence({ph});
}

/// The CoM of the reference posture standing with its right foot on the sequence's first placement
/// (the feet are 0.2 m apart, as in the reference posture).
Vec3d reference_standing_com(const ContactSequence& seq) {
  const auto& model = robots::hrp2();
  const auto q = wholebody::reference_on(model, ee::RF, seq.phase(0).find(ee::RF)->placement);
  robots::Hrp2Data<double> data(model);
  return center_of_mass(model, data, q);
}

/// A plan swaying sideways and down then back: nodes every h s, each interval's acceleration constant
/// (+a, -a, -a, +a over the four quarters), the forces those accelerations need (on the first point of
/// the right foot: the IK reads only their sum), the CoM and velocity by the exact flow.
ocp::Trajectory sway(const ContactSequence& seq, const Vec3d& c0, double h, const Vec3d& a) {
  ocp::Trajectory tr;
  tr.mass = robots::hrp2_contact_geometry().mass;
  const int n = int(std::lround(seq.duration() / h));
  Vec3d c = c0, v = Vec3d::Zero();
  for (int k = 0; k <= n; ++k) {
    ocp::TrajectoryNode node;
    node.t = k * h;
    node.x.head<3>() = c;
    node.x.segment<3>(3) = v;
    const double quarter = double(k) / n;
    const Vec3d acc = (quarter < 0.25 || quarter >= 0.75) ? a : Vec3d(-a);
    for (const Contact& ct : seq.phase(0).contacts) {
      ocp::ContactState cs;
      cs.ee = ct.ee;
      cs.placement = ct.placement;
      cs.mu = ct.mu;
      for (Index p = 0; p < ct.num_points(); ++p) {
        cs.points.push_back(ct.world_point(p));
        cs.normals.push_back(ct.world_normal(p));
        if (k < n) cs.forces.push_back(Vec3d::Zero());
      }
      node.contacts.push_back(cs);
    }
    if (k < n) node.contacts[0].forces[0] = tr.mass * (acc - tr.gravity);
    tr.nodes.push_back(node);
    c += h * v + 0.5 * h * h * acc;
    v += h * acc;
  }
  return tr;
}

TEST(TrackingInstants, HoldEveryNodeTimeAndIncrease) {
  const ContactSequence seq = standing_sequence(1.0);
  const ocp::Trajectory tr = sway(seq, Vec3d(0, 0, 0.7), 1.0 / 30, Vec3d::Zero());
  const std::vector<double> t = wholebody::tracking_instants(tr, 100);
  for (const auto& n : tr.nodes) EXPECT_NE(std::find(t.begin(), t.end(), n.t), t.end()) << n.t;
  for (std::size_t i = 1; i < t.size(); ++i) {
    EXPECT_GT(t[i], t[i - 1]);
    EXPECT_LE(t[i] - t[i - 1], 0.01 + 1e-12);
  }
  EXPECT_EQ(t.front(), 0.0);
  EXPECT_EQ(t.back(), tr.nodes.back().t);
  // 101 grid instants, plus the node times off the grid (k/30 for k not a multiple of 3)
  EXPECT_EQ(t.size(), 101u + 20u);
  EXPECT_THROW(wholebody::tracking_instants(tr, 0), ValueError);
}

TEST(PlanCom, IsTheExactFlowOfTheIntervalsForces) {
  const ContactSequence seq = standing_sequence(1.0);
  const Vec3d a(0.3, -0.8, 0.5);
  const double h = 0.05;
  const ocp::Trajectory tr = sway(seq, Vec3d(0.01, 0, 0.7), h, a);
  for (std::size_t k = 0; k < tr.nodes.size(); ++k)
    EXPECT_LT((wholebody::plan_com(tr, tr.nodes[k].t) - tr.nodes[k].x.head<3>()).norm(), 1e-13) << k;
  // between nodes: c_k + s v_k + s^2/2 a_k, and continuous at the next node
  for (std::size_t k = 0; k + 1 < tr.nodes.size(); ++k) {
    const auto& n = tr.nodes[k];
    const double s = 0.37 * h;
    const Vec3d acc = (double(k) / (tr.nodes.size() - 1) < 0.25 || double(k) / (tr.nodes.size() - 1) >= 0.75)
                          ? a
                          : Vec3d(-a);
    const Vec3d expected = n.x.head<3>() + s * n.x.segment<3>(3) + 0.5 * s * s * acc;
    EXPECT_LT((wholebody::plan_com(tr, n.t + s) - expected).norm(), 1e-12) << k;
    EXPECT_LT((wholebody::plan_com(tr, tr.nodes[k + 1].t - 1e-12) - tr.nodes[k + 1].x.head<3>()).norm(),
              1e-9);
  }
}

std::vector<std::vector<std::string>> split_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> row;
    std::istringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) row.push_back(cell);
    rows.push_back(row);
  }
  return rows;
}

TEST(TrackPlan, ReachesASwayingPlanAndItsCsvReplaysThePlansCom) {
  const auto& model = robots::hrp2();
  const ContactSequence seq = standing_sequence(1.0);
  const Vec3d c0 = reference_standing_com(seq);
  // sideways and downwards: 2.5 cm and 1.3 cm at the middle
  const ocp::Trajectory tr = sway(seq, c0, 0.05, Vec3d(0.0, 0.4, -0.2));
  const auto m = wholebody::track_plan(model, tr, seq);
  ASSERT_EQ(m.t.size(), 101u);
  EXPECT_EQ(m.summary.instants, 101);
  EXPECT_EQ(m.summary.reachable, 101);
  EXPECT_DOUBLE_EQ(m.summary.reachable_fraction, 1.0);
  EXPECT_LT(m.summary.max_com_error, 1e-6);
  EXPECT_LT(m.summary.max_position_error, 1e-6);
  EXPECT_GE(m.summary.min_joint_limit_margin, 0.0);
  EXPECT_GT(m.summary.min_capsule_distance, 0.0);

  // replay: every row of wholebody.csv through forward kinematics
  const auto rows = split_csv(wholebody::wholebody_csv_text(model, m));
  ASSERT_EQ(rows.size(), m.t.size() + 1);
  ASSERT_EQ(rows[0].size(), std::size_t(8 + robots::Hrp2Structure::nj));
  EXPECT_EQ(rows[0][0], "t");
  EXPECT_EQ(rows[0][7], "base_qw");
  for (int j = 0; j < robots::Hrp2Structure::nj; ++j)
    EXPECT_EQ(rows[0][std::size_t(8 + j)], model.joint_names[std::size_t(j)]);
  robots::Hrp2Data<double> data(model);
  double worst = 0;
  std::size_t nodes_seen = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), rows[0].size());
    const double t = std::stod(rows[i][0]);
    robots::Hrp2Model<double>::ConfigVector q;
    for (int k = 0; k < q.size(); ++k) q(k) = std::stod(rows[i][std::size_t(1 + k)]);
    center_of_mass(model, data, q);
    worst = std::max(worst, (data.com - wholebody::plan_com(tr, t)).norm());
    for (const auto& n : tr.nodes)
      if (n.t == t) {
        ++nodes_seen;
        EXPECT_LT((data.com - n.x.head<3>()).norm(), 1e-3) << "node time " << t;
      }
  }
  EXPECT_EQ(nodes_seen, tr.nodes.size());
  EXPECT_LT(worst, 1e-6);
  // the feet never left their placements and the motion is continuous
  for (std::size_t i = 1; i < m.q.size(); ++i)
    EXPECT_LT((m.q[i] - m.q[i - 1]).cwiseAbs().maxCoeff(), 0.05) << i;

  // every instant reached forward: the backward pass has nothing to fill and changes nothing
  EXPECT_EQ(m.summary.back_filled, 0);
  EXPECT_EQ(wholebody::ik_summary_json(m.summary)["back_filled_instants"].get<int>(), 0);
  wholebody::TrackOptions forward_only;
  forward_only.backward_fill = false;
  const auto f = wholebody::track_plan(model, tr, seq, forward_only);
  ASSERT_EQ(f.q.size(), m.q.size());
  for (std::size_t i = 0; i < m.q.size(); ++i) {
    EXPECT_EQ(f.q[i], m.q[i]) << i;
    EXPECT_EQ(f.reports[i].evaluations, m.reports[i].evaluations) << i;
  }
}

/// HRP-2's CoM and feet in a posture just off the reference one (each joint moved by 0.02 sin(1 + j)),
/// the right foot at (0.3, -0.1, 0.15): a target the reference posture reaches.
wholebody::IkTarget near_reference_target() {
  const auto& model = robots::hrp2();
  const SE3d rf(Mat3d::Identity(), Vec3d(0.3, -0.1, 0.15));
  auto q_true = wholebody::reference_on(model, ee::RF, rf);
  for (int j = 0; j < robots::Hrp2Structure::nj; ++j) q_true(7 + j) += 0.02 * std::sin(1.0 + j);
  robots::Hrp2Data<double> data(model);
  com_in_end_effectors(model, data, q_true);
  wholebody::IkTarget target;
  target.com = data.com;
  for (EndEffector e : {ee::RF, ee::LF})
    target.placement[std::size_t(index(e))] = data.end_effector_placement[std::size_t(index(e))];
  return target;
}

// The recovery of an instant the warm start missed (detail::recover): from a warm start a metre away
// and turned half a turn, a target made by forward kinematics near the reference posture is reached
// from the reference posture on the right foot, q and the report replaced, the evaluations of both
// counted; a CoM half a metre above the standing one is not, and q is left as it was.
TEST(TrackPlan, RecoveryReachesFromTheReferencePostureOrLeavesTheWarmSolution) {
  const auto& model = robots::hrp2();
  using St = robots::Hrp2Structure;
  wholebody::InverseKinematics<St> ik(model);
  wholebody::IkTarget target = near_reference_target();
  robots::Hrp2Data<double> data(model);
  auto q = model.reference;
  q.head<3>() = Vec3d(1.3, 0.8, 0.9);
  q.segment<4>(3) << 0, 0, 1, 0;  // half a turn about z
  const auto q_far = q;
  wholebody::IkReport report;
  report.evaluations = 7;  // what the warm start spent
  wholebody::TrackOptions options;
  options.recovery_solves = 4;
  options.recovery_starts = 0;  // the reference posture alone
  ASSERT_TRUE(wholebody::detail::recover(model, ik, target, options, 1, q, report));
  EXPECT_TRUE(report.reachable);
  EXPECT_LT(report.com_error, 1e-6);
  EXPECT_LT(report.position_error, 1e-6);
  EXPECT_GT(report.evaluations, 7);
  com_in_end_effectors(model, data, q);  // q itself reaches the target
  EXPECT_LT((data.com - target.com).norm(), 1e-6);
  for (EndEffector e : {ee::RF, ee::LF})
    EXPECT_LT(
        (data.end_effector_placement[std::size_t(index(e))].p - target.placement[std::size_t(index(e))]->p)
            .norm(),
        1e-6);

  target.com.z() += 0.5;  // out of reach with both feet down
  q = q_far;
  report = wholebody::IkReport{};
  report.evaluations = 3;
  options.recovery_solves = 2;
  options.recovery_starts = 2;
  EXPECT_FALSE(wholebody::detail::recover(model, ik, target, options, 1, q, report));
  EXPECT_FALSE(report.reachable);
  EXPECT_GT(report.evaluations, 3);
  EXPECT_EQ(q, q_far);
}

// The postures a recovery draws after the reference one (TrackOptions::recovery_starts): tried only
// when the reference posture failed, each a run of its own, and drawn from the instant's stream, so
// that the same instant spends the same evaluations whatever came before; q is left as it was when
// none reaches.
TEST(TrackPlan, RecoveryDrawsItsPosturesFromTheInstantsStreamOnlyAfterTheReferenceFailed) {
  const auto& model = robots::hrp2();
  using St = robots::Hrp2Structure;
  wholebody::InverseKinematics<St> ik(model);
  wholebody::IkTarget target = near_reference_target();
  auto q_far = model.reference;
  q_far.head<3>() = Vec3d(1.3, 0.8, 0.9);
  auto run = [&](const wholebody::TrackOptions& o, std::size_t instant, bool& found) {
    auto q = q_far;
    wholebody::IkReport r;
    found = wholebody::detail::recover(model, ik, target, o, instant, q, r);
    return std::make_pair(q, r.evaluations);
  };
  wholebody::TrackOptions none, drawn;
  none.recovery_starts = 0;
  drawn.recovery_starts = 3;
  bool f0 = false, f1 = false;
  // reachable from the reference posture: the drawn postures are never tried
  const auto a = run(none, 7, f0), b = run(drawn, 7, f1);
  EXPECT_TRUE(f0 && f1);
  EXPECT_EQ(a.second, b.second);
  EXPECT_EQ(a.first, b.first);

  target.com.z() += 0.5;  // out of reach: every drawn posture is a run of its own
  const auto c = run(none, 7, f0), d = run(drawn, 7, f1), e = run(drawn, 7, f1), g = run(drawn, 8, f1);
  EXPECT_FALSE(f0 || f1);
  EXPECT_GT(d.second, c.second);
  // c tried the reference posture on each of the two feet: each drawn posture costs at most twice that
  EXPECT_LE(d.second - c.second, 3 * 2 * (c.second / 2));
  EXPECT_EQ(d.second, e.second);  // the same instant, the same draws
  EXPECT_EQ(d.first, q_far);      // q left as it was
  EXPECT_EQ(g.first, q_far);
}

// The backward pass (detail::fill_backward) on ten instants of a slow sway near the reference posture,
// each first solved forward and reachable. Instants 2-6, 8 and 9 are then spoiled (q a metre away,
// marked unreachable) and instant 3's CoM is raised out of reach. The pass reaches 6, 5 and 4 from the
// instant after each, tries 3 and fails, and leaves 2, 8 and 9 as they were: it starts only from a
// reachable instant.
TEST(TrackPlan, BackwardPassReachesAStretchFromTheReachableInstantAfterIt) {
  const auto& model = robots::hrp2();
  using St = robots::Hrp2Structure;
  wholebody::InverseKinematics<St> ik(model);
  const int n = 10;
  std::vector<wholebody::IkTarget> targets(n, near_reference_target());
  wholebody::WholeBodyMotion<St> out;
  auto q = wholebody::reference_on(model, ee::RF, *targets[0].placement[std::size_t(index(ee::RF))]);
  for (int i = 0; i < n; ++i) {
    targets[std::size_t(i)].com += Vec3d(0.0, 0.002 * i, -0.001 * i);
    wholebody::IkReport r;
    for (int k = 0; k < 8 && !r.reachable; ++k) r = ik.solve(targets[std::size_t(i)], q);
    ASSERT_TRUE(r.reachable) << "instant " << i;
    out.t.push_back(0.01 * i);
    out.q.push_back(q);
    out.reports.push_back(r);
  }
  auto q_far = model.reference;
  q_far.head<3>() = Vec3d(1.3, 0.8, 0.9);
  // 1000 spoiled evaluations: more than any one solve spends (at most a few runs of max_evaluations)
  const int spoiled = 1000;
  for (int i : {2, 3, 4, 5, 6, 8, 9}) {
    out.q[std::size_t(i)] = q_far;
    out.reports[std::size_t(i)] = wholebody::IkReport{};
    out.reports[std::size_t(i)].evaluations = spoiled;
  }
  targets[3].com.z() += 0.5;
  EXPECT_EQ(wholebody::detail::fill_backward(ik, targets, out), 3);
  const std::vector<wholebody::IkTarget> fewer(targets.begin(), targets.end() - 1);
  EXPECT_THROW(wholebody::detail::fill_backward(ik, fewer, out), DimensionError);
  robots::Hrp2Data<double> data(model);
  for (int i : {4, 5, 6}) {
    const auto& r = out.reports[std::size_t(i)];
    EXPECT_TRUE(r.reachable) << "instant " << i;
    EXPECT_GT(r.evaluations, spoiled) << "instant " << i;  // the spoiled report's evaluations kept
    com_in_end_effectors(model, data, out.q[std::size_t(i)]);
    EXPECT_LT((data.com - targets[std::size_t(i)].com).norm(), 1e-3) << "instant " << i;
    // warm-started from the instant after: the posture stays near it, a metre from q_far
    EXPECT_LT((out.q[std::size_t(i)] - out.q[std::size_t(i + 1)]).norm(), 0.1) << "instant " << i;
  }
  EXPECT_FALSE(out.reports[3].reachable);
  EXPECT_GT(out.reports[3].evaluations, spoiled);  // tried
  EXPECT_EQ(out.q[3], q_far);
  for (int i : {2, 8, 9}) {  // not tried
    EXPECT_FALSE(out.reports[std::size_t(i)].reachable) << "instant " << i;
    EXPECT_EQ(out.reports[std::size_t(i)].evaluations, spoiled) << "instant " << i;
    EXPECT_EQ(out.q[std::size_t(i)], q_far) << "instant " << i;
  }
}

// track_plan refuses the recovery and approach options it cannot work with, naming them.
TEST(TrackPlan, RefusesBadRecoveryOptionsNamingThem) {
  const auto& model = robots::hrp2();
  const ContactSequence seq = standing_sequence(0.2);
  const ocp::Trajectory tr = sway(seq, reference_standing_com(seq), 0.05, Vec3d::Zero());
  auto expect_refused = [&](auto&& change, const std::string& field) {
    wholebody::TrackOptions o;
    change(o);
    try {
      wholebody::track_plan(model, tr, seq, o);
      ADD_FAILURE() << field << " accepted";
    } catch (const ValueError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  expect_refused([](auto& o) { o.recovery_spread = std::nan(""); }, "recovery_spread");
  expect_refused([](auto& o) { o.recovery_spread = -0.1; }, "recovery_spread");
  expect_refused([](auto& o) { o.recovery_starts = -1; }, "recovery_starts");
  expect_refused([](auto& o) { o.recovery_interval = 0; }, "recovery_interval");
  expect_refused([](auto& o) { o.recovery_interval_max = 4; }, "recovery_interval_max");
  expect_refused([](auto& o) { o.approach_time = -1; }, "approach_time");
}

// posture_path: the placement of a frame along the straight joint-space path between two postures
// starts at the first posture's placement, ends at the second's and moves continuously.
TEST(PosturePath, RunsFromTheFirstPosturesPlacementToTheSecondsContinuously) {
  const auto& model = robots::hrp2();
  const SE3d rf(Mat3d::Identity(), Vec3d(0.0, -0.1, 0.0));
  const auto q0 = wholebody::reference_on(model, ee::RF, rf);
  auto q1 = q0;
  q1(7 + model.joint_index("RARM_JOINT0")) -= 1.2;  // the right arm raised forward
  q1(7 + model.joint_index("RARM_JOINT3")) -= 0.6;
  q1.head<3>() += Vec3d(0.05, 0.02, -0.03);
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(0.3, Vec3d::UnitZ()));
  const Eigen::Quaterniond b = turn * Eigen::Quaterniond(q0(6), q0(3), q0(4), q0(5));
  q1.segment<4>(3) << b.x(), b.y(), b.z(), b.w();
  const int f = model.end_effector_frames[std::size_t(index(ee::RH))];
  const auto path = wholebody::detail::posture_path(model, q0, q1, f);
  robots::Hrp2Data<double> data(model);
  forward_kinematics(model, data, q0);
  const SE3d m0 = frame_placement(model, data, f);
  forward_kinematics(model, data, q1);
  const SE3d m1 = frame_placement(model, data, f);
  EXPECT_LT((path(0).p - m0.p).norm(), 1e-12);
  EXPECT_LT((path(1).p - m1.p).norm(), 1e-12);
  EXPECT_LT(log3(Mat3d(path(1).R.transpose() * m1.R)).norm(), 1e-12);
  EXPECT_GT((m1.p - m0.p).norm(), 0.2);  // the hand does travel
  double longest = 0;
  for (int k = 0; k < 100; ++k) {
    const SE3d x = path(k / 100.0), y = path((k + 1) / 100.0);
    longest = std::max(longest, (y.p - x.p).norm());
    EXPECT_LT(log3(Mat3d(x.R.transpose() * y.R)).norm(), 0.05) << k;
  }
  EXPECT_LT(longest, 0.05 * (m1.p - m0.p).norm());
}

// A hand free before its contact reaches it along the posture path: HRP-2 stands still for 1.5 s,
// then grasps with its right hand a placement the reference posture reaches with the arm raised. Every
// instant is reachable, the hand is on the grasp from the contact's first instant, the joints move by
// less than 0.05 rad between instants (no jump onto the grasp), and the hand leaves the straight line
// the Cartesian approach (approach_by_posture = false) keeps to.
TEST(TrackPlan, AHandReachesItsFirstContactAlongThePosturePathWithoutAJump) {
  const auto& model = robots::hrp2();
  ContactSequence standing = standing_sequence(1.5);
  Phase grasp = standing.phase(0);
  grasp.duration = 0.5;
  auto q_grasp = wholebody::reference_on(model, ee::RF, grasp.find(ee::RF)->placement);
  q_grasp(7 + model.joint_index("RARM_JOINT0")) -= 0.7;
  robots::Hrp2Data<double> data(model);
  com_in_end_effectors(model, data, q_grasp);
  Contact hand;
  hand.ee = ee::RH;
  hand.placement = data.end_effector_placement[std::size_t(index(ee::RH))];
  hand.points.push_back(ContactPoint{Vec3d::Zero(), Vec3d::UnitZ()});
  grasp.contacts.push_back(hand);
  const ContactSequence seq({standing.phase(0), grasp});
  const Vec3d c0 = reference_standing_com(seq);
  const ocp::Trajectory tr = sway(seq, c0, 0.05, Vec3d::Zero());
  const int f = model.end_effector_frames[std::size_t(index(ee::RH))];
  double off_line[2] = {0, 0};  // the hand's largest distance from the straight line of its approach
  for (bool by_posture : {true, false}) {
    wholebody::TrackOptions options;
    options.approach_by_posture = by_posture;
    options.recovery_starts = 0;
    const auto m = wholebody::track_plan(model, tr, seq, options);
    std::size_t jumps = 0;
    for (std::size_t i = 1; i < m.q.size(); ++i)
      jumps += (m.q[i] - m.q[i - 1]).tail<robots::Hrp2Structure::nj>().cwiseAbs().maxCoeff() >= 0.05;
    if (by_posture) {
      EXPECT_EQ(m.summary.reachable, m.summary.instants);
      EXPECT_EQ(jumps, 0u);
    }
    auto hand_at = [&](std::size_t i) {
      forward_kinematics(model, data, m.q[i]);
      return Vec3d(frame_placement(model, data, f).p);
    };
    const Vec3d a = hand_at(0), b = hand_at(m.t.size() - 1), u = (b - a).normalized();
    EXPECT_GT((b - a).norm(), 0.1);  // the hand does travel
    double& off = off_line[by_posture ? 0 : 1];
    for (std::size_t i = 0; i < m.t.size(); ++i) {
      const Vec3d p = hand_at(i);
      off = std::max(off, (p - a - (p - a).dot(u) * u).norm());
      if (m.t[i] >= 1.5 + 1e-9 && m.reports[i].reachable) {
        EXPECT_LT((p - hand.placement.p).norm(), 1e-3) << i;
      }
    }
    std::printf("approach by %s: %d of %d reachable, %zu joint steps >= 0.05 rad, %.2e m off the line\n",
                by_posture ? "posture" : "Cartesian path", m.summary.reachable, m.summary.instants, jumps,
                off);
  }
  // the Cartesian approach runs along the line (to within the hand's drift before its approach begins,
  // 0.2 mm); the posture path leaves it by centimetres (3.4 cm): the option is in effect
  EXPECT_LT(off_line[1], 1e-3);
  EXPECT_GT(off_line[0], 1e-2);
}

TEST(TrackPlanAccelerations, FollowsASwayingPlanWithinAMillimetre) {
  const auto& model = robots::hrp2();
  const ContactSequence seq = standing_sequence(1.0);
  const Vec3d c0 = reference_standing_com(seq);
  const ocp::Trajectory tr = sway(seq, c0, 0.05, Vec3d(0.0, 0.4, -0.2));
  const auto m = wholebody::track_plan_accelerations(model, tr, seq);
  ASSERT_EQ(m.t.size(), 101u);
  EXPECT_EQ(m.summary.reachable, 101);
  EXPECT_LT(m.summary.max_com_error, 1e-3);
  EXPECT_LT(m.summary.max_position_error, 1e-3);
  EXPECT_LT(m.summary.max_orientation_error, 1e-2);
  EXPECT_EQ(m.summary.evaluations, m.reports.front().evaluations);  // NLopt only at the first instant
  // the feet stay put: every row's feet against their placements, from the returned configurations
  robots::Hrp2Data<double> data(model);
  for (const auto& q : m.q) {
    forward_kinematics(model, data, q);
    end_effector_placements(model, data);
    EXPECT_LT((data.end_effector_placement[0].p - seq.phase(0).contacts[0].placement.p).norm(), 1e-3);
  }
  EXPECT_TRUE(std::isfinite(m.summary.max_joint_acceleration));
}

TEST(SolutionJson, ReadsBackWhatWasWrittenAndNamesABadField) {
  const ContactSequence seq = standing_sequence(0.5);
  const ocp::Trajectory tr = sway(seq, Vec3d(0.01, 0.02, 0.7), 0.05, Vec3d(0.1, 0.2, 0.3));
  ocp::SolutionInfo info;
  info.robot = "hrp2";
  info.scenario = "sway";
  info.proxy = "gmm";
  info.status = "converged";
  info.iterations = 7;
  info.objective = -1.5;
  const std::string text = ocp::solution_json_text(tr, info);
  const ocp::SolutionFile back = ocp::parse_solution_json(text, "sway.json");
  EXPECT_EQ(back.info.robot, "hrp2");
  EXPECT_EQ(back.info.iterations, 7);
  EXPECT_EQ(back.info.objective, -1.5);
  ASSERT_EQ(back.trajectory.nodes.size(), tr.nodes.size());
  EXPECT_EQ(back.trajectory.mass, tr.mass);
  for (std::size_t k = 0; k < tr.nodes.size(); ++k) {
    EXPECT_EQ(back.trajectory.nodes[k].t, tr.nodes[k].t);
    EXPECT_EQ(back.trajectory.nodes[k].x, tr.nodes[k].x);  // shortest round-trip numbers: bit for bit
    ASSERT_EQ(back.trajectory.nodes[k].contacts.size(), 2u);
    EXPECT_EQ(back.trajectory.nodes[k].contacts[0].forces, tr.nodes[k].contacts[0].forces);
    EXPECT_EQ(back.trajectory.nodes[k].contacts[1].placement.p, tr.nodes[k].contacts[1].placement.p);
  }
  // a force missing on node 2's first contact
  ocp::Trajectory bad = tr;
  bad.nodes[2].contacts[0].forces.pop_back();
  try {
    ocp::parse_solution_json(ocp::solution_json_text(bad, info), "bad.json");
    ADD_FAILURE() << "no error";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json: nodes[2].contacts[0].forces"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(ocp::read_solution_json("/nonexistent/solution.json"), IoError);
}

}  // namespace
}  // namespace proxima

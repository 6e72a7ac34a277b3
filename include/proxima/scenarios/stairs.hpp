// proxima/scenarios/stairs.hpp: straight stairs, an optional handrail, and the contact sequences of
// climbing them (A) on two feet and (B) with one gripper on the handrail.
//
// Geometry (world frame: x up the stairs, y to the left, z up; the floor is z = 0). The robot starts
// with its foot frames at x = 0, y = -/+ foot_spacing / 2. Step k = 1..steps has its riser at
// x_k = start_distance + (k - 1) tread and its tread at height z_k = k riser, from x_k to x_k + tread;
// the last tread is the top landing. The nose of step k is the edge (x_k, z_k), parallel to y. The
// stairs are `width` wide, centred on y = 0.
// Handrail (scenarios/handrail.hpp): its axis at abscissa x is
//   (x, y_rail, riser + (x - start_distance) riser / tread + height).
// A foot on tread k is centred on it: its sole's x-extent centred on the tread, foot frame flat.
//
// Foot moves: with pattern Both (the paper's), each step receives the lead foot, then the trail foot;
// with Alternate, the feet land on successive steps and the trail foot joins the lead on the top one.
// (A) two feet: rest (both feet, initial_rest), then for each move: single support on the other foot
//     (single_support) and double support (double_support), the last one lasting final_rest.
// (B) handrail, with H the gripper on the rail's side: rest (both feet, initial_rest; H reaches the
//     rail), then for each pair of moves: triple support (feet + H), double support (other foot + H:
//     the first foot moves), triple, double (the second foot moves), triple; between two pairs a
//     double support on both feet while H moves along the rail to its next grasp; finally a rest on both
//     feet (final_rest; H released). Double supports last double_support, triple ones triple_support.
//     The grasp of a pair is at x = nose of its highest target step + grasp_ahead, the gripper frame
//     of scenarios/handrail.hpp with a = grasp_angle.
// Checks: check_stairs (run by the builder) checks each parameter once, with the functions below and
// those of the contact module; a scenario reader runs the same functions on what it reads.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "proxima/contact/contact.hpp"
#include "proxima/contact/sequence.hpp"
#include "proxima/contact/swing.hpp"
#include "proxima/core/exception.hpp"
#include "proxima/robots/end_effectors.hpp"
#include "proxima/scenarios/handrail.hpp"

namespace proxima {

struct StairsGeometry {
  int steps = 6;
  double riser = 0.10;          ///< m
  double tread = 0.30;          ///< m
  double width = 1.0;           ///< m
  double start_distance = 0.3;  ///< m, from the initial foot frames to the first riser
  bool has_handrail = false;
  Handrail handrail;

  double nose_x(int k) const { return start_distance + (k - 1) * tread; }
  double tread_z(int k) const { return k * riser; }
  std::vector<Nose> noses() const {
    std::vector<Nose> n;
    for (int k = 1; k <= steps; ++k) n.push_back(Nose{nose_x(k), tread_z(k)});
    return n;
  }
  double rail_y() const {
    return handrail.side == Side::Right ? -handrail.lateral_offset : handrail.lateral_offset;
  }
  Vec3d rail_point(double x) const {
    return Vec3d(x, rail_y(), riser + (x - start_distance) * riser / tread + handrail.height);
  }
  Vec3d rail_direction() const { return Vec3d(tread, 0, riser).normalized(); }
  bool operator==(const StairsGeometry& o) const {
    return steps == o.steps && riser == o.riser && tread == o.tread && width == o.width &&
           start_distance == o.start_distance && has_handrail == o.has_handrail &&
           (!has_handrail || handrail == o.handrail);
  }
};

enum class StairsGait { TwoFeet, Handrail };
inline const char* to_string(StairsGait g) {
  return g == StairsGait::TwoFeet ? "two_feet" : "handrail";
}
inline StairsGait stairs_gait_from_string(const std::string& s) {
  if (s == "two_feet") return StairsGait::TwoFeet;
  if (s == "handrail") return StairsGait::Handrail;
  PROXIMA_THROW_FIELD("", "unknown gait '" << s << "', expected two_feet or handrail");
}

enum class FootPattern { Both, Alternate };
inline const char* to_string(FootPattern p) {
  return p == FootPattern::Both ? "both" : "alternate";
}
inline FootPattern foot_pattern_from_string(const std::string& s) {
  if (s == "both") return FootPattern::Both;
  if (s == "alternate") return FootPattern::Alternate;
  PROXIMA_THROW_FIELD("", "unknown foot pattern '" << s << "', expected both or alternate");
}

struct StairsTiming {
  double single_support = 1.4;  ///< s, (A)
  double double_support = 0.2;  ///< s
  double triple_support = 0.4;  ///< s, (B)
  double initial_rest = 3.0;    ///< s
  double final_rest = 3.0;      ///< s
  bool operator==(const StairsTiming& o) const {
    return single_support == o.single_support && double_support == o.double_support &&
           triple_support == o.triple_support && initial_rest == o.initial_rest && final_rest == o.final_rest;
  }
};

/// The builder's parameters besides geometry and timing.
struct StairsPlan {
  StairsGait gait = StairsGait::TwoFeet;
  FootPattern pattern = FootPattern::Both;
  EndEffector lead_foot = EndEffector::RF;
  double foot_spacing = 0.2;  ///< m, lateral distance between the foot frames
  double grasp_ahead = 0.1;   ///< m, (B) grasp abscissa past the nose of the pair's highest step
  double grasp_angle = 0.7853981633974483;  ///< rad, (B)
  GraspModel grasp;                         ///< (B) rail_radius is taken from the handrail
  double mu = 0.3;
  ConeSpec cone;
  SwingOptions swing;
  bool operator==(const StairsPlan& o) const {
    return gait == o.gait && pattern == o.pattern && lead_foot == o.lead_foot &&
           foot_spacing == o.foot_spacing && grasp_ahead == o.grasp_ahead && grasp_angle == o.grasp_angle &&
           grasp == o.grasp && mu == o.mu && cone == o.cone && swing == o.swing;
  }
};

namespace detail {
struct SoleExtent {
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
};
inline SoleExtent sole_extent(const std::vector<ContactPoint>& pts) {
  SoleExtent e;
  for (const auto& p : pts) {
    e.xmin = std::min(e.xmin, p.position.x());
    e.xmax = std::max(e.xmax, p.position.x());
    e.ymin = std::min(e.ymin, p.position.y());
    e.ymax = std::max(e.ymax, p.position.y());
  }
  return e;
}
}  // namespace detail

/// FieldError (fields "<field>.steps", ...) unless steps >= 1, riser, tread, width and start_distance are
/// finite and > 0, and the handrail, if any, passes check_handrail.
inline void check_stairs_geometry(const StairsGeometry& g, std::string_view field = "stairs") {
  PROXIMA_CHECK_FIELD(g.steps >= 1, field_path(field, "steps"), "expected >= 1, got " << g.steps);
  for (const auto& [v, name] : {std::pair{g.riser, "riser"}, std::pair{g.tread, "tread"},
                                std::pair{g.width, "width"}, std::pair{g.start_distance, "start_distance"}})
    check_positive(v, field_path(field, name));
  if (g.has_handrail) check_handrail(g.handrail, field_path(field, "handrail"));
}

/// FieldError (fields "<field>.single_support", ...) unless every duration is finite and > 0.
inline void check_stairs_timing(const StairsTiming& t, std::string_view field = "timing") {
  for (const auto& [v, name] :
       {std::pair{t.single_support, "single_support"}, std::pair{t.double_support, "double_support"},
        std::pair{t.triple_support, "triple_support"}, std::pair{t.initial_rest, "initial_rest"},
        std::pair{t.final_rest, "final_rest"}})
    check_positive(v, field_path(field, name));
}

/// FieldError ("<field>.handrail") unless the stairs have the handrail that the gait needs.
inline void check_stairs_gait(StairsGait gait, const StairsGeometry& g, std::string_view field = "stairs") {
  PROXIMA_CHECK_FIELD(gait != StairsGait::Handrail || g.has_handrail, field_path(field, "handrail"),
                      "the handrail gait needs a handrail, got none");
}

/// FieldError ("<field>.lead_foot", "<field>.foot_spacing") unless the lead foot is a foot and the
/// foot spacing is finite and > 0.
inline void check_foot_moves(const StairsPlan& p, std::string_view field = "") {
  PROXIMA_CHECK_FIELD(is_foot(p.lead_foot), field_path(field, "lead_foot"),
                      "expected rf or lf, got " << to_string(p.lead_foot));
  check_positive(p.foot_spacing, field_path(field, "foot_spacing"));
}

/// Throws FieldError naming the field ("stairs.tread: ...") when the geometry, timing or plan is out of
/// range or cannot hold the robot's feet (the swing options are checked by plan_swings, the grasp by
/// grasp_contact_points).
inline void check_stairs(const StairsGeometry& g, const StairsTiming& t, const StairsPlan& p,
                         const ContactGeometry& robot) {
  check_stairs_geometry(g);
  check_stairs_timing(t);
  check_stairs_gait(p.gait, g);
  check_foot_moves(p);
  check_friction(p.mu, "contact.mu");
  check_mass(robot.mass);
  for (EndEffector f : {EndEffector::RF, EndEffector::LF}) {
    const auto e = detail::sole_extent(foot_contact_points(robot, f));
    const double len = e.xmax - e.xmin;
    PROXIMA_CHECK_FIELD(g.tread >= len + 2 * p.swing.nose_margin, "stairs.tread",
                        g.tread << " m cannot hold the " << len << " m sole of " << to_string(f)
                                << " with swing.nose_margin = " << p.swing.nose_margin << " m on both sides");
    PROXIMA_CHECK_FIELD(e.xmax + p.swing.nose_margin <= g.start_distance, "stairs.start_distance",
                        g.start_distance << " m, but the initial sole of " << to_string(f) << " reaches x = "
                                         << e.xmax << " m; expected >= " << e.xmax + p.swing.nose_margin
                                         << " (swing.nose_margin included)");
    const double y = (f == EndEffector::RF ? -0.5 : 0.5) * p.foot_spacing;
    PROXIMA_CHECK_FIELD(y + e.ymin >= -0.5 * g.width && y + e.ymax <= 0.5 * g.width, "stairs.width",
                        g.width << " m, but the sole of " << to_string(f) << " spans y in [" << y + e.ymin
                                << ", " << y + e.ymax << "] m with foot_spacing = " << p.foot_spacing
                                << " m");
  }
}

/// The foot frame of `foot` on tread k (k = 0: the initial placement on the floor).
inline SE3d foot_on_tread(const StairsGeometry& g, const StairsPlan& p, const ContactGeometry& robot,
                          EndEffector foot, int k) {
  const double y = (foot == EndEffector::RF ? -0.5 : 0.5) * p.foot_spacing;
  if (k == 0) return SE3d(Mat3d::Identity(), Vec3d(0, y, 0));
  const auto e = detail::sole_extent(foot_contact_points(robot, foot));
  const double x = g.nose_x(k) + 0.5 * g.tread - 0.5 * (e.xmin + e.xmax);
  return SE3d(Mat3d::Identity(), Vec3d(x, y, g.tread_z(k)));
}

/// The gripper frame grasping the rail at abscissa x (scenarios/handrail.hpp).
inline SE3d grasp_on_rail(const StairsGeometry& g, const StairsPlan& p, double x) {
  return rail_grasp_frame(g.handrail, g.rail_point(x), g.rail_direction(),
                          Vec3d(-g.riser, 0, g.tread).normalized(), p.grasp_angle);
}

/// The contact sequence (with its swings) of climbing the stairs, gait (A) or (B) per plan.gait.
inline ContactSequence build_stairs_sequence(const StairsGeometry& g, const StairsTiming& t,
                                             const StairsPlan& p, const ContactGeometry& robot) {
  check_stairs(g, t, p, robot);
  const EndEffector lead = p.lead_foot;
  const EndEffector trail = lead == EndEffector::RF ? EndEffector::LF : EndEffector::RF;
  // the moves (foot, target tread)
  std::vector<std::pair<EndEffector, int>> moves;
  if (p.pattern == FootPattern::Both) {
    for (int k = 1; k <= g.steps; ++k) {
      moves.push_back({lead, k});
      moves.push_back({trail, k});
    }
  } else {
    for (int k = 1; k <= g.steps; ++k) moves.push_back({k % 2 == 1 ? lead : trail, k});
    moves.push_back({g.steps % 2 == 1 ? trail : lead, g.steps});
  }
  int tread[kNumEndEffectors] = {};  // current tread of each foot (hands unused)
  auto foot_contact = [&](EndEffector f) {
    Contact c;
    c.ee = f;
    c.placement = foot_on_tread(g, p, robot, f, tread[index(f)]);
    c.points = foot_contact_points(robot, f);
    c.mu = p.mu;
    c.cone = p.cone;
    return c;
  };
  auto feet = [&](double duration) {
    Phase ph;
    ph.duration = duration;
    ph.contacts = {foot_contact(EndEffector::RF), foot_contact(EndEffector::LF)};
    return ph;
  };
  std::vector<Phase> phases;
  phases.push_back(feet(t.initial_rest));
  if (p.gait == StairsGait::TwoFeet) {
    for (size_t m = 0; m < moves.size(); ++m) {
      const EndEffector f = moves[m].first;
      Phase ss;
      ss.duration = t.single_support;
      ss.contacts = {foot_contact(f == EndEffector::RF ? EndEffector::LF : EndEffector::RF)};
      phases.push_back(ss);
      tread[index(f)] = moves[m].second;
      phases.push_back(feet(m + 1 == moves.size() ? t.final_rest : t.double_support));
    }
  } else {
    const EndEffector hand = g.handrail.side == Side::Right ? EndEffector::RH : EndEffector::LH;
    GraspModel grasp = p.grasp;
    grasp.rail_radius = g.handrail.radius;
    const std::vector<ContactPoint> grasp_points = grasp_contact_points(grasp);
    for (size_t m0 = 0; m0 < moves.size(); m0 += 2) {
      const size_t m1 = std::min(moves.size(), m0 + 2);
      int highest = 0;
      for (size_t m = m0; m < m1; ++m) highest = std::max(highest, moves[m].second);
      Contact h;
      h.ee = hand;
      h.placement = grasp_on_rail(g, p, g.nose_x(highest) + p.grasp_ahead);
      h.points = grasp_points;
      h.mu = p.mu;
      h.cone = p.cone;
      h.max_normal_force = grasp.max_normal_force;
      auto with_hand = [&](Phase ph) {
        ph.contacts.push_back(h);
        return ph;
      };
      phases.push_back(with_hand(feet(t.triple_support)));
      for (size_t m = m0; m < m1; ++m) {
        const EndEffector f = moves[m].first;
        Phase ds;
        ds.duration = t.double_support;
        ds.contacts = {foot_contact(f == EndEffector::RF ? EndEffector::LF : EndEffector::RF), h};
        phases.push_back(ds);
        tread[index(f)] = moves[m].second;
        phases.push_back(with_hand(feet(t.triple_support)));
      }
      phases.push_back(feet(m1 == moves.size() ? t.final_rest : t.double_support));
    }
  }
  ContactSequence seq(std::move(phases));
  seq.set_swings(plan_swings(seq, p.swing, g.noses()));
  return seq;
}

}  // namespace proxima

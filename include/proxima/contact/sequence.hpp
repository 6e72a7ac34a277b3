// proxima/contact/sequence.hpp: contact phases, the contact sequence, and the swings between contacts.
//
// A phase is a duration and a set of active contacts (at most one per end-effector). A sequence is
// valid when every duration is finite and > 0, every phase has at least one contact, and a contact
// that stays active from one phase to the next does not move (same placement, points, mu and cone).
// Phase s spans [t_s, t_s + duration_s), t_0 = 0; the final instant T belongs to the last phase.
//
// Swings: an end-effector active in phase a, inactive in phases a+1..b-1 and active again in phase b
// swings over [end of phase a, start of phase b] along a SwingSpline (contact/swing.hpp). Before its
// first contact and after its last, an end-effector is free: the sequence prescribes nothing.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "proxima/contact/contact.hpp"
#include "proxima/contact/swing.hpp"

namespace proxima {

struct Phase {
  double duration = 0;
  std::vector<Contact> contacts;

  /// The contact of end-effector e in this phase, or nullptr.
  const Contact* find(EndEffector e) const {
    for (const auto& c : contacts)
      if (c.ee == e) return &c;
    return nullptr;
  }
  bool active(EndEffector e) const { return find(e) != nullptr; }
  Index num_points() const {
    Index n = 0;
    for (const auto& c : contacts) n += c.num_points();
    return n;
  }
  bool operator==(const Phase& o) const { return duration == o.duration && contacts == o.contacts; }
};

/// An end-effector's motion between two of its contacts.
struct Swing {
  EndEffector ee = EndEffector::RF;
  int from_phase = 0;  ///< last phase of the contact it leaves
  int to_phase = 0;    ///< first phase of the contact it reaches
  SwingSpline spline;
};

/// FieldError unless a phase has a duration > 0 ("<field>.duration") and at least one contact
/// ("<field>.contacts").
inline void check_phase(double duration, std::size_t num_contacts, std::string_view field) {
  check_positive(duration, field_path(field, "duration"));
  PROXIMA_CHECK_FIELD(num_contacts >= 1, field_path(field, "contacts"),
                      "expected at least one contact, got none");
}

/// FieldError unless there is at least one phase.
inline void check_phase_count(std::size_t n, std::string_view field = "phases") {
  PROXIMA_CHECK_FIELD(n >= 1, field, "expected at least one phase, got none");
}

namespace detail {
/// check_phases, throwing the FieldError.
inline void check_phases_or_throw(const std::vector<Phase>& phases) {
  check_phase_count(phases.size());
  for (size_t s = 0; s < phases.size(); ++s) {
    const Phase& ph = phases[s];
    const std::string ps = "phases[" + std::to_string(s) + "]";
    check_phase(ph.duration, ph.contacts.size(), ps);
    for (size_t i = 0; i < ph.contacts.size(); ++i) {
      const Contact& c = ph.contacts[i];
      const std::string where = ps + ".contacts[" + std::to_string(i) + "] (" + to_string(c.ee) + ")";
      for (size_t j = 0; j < i; ++j)
        PROXIMA_CHECK_FIELD(
            ph.contacts[j].ee != c.ee, where,
            "end-effector " << to_string(c.ee) << " appears twice (also contacts[" << j << "])");
      check_contact(c, where);
      const Contact* before = s > 0 ? phases[s - 1].find(c.ee) : nullptr;
      if (before && !(*before == c)) {
        std::ostringstream os;
        os << to_string(c.ee) << " is active in phases[" << s - 1 << "] and phases[" << s
           << "] but its contact changes between them (a contact cannot move while it stays active; "
              "insert a phase without it)";
        if (before->placement.p != c.placement.p)
          os << "; position " << before->placement.p.transpose() << " -> " << c.placement.p.transpose();
        PROXIMA_THROW_FIELD(where, os.str());
      }
    }
  }
}
}  // namespace detail

/// "" when the phases form a valid sequence, else the first problem, naming the phase and field
/// ("phases[3].duration: expected > 0, got -1").
inline std::string check_phases(const std::vector<Phase>& phases) {
  try {
    detail::check_phases_or_throw(phases);
  } catch (const FieldError& e) {
    return e.message();
  }
  return "";
}

class ContactSequence {
 public:
  ContactSequence() = default;
  /// Validates (check_phases) and throws ValueError with its message.
  explicit ContactSequence(std::vector<Phase> phases) : phases_(std::move(phases)) {
    const std::string err = check_phases(phases_);
    PROXIMA_CHECK(err.empty(), ValueError, "contact sequence: " << err);
    starts_.resize(phases_.size() + 1);
    starts_[0] = 0;
    for (size_t s = 0; s < phases_.size(); ++s) starts_[s + 1] = starts_[s] + phases_[s].duration;
  }

  Index size() const { return Index(phases_.size()); }
  const std::vector<Phase>& phases() const { return phases_; }
  const Phase& phase(Index s) const { return phases_.at(size_t(s)); }
  double start_time(Index s) const { return starts_.at(size_t(s)); }
  double end_time(Index s) const { return starts_.at(size_t(s) + 1); }
  double duration() const { return starts_.empty() ? 0 : starts_.back(); }

  /// The phase containing t in [0, T]: a boundary belongs to the phase that starts there; T to the last.
  Index phase_index(double t) const {
    PROXIMA_CHECK(!phases_.empty(), ValueError, "phase_index: empty sequence");
    PROXIMA_CHECK(t >= 0 && t <= duration(), ValueError,
                  "phase_index: t = " << t << " is outside [0, " << duration() << "]");
    const auto it = std::upper_bound(starts_.begin() + 1, starts_.end() - 1, t);
    return Index(it - (starts_.begin() + 1));
  }

  /// World positions (3 x n) of every contact point of phase s, contact by contact, in the order of
  /// phase(s).contacts: the order of the forces in the control u.
  Mat3X<double> world_points(Index s) const {
    const Phase& ph = phase(s);
    Mat3X<double> P(3, ph.num_points());
    Index j = 0;
    for (const auto& c : ph.contacts)
      for (Index k = 0; k < c.num_points(); ++k) P.col(j++) = c.world_point(k);
    return P;
  }
  /// The friction cones of every contact point of phase s, in the same order.
  std::vector<FrictionConed> cones(Index s) const {
    std::vector<FrictionConed> out;
    for (const auto& c : phase(s).contacts)
      for (Index k = 0; k < c.num_points(); ++k) out.push_back(c.cone_at(k));
    return out;
  }

  const std::vector<Swing>& swings() const { return swings_; }
  void set_swings(std::vector<Swing> swings) { swings_ = std::move(swings); }

  /// Where end-effector e is at time t: its contact placement when active, its swing when moving
  /// between two contacts, nothing when free (before its first or after its last contact).
  std::optional<EndEffectorMotion> end_effector_motion(EndEffector e, double t) const {
    const Index s = phase_index(t);
    if (const Contact* c = phase(s).find(e)) {
      EndEffectorMotion m;
      m.placement = c->placement;
      return m;
    }
    for (const auto& sw : swings_)
      if (sw.ee == e && sw.from_phase < s && s < sw.to_phase) return sw.spline.at(t);
    return std::nullopt;
  }

  bool operator==(const ContactSequence& o) const { return phases_ == o.phases_; }

 private:
  std::vector<Phase> phases_;
  std::vector<double> starts_;
  std::vector<Swing> swings_;
};

/// The swings of every end-effector between consecutive contacts of `seq`. Feet lift along world z,
/// to (the higher of the highest nose they pass over and their two contacts' sole heights) +
/// apex_height; grippers back off along their forearm (-z of the take-off frame) by hand_retreat.
/// Throws FieldError ("swing.lift_fraction: ...", check_swing_options) if options are out of range, and
/// ValueError naming the end-effector and phases if a sole comes closer than nose_margin to a nose (e.g.
/// a foot placed too near a step's edge).
inline std::vector<Swing> plan_swings(const ContactSequence& seq, const SwingOptions& opt,
                                      const std::vector<Nose>& noses = {}) {
  check_swing_options(opt);
  std::vector<Swing> out;
  const Index S = seq.size();
  for (EndEffector e : ee::all) {
    int last = -1;  // last phase in which e was active
    for (Index s = 0; s < S; ++s) {
      const bool act = seq.phase(s).active(e);
      if (act && last >= 0 && last < s - 1) {
        const Contact& a = *seq.phase(last).find(e);
        const Contact& b = *seq.phase(s).find(e);
        Swing sw;
        sw.ee = e;
        sw.from_phase = int(last);
        sw.to_phase = int(s);
        const double t0 = seq.end_time(last), t1 = seq.start_time(s);
        if (is_foot(e)) {
          double xmin = 1e300, xmax = -1e300, zsole = -1e300, origin_above_sole = 0;
          for (const Contact* c : {&a, &b})
            for (Index k = 0; k < c->num_points(); ++k) {
              const Vec3d w = c->world_point(k);
              xmin = std::min(xmin, w.x());
              xmax = std::max(xmax, w.x());
              zsole = std::max(zsole, w.z());
            }
          double zmin_a = 1e300;
          for (Index k = 0; k < a.num_points(); ++k) zmin_a = std::min(zmin_a, a.world_point(k).z());
          origin_above_sole = a.placement.p.z() - zmin_a;
          double top = zsole;
          for (const Nose& n : noses)
            if (n.x >= xmin - opt.nose_margin && n.x <= xmax + opt.nose_margin) top = std::max(top, n.z);
          sw.spline = SwingSpline(t0, t1, a.placement, b.placement, Vec3d::UnitZ(),
                                  top + opt.apex_height + origin_above_sole, opt.lift_fraction);
          std::vector<Vec3d> sole;
          for (const auto& p : a.points) sole.push_back(p.position);
          int j = -1;
          double when = 0;
          const double c = min_nose_clearance(sw.spline, sole, noses, opt.nose_margin, 400, &j, &when);
          PROXIMA_CHECK(c >= opt.nose_margin - 1e-9, ValueError,
                        "swing of " << to_string(e) << " from phases[" << last << "] to phases[" << s
                                    << "]: the sole passes " << c
                                    << " m above the nose at x = " << noses[size_t(j)].x
                                    << ", z = " << noses[size_t(j)].z << " (t = " << when
                                    << " s), less than swing.nose_margin = " << opt.nose_margin
                                    << "; is a foot placed within the margin of a step edge?");
        } else {
          const Vec3d u = -a.placement.R.col(2);
          const double top = std::max(u.dot(a.placement.p), u.dot(b.placement.p)) + opt.hand_retreat;
          sw.spline = SwingSpline(t0, t1, a.placement, b.placement, u, top, opt.lift_fraction);
        }
        out.push_back(sw);
      }
      if (act) last = int(s);
    }
  }
  std::sort(out.begin(), out.end(), [](const Swing& x, const Swing& y) {
    return x.from_phase != y.from_phase ? x.from_phase < y.from_phase : index(x.ee) < index(y.ee);
  });
  return out;
}

}  // namespace proxima

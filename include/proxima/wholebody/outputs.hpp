// proxima/wholebody/outputs.hpp: what the whole-body check writes: wholebody.csv (t, base position,
// base quaternion (x, y, z, w), the actuated joints by their URDF names; shortest round-trip numbers),
// reachability.csv (the IkReport of every instant), and report.json's "ik" object (ik_summary_json).
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <utility>

#include "proxima/core/json.hpp"
#include "proxima/wholebody/track.hpp"

namespace proxima {
namespace wholebody {

/// wholebody.csv's text: t, base_x, base_y, base_z, base_qx, base_qy, base_qz, base_qw, then the joints
/// by their URDF names; one row per instant.
template <class St>
std::string wholebody_csv_text(const TreeModel<double, St>& model, const WholeBodyMotion<St>& m) {
  std::string out = "t,base_x,base_y,base_z,base_qx,base_qy,base_qz,base_qw";
  for (const auto& n : model.joint_names) out += "," + n;
  out += '\n';
  for (std::size_t i = 0; i < m.t.size(); ++i) {
    ocp::detail::append_number(out, m.t[i]);
    for (Index k = 0; k < m.q[i].size(); ++k) {
      out += ',';
      ocp::detail::append_number(out, m.q[i](k));
    }
    out += '\n';
  }
  return out;
}

/// reachability.csv's text: the measures of every instant (IkReport).
template <class St>
std::string reachability_csv_text(const WholeBodyMotion<St>& m) {
  std::string out =
      "t,reachable,com_relaxed,evaluations,com_error,position_error,orientation_error,joint_limit_margin,"
      "limiting_joint,min_capsule_distance,closest_pair\n";
  for (const IkReport& r : m.reports) {
    ocp::detail::append_number(out, r.t);
    out += r.reachable ? ",1" : ",0";
    out += r.com_relaxed ? ",1," : ",0,";
    out += std::to_string(r.evaluations);
    for (double v : {r.com_error, r.position_error, r.orientation_error, r.joint_limit_margin}) {
      out += ',';
      ocp::detail::append_number(out, v);
    }
    out += ',' + std::to_string(r.limiting_joint) + ',';
    ocp::detail::append_number(out, r.min_capsule_distance);
    out += ',' + std::to_string(r.closest_pair) + '\n';
  }
  return out;
}

/// report.json's "ik" object.
inline nlohmann::ordered_json ik_summary_json(const IkSummary& s) {
  nlohmann::ordered_json j;
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(); };
  j["reachable_fraction"] = s.reachable_fraction;
  j["instants"] = s.instants;
  j["reachable_instants"] = s.reachable;
  j["rate_hz"] = s.rate_hz;
  j["com_relaxed_instants"] = s.com_relaxed;
  j["recovered_instants"] = s.recovered;
  j["back_filled_instants"] = s.back_filled;
  j["max_com_error"] = num(s.max_com_error);
  j["max_position_error"] = num(s.max_position_error);
  j["max_orientation_error"] = num(s.max_orientation_error);
  j["min_joint_limit_margin"] = num(s.min_joint_limit_margin);
  j["min_capsule_distance"] = num(s.min_capsule_distance);
  j["evaluations"] = s.evaluations;
  j["max_joint_acceleration"] = num(s.max_joint_acceleration);
  j["time_s"] = s.time_s;
  return j;
}

/// How the plan is followed: the IK at every instant (track_plan, the default) or the second-order
/// tracking (track_plan_accelerations).
enum class TrackingScheme { Position, Acceleration };

inline const char* to_string(TrackingScheme s) {
  return s == TrackingScheme::Position ? "position" : "acceleration";
}

struct PlanCheck {
  IkSummary summary;
  std::string wholebody_csv;     ///< wholebody.csv's text
  std::string reachability_csv;  ///< reachability.csv's text
};

/// Writes DIR/wholebody.csv and DIR/reachability.csv (creating DIR).
inline void write_check(const PlanCheck& check, const std::string& dir) {
  std::filesystem::create_directories(dir);
  for (const auto& [name, text] :
       {std::pair<std::string, const std::string*>{"wholebody.csv", &check.wholebody_csv},
        {"reachability.csv", &check.reachability_csv}}) {
    const std::string path = dir + "/" + name;
    std::ofstream f(path, std::ios::binary);
    PROXIMA_CHECK(f.good(), IoError, "write_check: cannot open '" << path << "' for writing");
    f << *text;
    PROXIMA_CHECK(f.good(), IoError, "write_check: writing '" << path << "' failed");
  }
}

}  // namespace wholebody
}  // namespace proxima

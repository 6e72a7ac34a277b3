// proxima/scenarios/scenario_io.hpp: scenario files (JSON): a robot, stairs, contact and swing
// parameters, and either the stairs builder's parameters ("sequence") or explicit phases ("phases").
//
// The format is documented, field by field, in docs/scenarios.md. Reading checks every field and names
// it in the error ("scenario 'x.json': phases[3].duration: expected > 0, got -1"); unknown fields are
// errors too (a misspelt optional field would otherwise be silently ignored). write then read gives back
// an equal Scenario (numbers are written with enough digits to read back the same doubles).
#pragma once

#include <array>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "proxima/contact/contact.hpp"
#include "proxima/contact/sequence.hpp"
#include "proxima/core/exception.hpp"
#include "proxima/scenarios/stairs.hpp"

namespace proxima {

/// A contact of an explicit phase as the file gives it: unset optionals take the scenario's defaults
/// (the robot's sole vertices for a foot, the grasp model's points for a gripper; contact.mu ...).
struct ContactSpec {
  EndEffector ee = EndEffector::RF;
  SE3d placement;
  std::optional<std::vector<ContactPoint>> points;
  std::optional<double> mu;
  std::optional<ConeSpec> cone;
  std::optional<double> max_normal_force;
  bool operator==(const ContactSpec& o) const {
    return ee == o.ee && placement == o.placement && points == o.points && mu == o.mu && cone == o.cone &&
           max_normal_force == o.max_normal_force;
  }
};

struct PhaseSpec {
  double duration = 0;
  std::vector<ContactSpec> contacts;
  bool operator==(const PhaseSpec& o) const { return duration == o.duration && contacts == o.contacts; }
};

struct Scenario {
  std::string name;
  std::string description;
  std::string robot;                                  ///< "hrp2", "talos", ...
  std::optional<double> robot_mass;                   ///< kg, optional in the file
  std::optional<std::array<std::vector<Vec3d>, 2>> robot_feet;  ///< rf, lf sole vertices, optional
  bool has_stairs = false;
  StairsGeometry stairs;
  StairsPlan plan;                                    ///< mu, cone, swing, grasp and the builder's choices
  bool explicit_phases = false;                       ///< true: `phases`; false: the stairs builder
  StairsTiming timing;                                ///< the builder's timing
  std::vector<PhaseSpec> phases;                      ///< explicit phases
  bool operator==(const Scenario& o) const {
    return name == o.name && description == o.description && robot == o.robot && robot_mass == o.robot_mass &&
           robot_feet == o.robot_feet && has_stairs == o.has_stairs && (!has_stairs || stairs == o.stairs) &&
           plan == o.plan && explicit_phases == o.explicit_phases &&
           (explicit_phases ? phases == o.phases : timing == o.timing);
  }
};

namespace scenario_detail {

using json = nlohmann::json;

/// Walks a JSON document keeping the path of the current field, for error messages.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& msg) const {
    PROXIMA_THROW(ParseError, "scenario '" << source_ << "': " << path << ": " << msg);
  }
  static std::string kind(const json& j) {
    if (j.is_null()) return "null";
    if (j.is_boolean()) return "a boolean";
    if (j.is_number()) return "a number";
    if (j.is_string()) return "a string";
    if (j.is_array()) return "an array";
    return "an object";
  }
  const json& object(const json& j, const std::string& path, std::set<std::string> allowed) const {
    if (!j.is_object()) fail(path, "expected an object, got " + kind(j));
    for (auto it = j.begin(); it != j.end(); ++it)
      if (!allowed.count(it.key()))
        fail(join(path, it.key()), "unknown field (expected one of " + list(allowed) + ")");
    return j;
  }
  const json* find(const json& obj, const std::string& key) const {
    auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
  }
  const json& need(const json& obj, const std::string& path, const std::string& key) const {
    const json* j = find(obj, key);
    if (!j) fail(join(path, key), "missing (required)");
    return *j;
  }
  double number(const json& j, const std::string& path) const {
    if (!j.is_number()) fail(path, "expected a number, got " + kind(j));
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(path, "expected a finite number");
    return v;
  }
  double number(const json& obj, const std::string& path, const std::string& key, double fallback) const {
    const json* j = find(obj, key);
    return j ? number(*j, join(path, key)) : fallback;
  }
  double positive(const json& obj, const std::string& path, const std::string& key, double fallback) const {
    const double v = number(obj, path, key, fallback);
    if (!(v > 0)) fail(join(path, key), "expected > 0, got " + str(v));
    return v;
  }
  double nonnegative(const json& obj, const std::string& path, const std::string& key, double fallback) const {
    const double v = number(obj, path, key, fallback);
    if (!(v >= 0)) fail(join(path, key), "expected >= 0, got " + str(v));
    return v;
  }
  int integer(const json& obj, const std::string& path, const std::string& key, int fallback, int lo) const {
    const json* j = find(obj, key);
    if (!j) return fallback;
    if (!j->is_number_integer()) fail(join(path, key), "expected an integer, got " + kind(*j));
    const long long v = j->get<long long>();
    if (v < lo || v > 1000000) fail(join(path, key), "expected an integer >= " + std::to_string(lo) + ", got " + std::to_string(v));
    return int(v);
  }
  std::string string(const json& j, const std::string& path) const {
    if (!j.is_string()) fail(path, "expected a string, got " + kind(j));
    return j.get<std::string>();
  }
  std::string string(const json& obj, const std::string& path, const std::string& key, const std::string& fallback) const {
    const json* j = find(obj, key);
    return j ? string(*j, join(path, key)) : fallback;
  }
  template <class F>
  auto parse_enum(const json& obj, const std::string& path, const std::string& key, F&& from_string,
                  decltype(from_string(std::string())) fallback) const {
    const json* j = find(obj, key);
    if (!j) return fallback;
    const std::string s = string(*j, join(path, key));
    try {
      return from_string(s);
    } catch (const ValueError& e) {
      const std::string w = e.what();
      const auto pos = w.find("unknown");
      fail(join(path, key), pos == std::string::npos ? w : w.substr(pos));
    }
  }
  Vec3d vec3(const json& j, const std::string& path) const {
    if (!j.is_array() || j.size() != 3) fail(path, "expected an array of 3 numbers, got " + kind(j) +
                                                       (j.is_array() ? " of size " + std::to_string(j.size()) : ""));
    return Vec3d(number(j[0], path + "[0]"), number(j[1], path + "[1]"), number(j[2], path + "[2]"));
  }
  std::vector<Vec3d> vec3_list(const json& j, const std::string& path) const {
    if (!j.is_array() || j.empty()) fail(path, "expected a non-empty array of [x, y, z], got " + kind(j));
    std::vector<Vec3d> out;
    for (size_t i = 0; i < j.size(); ++i) out.push_back(vec3(j[i], path + "[" + std::to_string(i) + "]"));
    return out;
  }
  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  static std::string str(double v) {
    std::ostringstream os;
    os << v;
    return os.str();
  }

 private:
  static std::string list(const std::set<std::string>& s) {
    std::string out;
    for (const auto& k : s) out += (out.empty() ? "" : ", ") + k;
    return out;
  }
  std::string source_;
};

inline ConeSpec read_cone(const Reader& r, const json& obj, const std::string& path, ConeSpec fallback) {
  ConeSpec c = fallback;
  c.model = r.parse_enum(obj, path, "cone", cone_model_from_string, fallback.model);
  c.facets = r.integer(obj, path, "facets", fallback.facets, 3);
  if (c.facets > kMaxConeFacets)
    r.fail(Reader::join(path, "facets"), "expected <= " + std::to_string(kMaxConeFacets) + ", got " + std::to_string(c.facets));
  return c;
}

inline SE3d read_placement(const Reader& r, const json& c, const std::string& path) {
  SE3d M;
  M.p = r.vec3(r.need(c, path, "position"), Reader::join(path, "position"));
  int given = 0;
  if (const json* j = r.find(c, "rpy")) {
    const Vec3d a = r.vec3(*j, Reader::join(path, "rpy"));
    M.R = rotation_from_rpy<double>(a(0), a(1), a(2));
    ++given;
  }
  if (const json* j = r.find(c, "quaternion")) {
    const std::string p = Reader::join(path, "quaternion");
    if (!j->is_array() || j->size() != 4) r.fail(p, "expected [w, x, y, z], got " + Reader::kind(*j));
    const Eigen::Quaterniond q(r.number((*j)[0], p + "[0]"), r.number((*j)[1], p + "[1]"), r.number((*j)[2], p + "[2]"),
                               r.number((*j)[3], p + "[3]"));
    // normalised below; a norm far from 1 is taken for a typo
    if (!(q.norm() > 0.5 && q.norm() < 2))
      r.fail(p, "expected a quaternion of norm near 1 (0.5 to 2; it is normalised), got norm " + Reader::str(q.norm()));
    M.R = q.normalized().toRotationMatrix();
    ++given;
  }
  if (const json* j = r.find(c, "rotation")) {
    const std::string p = Reader::join(path, "rotation");
    if (!j->is_array() || j->size() != 3) r.fail(p, "expected 3 rows of 3 numbers, got " + Reader::kind(*j));
    for (int i = 0; i < 3; ++i) M.R.row(i) = r.vec3((*j)[size_t(i)], p + "[" + std::to_string(i) + "]").transpose();
    if (rotation_error(M.R) > 1e-9 || M.R.determinant() < 0) r.fail(p, "not a rotation matrix");
    ++given;
  }
  if (given > 1) r.fail(path, "give at most one of rpy, quaternion, rotation");
  return M;
}

inline Scenario read(const json& doc, const std::string& source) {
  const Reader r(source);
  r.object(doc, "", {"format", "version", "name", "description", "robot", "contact", "swing", "stairs", "grasp",
                     "sequence", "phases"});
  Scenario s;
  const std::string format = r.string(r.need(doc, "", "format"), "format");
  if (format != "proxima.scenario") r.fail("format", "expected \"proxima.scenario\", got \"" + format + "\"");
  const json& ver = r.need(doc, "", "version");
  if (!ver.is_number_integer() || ver.get<long long>() != 1) r.fail("version", "expected 1");
  s.name = r.string(r.need(doc, "", "name"), "name");
  s.description = r.string(doc, "", "description", "");
  {  // robot
    const json& rob = r.object(r.need(doc, "", "robot"), "robot", {"name", "mass", "feet"});
    s.robot = r.string(r.need(rob, "robot", "name"), "robot.name");
    if (s.robot.empty()) r.fail("robot.name", "expected a robot name, got an empty string");
    if (r.find(rob, "mass")) s.robot_mass = r.positive(rob, "robot", "mass", 0);
    if (const json* f = r.find(rob, "feet")) {
      r.object(*f, "robot.feet", {"rf", "lf"});
      s.robot_feet = std::array<std::vector<Vec3d>, 2>{r.vec3_list(r.need(*f, "robot.feet", "rf"), "robot.feet.rf"),
                                                       r.vec3_list(r.need(*f, "robot.feet", "lf"), "robot.feet.lf")};
      for (int i = 0; i < 2; ++i)
        if ((*s.robot_feet)[size_t(i)].size() < 3)
          r.fail(std::string("robot.feet.") + (i == 0 ? "rf" : "lf"), "expected at least 3 sole vertices");
    }
  }
  StairsPlan& p = s.plan;
  if (const json* c = r.find(doc, "contact")) {
    r.object(*c, "contact", {"mu", "cone", "facets"});
    p.mu = r.positive(*c, "contact", "mu", p.mu);
    p.cone = read_cone(r, *c, "contact", p.cone);
  }
  if (const json* w = r.find(doc, "swing")) {
    r.object(*w, "swing", {"apex_height", "nose_margin", "lift_fraction", "hand_retreat"});
    p.swing.apex_height = r.positive(*w, "swing", "apex_height", p.swing.apex_height);
    p.swing.nose_margin = r.nonnegative(*w, "swing", "nose_margin", p.swing.nose_margin);
    p.swing.lift_fraction = r.positive(*w, "swing", "lift_fraction", p.swing.lift_fraction);
    p.swing.hand_retreat = r.positive(*w, "swing", "hand_retreat", p.swing.hand_retreat);
    if (!(p.swing.lift_fraction < 0.5)) r.fail("swing.lift_fraction", "expected < 0.5, got " + Reader::str(p.swing.lift_fraction));
    if (p.swing.apex_height < p.swing.nose_margin)
      r.fail("swing.apex_height", "expected >= swing.nose_margin = " + Reader::str(p.swing.nose_margin) + ", got " +
                                      Reader::str(p.swing.apex_height));
  }
  if (const json* g = r.find(doc, "grasp")) {
    r.object(*g, "grasp", {"rings", "points_per_ring", "ring_spacing", "max_normal_force", "angle", "ahead"});
    p.grasp.rings = r.integer(*g, "grasp", "rings", p.grasp.rings, 1);
    p.grasp.points_per_ring = r.integer(*g, "grasp", "points_per_ring", p.grasp.points_per_ring, 3);
    p.grasp.ring_spacing = r.nonnegative(*g, "grasp", "ring_spacing", p.grasp.ring_spacing);
    p.grasp.max_normal_force = r.nonnegative(*g, "grasp", "max_normal_force", p.grasp.max_normal_force);
    p.grasp_angle = r.number(*g, "grasp", "angle", p.grasp_angle);
    p.grasp_ahead = r.number(*g, "grasp", "ahead", p.grasp_ahead);
  }
  if (const json* st = r.find(doc, "stairs")) {
    r.object(*st, "stairs", {"steps", "riser", "tread", "width", "start_distance", "handrail"});
    s.has_stairs = true;
    StairsGeometry& g = s.stairs;
    g.steps = r.integer(*st, "stairs", "steps", g.steps, 1);
    g.riser = r.positive(*st, "stairs", "riser", g.riser);
    g.tread = r.positive(*st, "stairs", "tread", g.tread);
    g.width = r.positive(*st, "stairs", "width", g.width);
    g.start_distance = r.positive(*st, "stairs", "start_distance", g.start_distance);
    if (const json* h = r.find(*st, "handrail")) {
      r.object(*h, "stairs.handrail", {"height", "lateral_offset", "side", "radius"});
      g.has_handrail = true;
      g.handrail.height = r.positive(*h, "stairs.handrail", "height", g.handrail.height);
      g.handrail.lateral_offset = r.positive(*h, "stairs.handrail", "lateral_offset", g.handrail.lateral_offset);
      g.handrail.side = r.parse_enum(*h, "stairs.handrail", "side", side_from_string, g.handrail.side);
      g.handrail.radius = r.positive(*h, "stairs.handrail", "radius", g.handrail.radius);
    }
  }
  const json* seq = r.find(doc, "sequence");
  const json* phases = r.find(doc, "phases");
  if (!seq == !phases) r.fail(seq ? "phases" : "sequence", "give exactly one of sequence (the stairs builder) and phases");
  if (seq) {
    r.object(*seq, "sequence", {"generator", "gait", "pattern", "lead_foot", "foot_spacing", "timing"});
    const std::string gen = r.string(r.need(*seq, "sequence", "generator"), "sequence.generator");
    if (gen != "stairs") r.fail("sequence.generator", "expected \"stairs\", got \"" + gen + "\"");
    if (!s.has_stairs) r.fail("stairs", "missing (required by sequence.generator = \"stairs\")");
    p.gait = r.parse_enum(*seq, "sequence", "gait", stairs_gait_from_string, p.gait);
    p.pattern = r.parse_enum(*seq, "sequence", "pattern", foot_pattern_from_string, p.pattern);
    p.lead_foot = r.parse_enum(*seq, "sequence", "lead_foot", end_effector_from_string, p.lead_foot);
    if (!is_foot(p.lead_foot)) r.fail("sequence.lead_foot", "expected rf or lf");
    p.foot_spacing = r.positive(*seq, "sequence", "foot_spacing", p.foot_spacing);
    if (p.gait == StairsGait::Handrail && !s.stairs.has_handrail)
      r.fail("stairs.handrail", "missing (required by sequence.gait = \"handrail\")");
    const json& t = r.object(r.need(*seq, "sequence", "timing"), "sequence.timing",
                             {"single_support", "double_support", "triple_support", "initial_rest", "final_rest"});
    StairsTiming& tm = s.timing;
    const std::string tp = "sequence.timing";
    tm.single_support = r.positive(t, tp, "single_support", tm.single_support);
    tm.double_support = r.positive(t, tp, "double_support", tm.double_support);
    tm.triple_support = r.positive(t, tp, "triple_support", tm.triple_support);
    tm.initial_rest = r.positive(t, tp, "initial_rest", tm.initial_rest);
    tm.final_rest = r.positive(t, tp, "final_rest", tm.final_rest);
  } else {
    s.explicit_phases = true;
    if (!phases->is_array() || phases->empty()) r.fail("phases", "expected a non-empty array of phases, got " + Reader::kind(*phases));
    for (size_t i = 0; i < phases->size(); ++i) {
      const std::string pp = "phases[" + std::to_string(i) + "]";
      const json& ph = r.object((*phases)[i], pp, {"duration", "contacts"});
      PhaseSpec spec;
      spec.duration = r.number(r.need(ph, pp, "duration"), pp + ".duration");
      if (!(spec.duration > 0)) r.fail(pp + ".duration", "expected > 0, got " + Reader::str(spec.duration));
      const json& cs = r.need(ph, pp, "contacts");
      if (!cs.is_array() || cs.empty()) r.fail(pp + ".contacts", "expected at least one contact, got " +
                                                                     (cs.is_array() ? std::string("none") : Reader::kind(cs)));
      for (size_t k = 0; k < cs.size(); ++k) {
        const std::string cp = pp + ".contacts[" + std::to_string(k) + "]";
        const json& c = r.object(cs[k], cp, {"ee", "position", "rpy", "quaternion", "rotation", "points", "normals",
                                             "mu", "cone", "facets", "max_normal_force"});
        ContactSpec cspec;
        cspec.ee = r.parse_enum(c, cp, "ee", end_effector_from_string, EndEffector::RF);
        if (!r.find(c, "ee")) r.fail(cp + ".ee", "missing (required)");
        cspec.placement = read_placement(r, c, cp);
        if (const json* pts = r.find(c, "points")) {
          const std::vector<Vec3d> xs = r.vec3_list(*pts, cp + ".points");
          std::vector<ContactPoint> cpts;
          std::vector<Vec3d> ns(xs.size(), Vec3d::UnitZ());
          if (const json* nj = r.find(c, "normals")) {
            ns = r.vec3_list(*nj, cp + ".normals");
            if (ns.size() != xs.size())
              r.fail(cp + ".normals", "expected " + std::to_string(xs.size()) + " normals (one per point), got " +
                                          std::to_string(ns.size()));
          }
          for (size_t q = 0; q < xs.size(); ++q) {
            if (std::abs(ns[q].norm() - 1) > 1e-9)
              r.fail(cp + ".normals[" + std::to_string(q) + "]", "expected a unit vector, got norm " + Reader::str(ns[q].norm()));
            cpts.push_back(ContactPoint{xs[q], ns[q]});
          }
          cspec.points = cpts;
        } else if (r.find(c, "normals")) {
          r.fail(cp + ".normals", "given without points");
        }
        if (r.find(c, "mu")) cspec.mu = r.positive(c, cp, "mu", 0);
        if (r.find(c, "cone") || r.find(c, "facets")) cspec.cone = read_cone(r, c, cp, p.cone);
        if (r.find(c, "max_normal_force")) cspec.max_normal_force = r.nonnegative(c, cp, "max_normal_force", 0);
        spec.contacts.push_back(cspec);
      }
      s.phases.push_back(spec);
    }
  }
  return s;
}

/// e.what() without the "proxima::Type at file:line: " prefix of PROXIMA_CHECK.
inline std::string message_only(const Error& e) {
  const std::string w = e.what();
  if (w.rfind("proxima::", 0) != 0) return w;
  const auto at = w.find(" at ");
  const auto pos = at == std::string::npos ? at : w.find(": ", at);
  return pos == std::string::npos ? w : w.substr(pos + 2);
}

inline json vec(const Vec3d& v) { return json::array({v(0), v(1), v(2)}); }
inline json vec_list(const std::vector<Vec3d>& vs) {
  json a = json::array();
  for (const auto& v : vs) a.push_back(vec(v));
  return a;
}
inline void write_cone(json& j, const ConeSpec& c) {
  j["cone"] = to_string(c.model);
  if (c.model == ConeModel::Pyramid) j["facets"] = c.facets;
}

inline json write(const Scenario& s) {
  json doc = json::object();
  doc["format"] = "proxima.scenario";
  doc["version"] = 1;
  doc["name"] = s.name;
  if (!s.description.empty()) doc["description"] = s.description;
  json rob = {{"name", s.robot}};
  if (s.robot_mass) rob["mass"] = *s.robot_mass;
  if (s.robot_feet) rob["feet"] = {{"rf", vec_list((*s.robot_feet)[0])}, {"lf", vec_list((*s.robot_feet)[1])}};
  doc["robot"] = rob;
  const StairsPlan& p = s.plan;
  json contact = {{"mu", p.mu}};
  write_cone(contact, p.cone);
  doc["contact"] = contact;
  doc["swing"] = {{"apex_height", p.swing.apex_height}, {"nose_margin", p.swing.nose_margin},
                  {"lift_fraction", p.swing.lift_fraction}, {"hand_retreat", p.swing.hand_retreat}};
  doc["grasp"] = {{"rings", p.grasp.rings}, {"points_per_ring", p.grasp.points_per_ring},
                  {"ring_spacing", p.grasp.ring_spacing}, {"max_normal_force", p.grasp.max_normal_force},
                  {"angle", p.grasp_angle}, {"ahead", p.grasp_ahead}};
  if (s.has_stairs) {
    const StairsGeometry& g = s.stairs;
    json st = {{"steps", g.steps}, {"riser", g.riser}, {"tread", g.tread}, {"width", g.width},
               {"start_distance", g.start_distance}};
    if (g.has_handrail)
      st["handrail"] = {{"height", g.handrail.height}, {"lateral_offset", g.handrail.lateral_offset},
                        {"side", to_string(g.handrail.side)}, {"radius", g.handrail.radius}};
    doc["stairs"] = st;
  }
  if (!s.explicit_phases) {
    const StairsTiming& t = s.timing;
    doc["sequence"] = {{"generator", "stairs"},
                       {"gait", to_string(p.gait)},
                       {"pattern", to_string(p.pattern)},
                       {"lead_foot", to_string(p.lead_foot)},
                       {"foot_spacing", p.foot_spacing},
                       {"timing",
                        {{"single_support", t.single_support},
                         {"double_support", t.double_support},
                         {"triple_support", t.triple_support},
                         {"initial_rest", t.initial_rest},
                         {"final_rest", t.final_rest}}}};
  } else {
    json phases = json::array();
    for (const auto& ph : s.phases) {
      json cs = json::array();
      for (const auto& c : ph.contacts) {
        json j = {{"ee", to_string(c.ee)}, {"position", vec(c.placement.p)}};
        if (c.placement.R != Mat3d::Identity())
          j["rotation"] = json::array({vec(c.placement.R.row(0).transpose()), vec(c.placement.R.row(1).transpose()),
                                       vec(c.placement.R.row(2).transpose())});
        if (c.points) {
          std::vector<Vec3d> xs, ns;
          bool all_z = true;
          for (const auto& q : *c.points) {
            xs.push_back(q.position);
            ns.push_back(q.normal);
            all_z = all_z && q.normal == Vec3d::UnitZ();
          }
          j["points"] = vec_list(xs);
          if (!all_z) j["normals"] = vec_list(ns);
        }
        if (c.mu) j["mu"] = *c.mu;
        if (c.cone) write_cone(j, *c.cone);
        if (c.max_normal_force) j["max_normal_force"] = *c.max_normal_force;
        cs.push_back(j);
      }
      phases.push_back({{"duration", ph.duration}, {"contacts", cs}});
    }
    doc["phases"] = phases;
  }
  return doc;
}

}  // namespace scenario_detail

/// Parses a scenario from JSON text; `source` names it in errors (a file name).
inline Scenario scenario_from_json(const std::string& text, const std::string& source = "<string>") {
  scenario_detail::json doc;
  try {
    doc = scenario_detail::json::parse(text);
  } catch (const scenario_detail::json::parse_error& e) {
    PROXIMA_THROW(ParseError, "scenario '" << source << "': invalid JSON: " << e.what());
  }
  return scenario_detail::read(doc, source);
}

/// The scenario as JSON text (2-space indentation).
inline std::string scenario_to_json(const Scenario& s) { return scenario_detail::write(s).dump(2) + "\n"; }

inline Scenario read_scenario(const std::string& path) {
  std::ifstream in(path);
  PROXIMA_CHECK(in.good(), IoError, "scenario '" << path << "': cannot open the file");
  std::stringstream ss;
  ss << in.rdbuf();
  return scenario_from_json(ss.str(), path);
}

inline void write_scenario(const Scenario& s, const std::string& path) {
  std::ofstream out(path);
  PROXIMA_CHECK(out.good(), IoError, "scenario '" << path << "': cannot open the file for writing");
  out << scenario_to_json(s);
  PROXIMA_CHECK(out.good(), IoError, "scenario '" << path << "': write failed");
}

/// The robot geometry the scenario file embeds (robot.mass and robot.feet); ParseError naming the
/// missing field otherwise. Gripper points are left empty (the grasp model provides them).
inline ContactGeometry contact_geometry(const Scenario& s) {
  PROXIMA_CHECK(s.robot_mass.has_value(), ParseError,
                "scenario '" << s.name << "': robot.mass: missing (pass the robot's ContactGeometry instead)");
  PROXIMA_CHECK(s.robot_feet.has_value(), ParseError,
                "scenario '" << s.name << "': robot.feet: missing (pass the robot's ContactGeometry instead)");
  ContactGeometry g;
  g.robot = s.robot;
  g.mass = *s.robot_mass;
  g.points[index(EndEffector::RF)] = (*s.robot_feet)[0];
  g.points[index(EndEffector::LF)] = (*s.robot_feet)[1];
  return g;
}

/// The contact sequence (with its swings) the scenario describes, for the robot `robot` (whose name
/// must be the scenario's). Errors name the scenario and the field.
inline ContactSequence to_contact_sequence(const Scenario& s, const ContactGeometry& robot) {
  PROXIMA_CHECK(robot.robot == s.robot, ValueError,
                "scenario '" << s.name << "': robot.name: the scenario is for '" << s.robot
                             << "', the contact geometry given is for '" << robot.robot << "'");
  if (!s.explicit_phases) {
    try {
      return build_stairs_sequence(s.stairs, s.timing, s.plan, robot);
    } catch (const ValueError& e) {
      PROXIMA_THROW(ValueError, "scenario '" << s.name << "': " << scenario_detail::message_only(e));
    }
  }
  GraspModel grasp = s.plan.grasp;
  if (s.has_stairs && s.stairs.has_handrail) grasp.rail_radius = s.stairs.handrail.radius;
  std::vector<Phase> phases;
  for (const auto& ps : s.phases) {
    Phase ph;
    ph.duration = ps.duration;
    for (const auto& cs : ps.contacts) {
      Contact c;
      c.ee = cs.ee;
      c.placement = cs.placement;
      c.points = cs.points ? *cs.points : (is_foot(cs.ee) ? foot_contact_points(robot, cs.ee) : grasp_contact_points(grasp));
      c.mu = cs.mu.value_or(s.plan.mu);
      c.cone = cs.cone.value_or(s.plan.cone);
      c.max_normal_force = cs.max_normal_force.value_or(is_foot(cs.ee) ? 0.0 : grasp.max_normal_force);
      ph.contacts.push_back(c);
    }
    phases.push_back(ph);
  }
  const std::string err = check_phases(phases);
  PROXIMA_CHECK(err.empty(), ValueError, "scenario '" << s.name << "': " << err);
  ContactSequence seq(std::move(phases));
  try {
    seq.set_swings(plan_swings(seq, s.plan.swing, s.has_stairs ? s.stairs.noses() : std::vector<Nose>{}));
  } catch (const ValueError& e) {
    PROXIMA_THROW(ValueError, "scenario '" << s.name << "': " << scenario_detail::message_only(e));
  }
  return seq;
}

/// With the geometry embedded in the file.
inline ContactSequence to_contact_sequence(const Scenario& s) { return to_contact_sequence(s, contact_geometry(s)); }

}  // namespace proxima

// proxima/scenarios/scenario_io.hpp: scenario files (JSON), read into and written from a Scenario
// (scenarios/scenario.hpp).
//
// The format is documented, field by field, in docs/scenarios.md. Each struct has its from_json
// (reading with core/json.hpp's JsonCursor) and its to_json. A reader maps the JSON fields to the
// struct and runs the check of the code that uses them (check_swing_options, check_stairs_geometry,
// check_grasp_model...), so a value out of range is reported once, by that check, at its JSON path:
// "scenario 'x.json': phases[3].duration: expected > 0, got -1". Unknown fields are errors too (a
// misspelt optional field would otherwise be silently ignored). Write then read gives back an equal
// Scenario (numbers are written with enough digits to read back the same doubles).
#pragma once

#include <array>
#include <fstream>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "proxima/contact/contact.hpp"
#include "proxima/contact/friction_cone.hpp"
#include "proxima/contact/sequence.hpp"
#include "proxima/contact/swing.hpp"
#include "proxima/core/exception.hpp"
#include "proxima/core/file.hpp"
#include "proxima/core/json.hpp"
#include "proxima/scenarios/handrail.hpp"
#include "proxima/scenarios/scenario.hpp"
#include "proxima/scenarios/stairs.hpp"

namespace proxima {

// --- contact, swing and grasp parameters ----------------------------------------------------------

inline void from_json(const JsonCursor& c, SwingOptions& o) {
  c.object({"apex_height", "nose_margin", "lift_fraction", "hand_retreat"});
  c.read("apex_height", o.apex_height);
  c.read("nose_margin", o.nose_margin);
  c.read("lift_fraction", o.lift_fraction);
  c.read("hand_retreat", o.hand_retreat);
  c.check([&] { check_swing_options(o, ""); });
}
inline void to_json(Json& j, const SwingOptions& o) {
  j = {{"apex_height", o.apex_height},
       {"nose_margin", o.nose_margin},
       {"lift_fraction", o.lift_fraction},
       {"hand_retreat", o.hand_retreat}};
}

/// The fields "cone" and "facets" of an object (the scenario's "contact", or a contact); absent ones
/// keep the values `cone` has.
inline void from_json(const JsonCursor& c, ConeSpec& cone) {
  if (const auto m = c.find("cone")) cone.model = m->enumeration(cone_model_from_string);
  c.read("facets", cone.facets);
  c.check([&] { check_cone_spec(cone, ""); });
}
/// {"cone": ..., "facets": ... (pyramids only)}, to merge into the object holding the cone.
inline void to_json(Json& j, const ConeSpec& c) {
  j = {{"cone", to_string(c.model)}};
  if (c.model == ConeModel::Pyramid) j["facets"] = c.facets;
}

/// The grasp model's fields of the scenario's "grasp" (its rail_radius is the handrail's).
inline void from_json(const JsonCursor& c, GraspModel& g) {
  c.read("rings", g.rings);
  c.read("points_per_ring", g.points_per_ring);
  c.read("ring_spacing", g.ring_spacing);
  c.read("max_normal_force", g.max_normal_force);
  c.check([&] { check_grasp_model(g, ""); });
}
inline void to_json(Json& j, const GraspModel& g) {
  j = {{"rings", g.rings},
       {"points_per_ring", g.points_per_ring},
       {"ring_spacing", g.ring_spacing},
       {"max_normal_force", g.max_normal_force}};
}

// --- stairs -----------------------------------------------------------------------------------------

inline void from_json(const JsonCursor& c, Handrail& h) {
  c.object({"height", "lateral_offset", "side", "radius"});
  c.read("height", h.height);
  c.read("lateral_offset", h.lateral_offset);
  if (const auto s = c.find("side")) h.side = s->enumeration(side_from_string);
  c.read("radius", h.radius);
  c.check([&] { check_handrail(h, ""); });
}
inline void to_json(Json& j, const Handrail& h) {
  j = {{"height", h.height},
       {"lateral_offset", h.lateral_offset},
       {"side", to_string(h.side)},
       {"radius", h.radius}};
}

inline void from_json(const JsonCursor& c, StairsGeometry& g) {
  c.object({"steps", "riser", "tread", "width", "start_distance", "handrail"});
  c.read("steps", g.steps);
  c.read("riser", g.riser);
  c.read("tread", g.tread);
  c.read("width", g.width);
  c.read("start_distance", g.start_distance);
  c.check([&] { check_stairs_geometry(g, ""); });
  if (const auto h = c.find("handrail")) {
    g.has_handrail = true;
    g.handrail = h->get<Handrail>();
  }
}
inline void to_json(Json& j, const StairsGeometry& g) {
  j = {{"steps", g.steps},
       {"riser", g.riser},
       {"tread", g.tread},
       {"width", g.width},
       {"start_distance", g.start_distance}};
  if (g.has_handrail) j["handrail"] = g.handrail;
}

inline void from_json(const JsonCursor& c, StairsTiming& t) {
  c.object({"single_support", "double_support", "triple_support", "initial_rest", "final_rest"});
  c.read("single_support", t.single_support);
  c.read("double_support", t.double_support);
  c.read("triple_support", t.triple_support);
  c.read("initial_rest", t.initial_rest);
  c.read("final_rest", t.final_rest);
  c.check([&] { check_stairs_timing(t, ""); });
}
inline void to_json(Json& j, const StairsTiming& t) {
  j = {{"single_support", t.single_support},
       {"double_support", t.double_support},
       {"triple_support", t.triple_support},
       {"initial_rest", t.initial_rest},
       {"final_rest", t.final_rest}};
}

// --- explicit phases ----------------------------------------------------------------------------------

namespace detail {

/// A contact's placement: "position" and at most one of "rpy", "quaternion" (normalised; a norm
/// outside 0.5 to 2 is taken for a typo) and "rotation" (identity if none).
inline SE3d read_placement(const JsonCursor& c) {
  SE3d M;
  M.p = c["position"].get<Vec3d>();
  int given = 0;
  if (const auto j = c.find("rpy")) {
    const Vec3d a = j->get<Vec3d>();
    M.R = rotation_from_rpy<double>(a(0), a(1), a(2));
    ++given;
  }
  if (const auto j = c.find("quaternion")) {
    if (!j->json().is_array() || j->json().size() != 4)
      j->fail("expected [w, x, y, z], got " + JsonCursor::kind(j->json()));
    const Eigen::Vector4d w = j->get<Eigen::Vector4d>();
    const Eigen::Quaterniond q(w(0), w(1), w(2), w(3));
    j->check([&] {
      PROXIMA_CHECK_FIELD(
          q.norm() > 0.5 && q.norm() < 2, "",
          "expected a quaternion of norm near 1 (0.5 to 2; it is normalised), got norm " << q.norm());
    });
    M.R = q.normalized().toRotationMatrix();
    ++given;
  }
  if (const auto j = c.find("rotation")) {
    M.R = matrix_from_json<3, 3>(*j);
    j->check([&] { check_placement(M, ""); });
    ++given;
  }
  if (given > 1) c.fail("give at most one of rpy, quaternion, rotation");
  return M;
}

/// A contact's "points" and "normals" (+z if absent), if it gives points.
inline std::optional<std::vector<ContactPoint>> read_points(const JsonCursor& c) {
  const auto pts = c.find("points"), normals = c.find("normals");
  if (!pts) {
    if (normals) normals->fail("given without points");
    return std::nullopt;
  }
  std::vector<ContactPoint> out;
  for (const Vec3d& x : pts->get<std::vector<Vec3d>>()) out.push_back(ContactPoint{x, Vec3d::UnitZ()});
  pts->check([&] { check_contact_points(out, ""); });
  if (normals) {
    const auto ns = normals->get<std::vector<Vec3d>>();
    if (ns.size() != out.size())
      normals->fail("expected " + std::to_string(out.size()) + " normals (one per point), got " +
                    std::to_string(ns.size()));
    for (size_t q = 0; q < ns.size(); ++q) {
      normals->at(q).check([&] { check_contact_normal(ns[q], ""); });
      out[q].normal = ns[q];
    }
  }
  return out;
}

/// A contact of an explicit phase; a cone given by its facets alone takes the model of `scenario_cone`.
inline ContactSpec read_contact(const JsonCursor& c, const ConeSpec& scenario_cone) {
  c.object({"ee", "position", "rpy", "quaternion", "rotation", "points", "normals", "mu", "cone", "facets",
            "max_normal_force"});
  ContactSpec spec;
  spec.ee = c["ee"].enumeration(end_effector_from_string);
  spec.placement = read_placement(c);
  spec.points = read_points(c);
  c.read("mu", spec.mu);
  if (spec.mu) c.check([&] { check_friction(*spec.mu, "mu"); });
  if (c.has("cone") || c.has("facets")) {
    spec.cone = scenario_cone;
    from_json(c, *spec.cone);
  }
  c.read("max_normal_force", spec.max_normal_force);
  if (spec.max_normal_force)
    c.check([&] { check_max_normal_force(*spec.max_normal_force, "max_normal_force"); });
  return spec;
}

inline PhaseSpec read_phase(const JsonCursor& c, const ConeSpec& scenario_cone) {
  c.object({"duration", "contacts"});
  PhaseSpec spec;
  spec.duration = c["duration"].number();
  const JsonCursor contacts = c["contacts"];
  const std::size_t n = contacts.array_size();
  c.check([&] { check_phase(spec.duration, n, ""); });
  for (std::size_t k = 0; k < n; ++k) spec.contacts.push_back(read_contact(contacts.at(k), scenario_cone));
  return spec;
}

}  // namespace detail

inline void to_json(Json& j, const ContactSpec& c) {
  j = {{"ee", to_string(c.ee)}, {"position", json_array(c.placement.p)}};
  if (c.placement.R != Mat3d::Identity()) j["rotation"] = json_rows(c.placement.R);
  if (c.points) {
    std::vector<Vec3d> xs, ns;
    bool all_z = true;
    for (const auto& q : *c.points) {
      xs.push_back(q.position);
      ns.push_back(q.normal);
      all_z = all_z && q.normal == Vec3d::UnitZ();
    }
    j["points"] = json_array(xs);
    if (!all_z) j["normals"] = json_array(ns);
  }
  if (c.mu) j["mu"] = *c.mu;
  if (c.cone) j.update(Json(*c.cone));
  if (c.max_normal_force) j["max_normal_force"] = *c.max_normal_force;
}
inline void to_json(Json& j, const PhaseSpec& p) {
  j = {{"duration", p.duration}, {"contacts", p.contacts}};
}

// --- the scenario ---------------------------------------------------------------------------------------

namespace detail {

inline void read_robot(const JsonCursor& c, Scenario& s) {
  c.object({"name", "mass", "feet"});
  s.robot = c["name"].string();
  if (s.robot.empty()) c["name"].fail("expected a robot name, got an empty string");
  c.read("mass", s.robot_mass);
  if (s.robot_mass) c.check([&] { check_mass(*s.robot_mass, "mass"); });
  if (const auto f = c.find("feet")) {
    f->object({"rf", "lf"});
    std::array<std::vector<Vec3d>, 2> feet;
    for (int i = 0; i < 2; ++i) {
      const JsonCursor sole = (*f)[i == 0 ? "rf" : "lf"];
      feet[size_t(i)] = sole.get<std::vector<Vec3d>>();
      sole.check([&] { check_sole(feet[size_t(i)], ""); });
    }
    s.robot_feet = feet;
  }
}

/// The contact, swing and grasp parameters (the builder's choices are read with "sequence").
inline void read_plan(const JsonCursor& doc, StairsPlan& p) {
  if (const auto c = doc.find("contact")) {
    c->object({"mu", "cone", "facets"});
    c->read("mu", p.mu);
    c->check([&] { check_friction(p.mu, "mu"); });
    from_json(*c, p.cone);
  }
  doc.read("swing", p.swing);
  if (const auto g = doc.find("grasp")) {
    g->object({"rings", "points_per_ring", "ring_spacing", "max_normal_force", "angle", "ahead"});
    from_json(*g, p.grasp);
    g->read("angle", p.grasp_angle);
    g->read("ahead", p.grasp_ahead);
  }
}

/// "sequence" (the stairs builder: its choices go to s.plan) or "phases".
inline void read_sequence(const JsonCursor& doc, Scenario& s) {
  const auto seq = doc.find("sequence"), phases = doc.find("phases");
  if (!seq == !phases)
    doc.fail(seq ? "phases" : "sequence", "give exactly one of sequence (the stairs builder) and phases");
  if (phases) {
    const std::size_t n = phases->array_size();
    phases->check([&] { check_phase_count(n, ""); });
    ExplicitPhases out;
    for (std::size_t i = 0; i < n; ++i) out.push_back(read_phase(phases->at(i), s.plan.cone));
    s.sequence = out;
    return;
  }
  seq->object({"generator", "gait", "pattern", "lead_foot", "foot_spacing", "timing"});
  const JsonCursor gen = (*seq)["generator"];
  if (gen.string() != "stairs") gen.fail("expected \"stairs\", got \"" + gen.string() + "\"");
  if (!s.stairs) doc.fail("stairs", "missing (required by sequence.generator = \"stairs\")");
  StairsPlan& p = s.plan;
  if (const auto g = seq->find("gait")) p.gait = g->enumeration(stairs_gait_from_string);
  if (const auto f = seq->find("pattern")) p.pattern = f->enumeration(foot_pattern_from_string);
  if (const auto f = seq->find("lead_foot")) p.lead_foot = f->enumeration(end_effector_from_string);
  seq->read("foot_spacing", p.foot_spacing);
  seq->check([&] { check_foot_moves(p, ""); });
  doc.check([&] { check_stairs_gait(p.gait, *s.stairs); });
  s.sequence = (*seq)["timing"].get<StairsTiming>();
}

}  // namespace detail

inline void from_json(const JsonCursor& doc, Scenario& s) {
  doc.object({"format", "version", "name", "description", "robot", "contact", "swing", "stairs", "grasp",
              "sequence", "phases"});
  const JsonCursor format = doc["format"], version = doc["version"];
  if (format.string() != "proxima.scenario")
    format.fail("expected \"proxima.scenario\", got \"" + format.string() + "\"");
  if (!version.json().is_number_integer() || version.json().get<long long>() != 1) version.fail("expected 1");
  s.name = doc["name"].string();
  doc.read("description", s.description);
  detail::read_robot(doc["robot"], s);
  detail::read_plan(doc, s.plan);
  doc.read("stairs", s.stairs);
  detail::read_sequence(doc, s);
}

inline void to_json(Json& doc, const Scenario& s) {
  doc = {{"format", "proxima.scenario"}, {"version", 1}, {"name", s.name}};
  if (!s.description.empty()) doc["description"] = s.description;
  Json robot = {{"name", s.robot}};
  if (s.robot_mass) robot["mass"] = *s.robot_mass;
  if (s.robot_feet)
    robot["feet"] = {{"rf", json_array((*s.robot_feet)[0])}, {"lf", json_array((*s.robot_feet)[1])}};
  doc["robot"] = robot;
  const StairsPlan& p = s.plan;
  doc["contact"] = p.cone;
  doc["contact"]["mu"] = p.mu;
  doc["swing"] = p.swing;
  doc["grasp"] = p.grasp;
  doc["grasp"]["angle"] = p.grasp_angle;
  doc["grasp"]["ahead"] = p.grasp_ahead;
  if (s.stairs) doc["stairs"] = *s.stairs;
  if (const auto* t = std::get_if<StairsTiming>(&s.sequence))
    doc["sequence"] = {{"generator", "stairs"},           {"gait", to_string(p.gait)},
                       {"pattern", to_string(p.pattern)}, {"lead_foot", to_string(p.lead_foot)},
                       {"foot_spacing", p.foot_spacing},  {"timing", *t}};
  else
    doc["phases"] = std::get<ExplicitPhases>(s.sequence);
}

/// Parses a scenario from JSON text; `source` names it in errors (a file name).
inline Scenario scenario_from_json(const std::string& text, const std::string& source = "<string>") {
  const std::string name = "scenario '" + source + "'";
  const Json doc = JsonCursor::parse(text, name);
  return JsonCursor(doc, name).get<Scenario>();
}

/// The scenario as JSON text (2-space indentation).
inline std::string scenario_to_json(const Scenario& s) {
  return Json(s).dump(2) + "\n";
}

inline Scenario read_scenario(const std::string& path) {
  const auto text = read_file(path);
  PROXIMA_CHECK(text, IoError, "scenario '" << path << "': cannot open the file");
  return scenario_from_json(*text, path);
}

inline void write_scenario(const Scenario& s, const std::string& path) {
  std::ofstream out(path);
  PROXIMA_CHECK(out.good(), IoError, "scenario '" << path << "': cannot open the file for writing");
  out << scenario_to_json(s);
  PROXIMA_CHECK(out.good(), IoError, "scenario '" << path << "': write failed");
}

}  // namespace proxima

// proxima/density/proxy_io.hpp: the box and hull proxies as JSON files, with the provenance of the GMM
// files (density/io.hpp: robot, end_effector, frame, samples, seed).
//
//   box_<ee>.json:  {"robot", "end_effector", "frame", "samples", "seed",
//                    "lower": [x, y, z], "upper": [x, y, z]}
//   hull_<ee>.json: {"robot", "end_effector", "frame", "samples", "seed",
//                    "hull_facets": F, "hull_vertices": V, "hull_volume": m^3,   (of the exact hull)
//                    "normals": [[nx, ny, nz], ...], "offsets": [b, ...]}       (a_j . x <= b_j)
// Written with the shortest round-trip numbers (written, read and written again: the same bytes);
// read errors are ParseError naming the file and the JSON path, the models' own checks (BoxModel,
// HullModel) reported at the path of the file.
#pragma once

#include <fstream>
#include <string>
#include <utility>

#include "proxima/core/file.hpp"
#include "proxima/core/json.hpp"
#include "proxima/density/box.hpp"
#include "proxima/density/hull.hpp"
#include "proxima/density/io.hpp"

namespace proxima {

struct BoxFile {
  BoxModel<3> model;
  GmmFileInfo info;  ///< robot, end_effector, frame, samples, seed
};

struct HullFile {
  HullModel model;
  GmmFileInfo info;  ///< robot, end_effector, frame, samples, seed
  HullFitInfo fit;
};

namespace detail {

inline nlohmann::ordered_json proxy_header(const GmmFileInfo& info) {
  nlohmann::ordered_json j;
  j["robot"] = info.robot;
  j["end_effector"] = info.end_effector;
  j["frame"] = info.frame;
  j["samples"] = info.samples;
  j["seed"] = info.seed;
  return j;
}

inline void read_proxy_header(const JsonCursor& c, GmmFileInfo& info) {
  read_source_fields(c, info);
  read_sample_fields(c, info);
}

inline std::string read_text(const std::string& path, const char* who) {
  auto text = read_file(path);
  PROXIMA_CHECK(text, IoError, who << ": cannot open '" << path << "'");
  return std::move(*text);
}

inline void write_text(const std::string& path, const std::string& text, const char* who) {
  std::ofstream f(path, std::ios::binary);
  PROXIMA_CHECK(f.good(), IoError, who << ": cannot open '" << path << "' for writing");
  f << text;
  f.close();
  PROXIMA_CHECK(!f.fail(), IoError, who << ": writing '" << path << "' failed");
}

}  // namespace detail

inline std::string box_to_json(const BoxModel<3>& m, const GmmFileInfo& info) {
  auto j = detail::proxy_header(info);
  j["lower"] = json_array<nlohmann::ordered_json>(m.lower);
  j["upper"] = json_array<nlohmann::ordered_json>(m.upper);
  return j.dump(2) + "\n";
}

inline std::string hull_to_json(const HullModel& m, const GmmFileInfo& info, const HullFitInfo& fit) {
  auto j = detail::proxy_header(info);
  j["hull_facets"] = fit.hull_facets;
  j["hull_vertices"] = fit.hull_vertices;
  j["hull_volume"] = fit.hull_volume;
  j["normals"] = json_rows<nlohmann::ordered_json>(m.A);
  j["offsets"] = json_array<nlohmann::ordered_json>(Eigen::VectorXd(m.b));
  return j.dump(2) + "\n";
}

inline BoxFile parse_box_json(const std::string& text, const std::string& source) {
  const Json doc = JsonCursor::parse(text, source);
  const JsonCursor c(doc, source);
  c.object({"robot", "end_effector", "frame", "samples", "seed", "lower", "upper"});
  BoxFile out;
  detail::read_proxy_header(c, out.info);
  const auto lo = c["lower"].get<Eigen::Matrix<double, 3, 1>>();
  const auto hi = c["upper"].get<Eigen::Matrix<double, 3, 1>>();
  for (int i = 0; i < 3; ++i)
    if (!(lo(i) <= hi(i)))
      c["upper"]
          .at(std::size_t(i))
          .fail("expected >= lower[" + std::to_string(i) + "] = " + std::to_string(lo(i)));
  out.model = BoxModel<3>(lo, hi);
  return out;
}

inline HullFile parse_hull_json(const std::string& text, const std::string& source) {
  const Json doc = JsonCursor::parse(text, source);
  const JsonCursor c(doc, source);
  c.object({"robot", "end_effector", "frame", "samples", "seed", "hull_facets", "hull_vertices",
            "hull_volume", "normals", "offsets"});
  HullFile out;
  detail::read_proxy_header(c, out.info);
  out.fit.hull_facets = int(c["hull_facets"].integer());
  out.fit.hull_vertices = int(c["hull_vertices"].integer());
  out.fit.hull_volume = c["hull_volume"].number();
  const JsonCursor jn = c["normals"], jb = c["offsets"];
  const std::size_t F = jn.array_size();
  if (F < 4 || F > std::size_t(kMaxHullFacets))
    jn.fail("expected 4 to " + std::to_string(kMaxHullFacets) + " facets, got " + std::to_string(F));
  if (jb.array_size() != F)
    jb.fail("expected " + std::to_string(F) + " offsets (one per normal), got " +
            std::to_string(jb.array_size()));
  HullModel::Normals A(Index(F), 3);
  HullModel::Offsets b(static_cast<Index>(F));
  for (std::size_t j = 0; j < F; ++j) {
    const auto n = jn.at(j).get<Eigen::Matrix<double, 3, 1>>();
    if (std::abs(n.norm() - 1) > 1e-9)
      jn.at(j).fail("expected a unit normal, got norm " + std::to_string(n.norm()));
    A.row(Index(j)) = n.transpose();
    b(Index(j)) = jb.at(j).number();
  }
  out.model = HullModel(A, b);
  return out;
}

inline void write_box_json(const std::string& path, const BoxModel<3>& m, const GmmFileInfo& info) {
  detail::write_text(path, box_to_json(m, info), "write_box_json");
}
inline void write_hull_json(const std::string& path, const HullModel& m, const GmmFileInfo& info,
                            const HullFitInfo& fit) {
  detail::write_text(path, hull_to_json(m, info, fit), "write_hull_json");
}
inline BoxFile read_box_json(const std::string& path) {
  return parse_box_json(detail::read_text(path, "read_box_json"), path);
}
inline HullFile read_hull_json(const std::string& path) {
  return parse_hull_json(detail::read_text(path, "read_hull_json"), path);
}

}  // namespace proxima

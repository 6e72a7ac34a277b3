// proxima/core/file.hpp: a file's whole text, for the readers of proxima's files (mixtures, proxies,
// scenarios, solutions, robot descriptions). Each reader names the file in its own error.
#pragma once

#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

namespace proxima {

/// The whole text of the file at `path`, bytes as they are; nullopt if it cannot be opened or is a
/// directory (which opens on Linux and reads as nothing).
inline std::optional<std::string> read_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return std::nullopt;
  std::ifstream f(path, std::ios::binary);
  if (!f.good()) return std::nullopt;
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace proxima

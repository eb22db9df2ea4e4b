// A whole file as bytes.
#pragma once

#include <fstream>
#include <optional>
#include <sstream>
#include <string>

namespace clunk {

/// The bytes of the file at `path`, or nullopt if it cannot be opened.
inline std::optional<std::string> read_whole_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace clunk

#pragma once
// Reading a whole input file, with the errors a user can act on (named by the file's path).
#include "dem/input_error.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>

#include <nlohmann/json.hpp>

namespace dem::io {

inline std::string read_text_file(const std::string& path) {
  // A directory opens as a stream on Linux and fails only on the first read, less clearly.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, "is a directory, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open file");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw InputError(path, "read error");
  return s.str();
}

/// A whole JSON file; a syntax error is an InputError naming the file and the position.
inline nlohmann::json read_json_file(const std::string& path) {
  try {
    return nlohmann::json::parse(read_text_file(path));
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path, std::string("not valid JSON: ") + e.what());
  }
}

} // namespace dem::io

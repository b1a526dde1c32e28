#pragma once
// Reading a whole input file, with the errors a user can act on (named by the file's path).
#include "dem/input_error.hpp"

#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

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

/// A parser callback (nlohmann::basic_json::parse) that refuses a key given twice in one object
/// with an InputError naming `path`: JSON leaves duplicates open and nlohmann keeps the last,
/// which would silently drop the first value a user typed.
template <class Json = nlohmann::json> auto reject_duplicate_keys(const std::string& path) {
  // The keys of each object being parsed, innermost last (shared by the callback's copies).
  auto keys = std::make_shared<std::vector<std::set<std::string>>>();
  return [keys, path](int, typename Json::parse_event_t event, Json& parsed) {
    using E = typename Json::parse_event_t;
    if (event == E::object_start) keys->emplace_back();
    if (event == E::object_end && !keys->empty()) keys->pop_back();
    if (event == E::key && !keys->empty() && !keys->back().insert(parsed.template get<std::string>()).second)
      throw InputError(path, "the key \"" + parsed.template get<std::string>() +
                                 "\" appears twice in one object (each key may appear once)");
    return true;
  };
}

/// A whole JSON file; a syntax error is an InputError naming the file and the position, and so
/// is a key given twice in one object.
inline nlohmann::json read_json_file(const std::string& path) {
  try {
    return nlohmann::json::parse(read_text_file(path), reject_duplicate_keys(path));
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path, std::string("not valid JSON: ") + e.what());
  }
}

} // namespace dem::io

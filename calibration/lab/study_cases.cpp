#include "calibration/lab/study_cases.hpp"

#include <filesystem>

namespace calidem::lab {

namespace fs = std::filesystem;

std::vector<StudyCase> study_cases(const nlohmann::json& j, const std::string& file, const std::string& out,
                                   const std::string& only) {
  if (!j.is_object()) throw dem::InputError(file, "must be a JSON object");
  std::vector<StudyCase> runs;
  if (!j.contains("cases")) {
    auto spec = parse_test_spec(j, file);
    if (!j.contains("name")) spec.name = fs::path(file).stem().string();
    runs.push_back({spec, out});
    return runs;
  }
  const auto& cases = j["cases"];
  if (!cases.is_array() || cases.empty()) throw dem::InputError(file + ".cases", "must be a non-empty array");
  nlohmann::json base = j;
  base.erase("cases");
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string where = file + ".cases[" + std::to_string(i) + "]";
    if (!cases[i].is_object() || !cases[i].contains("name") || !cases[i]["name"].is_string())
      throw dem::InputError(where, "must be an object with a \"name\"");
    nlohmann::json merged = base;
    merged.merge_patch(cases[i]);
    auto spec = parse_test_spec(merged, where);
    if (!only.empty() && only != spec.name) continue;
    runs.push_back({spec, (fs::path(out) / spec.name).string()});
  }
  if (runs.empty()) throw dem::InputError("--case", "no case named '" + only + "' in " + file);
  return runs;
}

} // namespace calidem::lab

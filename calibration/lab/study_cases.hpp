#pragma once
// A lab-test config with "cases": each case is the base config merged with the case's fields
// (RFC 7386 merge patch) and runs into its own subfolder, so one file describes a study such as
// the paper's four surface energies. A config without cases is one case.
#include "calibration/lab/spec.hpp"

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace calidem::lab {

struct StudyCase {
  TestSpec spec;
  std::string folder; // its run folder
};

/// The cases of `config` (read from `file`, named in messages), each with its folder under
/// `output` (a config without cases: `output` itself, the spec named after the file unless it
/// has a "name"). `only` non-empty: that case alone (InputError if there is none of that name).
std::vector<StudyCase> study_cases(const nlohmann::json& config, const std::string& file,
                                   const std::string& output, const std::string& only = "");

} // namespace calidem::lab

#pragma once
// Where a calibration stands, read from its history and its evaluations' folders without
// changing either, so that it can be asked while the calibration runs (`calidem status`): per
// problem the evaluations recorded by stage against the study's budget, the failures and the best
// point so far; for the lab model, the EPT runs finished and unfinished (levels done, latest
// checkpoint, when last written).
#include "calibration/calib/study.hpp"

#include <string>

#include <nlohmann/json.hpp>

namespace calidem::calib {

/// The status of `study`'s calibration in runs_dir (its history.h5 and evaluations/); a study
/// with no history yet has zero evaluations. Layout in README "Calibration status".
nlohmann::json calibration_status(const Study& study, const std::string& runs_dir);

/// The status as text, a line per problem and per unfinished run.
std::string format_status(const nlohmann::json& status);

} // namespace calidem::calib

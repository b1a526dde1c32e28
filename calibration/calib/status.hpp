#pragma once
// Where a calibration stands, read from its history and its evaluations' folders without
// changing either, so that it can be asked while the calibration runs (`calidem status`): per
// problem the evaluations recorded by stage against the study's budget, the failures and the best
// point so far; for the lab model, the EPT runs finished and unfinished (levels done, latest
// checkpoint, when last written).
#include "calibration/calib/sensitivity_study.hpp"
#include "calibration/calib/study.hpp"

#include <string>

#include <nlohmann/json.hpp>

namespace calidem::calib {

/// The status of `study`'s calibration in runs_dir (its history.h5 and evaluations/); a study
/// with no history yet has zero evaluations. Layout in README "Calibration status".
nlohmann::json calibration_status(const Study& study, const std::string& runs_dir);

/// The status of a sensitivity study's runs in runs_dir: the design points it needs (Morris
/// trajectories x (parameters + 1), plus the LHS samples) and, for the lab model, its EPT runs
/// finished and unfinished, as above.
nlohmann::json sensitivity_status(const SensitivityStudy& study, const std::string& runs_dir);

/// Either status as text, a line per problem and per unfinished run.
std::string format_status(const nlohmann::json& status);

} // namespace calidem::calib

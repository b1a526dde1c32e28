#pragma once
// Warm start of the Bayesian search: the evaluations of other calibrations' histories that this
// study's model would have computed the same way enter the surrogate as data, read back and
// never recomputed (and never counted as computed). The matching rule, per history and record
// (docs/calibration.md "Warm start"):
//   - the history's study has the same "model", "fidelity", "test_spec", "standin" and
//     "lab_data" as this study, and the same problem (name, and for a joint problem the same
//     moisture contents in the same order, with the same K0 stresses);
//   - the record's parameters lie inside this study's box, and every recorded parameter (free
//     and fixed, lambda_p included) equals what this study sets at that point (relative 1e-9);
//   - its misfit is recomputed from its stored outputs with this study's misfit (weights,
//     uncertainties, measurements), so another study's objective does not leak in.
// Failed records that match are kept as failed: the feasibility model learns from them.
#include "calibration/calib/history.hpp"
#include "calibration/calib/problems.hpp"
#include "calibration/calib/study.hpp"

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace calidem::calib {

struct WarmStartFile {
  std::string path;
  long used = 0, failed_used = 0;
  std::map<std::string, long> rejected; // reason -> count
  nlohmann::json to_json() const;
};

struct WarmStart {
  std::vector<EvaluationRecord> records; // x in this problem's unit box, misfit of this study
  std::vector<WarmStartFile> files;
  nlohmann::json to_json() const;
};

/// The matching evaluations of study.bayes.warm_start for problem p. `own_history`: this
/// calibration's history, never its own warm start. InputError for a file that is not a history.
WarmStart load_warm_start(const Study& study, const Problem& p, const std::string& own_history);

} // namespace calidem::calib

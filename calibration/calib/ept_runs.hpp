#pragma once
// How many virtual-EPT runs a calibration rests on, counted from its history and its warm-start
// records alone (never from run folders), so that a report replayed from the committed history
// gives the same numbers (docs/calibration.md "EPT runs of a study"):
//   computed: the distinct run specs among this study's own evaluations (search and replicates,
//             failed ones included: each of their moisture contents was started);
//   reused:   the distinct run specs of the warm-start evaluations that entered the surrogate,
//             less those among the computed.
// A run spec is what names the lab model's run folder: a moisture content's sigma_1 and K0
// stress, the calibrated contact fields and the seed. So a step in one moisture content's surface
// energy of a joint problem adds one run, not one per moisture content, and two problems that ask
// for the same spec (DIRECT's first points) share it. A model that runs no EPT (the stand-in)
// counts none: calibrate() does not call this for it.
#include "calibration/calib/history.hpp"
#include "calibration/calib/problems.hpp"
#include "calibration/calib/study.hpp"

#include <vector>

namespace calidem::calib {

struct EptRunCount {
  long computed = 0;
  long reused = 0;
};

/// One problem's evaluations: its own (the history's, in order) and the warm-start records that
/// entered its surrogate (empty for NLopt). Each record holds one MoistureRecord per p.mcs.
struct ProblemEvaluations {
  const Problem* problem = nullptr;
  const std::vector<EvaluationRecord>* own = nullptr;
  const std::vector<EvaluationRecord>* warm = nullptr;
};

EptRunCount count_ept_runs(const Study& study, const std::vector<ProblemEvaluations>& problems);

} // namespace calidem::calib

#pragma once
// The calibration search: NLopt over the unit box of the scaled free parameters, a global stage
// then a local polish from the best point found, then replicates of the fitted point with other
// seeds to estimate the packing noise. Every evaluation goes to the history as it completes.
//
// Problems: when every free parameter is per moisture content, the moisture contents are
// independent and each is its own problem (its own search); when any is shared, all moisture
// contents form one joint problem whose evaluation runs the model at each of them.
//
// Resume by replay: NLopt is deterministic given the objective's values (its random generator
// is seeded with the study seed before each stage), so a restarted calibration answers the
// first recorded evaluations of each problem from the history, in order, after checking that
// NLopt asked for the same point, stage and seed; only then does it compute new ones.
#include "calibration/calib/concurrent.hpp"
#include "calibration/calib/history.hpp"
#include "calibration/calib/model.hpp"
#include "calibration/calib/study.hpp"
#include "calibration/report/calibration_report.hpp"

#include <memory>
#include <string>
#include <vector>

namespace calidem::calib {

struct CalibrationOptions {
  std::string runs_dir;          // history.h5 here, and the lab model's evaluation folders
  long max_new_evaluations = -1; // stop after this many newly computed evaluations (-1: no limit)
  bool progress = false;         // a line per computed evaluation on stdout
  int cores = 0;                 // cores to use for problems run at once (0: all of the machine's)
  // An MPI evaluation pool that `model` ships the evaluations to (calibration/pool/): its
  // workers are the cores of the plans, and the report's concurrency names it. The result is
  // the same with or without it (the searches are the same; only who computes differs).
  PoolShape pool{};
};

/// The fitted point of one moisture content (SI), as the report gives it.
struct FittedMoisture {
  double mc_percent = 0;
  lab::ContactSpec parameters; // the calibrated fields at the fit (parameters()), the study's elsewhere
  MisfitTerms terms;           // of this moisture content at the fit
  double flow_function_r2 = 0;
};

/// One problem's outcome: the misfit of its best evaluation, what it cost.
struct ProblemOutcome {
  std::string name;
  bool fitted = false; // false: no evaluation succeeded
  double misfit = 0;   // of the best evaluation (the penalty scale when none succeeded)
  MisfitTerms terms;
  long evaluations = 0;
  double evaluation_wall_s = 0; // s, summed over its evaluations
};

struct CalibrationResult {
  bool complete = false; // false: stopped by max_new_evaluations; rerun to continue
  long computed = 0;     // evaluations computed in this run
  long replayed = 0;     // answered from the history
  // Complete runs only:
  std::vector<ProblemOutcome> problems;
  std::vector<FittedMoisture> moisture; // by moisture content
  double misfit = 0;                    // summed over the fitted problems
  MisfitTerms terms;
  long evaluations = 0;
  report::CalibrationReport report; // the study report (report::to_json writes it)
};

/// The model a study asks for ("standin" or "lab"; the lab model keeps its folders in runs_dir).
/// `progress`: what the lab model's runs print (model.hpp; a calibration prints its own line per
/// evaluation besides).
std::unique_ptr<Model> make_model(const Study& study, const std::string& runs_dir,
                                  RunProgress progress = RunProgress::quiet);

CalibrationResult calibrate(const Study& study, const Model& model, const CalibrationOptions& options);

/// Physical value of free parameter `f` at unit-box coordinate u in [0, 1], and back.
double from_unit(const FreeParameter& f, double u);
double to_unit(const FreeParameter& f, double value);

} // namespace calidem::calib

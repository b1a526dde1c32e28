#pragma once
// The evaluation history of a calibration: every evaluation, as it completes, in one HDF5 file
// (runs/<study>/history.h5; layout in README "Calibration history"). It is what makes a
// calibration resumable: a restarted run replays the recorded evaluations to the optimiser in
// order instead of recomputing them (calibrate.hpp).
//
// Crash safety: each evaluation appends one row to every dataset of its problem, then raises the
// problem's "committed" attribute and flushes. Rows past "committed" belong to an evaluation
// that was cut off; opening a history drops them by rewriting the file (a temporary file and a
// rename, so the old file stays whole until the new one is). HDF5 itself has no journal: a kill
// in the milliseconds of a flush can still damage the file, which is then reported, not guessed.
#include "calibration/calib/misfit.hpp"
#include "calibration/calib/model.hpp"

#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace calidem::calib {

enum class Stage : std::int32_t { global = 0, local = 1, replicate = 2 };
std::string to_string(Stage s);

struct MoistureRecord {
  ContactParameters parameters;
  ModelOutputs outputs; // empty when the evaluation failed
  MisfitTerms terms;
};

struct EvaluationRecord {
  Stage stage = Stage::global;
  std::vector<double> x; // the optimiser's coordinates (unit box of the scaled free parameters)
  std::uint64_t seed = 0;
  bool ok = true;
  std::string error; // why it failed
  double misfit = 0; // the penalty when failed
  MisfitTerms terms;
  double wall_s = 0;
  std::vector<MoistureRecord> moisture; // one per moisture content of the problem
};

/// The shape of a problem's records: optimiser dimension and model levels per moisture content.
struct ProblemShape {
  std::size_t dimension = 0;
  std::vector<std::size_t> levels;
};

class History {
public:
  /// Opens (and cleans, see above) an existing history or creates one. `study_json` is stored
  /// for reference when the file is created.
  History(const std::string& path, const std::string& study_json);

  const std::string& path() const { return path_; }
  /// The recorded evaluations of a problem, in order (empty for a new problem).
  std::vector<EvaluationRecord> records(const std::string& problem) const;
  /// Appends one evaluation and flushes it to disk. The first append defines the problem.
  void append(const std::string& problem, const ProblemShape& shape, const EvaluationRecord& r);

private:
  std::string path_;
  std::map<std::string, std::vector<EvaluationRecord>> loaded_; // what the file held when opened
  // Problems run at once append from several threads: one open-append-close at a time.
  mutable std::mutex mutex_;
};

/// A history's committed evaluations per problem, read without changing the file (History's
/// constructor rewrites it): for looking at a calibration while it runs. InputError (naming the
/// file) if it is missing, not a history or unreadable.
std::map<std::string, std::vector<EvaluationRecord>> read_history(const std::string& path);

} // namespace calidem::calib

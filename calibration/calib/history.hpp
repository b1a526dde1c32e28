#pragma once
// The evaluation history of a calibration: every evaluation, as it completes, in one HDF5 file
// (runs/<study>/history.h5; layout in docs/file-formats.md). It is what makes a calibration
// resumable: a restarted run replays the recorded evaluations to the optimiser in order instead
// of recomputing them (calibrate.hpp).
//
// Crash safety: every append builds the whole file in memory and replaces the old one with
// dem::io::write_file_atomically (a temporary file, fsync, rename, fsync of the folder), so a
// kill at any write or a full disk leaves the previous history whole, and an I/O error is
// thrown (IoError) with nothing recorded. Each record carries a SHA-256 checksum of its values
// (format version 2): a flipped bit is found and named, never replayed.
//
// One writer: the calibration holds the runs folder's lock (runs_lock.hpp). Readers (`calidem
// status`, a report replay, h5py) never write and may read at any moment: a rename is atomic.
#include "calibration/calib/misfit.hpp"
#include "calibration/calib/model.hpp"

#include <cstdint>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

namespace calidem::calib {

// Stored as int32: codes are only ever added, so older histories read unchanged.
enum class Stage : std::int32_t { global = 0, local = 1, replicate = 2, initial = 3, bayes = 4 };
std::string to_string(Stage s);

struct MoistureRecord {
  lab::ContactSpec parameters; // the calibrated fields recorded (parameters()), Table 2 elsewhere
  ModelOutputs outputs;        // empty when the evaluation failed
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

/// A history file that is there but cannot be trusted: unreadable as HDF5, short datasets, or a
/// record whose checksum does not match. `problem` and `evaluation` name the first bad record
/// when one is known (else empty and -1).
class HistoryDamaged : public std::runtime_error {
public:
  HistoryDamaged(const std::string& path, const std::string& problem, long evaluation,
                 const std::string& why);
  const std::string& problem() const { return problem_; }
  long evaluation() const { return evaluation_; }

private:
  std::string problem_;
  long evaluation_;
};

class History {
public:
  /// Opens an existing history or starts a new one (nothing is written until the first append).
  /// `study_json` is stored for reference in a new file. A damaged file is moved aside
  /// (path.damaged-N, said on stderr) and what still checks is kept: nothing when the whole-file
  /// checksum fails (HDF5 never parses damaged bytes), else the records before the first one
  /// whose own checksum fails. The evaluations not kept are computed again; a model that keeps
  /// run folders reads them back. Throws InputError for a file that is not a calibration
  /// history (or of a newer format), IoError when it cannot be read.
  History(const std::string& path, const std::string& study_json);

  const std::string& path() const { return path_; }
  /// The recorded evaluations of a problem, in order (empty for a new problem).
  std::vector<EvaluationRecord> records(const std::string& problem) const;
  /// Appends one evaluation and makes it durable before returning (IoError if it cannot: then
  /// the file on disk is the one before this call). The first append defines the problem.
  void append(const std::string& problem, const ProblemShape& shape, const EvaluationRecord& r);

private:
  std::string path_;
  std::string study_json_;
  std::map<std::string, std::vector<EvaluationRecord>> records_;
  std::map<std::string, ProblemShape> shapes_;
  // Problems run at once append from several threads: one rewrite at a time.
  mutable std::mutex mutex_;
};

/// A history's evaluations per problem, read without changing anything (a read-only folder is
/// fine): for looking at a calibration while it runs. InputError (naming the file) if it is
/// missing or not a history; HistoryDamaged if it is damaged; IoError if it cannot be read.
std::map<std::string, std::vector<EvaluationRecord>> read_history(const std::string& path);

/// The same with the study text the history was started with (a warm start compares it).
struct HistoryFile {
  std::string study_json;
  std::map<std::string, std::vector<EvaluationRecord>> records;
};
HistoryFile read_history_file(const std::string& path);

} // namespace calidem::calib

#pragma once
// The output folder of a virtual lab test, shared by the EPT and the K0 test: config.json (the
// spec it runs), checkpoints/ (rested.h5, then sigma_1_K.h5 of the loading path), level_K.json
// (each finished EPT level, while the run is unfinished or failed: summary.json takes them in and
// they are removed), failed.json (a simulation failure), records *.h5 and summary.json (the
// finished test). Every file is written atomically; a file that is there but cannot be read back
// is DamagedRunFile, never a result. A finished folder that still has level files (written by an
// older calidem, or a kill right after the summary) is read from its summary alone.
#include "calibration/lab/ept_result.hpp"
#include "calibration/lab/spec.hpp"
#include "dem/io/checkpoint.hpp"
#include "dem/simulation_error.hpp"

#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

namespace dem::io {
class RunRecord;
}

namespace calidem::lab {

struct RunOptions {
  std::string output_dir;
  bool quiet = false;             // no progress lines
  bool records = true;            // HDF5 time series and snapshots of every phase
  double progress_every_s = 10.0; // wall seconds between progress lines
  // Called every 1,000 steps and between fill batches, on the thread that runs the test: it may
  // change that thread's OpenMP thread count, which does not change the results (optional).
  std::function<void()> rebalance;
  // Called as each level's result is written (level k of `levels`, as its level_K.json holds
  // it), for callers that report progress per level instead of per stage (optional).
  std::function<void(int k, int levels, const EptLevel& level)> level_done;
};

/// A file of a run folder that is there but cannot be read back: not JSON, a folder where a file
/// belongs, a truncated checkpoint, fields missing. Not a simulation result: the caller moves
/// the folder aside and runs again (the same configuration gives the same result).
struct DamagedRunFile : std::runtime_error {
  DamagedRunFile(const std::string& file, const std::string& why)
      : std::runtime_error(file + ": damaged run file: " + why), path(file) {}
  std::string path;
};

/// What run_ept throws for a folder whose run failed before (see ept_failure): the same
/// simulation failure, answered from its record.
struct RecordedFailure : dem::SimulationError {
  using dem::SimulationError::SimulationError;
};

/// Whether `dir` holds a finished flow-function test (its summary.json), which run_ept reads
/// back instead of rerunning.
bool ept_finished(const std::string& dir);

/// How many levels of the unfinished or failed test in `dir` are finished (level_0.json,
/// level_1.json, ... in turn); a finished test's are in its summary (ept_result).
int ept_levels_written(const std::string& dir);

/// The record of a run in `dir` that failed (its failed.json: the error, the levels finished
/// before it, K on the loading path if it got past the K0 stress), if there is one. A simulation
/// failure (dem::SimulationError) follows from the configuration, so run_ept records it and does
/// not rerun it; delete the file to try again. Nothing else is recorded as a failure.
std::optional<EptFailure> ept_failure(const std::string& dir);

/// The RecordedFailure for the run in `dir` whose record ept_failure returned.
RecordedFailure recorded_failure(const std::string& dir, const EptFailure& failure);

/// Level k's result (level_K.json) of the unfinished or failed test in `dir`.
EptLevel ept_level(const std::string& dir, int k);

/// The finished EPT in `dir` (its summary.json: it holds every level, so nothing else is read).
EptResult ept_result(const std::string& dir);

namespace output {
std::string config_path(const std::string& dir);
/// dir/summary.json: a finished test's results.
std::string summary_path(const std::string& dir);
std::string failure_path(const std::string& dir);
std::string level_path(const std::string& dir, int k);
/// The checkpoint of the EPT's loading path after `consolidated` levels: rested.h5 for none
/// (the rested packing, also the K0 test's), sigma_1_K.h5 with K = consolidated - 1.
std::string checkpoint_path(const std::string& dir, int consolidated);
/// How many levels the furthest checkpoint of an EPT of `levels` levels in `dir` has
/// consolidated; none if there is no checkpoint.
std::optional<int> latest_checkpoint(const std::string& dir, int levels);

/// Creates the folder; writes config.json, or checks that the existing one holds `spec`.
void prepare(const std::string& dir, const TestSpec& spec, const std::string& test);
/// What makes two config.json specs the same configuration: equal after this. The name is a
/// label and the thread count does not change results; a field added after a run was started
/// takes the value that reproduces the behaviour from before it existed.
nlohmann::json spec_identity(nlohmann::json spec);
/// Writes JSON to path with dem::io::write_file_atomically: a killed run or a full disk never
/// leaves half a file (IoError on failure).
void write_json(const std::string& path, const nlohmann::json& j);
/// Reads back a JSON file the folder holds: DamagedRunFile if it is missing, a folder, or not
/// JSON; IoError for an I/O error.
nlohmann::json read_json(const std::string& path);
/// Loads a checkpoint the folder holds: DamagedRunFile if it cannot be read back (IoError for
/// an I/O error). `config` receives its run configuration, parsed.
dem::io::Restored load_checkpoint(const std::string& path, const dem::ContactModel& model,
                                  nlohmann::json& config);
/// `f()`, with a missing or mistyped field of what it reads turned into DamagedRunFile(path).
template <class F> auto reading(const std::string& path, F&& f) {
  try {
    return f();
  } catch (const nlohmann::json::exception& e) {
    throw DamagedRunFile(path, e.what());
  }
}
/// The HDF5 record output_dir/name of a phase (sampled at the protocol's interval), or nullptr
/// when records are off.
std::unique_ptr<dem::io::RunRecord> open_record(const RunOptions& o, const std::string& name,
                                                const TestSpec& spec);
} // namespace output

} // namespace calidem::lab

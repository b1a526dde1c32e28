#pragma once
// Compact results of a folder of virtual-test evaluations: what a calibration, a sensitivity
// study or a prediction reads back from a finished run (sigma_u and bulk density per level, K0,
// the failure if it failed, the cost), without its records, curves and checkpoints. One HDF5
// file (layout in docs/file-formats.md), committed beside a report so that the report can be
// remade from it: a study that finds RUNS/evaluations.h5 answers every evaluation it holds from
// it, holding no core, and computes only the others.
//
// Keyed by the run folder's name (eval_ + a hash of the spec), and checked against the spec
// itself, so that a store is never read for another configuration. Sealed (sealed_file.hpp):
// a changed byte is found before HDF5 reads the file.
#include "calibration/calib/model.hpp"
#include "calibration/lab/ept_result.hpp"

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace calidem::calib {

/// One evaluation's results, SI.
struct StoredEvaluation {
  nlohmann::json spec;               // the run's config.json "spec" (what it simulated)
  bool failed = false;               // a simulation failure (failed.json)
  std::string error;                 // its message, when failed
  ModelOutputs outputs;              // NaN where a failed run measured nothing
  std::vector<double> lateral_ratio; // 1, K at each sigma_1 (NaN where not measured)
  std::vector<double> aspect_ratio;  // 1, sample height / mould diameter at each sigma_1
  double wall_s = 0;                 // s, wall time summed over its stages
  double steps = 0;                  // time steps summed over its stages
};

class EvaluationStore {
public:
  /// The evaluation of run folder `name` if the store holds it for `spec` (the config.json form,
  /// compared without name and threads, as a run folder compares it).
  const StoredEvaluation* find(const std::string& name, const nlohmann::json& spec) const;
  const std::map<std::string, StoredEvaluation>& evaluations() const { return evaluations_; }
  void add(const std::string& name, StoredEvaluation e) { evaluations_[name] = std::move(e); }

  /// Reads a store: InputError naming the file if it is not one (or its seal fails), IoError if
  /// it cannot be read.
  static EvaluationStore read(const std::string& path);
  /// Writes it whole (dem::io::write_file_atomically).
  void write(const std::string& path) const;

private:
  std::map<std::string, StoredEvaluation> evaluations_;
};

/// The results of the run folder `dir` if its run is final (summary.json, or failed.json with
/// the levels it finished); nullopt for an unfinished run. DamagedRunFile if a file it needs
/// cannot be read back.
std::optional<StoredEvaluation> read_run_folder(const std::string& dir);

/// What the failed run in `dir` (its record `failure`) measured before it failed: the levels it
/// finished, of `levels` (NaN beyond), K on the loading path if it got past the K0 stress, and
/// the cost of its finished levels; `spec` is left empty. DamagedRunFile if a level file it
/// needs cannot be read back. The one reader of a failed run folder, for the store and the model.
StoredEvaluation failed_run(const std::string& dir, const lab::EptFailure& failure, std::size_t levels);

/// RUNS/evaluations.h5 read, if the run folder holds one (null if not).
std::shared_ptr<const EvaluationStore> store_in(const std::string& runs_dir);

/// What archive_run_folders found.
struct ArchiveCounts {
  std::size_t finished = 0, failed = 0; // added from folders
  std::size_t unfinished = 0;           // folders skipped: their run is not final
  std::size_t aside = 0;                // folders moved aside as damaged (*.damaged-N), skipped
};

/// Adds the final runs of every eval_* folder in `evaluations_dir` to `store` (a folder's
/// results replace a stored entry of the same name: the same configuration gives the same).
ArchiveCounts archive_run_folders(const std::string& evaluations_dir, EvaluationStore& store);

} // namespace calidem::calib

#pragma once
// The virtual EPT as a calibration model: each evaluation builds a lab TestSpec (the study's
// fidelity preset, its test_spec overrides, the evaluation's contact parameters, the flow
// function's sigma_1, the K0 stress and the packing seed) and runs calidem::lab::run_ept in its
// own folder. The folder is named by a hash of the spec, so an evaluation cut off by a kill
// resumes from its DEM checkpoints when the calibration is restarted, and a finished one is
// read back instead of rerun.
#include "calibration/calib/evaluation_store.hpp"
#include "calibration/calib/model.hpp"
#include "calibration/lab/spec.hpp"

#include <map>
#include <memory>
#include <mutex>
#include <string>

#include <nlohmann/json.hpp>

namespace calidem::calib {

/// "eval_" and 16 hex digits of the SHA-256 of `spec` (LabTestModel::spec_json) without its name
/// and threads. Committed run folders are found by it: its rendering must never change.
std::string run_folder_name(const nlohmann::json& spec);

class LabTestModel : public Model {
public:
  /// Checks the overrides at once (an InputError naming `where`), before any evaluation. The
  /// evaluations `store` holds (if any) are answered from it, holding no core.
  LabTestModel(std::string fidelity, nlohmann::json test_spec, int threads, std::string folder,
               const std::string& where, RunProgress progress = RunProgress::quiet,
               std::shared_ptr<const EvaluationStore> store = nullptr);
  ModelOutputs evaluate(const ModelInput& input, std::uint64_t seed) const override;
  std::string name() const override { return "lab (virtual EPT, " + fidelity_ + " fidelity)"; }
  bool takes_core_itself() const override { return true; }

  /// The lab spec JSON of one evaluation: its run folder's key (run_folder_name) and its record.
  nlohmann::json spec_json(const ModelInput& input, std::uint64_t seed) const;
  /// The lab spec of one evaluation (what run_ept is given); an InputError (naming "lab model
  /// spec") if the point is outside the contact law's domain.
  lab::TestSpec spec(const ModelInput& input, std::uint64_t seed) const;

private:
  /// evaluate() in the run folder `dir`, holding its lock.
  ModelOutputs evaluate_in(const std::string& dir, const lab::TestSpec& spec, const ModelInput& in) const;

  std::string fidelity_;
  nlohmann::json test_spec_;
  lab::TestSpec base_; // the fidelity preset with the study's overrides, parsed once
  int threads_;
  std::string folder_;
  RunProgress progress_;
  std::shared_ptr<const EvaluationStore> store_;
  // Problems run at once may ask for the same spec at the same time (DIRECT's first point is
  // the box centre for every moisture content): one runs it, the other then reads it back.
  mutable std::mutex locks_mutex_;
  mutable std::map<std::string, std::shared_ptr<std::mutex>> folder_locks_;
};

} // namespace calidem::calib

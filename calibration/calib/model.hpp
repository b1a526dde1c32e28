#pragma once
// What a calibration evaluates: a model that maps one contact parameter set (one moisture
// content) and a packing seed to the quantities the lab measured. Implementations: the virtual
// EPT (lab_test_model.hpp) and an analytic stand-in for tests and quick studies (standin_model.hpp).
#include "calibration/calib/core_slots.hpp"
#include "calibration/calib/parameters.hpp"
#include "dem/simulation_error.hpp"

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace calidem::calib {

/// What a model that runs long simulations prints on stdout while it computes: nothing; a line
/// when a run starts computing and one per finished level (for studies that run several at
/// once); or every stage and progress line (one run alone).
enum class RunProgress { quiet, levels, stages };

struct ModelInput {
  // Its calibrated fields (parameters()): the study's fixed values (Table 2 elsewhere) and the
  // search's. The lab model takes the other fields from the study's test_spec.
  lab::ContactSpec contact;
  std::vector<double> sigma_1; // Pa, consolidation stresses, increasing
  double k0_stress = 50e3;     // Pa, vertical stress at which K0 is read
  std::string label;           // names the evaluation (its folder, for models that keep one)
  // The core this evaluation computes on, if the caller shares cores between evaluations; held
  // already unless the model takes it itself (Model::takes_core_itself). Null: no sharing.
  CoreSlots::Held* core = nullptr;
};

struct ModelOutputs {
  std::vector<double> sigma_u;      // Pa, unconfined yield strength at each sigma_1
  std::vector<double> bulk_density; // kg/m3, at each sigma_1
  std::optional<double> k0;         // 1, at k0_stress, if the model gives it
};

/// A simulation that failed, with what it had measured before (NaN where it got no value, no K0
/// if it did not reach the K0 stress): a calibration penalises it; a sensitivity study uses what
/// it has. Like every dem::SimulationError it is a result of the point; nothing else is.
struct EvaluationFailed : dem::SimulationError {
  EvaluationFailed(const std::string& what, ModelOutputs measured)
      : dem::SimulationError(what), partial(std::move(measured)) {}
  ModelOutputs partial;
};

class Model {
public:
  virtual ~Model() = default;
  /// Evaluates at `input` with packing seed `seed`. The same input and seed give the same
  /// outputs (common random numbers). A simulation failure is a dem::SimulationError
  /// (EvaluationFailed when the model has partial outputs), which the caller records; any other
  /// exception (I/O, damaged files, bugs) is not a result and stops the caller.
  virtual ModelOutputs evaluate(const ModelInput& input, std::uint64_t seed) const = 0;
  virtual std::string name() const = 0;
  /// Whether evaluate() acquires input.core itself, only once it must compute: a model that can
  /// answer from a finished run, or waits for a run another caller computes, holds no core then.
  virtual bool takes_core_itself() const { return false; }
};

} // namespace calidem::calib

#pragma once
// A sensitivity study (calidem sensitivity STUDY.json; format in README "Sensitivity"): the
// model and the parameters to vary (same entries as a calibration study's "parameters"), the
// fixed ones, the stresses to evaluate at, which outputs, and the Morris and LHS designs.
#include "calibration/calib/concurrent.hpp"
#include "calibration/calib/model.hpp"
#include "calibration/calib/sensitivity.hpp"
#include "calibration/calib/study.hpp"

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace calidem::calib {

struct SensitivityStudy {
  std::string name, file;
  nlohmann::json source;
  std::string model = "standin", fidelity = "reduced";
  nlohmann::json test_spec = nlohmann::json::object();
  double standin_noise = 0;
  double standin_delay_s = 0; // s, the stand-in's sleep per evaluation ("standin": {"delay_s"})
  int threads = 0;
  std::uint64_t seed = 1; // packing seed of every evaluation (common random numbers)
  std::vector<FreeParameter> parameters;
  lab::ContactSpec fixed;
  std::vector<Setting> fixed_derived;
  std::vector<double> sigma_1; // Pa
  double k0_stress = 50e3;     // Pa
  bool sigma_u = true, bulk_density = true, k0 = true;
  std::optional<MorrisSettings> morris;
  std::optional<LhsSettings> lhs;
};

SensitivityStudy parse_sensitivity_study(const nlohmann::json& j, const std::string& file);

/// Runs the designs the study asks for and returns the report (mu*, sigma, Spearman per
/// parameter and output). A failed evaluation stops the analysis (the designs need every point).
/// The points of a design are evaluated at once on up to `cores` cores (0: all), as
/// calibration problems are (calib/concurrent.hpp); the result does not depend on it.
/// `progress`: a line on stdout per finished point (computed or read back from its folder).
/// With an MPI evaluation pool (`pool`.workers > 0, `model` its rank-0 side) the pool's workers
/// are the cores, and the report's concurrency names the pool.
nlohmann::json run_sensitivity(const SensitivityStudy& s, const Model& model, int cores = 0,
                               bool progress = false, const PoolShape& pool = {});

} // namespace calidem::calib

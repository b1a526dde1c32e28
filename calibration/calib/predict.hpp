#pragma once
// What the calibrated DEM predicts at a moisture content that was not tested: the surface energy
// the moisture map gives there, the other contact parameters of the calibration the map came
// from, and the study's model (the virtual EPT at the study's fidelity, or the stand-in)
// evaluated with them. Only surface energy is mapped, so the other parameters must be the same
// at every calibrated moisture content (fixed or shared).
#include "calibration/calib/model.hpp"
#include "calibration/calib/parameters.hpp"
#include "calibration/calib/study.hpp"

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace calidem::calib {

struct FlowFunctionPrediction {
  double mc_percent = 0;
  double nearest_calibrated_mc = 0; // percent: whose sigma_1 and K0 stress are used by default
  lab::ContactSpec parameters;
  std::vector<double> sigma_1; // Pa
  double k0_stress = 0;        // Pa
  std::uint64_t seed = 1;
  double particle_density = lab::ParticleSpec{}.density; // kg/m3, the model's: solid fraction = bulk / it
  ModelOutputs outputs;
  /// Report form (kPa, kg/m3), with the least-squares line sigma_u = a sigma_1 + b.
  nlohmann::json to_json() const;
};

/// The calibration's parameters with `surface_energy` (J/m^2); an InputError naming `where` if a
/// parameter other than surface energy differs between the calibrated moisture contents.
lab::ContactSpec predicted_parameters(const nlohmann::json& report, double surface_energy,
                                      const std::string& where);

/// Evaluates the report's study model at `mc_percent` with `surface_energy`, at `sigma_1` (Pa;
/// empty: the lab stresses of the nearest calibrated moisture content) with the study's seed.
/// The lab model's run folder goes under `runs_dir`/evaluations, as a calibration's would.
/// `model`: what evaluates, if not the study's own (make_model): an MPI pool's on rank 0.
FlowFunctionPrediction simulate_prediction(const nlohmann::json& report, const std::string& where,
                                           double mc_percent, double surface_energy,
                                           const std::vector<double>& sigma_1, const std::string& runs_dir,
                                           const Model* model = nullptr);

/// The study of the calibration `report` (its study_source); an InputError naming `where` if
/// the report does not hold it.
Study prediction_study(const nlohmann::json& report, const std::string& where);

/// The study's calibrated moisture content nearest to mc_percent (%), whose stresses a prediction
/// uses by default. InputError naming `where` if the study has none.
const MoistureTarget& nearest_moisture(const Study& study, double mc_percent, const std::string& where);

} // namespace calidem::calib

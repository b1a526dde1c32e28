#pragma once
// The uncertainty of a prediction at a moisture content that was not tested (issue 30 §3), from
// the posterior samples of the calibration (posterior_samples.h5, report/posterior_samples.hpp):
//   - the surface energy's 95 % interval: the moisture map refitted to each posterior draw of the
//     per-moisture surface energies (the moisture contents whose surface energy is not sampled
//     keep the report's value) and evaluated at the moisture content; the 2.5, 50 and 97.5 %
//     quantiles of those values. Each draw keeps the joint posterior's correlations between
//     moisture contents (a joint problem's draw holds all of them; independent problems'
//     draws are independent, paired row by row);
//   - the predictive flow-function band: sigma_u at each sigma_1 at posterior draws for a model
//     that costs nothing (the stand-in; shared free parameters at the draw's values too), or,
//     for the virtual EPT, at the interval's three surface energies (three runs; the other
//     parameters at the fit): sigma_u grows monotonically with surface energy, so these are
//     the quantiles of sigma_u that the surface energy's uncertainty gives.
// docs/calibration.md "Moisture map" says why this method.
#include "calibration/calib/model.hpp"
#include "calibration/report/posterior_samples.hpp"

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace calidem::calib {

/// One posterior draw mapped to the moisture content.
struct MappedDraw {
  double surface_energy = 0;     // J/m^2, the refitted map at the moisture content
  std::vector<std::size_t> rows; // its row in each problem's samples (in file order)
};

struct SurfaceEnergyInterval {
  double lower95 = 0, median = 0, upper95 = 0; // J/m^2: 2.5, 50, 97.5 % quantiles
  std::vector<MappedDraw> draws;               // in draw order
  std::string form;                            // the map's
  nlohmann::json to_json() const;
};

/// `report`: the calibration report the samples belong to (its moisture[] surface energies are
/// the map's points where a moisture content's surface energy is not sampled). InputError naming
/// `where` if no problem's samples hold a per-moisture surface energy.
SurfaceEnergyInterval surface_energy_interval(const nlohmann::json& report,
                                              const std::vector<report::ProblemSamples>& samples,
                                              const std::string& form, double mc_percent,
                                              const std::string& where);

struct FlowFunctionBand {
  std::string method;
  std::vector<double> sigma_1;              // Pa
  std::vector<double> lower, median, upper; // Pa, sigma_u at each sigma_1
  std::vector<double> surface_energy;       // J/m^2, of the runs (three for the EPT, the draws' otherwise)
  long draws_failed = 0;                    // draws whose simulation failed (left out)
  nlohmann::json to_json() const;           // kPa
};

/// The band at `mc_percent`: with `at_draws`, the model at up to `max_draws` of the interval's
/// draws (evenly spaced), else at its three quantiles. Other arguments as simulate_prediction's.
FlowFunctionBand simulate_band(const nlohmann::json& report, const std::string& where, double mc_percent,
                               const SurfaceEnergyInterval& interval,
                               const std::vector<report::ProblemSamples>& samples, bool at_draws,
                               int max_draws, const std::vector<double>& sigma_1, const std::string& runs_dir,
                               const Model& model);

} // namespace calidem::calib

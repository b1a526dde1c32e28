#pragma once
// The moisture map: surface energy against moisture content, fitted to the per-moisture
// surface energies of a calibration report, so that a moisture content that was not calibrated
// gets a surface energy. Two forms: a straight line, and the bounded monotone saturating form
//   gamma = a (1 - exp(-mc / b)),  a >= 0, b > 0,
// which passes through the origin (dry material, no liquid bridges) and levels off. A map is
// supported on the calibrated moisture range only; predicting outside it is refused unless the
// caller allows extrapolation (and is then flagged).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace calidem::calib {

struct MapPoint {
  double mc_percent = 0;
  double surface_energy = 0; // J/m^2
};

struct SurfaceEnergyMap {
  std::vector<MapPoint> points;
  double mc_min = 0, mc_max = 0;                  // percent: the supported range
  double slope = 0, intercept = 0, linear_r2 = 0; // gamma = slope mc + intercept
  double a = 0, b = 0, saturating_r2 = 0;         // gamma = a (1 - exp(-mc/b))
  bool b_at_bound = false;                        // b hit its search bound: a weak fit
  nlohmann::json to_json() const;
};

/// Needs at least two distinct moisture contents (InputError otherwise).
SurfaceEnergyMap fit_surface_energy_map(const std::vector<MapPoint>& points);

/// The per-moisture surface energies of a calibration report ("moisture"[].parameters).
std::vector<MapPoint> map_points_from_report(const nlohmann::json& report, const std::string& where);

/// A map written by to_json(), or fitted from a calibration report; `where` names the file.
SurfaceEnergyMap read_map(const nlohmann::json& j, const std::string& where);

struct Prediction {
  double surface_energy = 0; // J/m^2
  bool extrapolated = false;
};

/// form: "saturating" or "linear". Outside [mc_min, mc_max] throws InputError unless `extrapolate`.
Prediction predict_surface_energy(const SurfaceEnergyMap& map, const std::string& form, double mc_percent,
                                  bool extrapolate);

} // namespace calidem::calib

#pragma once
// The contact parameters a calibration may vary, with their units and allowed ranges, and the
// value type an evaluation receives: one full parameter set for one moisture content (SI).
//
// The plasticity ratio lambda_p = 1 - k1/k2 is an alternative to k2: searching (k1, lambda_p)
// keeps k2 >= k1 by construction, where a box on (k1, k2) would let the search propose k2 < k1.
#include "dem/param_fields.hpp"

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace calidem::calib {

/// One full set of the calibratable contact parameters (defaults: seed paper Table 2).
struct ContactParameters {
  double surface_energy = 8;       // J/m^2
  double k1 = 1.0e5;               // N/m^1.5
  double k2 = 4.0e6;               // N/m^1.5
  double sliding_friction = 0.5;   // 1
  double rolling_friction = 0.005; // 1
  double f0 = 0;                   // N (<= 0: a constant pull-off force)

  double lambda_p() const { return 1 - k1 / k2; }
  /// Report form: every name carries its unit (surface_energy_J_m2, k1_N_m1_5, ..., f0_N).
  nlohmann::json to_json() const;
};

/// What can be named in a study: the six parameters and lambda_p (which sets k2 from k1).
struct ParameterInfo {
  std::string_view name;
  std::string_view unit; // as a study file must write it
  double lower, upper;   // allowed range, closed
  std::string_view meaning;
  bool per_moisture_by_default; // surface energy carries the moisture; the rest are the solid's
};

const std::array<ParameterInfo, 7>& parameter_infos();
/// nullptr if `name` is not a calibratable parameter.
const ParameterInfo* find_parameter(std::string_view name);

/// Sets one named parameter (lambda_p sets k2 = k1 / (1 - lambda_p), so apply it after k1).
void set_parameter(ContactParameters& p, std::string_view name, double value);
double get_parameter(const ContactParameters& p, std::string_view name);

} // namespace calidem::calib

#pragma once
// The parameters a calibration may vary, addressed by descriptor path into the lab spec
// ("contact.surface_energy"): each is a field of lab::ContactSpec, whose descriptor gives its
// name, unit, physical range and meaning (calibration/lab/spec.cpp), or one of a short list of
// derived parameters. A study's bounds must lie inside the physical range.
//
// The plasticity ratio lambda_p = 1 - k1/k2 is derived: it sets k2 from k1. Searching
// (k1, lambda_p) keeps k2 >= k1 by construction, where a box on (k1, k2) would let the search
// propose k2 < k1.
#include "calibration/lab/spec.hpp"
#include "dem/param_fields.hpp"

#include <map>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace calidem::calib {

/// One calibratable parameter, set and read through its descriptor's member pointer (or, for a
/// derived one, through its rule).
struct Parameter {
  dem::Field<lab::ContactSpec> field;   // name, unit, physical range; member null for a derived one
  std::string path;                     // "contact.k1": what a study may write
  std::string unit;                     // SI, as a study writes it: "N/m^1.5" for "N/m^n" (see .cpp)
  bool per_moisture_by_default = false; // surface energy carries the moisture; the rest are the solid's
  // A derived parameter: the field it sets (applied after the fields, which it reads).
  std::string_view sets;
  double (*derived_get)(const lab::ContactSpec&) = nullptr;
  void (*derived_set)(lab::ContactSpec&, double) = nullptr;

  /// The short name: what committed studies, histories and reports say.
  std::string_view name() const { return field.name; }
  bool derived() const { return field.member == nullptr; }
  double get(const lab::ContactSpec& c) const { return derived() ? derived_get(c) : c.*(field.member); }
  void set(lab::ContactSpec& c, double v) const {
    if (derived())
      derived_set(c, v);
    else
      c.*(field.member) = v;
  }
  /// The report's key: the name with its unit ("surface_energy_J_m2", "k1_N_m1_5", "lambda_p").
  std::string report_key() const;
};

/// The contact fields a calibration may set (those its history records, in its column order),
/// then the derived parameters.
const std::vector<Parameter>& parameters();
/// By short name ("k1") or descriptor path ("contact.k1"); nullptr if not calibratable.
const Parameter* find_parameter(std::string_view name_or_path);

/// One value to set: the search's, or a study's fixed one.
struct Setting {
  const Parameter* parameter;
  double value;
};
/// `base` with `values` set, the fields first and then the derived ones (lambda_p reads k1).
lab::ContactSpec with_values(lab::ContactSpec base, const std::vector<Setting>& values);

/// Every parameter's value (SI) under its report key.
std::map<std::string, double> report_values(const lab::ContactSpec& c);
/// The same as a JSON object (report_values).
nlohmann::json parameters_json(const lab::ContactSpec& c);

} // namespace calidem::calib

#include "calibration/calib/parameters.hpp"

#include <algorithm>
#include <stdexcept>

namespace calidem::calib {

namespace {

/// The field's unit as a study writes it. A calibration never changes the EEPA exponent n (a
/// study's test_spec may not set the contact section), so "N/m^n" is Table 2's "N/m^1.5".
std::string study_unit(std::string_view unit) {
  std::string u(unit);
  const auto at = u.find("^n");
  if (at != std::string::npos) u.replace(at, 2, "^" + dem::format_number(lab::ContactSpec{}.n));
  return u;
}

Parameter field_parameter(std::string_view name, bool per_moisture) {
  for (const auto& f : lab::ContactSpec::fields())
    if (f.name == name) {
      Parameter p;
      p.field = f;
      p.path = "contact." + std::string(name);
      p.unit = study_unit(f.unit);
      p.per_moisture_by_default = per_moisture;
      return p;
    }
  throw std::logic_error("calibratable parameter " + std::string(name) + " is not a contact field");
}

} // namespace

std::string Parameter::report_key() const {
  if (unit == "1") return std::string(name());
  std::string key = std::string(name()) + "_";
  for (const char c : unit) {
    if (c == '/' || c == '.')
      key += '_';
    else if (c != '^')
      key += c;
  }
  return key;
}

const std::vector<Parameter>& parameters() {
  static const std::vector<Parameter> list = [] {
    // The history's parameter columns, in order (calibration/calib/history.cpp): a field added
    // here is recorded, reported and part of the lab model's run folder key (lab_test_model.cpp).
    std::vector<Parameter> p{field_parameter("surface_energy", true),
                             field_parameter("k1", false),
                             field_parameter("k2", false),
                             field_parameter("sliding_friction", false),
                             field_parameter("rolling_friction", false),
                             field_parameter("f0", false)};
    Parameter lambda_p;
    // [0, 1): k2 from k1 up to (not including) infinity.
    lambda_p.field = {"lambda_p", "1",   nullptr,      0,
                      1,          false, std::nullopt, "EEPA plasticity ratio 1 - k1/k2 (sets k2)",
                      true};
    lambda_p.path = "contact.lambda_p";
    lambda_p.unit = "1";
    lambda_p.sets = "k2";
    lambda_p.derived_get = [](const lab::ContactSpec& c) { return c.lambda_p(); };
    lambda_p.derived_set = [](lab::ContactSpec& c, double v) { c.k2 = c.k1 / (1 - v); };
    p.push_back(lambda_p);
    return p;
  }();
  return list;
}

const Parameter* find_parameter(std::string_view name_or_path) {
  for (const auto& p : parameters())
    if (p.name() == name_or_path || p.path == name_or_path) return &p;
  return nullptr;
}

lab::ContactSpec with_values(lab::ContactSpec base, const std::vector<Setting>& values) {
  for (const bool derived : {false, true})
    for (const auto& v : values)
      if (v.parameter->derived() == derived) v.parameter->set(base, v.value);
  return base;
}

std::map<std::string, double> report_values(const lab::ContactSpec& c) {
  std::map<std::string, double> v;
  for (const auto& p : parameters()) v[p.report_key()] = p.get(c);
  return v;
}

nlohmann::json parameters_json(const lab::ContactSpec& c) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [key, value] : report_values(c)) j[key] = value;
  return j;
}

} // namespace calidem::calib

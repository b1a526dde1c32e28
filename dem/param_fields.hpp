#pragma once
// One descriptor per parameter struct: name, unit, bounds and default of each field.
// Parsing, validation, reports and (later) the calibration's parameter vector all read it,
// so a parameter is added in one place.
#include "dem/input_error.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace dem {

inline constexpr double unbounded = std::numeric_limits<double>::infinity();

template <class P> struct Field {
  std::string_view name;
  std::string_view unit; // SI unit as text, "1" for dimensionless
  double P::*member;
  double lower;                                       // allowed range [lower, upper]
  double upper;                                       //
  bool lower_open = false;                            // true: value must be > lower
  std::optional<double> default_value = std::nullopt; // nullopt: required
  std::string_view meaning = "";
  bool upper_open = false; // true: value must be < upper
};

inline std::string format_number(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

template <class P> std::string describe_range(const Field<P>& f) {
  std::string lo = f.lower == -unbounded ? "(-inf" : (f.lower_open ? "(" : "[") + format_number(f.lower);
  std::string hi = f.upper == unbounded ? "inf)" : format_number(f.upper) + (f.upper_open ? ")" : "]");
  return lo + ", " + hi + (f.unit == "1" ? "" : " " + std::string(f.unit));
}

/// Checks one value against its field's range; throws InputError naming `where`.
template <class P> void check_field(const Field<P>& f, double v, const std::string& where) {
  if (!std::isfinite(v)) throw InputError(where, "must be a finite number, got " + format_number(v));
  const bool low_ok = f.lower_open ? v > f.lower : v >= f.lower;
  const bool high_ok = f.upper_open ? v < f.upper : v <= f.upper;
  if (!low_ok || !high_ok)
    throw InputError(where,
                     "value " + format_number(v) + " is outside the allowed range " + describe_range(f));
}

/// Reads the fields of P from a JSON object. Unknown keys are errors, missing required
/// fields are errors, and every value is range-checked. `path` prefixes messages.
template <class P, std::size_t N>
P parse_fields(const nlohmann::json& j, const std::string& path, const std::array<Field<P>, N>& fields,
               P out = P{}) {
  if (!j.is_object()) throw InputError(path, "must be a JSON object");
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool known = false;
    for (const auto& f : fields) known = known || (it.key() == f.name);
    if (!known) {
      std::string allowed;
      for (const auto& f : fields) allowed += (allowed.empty() ? "" : ", ") + std::string(f.name);
      throw InputError(path + "." + it.key(), "unknown key (allowed: " + allowed + ")");
    }
  }
  for (const auto& f : fields) {
    const std::string where = path + "." + std::string(f.name);
    const auto it = j.find(std::string(f.name));
    if (it == j.end()) {
      if (!f.default_value)
        throw InputError(where, "missing required field (" + std::string(f.meaning) + ")");
      out.*(f.member) = *f.default_value;
    } else {
      if (!it->is_number()) throw InputError(where, "must be a number in " + std::string(f.unit));
      out.*(f.member) = it->template get<double>();
    }
    check_field(f, out.*(f.member), where);
  }
  return out;
}

/// Writes the fields of P as a JSON object (used by reports and records).
template <class P, std::size_t N>
nlohmann::json fields_to_json(const P& p, const std::array<Field<P>, N>& fields) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& f : fields) j[std::string(f.name)] = p.*(f.member);
  return j;
}

/// Validates an already-built struct against its descriptor (for structs built in code).
template <class P, std::size_t N>
void check_fields(const P& p, const std::string& path, const std::array<Field<P>, N>& fields) {
  for (const auto& f : fields) check_field(f, p.*(f.member), path + "." + std::string(f.name));
}

} // namespace dem

#include "calibration/calib/parameters.hpp"

#include <stdexcept>

namespace calidem::calib {

nlohmann::json ContactParameters::to_json() const {
  return {{"surface_energy_J_m2", surface_energy},
          {"k1_N_m1_5", k1},
          {"k2_N_m1_5", k2},
          {"lambda_p", lambda_p()},
          {"sliding_friction", sliding_friction},
          {"rolling_friction", rolling_friction},
          {"f0_N", f0}};
}

const std::array<ParameterInfo, 7>& parameter_infos() {
  static const std::array<ParameterInfo, 7> infos{{
      {"surface_energy", "J/m^2", 0, 1e3, "EEPA surface energy", true},
      {"k1", "N/m^1.5", 1, 1e10, "EEPA virgin loading stiffness", false},
      {"k2", "N/m^1.5", 1, 1e10, "EEPA unloading stiffness (>= k1)", false},
      {"lambda_p", "1", 0, 0.9999, "plasticity ratio 1 - k1/k2 (sets k2)", false},
      {"sliding_friction", "1", 0, 10, "particle sliding friction", false},
      {"rolling_friction", "1", 0, 1, "particle rolling friction", false},
      {"f0", "N", -1, 0, "EEPA constant pull-off force", false},
  }};
  return infos;
}

const ParameterInfo* find_parameter(std::string_view name) {
  for (const auto& p : parameter_infos())
    if (p.name == name) return &p;
  return nullptr;
}

void set_parameter(ContactParameters& p, std::string_view name, double value) {
  if (name == "surface_energy")
    p.surface_energy = value;
  else if (name == "k1")
    p.k1 = value;
  else if (name == "k2")
    p.k2 = value;
  else if (name == "lambda_p")
    p.k2 = p.k1 / (1 - value);
  else if (name == "sliding_friction")
    p.sliding_friction = value;
  else if (name == "rolling_friction")
    p.rolling_friction = value;
  else if (name == "f0")
    p.f0 = value;
  else
    throw std::logic_error("set_parameter: unknown parameter " + std::string(name));
}

double get_parameter(const ContactParameters& p, std::string_view name) {
  if (name == "surface_energy") return p.surface_energy;
  if (name == "k1") return p.k1;
  if (name == "k2") return p.k2;
  if (name == "lambda_p") return p.lambda_p();
  if (name == "sliding_friction") return p.sliding_friction;
  if (name == "rolling_friction") return p.rolling_friction;
  if (name == "f0") return p.f0;
  throw std::logic_error("get_parameter: unknown parameter " + std::string(name));
}

} // namespace calidem::calib

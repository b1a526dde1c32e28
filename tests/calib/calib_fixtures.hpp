#pragma once
// Shared by the calibration tests: synthetic lab data made by the analytic stand-in at known
// parameters (written as a lab data file derived from experiments_data/kprs.json, so it passes
// the real loader), and a study on it.
#include "calibration/calib/standin_model.hpp"
#include "tests/temp_dir.hpp"

#include <string>

#include <nlohmann/json.hpp>

namespace calidem::test {

struct TruePoint {
  double gamma_1 = 9, gamma_2 = 14; // J/m^2 at MC 1 and 2 %
  double sliding_friction = 0.45;
  double k1 = 1.5e5; // N/m^1.5
};

/// kprs.json with the flow functions at MC 1 and 2, the bulk densities at MC 1.33 and 2.57 (moved
/// to the flow function's stresses) and K0 at MC 0.2 replaced by the stand-in's outputs at `t`.
inline std::string write_synthetic_data(const TempDir& dir, const TruePoint& t) {
  auto j = nlohmann::ordered_json::parse(read_text(source_path("experiments_data/kprs.json")));
  const calib::StandinModel model;
  const std::vector<double> s1{17.9e3, 37.8e3, 57.9e3, 77.5e3, 96.7e3};
  const auto outputs = [&](double gamma) {
    calib::ModelInput in;
    in.contact.surface_energy = gamma;
    in.contact.sliding_friction = t.sliding_friction;
    in.contact.k1 = t.k1;
    in.sigma_1 = s1;
    in.k0_stress = 53.2e3;
    return model.evaluate(in, 1);
  };
  const auto kpa = [](const std::vector<double>& v) {
    std::vector<double> o;
    for (const double x : v) o.push_back(x / 1e3);
    return o;
  };
  for (auto& m : j["moisture"]) {
    const double mc = m["mc_percent"].get<double>();
    if (mc == 1 || mc == 2) {
      m["flow_function"][0]["sigma_u_kPa"] = kpa(outputs(mc == 1 ? t.gamma_1 : t.gamma_2).sigma_u);
      m["flow_function"].erase(m["flow_function"].begin() + 1, m["flow_function"].end());
    }
    if (mc == 1.33 || mc == 2.57) {
      m["bulk_density"]["sigma_1_kPa"] = kpa(s1);
      m["bulk_density"]["density_kg_m3"] = outputs(mc == 1.33 ? t.gamma_1 : t.gamma_2).bulk_density;
    }
    if (mc == 0.2) m["k0"]["k0"] = *outputs(t.gamma_1).k0;
  }
  return dir.write("synthetic.json", j.dump(2));
}

/// A joint study: surface energy per moisture content, sliding friction and k1 (log) shared.
inline nlohmann::json synthetic_study(const std::string& data_file) {
  auto j = nlohmann::json::parse(R"({
    "name": "synthetic",
    "model": "standin",
    "measurements": ["flow_function", "bulk_density", "k0"],
    "moisture": [
      {"mc_percent": 1, "bulk_density_mc_percent": 1.33, "k0_mc_percent": 0.2},
      {"mc_percent": 2, "bulk_density_mc_percent": 2.57, "k0_mc_percent": 0.2}
    ],
    "parameters": [
      {"name": "surface_energy", "unit": "J/m^2", "lower": 2, "upper": 40, "start": 25},
      {"name": "sliding_friction", "unit": "1", "lower": 0.1, "upper": 1.0, "start": 0.8},
      {"name": "k1", "unit": "N/m^1.5", "lower": 2e4, "upper": 1e6, "scale": "log", "start": 5e5}
    ],
    "fixed": {"k2": 4e6, "rolling_friction": 0.005},
    "seed": 1,
    "search": {
      "global": {"algorithm": "DIRECT_L", "max_evaluations": 150},
      "local": {"algorithm": "BOBYQA", "max_evaluations": 400, "xtol_rel": 1e-8, "ftol_abs": 1e-10}
    }
  })");
  j["lab_data"] = data_file;
  return j;
}

} // namespace calidem::test

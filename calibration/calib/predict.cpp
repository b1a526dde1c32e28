#include "calibration/calib/predict.hpp"

#include "calibration/calib/calibrate.hpp"
#include "calibration/calib/runs_lock.hpp"
#include "calibration/calib/study.hpp"
#include "calibration/lab/ept.hpp"
#include "dem/input_error.hpp"
#include "dem/param_fields.hpp"

#include <cmath>

namespace calidem::calib {

using dem::InputError;
using nlohmann::json;

namespace {

const json& moisture_of(const json& report, const std::string& where) {
  if (report.value("format", std::string()) != "calidem-calibration-report")
    throw InputError(where + ".format", "must be a calibration report (\"calidem-calibration-report\")");
  const json& m = report.at("moisture");
  if (!m.is_array() || m.empty()) throw InputError(where + ".moisture", "no calibrated moisture content");
  return m;
}

} // namespace

lab::ContactSpec predicted_parameters(const json& report, double surface_energy, const std::string& where) {
  const json& moisture = moisture_of(report, where);
  const auto value = [&](std::size_t i, const std::string& key) {
    const json& p = moisture[i].at("parameters");
    if (!p.contains(key) || !p[key].is_number())
      throw InputError(where + ".moisture[" + std::to_string(i) + "].parameters." + key, "missing");
    return p[key].get<double>();
  };
  lab::ContactSpec c;
  c.surface_energy = surface_energy;
  // The report's other recorded fields (the derived ones follow from them).
  for (const auto& p : parameters()) {
    if (p.derived() || p.name() == "surface_energy") continue;
    const std::string key = p.report_key();
    const double v = value(0, key);
    for (std::size_t i = 1; i < moisture.size(); ++i)
      if (value(i, key) != v)
        throw InputError(where + ".moisture[" + std::to_string(i) + "].parameters." + key,
                         "differs between the calibrated moisture contents; the moisture map gives "
                         "surface energy only, so it cannot predict the other parameters");
    p.set(c, v);
  }
  return c;
}

const MoistureTarget& nearest_moisture(const Study& study, double mc_percent, const std::string& where) {
  const MoistureTarget* nearest = nullptr;
  for (const MoistureTarget& t : study.moisture)
    if (!nearest || std::abs(t.mc_percent - mc_percent) < std::abs(nearest->mc_percent - mc_percent))
      nearest = &t;
  if (!nearest) throw InputError(where + ".study_source.moisture", "no moisture content");
  return *nearest;
}

FlowFunctionPrediction simulate_prediction(const json& report, const std::string& where, double mc_percent,
                                           double surface_energy, const std::vector<double>& sigma_1,
                                           const std::string& runs_dir, const Model* model) {
  FlowFunctionPrediction p;
  p.mc_percent = mc_percent;
  p.parameters = predicted_parameters(report, surface_energy, where);
  const Study study = prediction_study(report, where);
  const MoistureTarget* nearest = &nearest_moisture(study, mc_percent, where);
  p.nearest_calibrated_mc = nearest->mc_percent;
  p.sigma_1 = sigma_1.empty() ? nearest->sigma_1 : sigma_1;
  p.k0_stress = nearest->k0_stress;
  p.seed = study.seed;
  p.particle_density = study.model_particle_density;
  const RunsLock writer(runs_dir, "calidem predict --simulate (" + study.name + ")");
  std::unique_ptr<Model> own;
  if (!model) model = (own = make_model(study, runs_dir, RunProgress::stages)).get();
  ModelInput in{p.parameters, p.sigma_1, p.k0_stress,
                study.name + "_predict_mc" + dem::format_number(mc_percent)};
  p.outputs = model->evaluate(in, p.seed);
  return p;
}

Study prediction_study(const json& report, const std::string& where) {
  if (!report.contains("study_source") || !report.contains("study_file"))
    throw InputError(where + ".study_source", "missing: the report does not hold its study");
  return parse_study(report["study_source"], report["study_file"].at("path").get<std::string>());
}

json FlowFunctionPrediction::to_json() const {
  json points = json::array();
  std::vector<double> x, y;
  for (std::size_t i = 0; i < sigma_1.size(); ++i) {
    x.push_back(sigma_1[i] / 1e3);
    y.push_back(outputs.sigma_u[i] / 1e3);
    points.push_back({{"sigma_1_kPa", x.back()},
                      {"sigma_u_kPa", y.back()},
                      {"bulk_density_kg_m3", outputs.bulk_density[i]},
                      {"solid_fraction", outputs.bulk_density[i] / particle_density}});
  }
  json line = nullptr;
  if (x.size() >= 2) {
    const lab::LinearFit f = lab::fit_line(x, y);
    line = {{"slope", f.slope}, {"intercept_kPa", f.intercept}, {"r2", f.r2}};
  }
  return {{"mc_percent", mc_percent},
          {"nearest_calibrated_mc_percent", nearest_calibrated_mc},
          {"parameters", parameters_json(parameters)},
          {"seed", seed},
          {"flow_function", points},
          {"flow_function_line", line},
          {"k0_stress_kPa", k0_stress / 1e3},
          {"k0", outputs.k0 ? json(*outputs.k0) : json(nullptr)}};
}

} // namespace calidem::calib

#include "calibration/calib/predict_interval.hpp"

#include "calibration/calib/map_fit.hpp"
#include "calibration/calib/parameters.hpp"
#include "calibration/calib/predict.hpp"
#include "calibration/calib/runs_lock.hpp"
#include "calibration/data/sample_statistics.hpp"
#include "dem/input_error.hpp"
#include "dem/param_fields.hpp"
#include "dem/simulation_error.hpp"

#include <algorithm>
#include <cmath>

namespace calidem::calib {

using dem::InputError;
using nlohmann::json;

namespace {

/// A sampled column of surface energy for one moisture content.
struct SampledEnergy {
  std::size_t problem, column;
  double mc_percent;
};

double quantile_of(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return data::quantile_of_sorted(v, q);
}

/// The posterior draws the band's runs use: every one, or max_draws evenly spaced.
std::vector<std::size_t> spaced(std::size_t n, int max_draws) {
  const std::size_t k = std::min<std::size_t>(n, static_cast<std::size_t>(std::max(1, max_draws)));
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < k; ++i) out.push_back(i * n / k);
  return out;
}

} // namespace

json SurfaceEnergyInterval::to_json() const {
  return {{"lower_2_5_J_m2", lower95},
          {"median_J_m2", median},
          {"upper_97_5_J_m2", upper95},
          {"draws", draws.size()},
          {"form", form},
          {"method", "the " + form +
                         " moisture map refitted to each posterior draw of the per-moisture surface "
                         "energies (posterior_samples.h5), evaluated at the moisture content; 2.5, 50 "
                         "and 97.5 % quantiles"}};
}

json FlowFunctionBand::to_json() const {
  const auto kpa = [](const std::vector<double>& v) {
    json a = json::array();
    for (const double x : v) a.push_back(x / 1e3);
    return a;
  };
  return {{"method", method},
          {"sigma_1_kPa", kpa(sigma_1)},
          {"sigma_u_lower_2_5_kPa", kpa(lower)},
          {"sigma_u_median_kPa", kpa(median)},
          {"sigma_u_upper_97_5_kPa", kpa(upper)},
          {"runs", surface_energy.size()},
          {"draws_failed", draws_failed}};
}

SurfaceEnergyInterval surface_energy_interval(const json& report,
                                              const std::vector<report::ProblemSamples>& samples,
                                              const std::string& form, double mc_percent,
                                              const std::string& where) {
  const std::vector<MapPoint> fitted = map_points_from_report(report, where);
  std::vector<SampledEnergy> columns;
  std::size_t n = 0;
  for (std::size_t p = 0; p < samples.size(); ++p)
    for (std::size_t c = 0; c < samples[p].parameters.size(); ++c) {
      const auto& par = samples[p].parameters[c];
      if (par.parameter != "surface_energy" || !par.mc_percent || samples[p].rows == 0) continue;
      columns.push_back({p, c, *par.mc_percent});
      n = std::max(n, samples[p].rows);
    }
  if (columns.empty())
    throw InputError(where, "its posterior samples hold no per-moisture surface energy: no interval");
  SurfaceEnergyInterval out;
  out.form = form;
  std::vector<double> values;
  for (std::size_t i = 0; i < n; ++i) {
    // Draw i: row i of a problem with n rows; a problem with fewer rows (other sampler
    // settings) is paired at the same fraction of its samples.
    MappedDraw draw;
    for (const auto& s : samples) draw.rows.push_back(s.rows == 0 ? 0 : i * s.rows / n);
    std::vector<MapPoint> points = fitted;
    for (const SampledEnergy& c : columns) {
      const double gamma = samples[c.problem].value(draw.rows[c.problem], c.column);
      bool found = false;
      for (auto& pt : points)
        if (pt.mc_percent == c.mc_percent) {
          pt.surface_energy = gamma;
          found = true;
        }
      if (!found)
        throw InputError(where, "the posterior samples hold a surface energy at MC " +
                                    dem::format_number(c.mc_percent) +
                                    " %, which the report does not calibrate");
    }
    // The moisture content was checked against the map's range already (predict_surface_energy).
    draw.surface_energy =
        predict_surface_energy(fit_surface_energy_map(points), form, mc_percent, true).surface_energy;
    values.push_back(draw.surface_energy);
    out.draws.push_back(std::move(draw));
  }
  out.lower95 = quantile_of(values, 0.025);
  out.median = quantile_of(values, 0.5);
  out.upper95 = quantile_of(values, 0.975);
  return out;
}

FlowFunctionBand simulate_band(const json& report, const std::string& where, double mc_percent,
                               const SurfaceEnergyInterval& interval,
                               const std::vector<report::ProblemSamples>& samples, bool at_draws,
                               int max_draws, const std::vector<double>& sigma_1, const std::string& runs_dir,
                               const Model& model) {
  const Study study = prediction_study(report, where);
  const MoistureTarget* nearest = &nearest_moisture(study, mc_percent, where);
  FlowFunctionBand band;
  band.sigma_1 = sigma_1.empty() ? nearest->sigma_1 : sigma_1;
  const RunsLock writer(runs_dir, "calidem predict --simulate (" + study.name + ", band)");
  const std::string label = study.name + "_predict_mc" + dem::format_number(mc_percent);
  const auto run = [&](const lab::ContactSpec& c, const std::string& tag) {
    ModelInput in{c, band.sigma_1, nearest->k0_stress, label + "_" + tag};
    return model.evaluate(in, study.seed).sigma_u;
  };
  std::vector<std::vector<double>> su; // [run][level]
  if (at_draws) {
    const std::vector<std::size_t> picked = spaced(interval.draws.size(), max_draws);
    band.method = "the model at " + std::to_string(picked.size()) +
                  " posterior draws (the mapped surface energy and the draw's shared parameters), with "
                  "the study's seed; 2.5, 50 and 97.5 % quantiles at each sigma_1";
    for (const std::size_t i : picked) {
      const MappedDraw& d = interval.draws[i];
      lab::ContactSpec c = predicted_parameters(report, d.surface_energy, where);
      // The draw's shared free parameters: fields first, then the derived ones (lambda_p sets k2
      // from k1).
      for (const bool derived : {false, true})
        for (std::size_t p = 0; p < samples.size(); ++p)
          for (std::size_t k = 0; k < samples[p].parameters.size(); ++k) {
            const auto& sp = samples[p].parameters[k];
            if (sp.mc_percent || samples[p].rows == 0) continue;
            for (const auto& par : parameters())
              if (par.name() == sp.parameter && par.derived() == derived)
                par.set(c, samples[p].value(d.rows[p], k));
          }
      try {
        su.push_back(run(c, "draw" + std::to_string(i)));
        band.surface_energy.push_back(d.surface_energy);
      } catch (const dem::SimulationError&) {
        ++band.draws_failed; // a failed draw has no outputs
      }
    }
  } else {
    band.method = "the model at the surface energy's 2.5, 50 and 97.5 % quantiles (the other parameters at "
                  "the fit), with the study's seed: sigma_u grows monotonically with surface energy";
    const double q[3] = {interval.lower95, interval.median, interval.upper95};
    const char* tag[3] = {"q2.5", "q50", "q97.5"};
    for (int k = 0; k < 3; ++k) {
      su.push_back(run(predicted_parameters(report, q[k], where), tag[k]));
      band.surface_energy.push_back(q[k]);
    }
  }
  if (su.empty()) throw InputError(where, "every posterior draw's simulation failed: no band");
  for (std::size_t l = 0; l < band.sigma_1.size(); ++l) {
    std::vector<double> v;
    for (const auto& r : su) v.push_back(r[l]);
    if (at_draws) {
      band.lower.push_back(quantile_of(v, 0.025));
      band.median.push_back(quantile_of(v, 0.5));
      band.upper.push_back(quantile_of(v, 0.975));
    } else {
      band.lower.push_back(v[0]);
      band.median.push_back(v[1]);
      band.upper.push_back(v[2]);
    }
  }
  return band;
}

} // namespace calidem::calib

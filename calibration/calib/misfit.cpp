#include "calibration/calib/misfit.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace calidem::calib {

std::vector<data::BulkDensityPoint> bulk_density_in_range(const MoistureTarget& t) {
  std::vector<data::BulkDensityPoint> out;
  if (t.sigma_1.empty()) return out;
  // Both stresses are the lab file's kPa times 1e3 (lab_data.cpp), and nothing converts them
  // back: a bulk density at a flow-function stress equals it exactly, no tolerance needed.
  for (const auto& p : t.bulk_density)
    if (p.sigma_1 >= t.sigma_1.front() && p.sigma_1 <= t.sigma_1.back()) out.push_back(p);
  return out;
}

MoistureMisfit compute_misfit(const Study& study, const MoistureTarget& t, const ModelOutputs& out) {
  const std::size_t n = t.sigma_1.size();
  if (out.sigma_u.size() != n || out.bulk_density.size() != n)
    throw std::runtime_error("model returned " + std::to_string(out.sigma_u.size()) + " sigma_u and " +
                             std::to_string(out.bulk_density.size()) + " bulk densities for " +
                             std::to_string(n) + " consolidation stresses");
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(out.sigma_u[i]) || !std::isfinite(out.bulk_density[i]))
      throw std::runtime_error("model returned a non-finite output");
  const auto uncertainty = [&](double stated, double lab) {
    return study.uncertainty_from_data && stated > 0 ? stated
                                                     : study.default_relative_uncertainty * std::abs(lab);
  };
  // t.sigma_1 holds the flow function's own stresses (study.cpp), and the model is given them in
  // SI without a trip through kPa (lab_test_model.cpp): a level is found by equality.
  const auto level_of = [&](double s1) {
    for (std::size_t i = 0; i < n; ++i)
      if (t.sigma_1[i] == s1) return i;
    throw std::logic_error("flow-function stress is not a model level");
  };
  MoistureMisfit m;
  double mean = 0;
  for (const auto& p : t.flow_function) mean += p.sigma_u / double(t.flow_function.size());
  double ss_res = 0, ss_tot = 0;
  for (const auto& p : t.flow_function) {
    PointResidual r{"flow_function", p.sigma_1, p.sigma_u, out.sigma_u[level_of(p.sigma_1)],
                    uncertainty(p.sigma_u_uncertainty, p.sigma_u)};
    m.terms.flow_function += study.weights.flow_function * std::pow(r.residual() / r.uncertainty, 2);
    ss_res += r.residual() * r.residual();
    ss_tot += (p.sigma_u - mean) * (p.sigma_u - mean);
    m.points.push_back(r);
  }
  m.flow_function_r2 = ss_tot > 0 ? 1 - ss_res / ss_tot : 0;
  if (study.measurements.bulk_density) {
    for (const auto& p : bulk_density_in_range(t)) {
      std::size_t k = 0;
      while (k + 2 < n && t.sigma_1[k + 1] < p.sigma_1) ++k;
      double model = out.bulk_density[k];
      if (n > 1) {
        const double w = std::clamp((p.sigma_1 - t.sigma_1[k]) / (t.sigma_1[k + 1] - t.sigma_1[k]), 0.0, 1.0);
        model = (1 - w) * out.bulk_density[k] + w * out.bulk_density[k + 1];
      }
      PointResidual r{"bulk_density", p.sigma_1, p.density, model,
                      uncertainty(p.density_uncertainty, p.density)};
      r.lab_solid_density = study.lab_data.densities.solid;
      r.model_particle_density = study.model_particle_density;
      r.as_solid_fraction = study.density_measure == DensityMeasure::solid_fraction;
      // In kg/m3 (the default) compared() is the point itself: the same term, bit for bit.
      const PointResidual c = r.compared();
      m.terms.bulk_density += study.weights.bulk_density * std::pow(c.residual() / c.uncertainty, 2);
      m.points.push_back(r);
    }
  }
  if (study.measurements.k0) {
    if (!out.k0 || !std::isfinite(*out.k0)) throw std::runtime_error("model gave no K0");
    PointResidual r{"k0", t.k0->vertical_stress, t.k0->k0, *out.k0,
                    uncertainty(t.k0->k0_uncertainty, t.k0->k0)};
    m.terms.k0 += study.weights.k0 * std::pow(r.residual() / r.uncertainty, 2);
    m.points.push_back(r);
  }
  return m;
}

} // namespace calidem::calib

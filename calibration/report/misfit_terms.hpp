#pragma once
// The misfit of a calibration, as values: the weighted terms of each kind of lab measurement,
// and the residual of each lab point. Filled by the misfit (calibration/calib/misfit.hpp),
// kept in histories and reports; SI until a file is written.
#include <optional>
#include <stdexcept>
#include <string>

namespace calidem::report {

/// The weighted sum of squared normalised residuals of each kind of measurement.
struct MisfitTerms {
  double flow_function = 0, bulk_density = 0, k0 = 0; // 1, weighted
  double total() const { return flow_function + bulk_density + k0; }
  bool operator==(const MisfitTerms&) const = default;
};

/// One lab point against the model.
struct PointResidual {
  std::string kind;       // flow_function, bulk_density or k0
  double stress = 0;      // Pa: sigma_1, or the K0 vertical stress
  double lab = 0;         // SI (Pa, kg/m3, 1)
  double model = 0;       //
  double uncertainty = 0; // the divisor used, in the unit of lab
  // A bulk-density point's solid fractions (1) are its densities over these (kg/m3): the lab
  // material's solid density (none where the lab data state none) and the model's particle
  // density. They differ (3700 against Table 2's 4150 for KPRS: issue 28, finding 3).
  std::optional<double> lab_solid_density = std::nullopt;
  std::optional<double> model_particle_density = std::nullopt;
  bool as_solid_fraction = false; // the misfit compares the solid fractions (density_measure)

  double residual() const { return model - lab; }
  std::optional<double> lab_solid_fraction() const {
    return lab_solid_density ? std::optional<double>(lab / *lab_solid_density) : std::nullopt;
  }
  std::optional<double> model_solid_fraction() const {
    return model_particle_density ? std::optional<double>(model / *model_particle_density) : std::nullopt;
  }
  /// The point in the measure the misfit compares: itself, or its solid fractions, the lab's
  /// uncertainty scaled as the lab value is.
  PointResidual compared() const {
    if (!as_solid_fraction) return *this;
    if (!lab_solid_density || !model_particle_density)
      throw std::logic_error("a solid-fraction comparison without both densities");
    PointResidual c = *this;
    c.lab = lab / *lab_solid_density;
    c.uncertainty = uncertainty / *lab_solid_density;
    c.model = model / *model_particle_density;
    c.as_solid_fraction = false;
    c.lab_solid_density = c.model_particle_density = std::nullopt;
    return c;
  }
  /// (model - lab) / uncertainty in the compared measure: what the misfit squares.
  double normalised_residual() const {
    const PointResidual c = compared();
    return c.residual() / c.uncertainty;
  }
  bool operator==(const PointResidual&) const = default;
};

} // namespace calidem::report

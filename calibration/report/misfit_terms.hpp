#pragma once
// The misfit of a calibration, as values: the weighted terms of each kind of lab measurement,
// and the residual of each lab point. Filled by the misfit (calibration/calib/misfit.hpp),
// kept in histories and reports; SI until a file is written.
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
  double residual() const { return model - lab; }
  bool operator==(const PointResidual&) const = default;
};

} // namespace calidem::report

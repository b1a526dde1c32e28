#pragma once
// The misfit of one model evaluation at one moisture content against its lab points:
//   sum over kinds k of w_k sum_i ((model_i - lab_i) / u_i)^2
// with u_i the point's stated standard uncertainty (or default_relative |lab_i| where the study
// says so, or the data give none). Each kind's term is kept apart for the report.
//
// The model runs at the flow function's sigma_1; bulk densities are compared at the lab's own
// stresses inside that range, the model's density interpolated linearly between its levels.
#include "calibration/calib/model.hpp"
#include "calibration/calib/study.hpp"

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace calidem::calib {

struct MisfitTerms {
  double flow_function = 0, bulk_density = 0, k0 = 0; // weighted
  double total() const { return flow_function + bulk_density + k0; }
  nlohmann::json to_json() const;
};

struct PointResidual {
  std::string kind;       // flow_function, bulk_density or k0
  double stress = 0;      // Pa: sigma_1, or the K0 vertical stress
  double lab = 0;         // SI (Pa, kg/m3, 1)
  double model = 0;       //
  double uncertainty = 0; // the divisor used
  double residual() const { return model - lab; }
  nlohmann::json to_json() const; // in file units (kPa)
};

struct MoistureMisfit {
  MisfitTerms terms;
  std::vector<PointResidual> points;
  double flow_function_r2 = 0; // 1 - SS_res / SS_tot of sigma_u
};

/// Throws std::runtime_error if the outputs do not have the shape the study asks for (a model
/// failure: the evaluation is recorded as failed).
MoistureMisfit compute_misfit(const Study& study, const MoistureTarget& target, const ModelOutputs& out);

/// The lab bulk-density points inside the model's sigma_1 range (what the misfit compares).
std::vector<data::BulkDensityPoint> bulk_density_in_range(const MoistureTarget& target);

} // namespace calidem::calib

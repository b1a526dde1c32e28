#pragma once
// The misfit of one model evaluation at one moisture content against its lab points:
//   sum over kinds k of w_k sum_i ((model_i - lab_i) / u_i)^2
// with u_i the point's stated standard uncertainty (or default_relative |lab_i| where the study
// says so, or the data give none). Each kind's term is kept apart for the report.
//
// The model runs at the flow function's sigma_1; bulk densities are compared at the lab's own
// stresses inside that range, the model's density interpolated linearly between its levels.
// With the study's density_measure "solid_fraction" a bulk-density term compares solid
// fractions instead: lab / lab solid density (its uncertainty scaled alike) against model /
// model particle density, so that two materials' different particle densities do not count as
// misfit (issue 28, finding 3).
#include "calibration/calib/model.hpp"
#include "calibration/calib/study.hpp"
#include "calibration/report/misfit_terms.hpp"

#include <vector>

namespace calidem::calib {

// Plain values of the report layer, used by the history and the report alike.
using report::MisfitTerms;
using report::PointResidual;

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

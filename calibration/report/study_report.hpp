#pragma once
// The report of a lab-test study (a config with "cases", run by calidem ept): for each case its
// simulated flow function, bulk densities and K0, compared with the lab data it names
// ("compare": {"lab_data", "mc_percent"}) and with a reference run ("reference": a run folder,
// as the fidelity study compares reduced with full). A case whose run has not finished is
// reported as incomplete with the levels it has, never as a result.
#include <string>

#include <nlohmann/json.hpp>

namespace calidem::report {

/// `study` as parsed from `study_file`; `runs_dir` holds one folder per case. Relative paths in
/// the study (lab data, references) are taken from the current directory, as calidem ept does.
nlohmann::json study_report(const nlohmann::json& study, const std::string& study_file,
                            const std::string& runs_dir);

/// Linear interpolation of y(x) on increasing x; outside the range, the end segments extended.
double interpolate(const std::vector<double>& x, const std::vector<double>& y, double at);

} // namespace calidem::report

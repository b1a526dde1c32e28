#pragma once
// The virtual Edinburgh Powder Tester (seed paper 2.2, 4.2): one rainfall fill, one confined
// loading path that passes every sigma_1 in turn and checkpoints at each, and from each
// checkpoint a branch that unloads, removes the mould, relaxes and crushes the sample. The
// peak unconfined stress is sigma_u; sigma_u against sigma_1 is the flow function.
//
// Resumable: everything lives in an output folder (run_folder.hpp). Run again with the same
// spec and folder and it continues from the furthest checkpoint of the loading path, skipping
// finished branches.
#include "calibration/lab/ept_result.hpp"
#include "calibration/lab/run_folder.hpp"
#include "calibration/lab/spec.hpp"

#include <vector>

namespace calidem::lab {

/// Runs or resumes the flow-function test of `spec` (unscaled: its fidelity is applied here)
/// and returns its result, as output_dir/summary.json holds it. Throws InputError if the
/// folder holds a run of another spec or the spec cannot be run, a dem::SimulationError if the
/// simulation fails (recorded in failed.json first), RecordedFailure if an earlier run failed,
/// DamagedRunFile if a file the folder already holds cannot be read back, and I/O errors as they
/// come (nothing recorded).
EptResult run_ept(const TestSpec& spec, const RunOptions& options);

/// Least squares y = slope x + intercept (Eigen), with the coefficient of determination.
LinearFit fit_line(const std::vector<double>& x, const std::vector<double>& y);

} // namespace calidem::lab

#pragma once
// The posterior samples behind a calibration report's posterior (the Bayesian search's
// "posterior" section of each problem): the thinned ensemble after burn-in, in the unit box of
// the scaled free parameters and in physical units (SI). Written beside report.json as
// posterior_samples.h5 (format calidem-posterior-samples, docs/file-formats.md), atomically;
// read back by calidem predict (the moisture map refitted to each draw) and calidem plot (the
// corner figure). The report's posterior means, quantiles and correlations are of these samples.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace calidem::report {

/// One column of a problem's samples: a free parameter (for one moisture content, or shared).
struct SampledParameter {
  std::string parameter;            // short name ("surface_energy")
  std::string unit;                 // SI
  std::optional<double> mc_percent; // none: shared by the problem's moisture contents
  bool log_scale = false;
  double prior_lower = 0, prior_upper = 0; // SI: the study's box
};

struct ProblemSamples {
  std::string problem; // the report's problem name ("joint", "mc_2")
  std::vector<SampledParameter> parameters;
  std::size_t rows = 0;
  std::vector<double> unit_box; // rows x parameters, row-major, in [0, 1]
  std::vector<double> physical; // the same draws in SI
  int walkers = 0, steps = 0, burn_in = 0;
  int thin = 1; // every thin-th step after burn-in, all walkers of each

  double unit(std::size_t row, std::size_t column) const {
    return unit_box[row * parameters.size() + column];
  }
  double value(std::size_t row, std::size_t column) const {
    return physical[row * parameters.size() + column];
  }
};

inline constexpr const char* posterior_samples_file_name = "posterior_samples.h5";

/// Writes `problems` to `path` atomically (a temporary file renamed over it): IoError on failure.
/// The same samples give the same file contents.
void write_posterior_samples(const std::string& path, const std::string& study,
                             const std::vector<ProblemSamples>& problems);

/// Reads a file written by write_posterior_samples; InputError naming the file and object if it
/// is not one (or of a newer format version).
std::vector<ProblemSamples> read_posterior_samples(const std::string& path);

} // namespace calidem::report

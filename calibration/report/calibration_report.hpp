#pragma once
// The report of a calibration (calidem calibrate) as a value: what was fitted, how well, at what
// cost and from which files. calibrate() fills it from its typed results; to_json writes it at
// the file edge, report.json (format calidem-calibration-report, docs/file-formats.md), in the
// file's units (stresses kPa). SI here.
#include "calibration/report/misfit_terms.hpp"
#include "calibration/report/posterior_samples.hpp"

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace calidem::report {

/// A file the report rests on, by content.
struct FileDigest {
  std::string path;
  std::string sha256; // hex
};

/// An MPI evaluation pool (calibration/pool/): worker ranks and the OpenMP threads of each.
struct PoolUsed {
  int workers = 0;
  int threads_per_worker = 1;
};

/// How the evaluations shared the machine.
struct ConcurrencyUsed {
  int problems_at_once = 1;
  int moisture_contents_at_once = 1;
  int dem_threads_each = 1;
  std::optional<PoolUsed> pool; // when a pool computed them
};

/// A search stage of a problem (global, local).
struct StageReport {
  std::string stage;     // "global" or "local"
  std::string algorithm; // NLopt's, as the study names it
  std::string result;    // NLopt's result, as text
  std::size_t evaluations = 0;
};

/// A failed evaluation of a problem (the report lists the first few).
struct FailureReport {
  std::size_t evaluation = 0; // index in the problem's evaluations
  std::string error;
};

/// A free parameter at the best evaluation.
struct FreeParameterValue {
  std::string parameter;            // short name ("surface_energy")
  std::string unit;                 // SI
  double value = 0;                 // SI
  double unit_box = 0;              // its search coordinate in [0, 1]
  bool at_bound = false;            // within 1e-6 of a bound of the unit box
  std::optional<double> mc_percent; // the moisture content it belongs to; none: shared
};

/// The best search evaluation of a problem.
struct BestEvaluation {
  std::size_t index = 0; // in the problem's evaluations
  double misfit = 0;
  MisfitTerms terms;
  std::vector<FreeParameterValue> free_parameters; // in search-vector order
};

/// One search problem: its stages, what it cost, and its fit (none if no evaluation succeeded).
struct ProblemReport {
  std::string name;
  std::vector<double> moisture_mc_percent;
  std::size_t dimension = 0;
  std::vector<StageReport> stages;
  std::size_t evaluations = 0; // recorded, replicates included
  long computed_this_run = 0;
  long replayed_from_history = 0;
  long failed = 0;
  std::vector<FailureReport> failures; // the first 20
  double evaluation_wall_s = 0;        // s, summed over its evaluations
  std::optional<BestEvaluation> best;
  // Sections of a search method's own (the Bayesian search's "bayes", "warm_start", "posterior"),
  // written by their types in calib/ (bayes_search.hpp, posterior.hpp, warm_start.hpp), which
  // this layer cannot name: key -> JSON object.
  std::map<std::string, nlohmann::json> search_sections;
  // The samples its "posterior" section summarises (posterior_samples.h5, not report.json).
  std::optional<ProblemSamples> posterior_samples;
};

/// The fitted point with other seeds, as an estimate of the packing noise.
struct Replicates {
  std::vector<std::uint64_t> seeds;      // the first is the fitted evaluation's (the study's seed)
  std::vector<double> misfit_of_problem; // of each seed
  double misfit_mean = 0, misfit_sd = 0;
  std::vector<double> sigma_u_sd; // Pa, sample standard deviation of sigma_u at each sigma_1
};

/// One moisture content at its problem's fit.
struct MoistureReport {
  double mc_percent = 0;
  std::string problem;
  std::map<std::string, double> parameters; // SI, by report key ("surface_energy_J_m2")
  MisfitTerms terms;                        // of this moisture content
  double flow_function_r2 = 0;
  std::vector<PointResidual> residuals;
  std::optional<double> bulk_density_from_mc_percent; // where the study compares another MC's
  std::optional<double> k0_from_mc_percent;           //
  Replicates replicates;
};

struct CalibrationReport {
  std::string study;
  FileDigest study_file;
  std::vector<FileDigest> data_files;
  std::string model;                   // the model's name
  std::optional<std::string> fidelity; // the lab model's; none for the stand-in
  nlohmann::json provenance;           // lab::provenance(), as written
  unsigned cores = 0;                  // hardware threads of the machine
  ConcurrencyUsed concurrency;
  double misfit = 0; // summed over the fitted problems
  MisfitTerms terms;
  long evaluations = 0;
  long evaluations_computed_this_run = 0;
  long evaluations_replayed_from_history = 0;
  // Distinct virtual-EPT runs (run specs) of this study's own evaluations, and of the warm-start
  // evaluations its surrogate used that are not among them; from the history alone, so a replay
  // gives the same numbers (calib/ept_runs.hpp). 0 for a model that runs no EPT (the stand-in).
  long ept_runs_computed = 0;
  long ept_runs_reused = 0;
  double evaluation_wall_s = 0; // s, summed over the evaluations
  double wall_s_this_run = 0;   // s
  std::string history;          // path of history.h5
  std::vector<ProblemReport> problems;
  std::vector<MoistureReport> moisture; // by moisture content
  nlohmann::json study_source;          // the study file as read, echoed
  std::optional<std::string> command;   // the command line, where a program ran it
};

/// report.json: every key of the format, in file units.
nlohmann::json to_json(const CalibrationReport& report);

} // namespace calidem::report

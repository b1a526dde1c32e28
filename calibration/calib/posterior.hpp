#pragma once
// The posterior of a problem's free parameters after the Bayesian search (docs/calibration.md
// "Posterior"):
//   log p(u) = log prior(u) - misfit_post(u) / 2,
// u in the unit box of the scaled parameters (a uniform prior there is uniform in a linear and
// log-uniform in a log-scaled parameter's physical value). misfit_post is the study's misfit
// with each point's variance widened by the per-kind model discrepancy and packing noise:
//   sigma^2 = u_lab^2 + (discrepancy_kind lab)^2 + (packing_kind lab)^2,
// packing_kind the pooled relative sd of that kind's outputs over points evaluated with several
// seeds (0 without replicates). It is recomputed for every stored evaluation from its outputs
// and modelled by a Gaussian process on log(misfit_post); the sampler uses exp(GP mean), the
// surrogate's median, not its variance (posterior.cpp says why). Sampled with
// search::sample_ensemble.
#include "calibration/calib/history.hpp"
#include "calibration/calib/model.hpp"
#include "calibration/calib/problems.hpp"
#include "calibration/calib/study.hpp"
#include "calibration/report/posterior_samples.hpp"

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace calidem::calib {

struct ParameterPosterior {
  std::string parameter, unit;
  std::optional<double> mc_percent; // per-moisture coordinate; none: shared
  bool log_scale = false;
  double mean = 0, median = 0, lower95 = 0, upper95 = 0; // SI, 2.5 % and 97.5 % quantiles
  double prior_lower = 0, prior_upper = 0;               // SI
  double width_ratio = 0;                                // 95 % width / prior width, in the scaled coordinate
  bool identified = false;                               // width_ratio < identified_ratio
  double autocorrelation_time = 0;                       // steps, integrated (Sokal window c = 5)
  nlohmann::json to_json() const;
};

/// Quantiles of one model output over the posterior, at one stress.
struct PredictiveBand {
  std::string kind; // flow_function (sigma_u), bulk_density, k0
  double mc_percent = 0;
  std::vector<double> stress;                 // Pa: sigma_1 (K0: its vertical stress)
  std::vector<double> lower, median, upper;   // SI (Pa, kg/m3, 1)
  std::vector<std::pair<double, double>> lab; // (stress, value) SI
  nlohmann::json to_json() const;             // kPa for stresses and sigma_u
};

/// At most about this many posterior samples are kept (the chain after burn-in, thinned by
/// whole steps): the report's summaries and posterior_samples.h5 are of the same samples.
inline constexpr long max_posterior_samples = 4000;

struct Posterior {
  std::vector<ParameterPosterior> parameters;
  Eigen::MatrixXd correlation; // of the scaled coordinates
  int walkers = 0, steps = 0, burn = 0;
  int thin = 1;                 // every thin-th step after burn-in, all walkers of each
  long samples = 0;             // kept: rows of unit_samples
  Eigen::MatrixXd unit_samples; // samples x parameters, the unit box of the scaled coordinates
  Eigen::MatrixXd samples_si;   // the same draws in SI
  double acceptance_fraction = 0;
  long evaluations_used = 0;                 // successful stored evaluations in the surrogate
  double packing_relative_sd[3] = {0, 0, 0}; // flow_function, bulk_density, k0
  double min_misfit = 0;                     // lowest misfit_post of an evaluation
  std::string predictive_source;             // "model at posterior draws" or "evaluated points ..."
  std::vector<PredictiveBand> predictive;
  nlohmann::json to_json() const;
  /// The kept samples as posterior_samples.h5 holds them, for problem `problem`.
  report::ProblemSamples samples_file(const std::string& problem) const;
};

/// `records`: the problem's own evaluations and the warm-start ones. `model`: evaluated at
/// posterior draws for the predictive bands when `evaluate_draws` (a model that costs nothing,
/// the stand-in); else the bands come from the evaluated points inside the 95 % likelihood-ratio
/// region (misfit_post below its minimum + the chi^2 95 % quantile for d parameters).
/// Deterministic given the study (its bayes seed).
Posterior sample_posterior(const Study& study, const Problem& p, const std::vector<EvaluationRecord>& records,
                           const Model& model, bool evaluate_draws);

} // namespace calidem::calib

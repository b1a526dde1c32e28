#pragma once
// The batch Bayesian search of one problem (study "search": {"method": "bayes"}; settings in
// bayes_settings.hpp, rules in docs/calibration.md "Bayesian search"):
//   1. a seeded Latin hypercube of initial_design points in the unit box (one batch);
//   2. rounds: fit a Gaussian process (search::fit) to log(misfit) of every successful
//      evaluation (own and warm-start), with the pooled replicate variance as the known noise of
//      each observation and a fitted nugget on top; propose q points by maximising the
//      acquisition times P(feasible) with NLopt (DIRECT_L then BOBYQA polishes, no random
//      generator), the batch by Kriging believer; evaluate them as one batch; repeat until
//      max_evaluations;
//   3. replicate policy: the first slot of a round is a new seed at the incumbent (the evaluated
//      point of lowest surrogate mean) when the surrogate's noise sd is at least the best
//      expected improvement in log misfit and the incumbent has fewer than max_seeds_per_point
//      seeds.
// Failed evaluations are not data of the surrogate: a kernel-smoothed failure classifier
// (feasibility.hpp) multiplies the acquisition.
//
// Resume: every proposal is a deterministic function of the evaluations before it, so a
// restarted search asks the same points and the history replays them (calibrate.cpp's Runner).
#include "calibration/calib/history.hpp"
#include "calibration/calib/problems.hpp"
#include "calibration/calib/study.hpp"
#include "calibration/search/gaussian_process.hpp"

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace calidem::calib {

/// One point to evaluate: where (unit box), in which stage, with which packing seed.
struct Proposal {
  std::vector<double> x;
  Stage stage = Stage::bayes;
  std::uint64_t seed = 0;
};

/// What runs the proposals: replays them from the history or computes them, q at once, and
/// appends them to the problem's evaluations in proposal order.
class BatchEvaluator {
public:
  virtual ~BatchEvaluator() = default;
  virtual void evaluate_batch(const std::vector<Proposal>& batch) = 0;
  /// The problem's evaluations so far, in order.
  virtual const std::vector<EvaluationRecord>& evaluations() const = 0;
};

/// An evaluation as surrogate data: unit-box point, success, misfit, seed.
struct Observation {
  Eigen::VectorXd x;
  bool ok = true;
  double misfit = 0;
  std::uint64_t seed = 0;
};

/// The surrogate's training data: log(misfit + 1e-12) of the successful observations, each
/// with the pooled sample variance of log misfit over the points evaluated with several seeds
/// (0 when there are none; the fitted nugget then carries the noise).
struct LogMisfitData {
  search::TrainingData data;
  double pooled_variance = 0; // (log misfit)^2
  long replicated_points = 0;
};
LogMisfitData log_misfit_data(const std::vector<Observation>& obs);

/// The surrogate fit used by the search and the posterior (deterministic given data and seed).
search::GaussianProcess fit_surrogate(search::Kernel kernel, const search::TrainingData& data,
                                      std::uint64_t seed);

/// One round's record for the report.
struct BayesRound {
  long evaluations_before = 0;
  int proposed = 0;
  bool replicate = false; // the first slot was a replicate seed at the incumbent
  double incumbent_log_misfit = 0;
  double noise_sd = 0;         // sqrt(nugget + pooled variance), log misfit
  double best_acquisition = 0; // of the first proposal (EI or LCB improvement, log misfit)
  nlohmann::json to_json() const;
};

struct BayesSearchResult {
  int initial_design = 0;
  long warm_start_evaluations = 0; // used as data, not computed
  std::vector<BayesRound> rounds;
  nlohmann::json to_json() const; // the report's "bayes" section of the problem
};

/// The seeded Latin hypercube: n points in [0, 1]^d, one per stratum in every dimension, at a
/// random place inside it (dem::Rng from `seed`).
std::vector<std::vector<double>> latin_hypercube(int n, int d, std::uint64_t seed);

/// Runs the search until the problem holds max_evaluations of its own. `warm`: observations of
/// warm-start histories (warm_start.hpp), data only.
BayesSearchResult run_bayes_search(const Study& study, const Problem& problem, BatchEvaluator& evaluator,
                                   const std::vector<Observation>& warm);

} // namespace calidem::calib

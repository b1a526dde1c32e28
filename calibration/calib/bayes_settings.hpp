#pragma once
// The settings of the Bayesian search method of a study ("search": {"method": "bayes", "bayes":
// {...}}; docs/calibration.md "Bayesian search"): a seeded space-filling initial design, then
// rounds of a batch of points proposed on a Gaussian-process surrogate of log(misfit), replicate
// seeds where the surrogate's noise estimate says they pay, and after the search the posterior of
// the free parameters sampled on a surrogate. Batch size and seeds are study settings, never the
// worker or core count, so the result does not depend on the machine.
#include "calibration/search/kernel.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace calidem::calib {

enum class Acquisition { expected_improvement, lower_confidence_bound };

/// Relative model discrepancy per kind: sigma^2 = lab uncertainty^2 + (discrepancy * lab value)^2
/// in the posterior's misfit (not in the search's, which is the study's misfit).
struct Discrepancy {
  double flow_function = 0, bulk_density = 0, k0 = 0; // 1
};

struct PosteriorSettings {
  int walkers = 0;               // even; 0: max(16, 4 d) rounded up to even
  int steps = 2000;              // per walker; the first half is burn-in
  double identified_ratio = 0.5; // identified: 95 % width below this fraction of the prior's
  int predictive_draws = 200;    // posterior draws the stand-in is evaluated at for the bands
};

struct BayesSettings {
  // Points of the initial Latin hypercube; unset: 2 d + 2. Zero is allowed: a warm start of a
  // local search (the points of an earlier fit) may be all the design a small budget affords.
  std::optional<int> initial_design;
  int batch_size = 4;      // q: points proposed (and evaluated at once) per round
  int max_evaluations = 0; // initial design + rounds, replicate seeds included, per problem
  search::Kernel kernel = search::Kernel::matern52;
  Acquisition acquisition = Acquisition::expected_improvement;
  double lcb_beta = 2;         // lower confidence bound mean - beta sd (log misfit)
  int max_seeds_per_point = 3; // replicate policy: at most this many seeds at one point (1: none)
  std::uint64_t seed = 1;      // of the design, the hyperparameter restarts and the sampler
  Discrepancy discrepancy;
  PosteriorSettings posterior;
  std::vector<std::string> warm_start; // history.h5 files whose matching evaluations are data
};

} // namespace calidem::calib

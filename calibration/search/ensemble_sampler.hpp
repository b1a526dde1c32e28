#pragma once
// Affine-invariant ensemble MCMC (Goodman & Weare 2010, "stretch move"), as emcee implements it
// (Foreman-Mackey et al. 2013): the walkers are split in two halves at random each step, and each
// half moves using only the other, so a half's log densities could be evaluated in parallel. For
// posteriors on the surrogate (issue 30); checked against python3-emcee (tests/search/).
#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <vector>

namespace calidem::search {

/// log p(x) up to a constant; -infinity where p = 0 (such a proposal is rejected). NaN is an error.
using LogDensity = std::function<double(const Eigen::Ref<const Eigen::VectorXd>&)>;

struct SamplerOptions {
  int steps = 1000;
  double stretch = 2.0; ///< a: the stretch factor z has density ~ 1/sqrt(z) on [1/a, a]
  std::uint64_t seed = 0;
};

/// Every state of every walker: samples(step, walker) is a point of R^d.
struct Chain {
  int walkers = 0, steps = 0, dim = 0;
  std::vector<double> positions;   ///< steps x walkers x dim, row-major
  std::vector<double> log_density; ///< steps x walkers
  std::vector<int> accepted;       ///< per walker, over all steps

  Eigen::Map<const Eigen::VectorXd> sample(int step, int walker) const {
    return Eigen::Map<const Eigen::VectorXd>(positions.data() + (std::size_t(step) * walkers + walker) * dim,
                                             dim);
  }
  /// Accepted moves / proposed moves over all walkers and steps.
  double acceptance_fraction() const;
  /// The states from step `burn` on, one per row (steps - burn) * walkers x dim, step-major.
  Eigen::MatrixXd flat(int burn) const;
};

/// Runs the ensemble from `initial` (walkers x d, an even number of walkers >= 2 d, each with a
/// finite log density) for options.steps steps. Deterministic given the seed: the random draws
/// are dem::Rng (mt19937_64) through dem::uniform01, in a fixed order.
Chain sample_ensemble(const LogDensity& log_density, const Eigen::MatrixXd& initial,
                      const SamplerOptions& options);

} // namespace calidem::search

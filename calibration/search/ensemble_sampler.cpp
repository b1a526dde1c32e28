#include "calibration/search/ensemble_sampler.hpp"

#include "dem/random.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

namespace calidem::search {
namespace {

double evaluate(const LogDensity& log_density, const Eigen::VectorXd& x) {
  const double lp = log_density(x);
  if (std::isnan(lp)) throw std::domain_error("ensemble sampler: the log density is NaN");
  return lp;
}

/// Uniform index in [0, n): std::uniform_int_distribution differs between library vendors.
int index_below(dem::Rng& rng, int n) {
  return std::min(n - 1, static_cast<int>(dem::uniform01(rng) * n));
}

} // namespace

double Chain::acceptance_fraction() const {
  const double proposed = static_cast<double>(walkers) * steps;
  return proposed > 0 ? std::accumulate(accepted.begin(), accepted.end(), 0.0) / proposed : 0.0;
}

Eigen::MatrixXd Chain::flat(int burn) const {
  if (burn < 0 || burn >= steps) throw std::invalid_argument("ensemble sampler: burn-in outside the chain");
  const Eigen::Index rows = static_cast<Eigen::Index>(steps - burn) * walkers;
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  return Eigen::Map<const RowMajor>(positions.data() + std::size_t(burn) * walkers * dim, rows, dim);
}

Chain sample_ensemble(const LogDensity& log_density, const Eigen::MatrixXd& initial,
                      const SamplerOptions& o) {
  const int walkers = static_cast<int>(initial.rows()), dim = static_cast<int>(initial.cols());
  if (dim < 1 || walkers % 2 != 0 || walkers < 2 * dim)
    throw std::invalid_argument("ensemble sampler: need an even number of walkers, at least twice the "
                                "dimension (" +
                                std::to_string(walkers) + " walkers, " + std::to_string(dim) +
                                " dimensions)");
  if (o.steps < 1 || !(o.stretch > 1))
    throw std::invalid_argument("ensemble sampler: steps < 1 or stretch <= 1");

  Chain chain{walkers, o.steps, dim, {}, {}, std::vector<int>(walkers, 0)};
  chain.positions.resize(std::size_t(o.steps) * walkers * dim);
  chain.log_density.resize(std::size_t(o.steps) * walkers);

  Eigen::MatrixXd x = initial; // current state, walkers x dim
  Eigen::VectorXd lp(walkers);
  for (int k = 0; k < walkers; ++k) {
    lp(k) = evaluate(log_density, x.row(k).transpose());
    if (!std::isfinite(lp(k)))
      throw std::invalid_argument("ensemble sampler: initial walker " + std::to_string(k) +
                                  " has zero density");
  }

  dem::Rng rng(o.seed);
  const double a = o.stretch;
  std::vector<int> half(walkers);
  for (int k = 0; k < walkers; ++k) half[k] = k % 2;
  std::vector<int> movers, others;
  Eigen::MatrixXd proposal;
  Eigen::VectorXd log_factor, proposal_lp;
  for (int step = 0; step < o.steps; ++step) {
    // emcee's randomize_split: which walkers form each half is reshuffled every step.
    for (int k = walkers - 1; k > 0; --k) std::swap(half[k], half[index_below(rng, k + 1)]);
    for (int split = 0; split < 2; ++split) {
      movers.clear();
      others.clear();
      for (int k = 0; k < walkers; ++k) (half[k] == split ? movers : others).push_back(k);
      const int m = static_cast<int>(movers.size());
      proposal.resize(m, dim);
      log_factor.resize(m);
      proposal_lp.resize(m);
      // All of a half's proposals are drawn first, then its densities (independent: parallelisable).
      for (int i = 0; i < m; ++i) {
        const double u = (a - 1) * dem::uniform01(rng) + 1;
        const double z = u * u / a; // density ~ 1/sqrt(z) on [1/a, a]
        const int c = others[index_below(rng, static_cast<int>(others.size()))];
        proposal.row(i) = x.row(c) + z * (x.row(movers[i]) - x.row(c));
        log_factor(i) = (dim - 1) * std::log(z);
      }
      for (int i = 0; i < m; ++i) proposal_lp(i) = evaluate(log_density, proposal.row(i).transpose());
      for (int i = 0; i < m; ++i) {
        const int k = movers[i];
        const double log_ratio = log_factor(i) + proposal_lp(i) - lp(k);
        if (std::log(dem::uniform01(rng)) < log_ratio) {
          x.row(k) = proposal.row(i);
          lp(k) = proposal_lp(i);
          ++chain.accepted[k];
        }
      }
    }
    std::copy_n(Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>(x).data(),
                std::size_t(walkers) * dim, chain.positions.begin() + std::size_t(step) * walkers * dim);
    std::copy_n(lp.data(), walkers, chain.log_density.begin() + std::size_t(step) * walkers);
  }
  return chain;
}

} // namespace calidem::search

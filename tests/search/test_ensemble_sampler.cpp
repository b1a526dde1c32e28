// The affine-invariant ensemble sampler (calibration/search/ensemble_sampler.hpp) on densities
// with known moments, and against emcee on the same density, walkers and steps
// (tests/search/emcee_check.py). Tolerances are 4 standard errors of the estimate, with the
// effective sample size N / tau from the integrated autocorrelation time tau (estimated as emcee
// does: walker-averaged autocorrelation, Sokal's window with c = 5).
#include "calibration/search/ensemble_sampler.hpp"
#include "dem/random.hpp"
#include "tests/search/python_reference.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

using namespace calidem;
using namespace calidem::search;
using calidem::test::rows;
using nlohmann::json;

namespace {

/// Integrated autocorrelation time of coordinate k after the burn-in (emcee's integrated_time).
double integrated_time(const Chain& chain, int burn, int k) {
  const int n = chain.steps - burn;
  std::vector<double> acf(n, 0.0);
  std::vector<double> x(n);
  const int max_lag = n / 2;
  for (int w = 0; w < chain.walkers; ++w) {
    for (int s = 0; s < n; ++s) x[s] = chain.sample(burn + s, w)(k);
    double mean = 0;
    for (const double v : x) mean += v / n;
    for (double& v : x) v -= mean;
    double c0 = 0;
    for (const double v : x) c0 += v * v;
    for (int t = 0; t < max_lag; ++t) {
      double c = 0;
      for (int s = 0; s + t < n; ++s) c += x[s] * x[s + t];
      acf[t] += c / c0 / chain.walkers;
    }
  }
  double tau = 1;
  for (int t = 1; t < max_lag; ++t) {
    tau += 2 * acf[t];
    if (t >= 5 * tau) return tau;
  }
  FAIL("the chain is too short to estimate its autocorrelation time");
  return tau;
}

double max_integrated_time(const Chain& chain, int burn) {
  double tau = 0;
  for (int k = 0; k < chain.dim; ++k) tau = std::max(tau, integrated_time(chain, burn, k));
  return tau;
}

/// Walkers spread uniformly in a box of half-width `spread` around `centre`.
Eigen::MatrixXd initial_walkers(int walkers, const Eigen::VectorXd& centre, double spread) {
  dem::Rng rng(99);
  Eigen::MatrixXd x(walkers, centre.size());
  for (int w = 0; w < walkers; ++w)
    for (Eigen::Index k = 0; k < centre.size(); ++k) x(w, k) = centre(k) + dem::uniform(rng, -spread, spread);
  return x;
}

/// Fraction of the column's samples at or below v: the empirical distribution function.
double fraction_below(const Eigen::MatrixXd& flat, int k, double v) {
  return static_cast<double>((flat.col(k).array() <= v).count()) / static_cast<double>(flat.rows());
}

constexpr int walkers = 32, steps = 3000, burn = 500;

} // namespace

TEST_CASE("sampler: on a correlated 2-D Gaussian the mean and covariance agree with the exact ones and "
          "with emcee's within 4 autocorrelation-adjusted standard errors") {
  const Eigen::Vector2d mu(1.0, -2.0);
  Eigen::Matrix2d sigma;
  sigma << 2.0, 1.2, 1.2, 1.0; // correlation 0.85
  const Eigen::Matrix2d precision = sigma.inverse();
  const LogDensity log_density = [&](const Eigen::Ref<const Eigen::VectorXd>& x) {
    return -0.5 * (x - mu).dot(precision * (x - mu));
  };
  const Eigen::MatrixXd initial = initial_walkers(walkers, Eigen::Vector2d(0.0, 0.0), 0.5);
  const Chain chain = sample_ensemble(log_density, initial, {steps, 2.0, 5});
  const Eigen::MatrixXd flat = chain.flat(burn);
  const Eigen::Vector2d mean = flat.colwise().mean();
  const Eigen::MatrixXd centred = flat.rowwise() - mean.transpose();
  const Eigen::Matrix2d cov = centred.transpose() * centred / static_cast<double>(flat.rows());
  const double tau = max_integrated_time(chain, burn);
  const double n = static_cast<double>(flat.rows());
  CAPTURE(tau);
  CAPTURE(chain.acceptance_fraction());
  REQUIRE(tau < 100); // else the tolerances below are meaningless

  const json ref = test::run_python_reference(
      "emcee_check.py", {{"density",
                          {{"type", "gaussian"},
                           {"mean", {mu(0), mu(1)}},
                           {"covariance", {{sigma(0, 0), sigma(0, 1)}, {sigma(1, 0), sigma(1, 1)}}}}},
                         {"initial", rows(initial)},
                         {"steps", steps},
                         {"burn", burn},
                         {"seed", 5},
                         {"probabilities", {0.5}}});
  double tau_emcee = 0;
  for (const auto& t : ref["tau"]) tau_emcee = std::max(tau_emcee, t.get<double>());
  CAPTURE(tau_emcee);
  // Our estimate of tau and emcee's agree roughly (each is itself noisy).
  CHECK(tau == doctest::Approx(tau_emcee).epsilon(0.3));
  CHECK(chain.acceptance_fraction() ==
        doctest::Approx(ref["acceptance_fraction"].get<double>()).epsilon(0.05));

  for (int i = 0; i < 2; ++i) {
    CAPTURE(i);
    // Mean: standard error sqrt(Sigma_ii tau / N).
    const double se_mean = std::sqrt(sigma(i, i) * tau / n);
    const double se_mean_emcee = std::sqrt(sigma(i, i) * tau_emcee / n);
    CHECK(std::abs(mean(i) - mu(i)) < 4 * se_mean);
    CHECK(std::abs(mean(i) - ref["mean"][i].get<double>()) < 4 * std::hypot(se_mean, se_mean_emcee));
    for (int j = 0; j <= i; ++j) {
      CAPTURE(j);
      // Covariance: for a Gaussian Var(x_i x_j) = Sigma_ii Sigma_jj + Sigma_ij^2.
      const double v = sigma(i, i) * sigma(j, j) + sigma(i, j) * sigma(i, j);
      const double se = std::sqrt(v * tau / n), se_emcee = std::sqrt(v * tau_emcee / n);
      CHECK(std::abs(cov(i, j) - sigma(i, j)) < 4 * se);
      CHECK(std::abs(cov(i, j) - ref["covariance"][i][j].get<double>()) < 4 * std::hypot(se, se_emcee));
    }
  }
}

TEST_CASE("sampler: on a banana-shaped density the marginal quantiles agree with emcee's, and x0's with "
          "its exact N(0, 1) ones, within 4 autocorrelation-adjusted standard errors") {
  // x0 ~ N(0, 1), x1 | x0 ~ N(b (x0^2 - 1), sigma^2): curved, far from what a Gaussian proposal fits.
  const double b = 1.0, s = 0.5;
  const LogDensity log_density = [&](const Eigen::Ref<const Eigen::VectorXd>& x) {
    const double r = (x(1) - b * (x(0) * x(0) - 1)) / s;
    return -0.5 * x(0) * x(0) - 0.5 * r * r;
  };
  const Eigen::MatrixXd initial = initial_walkers(walkers, Eigen::Vector2d(0.0, -1.0), 0.3);
  const Chain chain = sample_ensemble(log_density, initial, {steps, 2.0, 8});
  const Eigen::MatrixXd flat = chain.flat(burn);
  const double n = static_cast<double>(flat.rows());
  const std::vector<double> probabilities{0.05, 0.25, 0.5, 0.75, 0.95};
  const json ref =
      test::run_python_reference("emcee_check.py", {{"density", {{"type", "banana"}, {"b", b}, {"sigma", s}}},
                                                    {"initial", rows(initial)},
                                                    {"steps", steps},
                                                    {"burn", burn},
                                                    {"seed", 8},
                                                    {"probabilities", probabilities}});
  double tau_emcee = 0;
  for (const auto& t : ref["tau"]) tau_emcee = std::max(tau_emcee, t.get<double>());
  // The indicator x <= q has its own autocorrelation; the coordinates' largest tau stands in for it.
  const double tau = std::max(max_integrated_time(chain, burn), tau_emcee);
  CAPTURE(tau);
  CAPTURE(tau_emcee);
  REQUIRE(tau < 200);

  const std::vector<double> normal_quantiles{-1.6448536269514722, -0.6744897501960817, 0.0,
                                             0.6744897501960817, 1.6448536269514722};
  for (std::size_t q = 0; q < probabilities.size(); ++q) {
    const double p = probabilities[q];
    CAPTURE(p);
    // In probability space: our distribution function at emcee's quantile is p up to both
    // samplers' errors, each sqrt(p (1 - p) tau / N).
    const double se = std::sqrt(p * (1 - p) * tau / n);
    for (int k = 0; k < 2; ++k) {
      CAPTURE(k);
      CHECK(std::abs(fraction_below(flat, k, ref["quantiles"][k][q].get<double>()) - p) <
            4 * std::sqrt(2.0) * se);
    }
    CHECK(std::abs(fraction_below(flat, 0, normal_quantiles[q]) - p) < 4 * se);
  }
  // And the exact moments of x1: mean 0, variance 2 b^2 + sigma^2.
  const double m1 = flat.col(1).mean();
  const double v1 = 2 * b * b + s * s;
  CHECK(std::abs(m1) < 4 * std::sqrt(v1 * tau / n));
}

TEST_CASE("sampler: the same seed gives the same chain bitwise, another seed another, zero density is never "
          "entered, and a bad ensemble is refused") {
  // A half-Gaussian: log density -infinity for x0 < 0.
  const LogDensity log_density = [](const Eigen::Ref<const Eigen::VectorXd>& x) {
    return x(0) < 0 ? -std::numeric_limits<double>::infinity() : -0.5 * x.squaredNorm();
  };
  const Eigen::MatrixXd initial = initial_walkers(8, Eigen::Vector3d(1.0, 0.0, 0.0), 0.5);
  const Chain a = sample_ensemble(log_density, initial, {200, 2.0, 1});
  const Chain again = sample_ensemble(log_density, initial, {200, 2.0, 1});
  const Chain other = sample_ensemble(log_density, initial, {200, 2.0, 2});
  CHECK(a.positions == again.positions);
  CHECK(a.log_density == again.log_density);
  CHECK(a.positions != other.positions);
  CHECK(a.flat(0).col(0).minCoeff() >= 0);
  CHECK(a.acceptance_fraction() > 0.2);
  CHECK(a.acceptance_fraction() < 1);

  CHECK_THROWS_AS(sample_ensemble(log_density, initial.topRows(5), {10, 2.0, 1}), std::invalid_argument);
  CHECK_THROWS_AS(sample_ensemble(log_density, initial.topRows(4), {10, 2.0, 1}), std::invalid_argument);
  Eigen::MatrixXd outside = initial;
  outside(3, 0) = -1;
  CHECK_THROWS_AS(sample_ensemble(log_density, outside, {10, 2.0, 1}), std::invalid_argument);
  const LogDensity nan = [](const Eigen::Ref<const Eigen::VectorXd>& x) {
    return x(0) > 1.2 ? std::numeric_limits<double>::quiet_NaN() : 0.0;
  };
  CHECK_THROWS_AS(
      sample_ensemble(nan, initial_walkers(8, Eigen::Vector3d(1.0, 0.0, 0.0), 0.1), {200, 2.0, 1}),
      std::domain_error);
}

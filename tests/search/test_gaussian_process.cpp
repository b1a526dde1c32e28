// The Gaussian process (calibration/search/gaussian_process.hpp) against scikit-learn's
// GaussianProcessRegressor on the same data and hyperparameters (tests/search/sklearn_gp.py),
// its analytic LML gradient against finite differences, and its hyperparameter fit.
#include "calibration/search/gaussian_process.hpp"
#include "dem/random.hpp"
#include "tests/search/python_reference.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

using namespace calidem;
using namespace calidem::search;
using calidem::test::rows;
using nlohmann::json;

namespace {

/// 20 points in [0, 1]^2 of a smooth function, with heteroscedastic noise as from replicates.
TrainingData sample_data(std::uint64_t seed = 7) {
  dem::Rng rng(seed);
  const int n = 20;
  TrainingData data{Eigen::MatrixXd(n, 2), Eigen::VectorXd(n), Eigen::VectorXd(n)};
  for (int i = 0; i < n; ++i) {
    data.x(i, 0) = dem::uniform01(rng);
    data.x(i, 1) = dem::uniform01(rng);
    data.noise_variance(i) = 1e-3 * (1 + i % 3);
    const double noise = std::sqrt(data.noise_variance(i)) * (2 * dem::uniform01(rng) - 1) * std::sqrt(3.0);
    data.y(i) = 3 + std::sin(3 * data.x(i, 0)) + 2 * data.x(i, 1) * data.x(i, 1) + noise;
  }
  return data;
}

Eigen::MatrixXd test_points() {
  dem::Rng rng(11);
  Eigen::MatrixXd x(12, 2);
  for (Eigen::Index i = 0; i < x.rows(); ++i) x.row(i) << dem::uniform01(rng), dem::uniform01(rng);
  x.row(0) << 0.0, 1.0; // a corner: extrapolation, large variance
  return x;
}

std::vector<double> vec(const Eigen::VectorXd& v) {
  return {v.data(), v.data() + v.size()};
}

std::string kernel_name(Kernel k) {
  return k == Kernel::squared_exponential ? "squared_exponential" : "matern52";
}

/// One case for sklearn_gp.py: y with the mean subtracted, so that both use the same prior mean.
json sklearn_case(Kernel kernel, const TrainingData& data, const Hyperparameters& h) {
  return {{"kernel", kernel_name(kernel)},
          {"x", rows(data.x)},
          {"y", vec(data.y.array() - h.mean)},
          {"noise_variance", vec(data.noise_variance)},
          {"length_scales", vec(h.length_scales)},
          {"signal_variance", h.signal_variance},
          {"nugget", h.nugget}};
}

bool close(double a, double b, double rel) {
  return std::abs(a - b) <= rel * std::abs(b);
}

} // namespace

TEST_CASE("gp: mean, variance and log marginal likelihood equal scikit-learn's for both kernels, "
          "with and without a nugget") {
  const TrainingData data = sample_data();
  const Eigen::MatrixXd xt = test_points();
  struct Case {
    Kernel kernel;
    double nugget;
  };
  const std::vector<Case> cases{{Kernel::squared_exponential, 0.0},
                                {Kernel::squared_exponential, 2e-3},
                                {Kernel::matern52, 0.0},
                                {Kernel::matern52, 2e-3}};
  json input{{"cases", json::array()}};
  std::vector<GaussianProcess> gps;
  for (const auto& c : cases) {
    Hyperparameters h{Eigen::Vector2d(0.3, 0.7), 0.8, c.nugget, data.y.mean()};
    gps.emplace_back(c.kernel, data, h);
    json j = sklearn_case(c.kernel, data, h);
    j["x_test"] = rows(xt);
    input["cases"].push_back(j);
  }
  const json out = test::run_python_reference("sklearn_gp.py", input);
  for (std::size_t c = 0; c < cases.size(); ++c) {
    CAPTURE(kernel_name(cases[c].kernel));
    CAPTURE(cases[c].nugget);
    const auto& ref = out["cases"][c];
    const GaussianProcess& gp = gps[c];
    CHECK(gp.jitter() == 0);
    CHECK(close(gp.log_marginal_likelihood(), ref["log_marginal_likelihood"].get<double>(), 1e-8));
    CHECK(close(log_marginal_likelihood(cases[c].kernel, data, gp.hyperparameters()).value,
                ref["log_marginal_likelihood"].get<double>(), 1e-8));
    for (Eigen::Index i = 0; i < xt.rows(); ++i) {
      CAPTURE(i);
      const Prediction p = gp.predict(xt.row(i).transpose());
      // sklearn's prior mean is 0: its mean is ours less our constant mean.
      CHECK(close(p.mean - gp.hyperparameters().mean, ref["mean"][i].get<double>(), 1e-9));
      // sklearn's std includes the WhiteKernel's noise: our latent variance plus the nugget.
      const double s = ref["std"][i].get<double>();
      CHECK(close(p.observed_variance(), s * s, 1e-8));
    }
  }
}

TEST_CASE("gp: the analytic gradient of the log marginal likelihood equals central differences") {
  const TrainingData data = sample_data();
  for (const Kernel kernel : {Kernel::squared_exponential, Kernel::matern52}) {
    CAPTURE(kernel_name(kernel));
    const Hyperparameters h{Eigen::Vector2d(0.25, 0.6), 1.3, 4e-3, 3.4};
    const Eigen::VectorXd g = log_marginal_likelihood(kernel, data, h).gradient;
    // Perturb each log-parameter (the mean directly) by +-eps.
    for (int k = 0; k < 5; ++k) {
      CAPTURE(k);
      const double eps = 1e-5;
      auto shifted = [&](double s) {
        Hyperparameters p = h;
        if (k < 2) p.length_scales(k) *= std::exp(s);
        if (k == 2) p.signal_variance *= std::exp(s);
        if (k == 3) p.nugget *= std::exp(s);
        if (k == 4) p.mean += s;
        return log_marginal_likelihood(kernel, data, p).value;
      };
      const double fd = (shifted(eps) - shifted(-eps)) / (2 * eps);
      CHECK(g(k) == doctest::Approx(fd).epsilon(1e-6).scale(1.0));
    }
  }
}

TEST_CASE("gp: the fitted hyperparameters maximise the log marginal likelihood: scikit-learn's "
          "optimiser from them and from 5 restarts finds no higher one, and refitting is bitwise equal") {
  const TrainingData data = sample_data(3);
  const double vy = (data.y.array() - data.y.mean()).square().mean();
  const FitOptions options;
  const std::vector<Kernel> kernels{Kernel::squared_exponential, Kernel::matern52};
  std::vector<GaussianProcess> gps;
  json input{{"cases", json::array()}};
  for (const Kernel kernel : kernels) {
    gps.push_back(fit(kernel, data, options));
    json c = sklearn_case(kernel, data, gps.back().hyperparameters());
    c["optimize"] = true;
    c["restarts"] = 5;
    c["bounds"] = {{"length_scales", {options.min_length_scale, options.max_length_scale}},
                   {"signal_variance", {options.min_signal_variance * vy, options.max_signal_variance * vy}},
                   {"nugget", {options.min_nugget * vy, options.max_nugget * vy}}};
    input["cases"].push_back(c);
  }
  const json out = test::run_python_reference("sklearn_gp.py", input);
  for (std::size_t k = 0; k < kernels.size(); ++k) {
    CAPTURE(kernel_name(kernels[k]));
    const GaussianProcess& gp = gps[k];
    const Hyperparameters& h = gp.hyperparameters();
    const GaussianProcess again = fit(kernels[k], data, options);
    CHECK((again.hyperparameters().length_scales.array() == h.length_scales.array()).all());
    CHECK(again.hyperparameters().signal_variance == h.signal_variance);
    CHECK(again.hyperparameters().nugget == h.nugget);
    CHECK(h.mean == data.y.mean());
    const double theirs = out["cases"][k]["log_marginal_likelihood"].get<double>();
    CAPTURE(out["cases"][k]["kernel"].get<std::string>());
    CAPTURE(gp.log_marginal_likelihood());
    CAPTURE(theirs);
    CHECK(theirs <= gp.log_marginal_likelihood() + 1e-9 * std::abs(gp.log_marginal_likelihood()));
  }
}

TEST_CASE("gp: fitting the mean too raises the log marginal likelihood and leaves no gradient in the mean") {
  const TrainingData data = sample_data(3);
  FitOptions options;
  const GaussianProcess sample_mean = fit(Kernel::matern52, data, options);
  options.fit_mean = true;
  const GaussianProcess fitted = fit(Kernel::matern52, data, options);
  const Hyperparameters& h = fitted.hyperparameters();
  CAPTURE(h.mean);
  CHECK(h.mean != data.y.mean());
  CHECK(fitted.log_marginal_likelihood() >= sample_mean.log_marginal_likelihood());
  const LikelihoodValue l = log_marginal_likelihood(Kernel::matern52, data, h);
  CHECK(l.value == fitted.log_marginal_likelihood());
  // The mean lies inside its bounds (the range of y): d LML / d m = 1' K^-1 (y - m) vanishes there
  // up to LBFGS's tolerance (seen: 1e-8; y is O(1)).
  CHECK(std::abs(l.gradient(4)) < 1e-6);
}

TEST_CASE("gp: a repeated noiseless point makes the covariance singular: a jitter is added and reported") {
  TrainingData data{Eigen::MatrixXd(3, 1), Eigen::Vector3d(1.0, 1.0, 2.0), Eigen::Vector3d::Zero()};
  data.x << 0.2, 0.2, 0.8;
  const GaussianProcess gp(Kernel::squared_exponential, data,
                           {Eigen::VectorXd::Constant(1, 0.3), 1.0, 0.0, 1.5});
  CHECK(gp.jitter() > 0);
  CHECK(gp.jitter() <= 1e-4);
  const Prediction p = gp.predict(Eigen::VectorXd::Constant(1, 0.2));
  CHECK(p.mean == doctest::Approx(1.0).epsilon(1e-4));
  CHECK(p.variance < 1e-4);
}

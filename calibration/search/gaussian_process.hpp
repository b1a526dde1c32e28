#pragma once
// Gaussian-process regression for the surrogate Bayesian search (issue 30): exact inference on
// the unit box of the scaled free parameters, with a constant mean, a stationary ARD kernel
// (kernel.hpp), per-point noise variances (from the replicates) and an optional homoscedastic
// nugget. Checked against scikit-learn's GaussianProcessRegressor (tests/search/).
#include "calibration/search/kernel.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <cstdint>

namespace calidem::search {

/// What the surrogate is fitted to: n points in the unit box and the observed misfits.
struct TrainingData {
  Eigen::MatrixXd x;              ///< n x d, each row a point in [0, 1]^d
  Eigen::VectorXd y;              ///< n observations (output unit)
  Eigen::VectorXd noise_variance; ///< n known noise variances (output unit^2), e.g. replicate variances
};

struct Hyperparameters {
  Eigen::VectorXd length_scales; ///< d, dimensionless (unit-box units)
  double signal_variance = 1;    ///< output unit^2
  double nugget = 0;             ///< homoscedastic noise variance added to every point (output unit^2)
  double mean = 0;               ///< constant prior mean (output unit)
};

/// Log marginal likelihood and its gradient with respect to the log length scales, the log
/// signal variance, the log nugget and the mean, in that order (d + 3 entries).
struct LikelihoodValue {
  double value;
  Eigen::VectorXd gradient;
};

/// The covariance of the observations: kernel plus noise variances plus nugget on the diagonal.
Eigen::MatrixXd observation_covariance(Kernel kernel, const TrainingData& data, const Hyperparameters& h);

/// log p(y | x, h) = -r'K^-1 r / 2 - log|K| / 2 - n log(2 pi) / 2, r = y - mean.
LikelihoodValue log_marginal_likelihood(Kernel kernel, const TrainingData& data, const Hyperparameters& h);

/// The posterior at one point. The latent variance is that of the underlying function; the
/// nugget is the noise a new observation there would add (its own replicate noise is unknown).
struct Prediction {
  double mean;
  double variance; ///< latent, output unit^2
  double nugget;   ///< output unit^2
  double observed_variance() const { return variance + nugget; }
};

/// A GP conditioned on its training data with fixed hyperparameters. The Cholesky factor is
/// computed once; if the covariance is numerically not positive definite, a jitter (reported
/// by jitter()) is added to its diagonal, growing tenfold from 1e-12 of the mean diagonal until
/// the factorisation succeeds (std::runtime_error past 1e-4).
class GaussianProcess {
public:
  GaussianProcess(Kernel kernel, TrainingData data, Hyperparameters h);

  Prediction predict(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  double log_marginal_likelihood() const { return lml_; }
  double jitter() const { return jitter_; }
  Kernel kernel() const { return kernel_; }
  const TrainingData& data() const { return data_; }
  const Hyperparameters& hyperparameters() const { return h_; }

private:
  Kernel kernel_;
  TrainingData data_;
  Hyperparameters h_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::VectorXd alpha_; ///< K^-1 (y - mean)
  double jitter_ = 0;
  double lml_ = 0;
};

/// Bounds of the hyperparameter fit, relative where the scale comes from the data: the signal
/// variance and nugget relative to the sample variance of y, the mean within [min y, max y].
struct FitOptions {
  double min_length_scale = 1e-2, max_length_scale = 1e2;
  double min_signal_variance = 1e-3, max_signal_variance = 1e3;
  bool fit_nugget = true;
  double min_nugget = 1e-8, max_nugget = 1; ///< with fit_nugget; otherwise the nugget is 0
  bool fit_mean = false;                    ///< else the sample mean of y
  int restarts = 4;                         ///< starts after the first, uniform in the log bounds
  std::uint64_t seed = 0;                   ///< of the restart points
  int max_evaluations = 400;                ///< per start
};

/// The hyperparameters that maximise the log marginal likelihood: NLopt LD_LBFGS with the
/// analytic gradient on log-parameters, from a fixed first start (length scales 0.5, signal
/// variance the sample variance, nugget 1e-2 of it) and `restarts` seeded random starts; the
/// best start wins (the first one on a tie). Same data and options, same result, bitwise.
GaussianProcess fit(Kernel kernel, const TrainingData& data, const FitOptions& options = {});

} // namespace calidem::search

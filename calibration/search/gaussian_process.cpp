#include "calibration/search/gaussian_process.hpp"

#include "dem/random.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace calidem::search {
namespace {

void check(const TrainingData& data, const Hyperparameters& h) {
  const auto n = data.x.rows();
  if (n == 0) throw std::invalid_argument("Gaussian process: no training points");
  if (data.y.size() != n || data.noise_variance.size() != n)
    throw std::invalid_argument("Gaussian process: x, y and noise_variance differ in length");
  if (h.length_scales.size() != data.x.cols())
    throw std::invalid_argument("Gaussian process: " + std::to_string(h.length_scales.size()) +
                                " length scales for " + std::to_string(data.x.cols()) + " dimensions");
  if (!(h.length_scales.array() > 0).all() || !(h.signal_variance > 0) || !(h.nugget >= 0) ||
      !(data.noise_variance.array() >= 0).all())
    throw std::invalid_argument("Gaussian process: a length scale, the signal variance, the nugget or a "
                                "noise variance is not positive");
}

/// Kernel part only (no noise), sf2 included.
Eigen::MatrixXd signal_covariance(Kernel kernel, const Eigen::MatrixXd& x, const Hyperparameters& h) {
  const auto n = x.rows();
  Eigen::MatrixXd k(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    k(j, j) = h.signal_variance;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      const double r2 = scaled_distance2(x.row(i).transpose(), x.row(j).transpose(), h.length_scales);
      k(i, j) = k(j, i) = h.signal_variance * kernel_terms(kernel, r2).value;
    }
  }
  return k;
}

struct Factor {
  Eigen::LLT<Eigen::MatrixXd> llt;
  double jitter;
};

/// Cholesky of k; a jitter only when plain LLT fails (the surrogate's points can nearly coincide
/// when the search converges, and the replicate noise can be zero).
Factor factorise(Eigen::MatrixXd k) {
  Eigen::LLT<Eigen::MatrixXd> llt(k);
  if (llt.info() == Eigen::Success) return {std::move(llt), 0.0};
  const double scale = k.diagonal().mean();
  for (double rel = 1e-12; rel <= 1e-4; rel *= 10) {
    const double jitter = rel * scale;
    llt.compute(k + jitter * Eigen::MatrixXd::Identity(k.rows(), k.cols()));
    if (llt.info() == Eigen::Success) return {std::move(llt), jitter};
  }
  throw std::runtime_error("Gaussian process: the covariance is not positive definite even with a jitter "
                           "of 1e-4 of its mean diagonal");
}

double log_likelihood_value(const Eigen::LLT<Eigen::MatrixXd>& llt, const Eigen::VectorXd& r,
                            const Eigen::VectorXd& alpha) {
  const double n = static_cast<double>(r.size());
  const double log_det_half = llt.matrixLLT().diagonal().array().log().sum();
  return -0.5 * r.dot(alpha) - log_det_half - 0.5 * n * std::log(2 * std::numbers::pi);
}

/// The LML over the search vector of `fit`: log length scales, log signal variance, [log nugget],
/// [mean]. It keeps the best point it evaluates: LBFGS's own return can be an exception
/// (ROUNDOFF_LIMITED) that carries no point.
struct FitProblem {
  Kernel kernel;
  const TrainingData& data;
  bool fit_nugget, fit_mean;
  double sample_mean;
  std::vector<double> best = {};
  double best_value = -std::numeric_limits<double>::infinity();

  Hyperparameters hyperparameters(const std::vector<double>& p) const {
    const auto d = data.x.cols();
    Hyperparameters h;
    h.length_scales = Eigen::Map<const Eigen::VectorXd>(p.data(), d).array().exp();
    h.signal_variance = std::exp(p[d]);
    h.nugget = fit_nugget ? std::exp(p[d + 1]) : 0.0;
    h.mean = fit_mean ? p.back() : sample_mean;
    return h;
  }

  double value(const std::vector<double>& p, std::vector<double>& grad) {
    const auto d = data.x.cols();
    LikelihoodValue l{};
    try {
      l = log_marginal_likelihood(kernel, data, hyperparameters(p));
    } catch (const std::runtime_error&) { // not positive definite even with a jitter: a very poor point
      std::fill(grad.begin(), grad.end(), 0.0);
      return -1e300;
    }
    if (!grad.empty()) {
      for (Eigen::Index k = 0; k <= d; ++k) grad[k] = l.gradient(k);
      if (fit_nugget) grad[d + 1] = l.gradient(d + 1);
      if (fit_mean) grad.back() = l.gradient(d + 2);
    }
    if (std::isfinite(l.value) && l.value > best_value) {
      best_value = l.value;
      best = p;
    }
    return l.value;
  }
};

} // namespace

Eigen::MatrixXd observation_covariance(Kernel kernel, const TrainingData& data, const Hyperparameters& h) {
  check(data, h);
  Eigen::MatrixXd k = signal_covariance(kernel, data.x, h);
  k.diagonal() += data.noise_variance + Eigen::VectorXd::Constant(data.y.size(), h.nugget);
  return k;
}

LikelihoodValue log_marginal_likelihood(Kernel kernel, const TrainingData& data, const Hyperparameters& h) {
  check(data, h);
  const auto n = data.x.rows(), d = data.x.cols();
  const Eigen::MatrixXd ks = signal_covariance(kernel, data.x, h);
  Eigen::MatrixXd k = ks;
  k.diagonal() += data.noise_variance + Eigen::VectorXd::Constant(n, h.nugget);
  const Factor f = factorise(std::move(k));
  const Eigen::VectorXd r = data.y.array() - h.mean;
  const Eigen::VectorXd alpha = f.llt.solve(r);

  // d LML / d p = tr(W dK/dp) / 2 with W = alpha alpha' - K^-1 (Rasmussen & Williams eq. 5.9).
  const Eigen::MatrixXd w = alpha * alpha.transpose() - f.llt.solve(Eigen::MatrixXd::Identity(n, n));
  Eigen::VectorXd g = Eigen::VectorXd::Zero(d + 3);
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = j + 1; i < n; ++i) {
      const Eigen::ArrayXd s2 =
          ((data.x.row(i) - data.x.row(j)).transpose().array() / h.length_scales.array()).square();
      const double factor = h.signal_variance * kernel_terms(kernel, s2.sum()).log_factor;
      // (i, j) and (j, i) both count, which cancels the 1/2; the diagonal's s2 is 0.
      g.head(d) += (w(i, j) * factor) * s2.matrix();
    }
  }
  g(d) = 0.5 * (w.array() * ks.array()).sum();
  g(d + 1) = 0.5 * h.nugget * w.trace();
  g(d + 2) = alpha.sum();
  return {log_likelihood_value(f.llt, r, alpha), std::move(g)};
}

GaussianProcess::GaussianProcess(Kernel kernel, TrainingData data, Hyperparameters h)
    : kernel_(kernel), data_(std::move(data)), h_(std::move(h)) {
  Factor f = factorise(observation_covariance(kernel_, data_, h_));
  llt_ = std::move(f.llt);
  jitter_ = f.jitter;
  const Eigen::VectorXd r = data_.y.array() - h_.mean;
  alpha_ = llt_.solve(r);
  lml_ = log_likelihood_value(llt_, r, alpha_);
}

Prediction GaussianProcess::predict(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  if (x.size() != data_.x.cols()) throw std::invalid_argument("Gaussian process: point of wrong dimension");
  const auto n = data_.x.rows();
  Eigen::VectorXd ks(n);
  for (Eigen::Index i = 0; i < n; ++i)
    ks(i) = h_.signal_variance *
            kernel_terms(kernel_, scaled_distance2(data_.x.row(i).transpose(), x, h_.length_scales)).value;
  const Eigen::VectorXd v = llt_.matrixL().solve(ks);
  // Rounding can make the difference slightly negative where the point is a noiseless datum.
  const double variance = std::max(0.0, h_.signal_variance - v.squaredNorm());
  return {h_.mean + ks.dot(alpha_), variance, h_.nugget};
}

GaussianProcess fit(Kernel kernel, const TrainingData& data, const FitOptions& o) {
  const auto n = data.y.size();
  const auto d = data.x.cols();
  if (n < 2) throw std::invalid_argument("Gaussian process fit: fewer than 2 training points");
  const double mean = data.y.mean();
  const double var0 = (data.y.array() - mean).square().sum() / static_cast<double>(n);
  const double vy = var0 > 0 ? var0 : 1.0; // constant data: the scale is arbitrary

  // Search vector: log length scales, log signal variance, [log nugget], [mean].
  const int nn = o.fit_nugget ? 1 : 0, nm = o.fit_mean ? 1 : 0;
  const auto dim = static_cast<unsigned>(d + 1 + nn + nm);
  std::vector<double> lo(dim), hi(dim), start(dim);
  for (Eigen::Index k = 0; k < d; ++k) {
    lo[k] = std::log(o.min_length_scale);
    hi[k] = std::log(o.max_length_scale);
    start[k] = std::log(0.5);
  }
  lo[d] = std::log(o.min_signal_variance * vy);
  hi[d] = std::log(o.max_signal_variance * vy);
  start[d] = std::log(vy);
  if (o.fit_nugget) {
    lo[d + 1] = std::log(o.min_nugget * vy);
    hi[d + 1] = std::log(o.max_nugget * vy);
    start[d + 1] = std::log(1e-2 * vy);
  }
  if (o.fit_mean) {
    lo[dim - 1] = data.y.minCoeff();
    hi[dim - 1] = data.y.maxCoeff();
    start[dim - 1] = mean;
  }
  for (unsigned k = 0; k < dim; ++k) start[k] = std::clamp(start[k], lo[k], hi[k]);

  FitProblem problem{kernel, data, o.fit_nugget, o.fit_mean, mean};
  const auto objective = [](const std::vector<double>& p, std::vector<double>& grad, void* raw) {
    return static_cast<FitProblem*>(raw)->value(p, grad);
  };

  dem::Rng rng(o.seed);
  for (int start_index = 0; start_index <= o.restarts; ++start_index) {
    std::vector<double> p = start;
    if (start_index > 0)
      for (unsigned k = 0; k < dim; ++k) p[k] = dem::uniform(rng, lo[k], hi[k]);
    nlopt::opt opt(nlopt::LD_LBFGS, dim);
    opt.set_lower_bounds(lo);
    opt.set_upper_bounds(hi);
    opt.set_max_objective(objective, &problem);
    opt.set_maxeval(o.max_evaluations);
    opt.set_ftol_rel(1e-12);
    opt.set_xtol_rel(1e-10);
    double value = 0;
    try {
      opt.optimize(p, value);
    } catch (const std::runtime_error&) { // roundoff-limited or a failed line search: keep the best seen
    }
  }
  if (problem.best.empty())
    throw std::runtime_error("Gaussian process fit: no start gave a finite log marginal likelihood");
  return GaussianProcess(kernel, data, problem.hyperparameters(problem.best));
}

} // namespace calidem::search

#pragma once
// Stationary covariance kernels with ARD length scales for the Gaussian-process surrogate
// (gaussian_process.hpp). Inputs live in the unit box of the scaled free parameters, so the
// length scales are dimensionless; the signal variance carries the output's unit squared.
#include <Eigen/Core>

#include <cmath>

namespace calidem::search {

enum class Kernel {
  squared_exponential, ///< sf2 exp(-r^2 / 2), r the ARD-scaled distance (sklearn's RBF)
  matern52,            ///< sf2 (1 + sqrt5 r + 5 r^2 / 3) exp(-sqrt5 r) (sklearn's Matern, nu = 2.5)
};

/// Kernel value and its derivative with respect to log length scale k, as a function of the
/// squared scaled distance r2 = sum_k (dx_k / l_k)^2 and the term s2_k = (dx_k / l_k)^2:
/// d k / d log l_k = g(r2) * s2_k, so one factor g serves every dimension.
struct KernelTerms {
  double value;      ///< k(r2) / sf2
  double log_factor; ///< g(r2) / sf2
};

inline KernelTerms kernel_terms(Kernel kernel, double r2) {
  if (kernel == Kernel::squared_exponential) {
    const double e = std::exp(-0.5 * r2);
    return {e, e};
  }
  // Matern 5/2: d/dr of the value is -(5/3) r (1 + sqrt5 r) exp(-sqrt5 r), and
  // dr / dlog l_k = -s2_k / r, so the factor has no 1/r (finite at r = 0).
  const double s5r = std::sqrt(5.0 * r2);
  const double e = std::exp(-s5r);
  return {(1.0 + s5r + 5.0 * r2 / 3.0) * e, 5.0 / 3.0 * (1.0 + s5r) * e};
}

/// Squared ARD-scaled distance between two points.
inline double scaled_distance2(const Eigen::Ref<const Eigen::VectorXd>& a,
                               const Eigen::Ref<const Eigen::VectorXd>& b,
                               const Eigen::VectorXd& length_scales) {
  return ((a - b).array() / length_scales.array()).square().sum();
}

} // namespace calidem::search

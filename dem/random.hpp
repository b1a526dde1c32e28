#pragma once
// Reproducible random numbers. std::mt19937_64's output sequence is fixed by the C++
// standard, but the standard distributions are not (they differ between library vendors), so
// the few distributions the kernel needs are written out here.
#include "dem/types.hpp"

#include <cmath>
#include <cstdint>
#include <random>

namespace dem {

using Rng = std::mt19937_64;

/// Uniform in [0, 1) with 53 random bits.
inline double uniform01(Rng& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

inline double uniform(Rng& rng, double lo, double hi) {
  return lo + (hi - lo) * uniform01(rng);
}

/// Uniformly distributed rotation (Shoemake 1992).
inline Quat random_orientation(Rng& rng) {
  const double u1 = uniform01(rng), u2 = 2 * pi * uniform01(rng), u3 = 2 * pi * uniform01(rng);
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  return Quat(a * std::sin(u2), a * std::cos(u2), b * std::sin(u3), b * std::cos(u3)).normalized();
}

} // namespace dem

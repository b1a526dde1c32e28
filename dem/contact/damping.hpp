#pragma once
// Viscous damping tied to a coefficient of restitution, the form used with Hertz-Mindlin in
// EDEM and LIGGGHTS: F = -2 sqrt(5/6) beta sqrt(S m*) v, beta = ln e / sqrt(ln^2 e + pi^2) <= 0,
// S the current normal or tangential stiffness, v the relative velocity; the force opposes v.
#include "dem/types.hpp"

#include <cmath>

namespace dem {

/// beta of the restitution coefficient e in (0, 1]; e = 1 gives 0 (no damping).
inline double damping_ratio(double restitution) {
  if (restitution >= 1) return 0;
  const double l = std::log(restitution);
  return l / std::sqrt(l * l + pi * pi); // negative: the force opposes v
}

struct RestitutionDamping {
  double beta = 0; // <= 0, from damping_ratio()

  /// Damping coefficient c >= 0 (N s/m) for stiffness S (N/m) and effective mass m* (kg):
  /// the damping force is -c v.
  double coefficient(double stiffness, double effective_mass) const {
    return -2 * std::sqrt(5.0 / 6.0) * beta * std::sqrt(stiffness * effective_mass);
  }
  bool active() const { return beta != 0; }
};

} // namespace dem

#pragma once
// What every contact sub-model sees of a contact: its overlap and the sizes and masses that
// set its stiffness. Walls are spheres of infinite radius and infinite mass.
#include <algorithm>
#include <limits>

namespace dem {

struct ContactGeometry {
  double overlap;          // m, > 0 while in contact
  double radius_1;         // m
  double radius_2;         // m, infinity for a wall
  double effective_radius; // m, R* = r1 r2 / (r1 + r2) (r1 against a wall)
  double effective_mass;   // kg, m* = m1 m2 / (m1 + m2) (m1 against a wall)
  // The two bodies' masses (kg; mass_2 infinite for a wall), for the rolling spring's damping
  // (rolling model C). NaN unless set, so that a caller that forgets them gets NaN, not a guess.
  double mass_1 = std::numeric_limits<double>::quiet_NaN();
  double mass_2 = std::numeric_limits<double>::quiet_NaN();
};

inline constexpr double wall_radius = std::numeric_limits<double>::infinity();
inline constexpr double wall_mass = std::numeric_limits<double>::infinity();

inline double effective(double a, double b) {
  // Against a wall (b infinite) this gives a, not NaN.
  return b == std::numeric_limits<double>::infinity() ? a : a * b / (a + b);
}

/// What a normal sub-model hands to the tangential and rolling stages.
struct NormalForce {
  double force;     // N, along the contact normal, > 0 repulsive
  double adhesive;  // N, <= 0: the attractive part of `force`
  double stiffness; // N/m, tangent stiffness dF/d(overlap) of the branch in use
  /// The compressive load that sets the Coulomb and rolling limits: the normal force
  /// without its adhesive part, so that adhesion raises the friction limit (as in JKR).
  /// Never negative (viscous damping can make a separating contact pull).
  double load() const { return std::max(0.0, force - adhesive); }
};

} // namespace dem

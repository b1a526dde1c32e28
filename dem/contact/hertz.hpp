#pragma once
// Hertz normal force for elastic spheres: F = 4/3 E* sqrt(R*) d^1.5, with restitution damping.
// The cohesionless baseline against which the EEPA model is compared.
#include "dem/contact/contact_geometry.hpp"
#include "dem/contact/damping.hpp"

#include <array>
#include <cmath>
#include <string_view>

namespace dem {

struct HertzNormal {
  double effective_youngs_modulus; // Pa, E*
  RestitutionDamping damping;

  struct History { // Hertz is elastic: nothing to remember.
    static constexpr std::array<std::string_view, 0> value_names{};
    void to_values(double*) const {}
    static History from_values(const double*) { return {}; }
  };

  /// overlap_rate: d(overlap)/dt (m/s), positive when approaching.
  DEM_ALWAYS_INLINE NormalForce evaluate(const ContactGeometry& g, double overlap_rate) const {
    const double root = std::sqrt(g.effective_radius * g.overlap);
    const double elastic = 4.0 / 3.0 * effective_youngs_modulus * root * g.overlap;
    const double stiffness = 2 * effective_youngs_modulus * root; // dF/d(overlap)
    // Opposes the relative normal motion: repulsive while approaching.
    const double viscous = damping.coefficient(stiffness, g.effective_mass) * overlap_rate;
    return {elastic + viscous, 0.0, stiffness};
  }
};

} // namespace dem

#pragma once
// Mindlin no-slip tangential force: an incremental spring of stiffness kt = 8 G* sqrt(R* d)
// carried in the contact history, bounded by Coulomb friction.
#include "dem/contact/contact_geometry.hpp"
#include "dem/contact/damping.hpp"
#include "dem/contact/plane_spring.hpp"
#include "dem/types.hpp"

#include <array>
#include <cmath>
#include <string_view>

namespace dem {

struct MindlinTangential {
  double effective_shear_modulus; // Pa, G*
  double stiffness_multiplier = 1;
  RestitutionDamping damping;

  struct History {
    Vec3 spring_force = Vec3::Zero(); // N, elastic tangential force on body 1
    /// The same contact seen with bodies 1 and 2 exchanged.
    History swapped() const { return {-spring_force}; }
    // Named values, for checkpoints.
    static constexpr std::array<std::string_view, 3> value_names{"spring_force_x", "spring_force_y",
                                                                 "spring_force_z"};
    void to_values(double* out) const {
      for (int k = 0; k < 3; ++k) out[k] = spring_force[k];
    }
    static History from_values(const double* in) { return {Vec3(in[0], in[1], in[2])}; }
  };
  struct Result {
    Vec3 force; // N, tangential force on body 1
    History history;
    bool sliding;
  };

  double stiffness(const ContactGeometry& g) const {
    return stiffness_multiplier * 8 * effective_shear_modulus * std::sqrt(g.effective_radius * g.overlap);
  }

  /// normal: unit normal from body 1 to body 2. tangential_velocity: velocity of body 1
  /// relative to body 2 at the contact point, in the contact plane (m/s). friction: mu_s.
  DEM_ALWAYS_INLINE Result evaluate(const ContactGeometry& g, const NormalForce& nf, const Vec3& normal,
                                    const Vec3& tangential_velocity, double friction, double dt,
                                    const History& h) const {
    Vec3 spring = into_contact_plane(h.spring_force, normal); // the plane turns with the bodies
    // Incremental (not total-displacement) form: kt changes with the overlap, and the
    // increment form does no work when only the normal load changes.
    const double kt = stiffness(g);
    spring -= kt * dt * tangential_velocity;

    const double limit = friction * nf.load();
    const double spring_norm2 = spring.squaredNorm();
    if (spring_norm2 > limit * limit) {
      // Sliding: the spring holds the Coulomb force and damping is not added on top.
      spring *= spring_norm2 > 0 ? limit / std::sqrt(spring_norm2) : 0.0;
      return {spring, {spring}, true};
    }
    Vec3 total = spring;
    if (damping.active()) {
      total -= damping.coefficient(kt, g.effective_mass) * tangential_velocity;
      const double total_norm2 = total.squaredNorm();
      if (total_norm2 > limit * limit) total *= limit / std::sqrt(total_norm2);
    }
    return {total, {spring}, false};
  }
};

} // namespace dem

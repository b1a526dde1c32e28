#pragma once
// Rolling resistance model C of Ai, Chen, Rotter & Ooi (2011, "Assessment of rolling resistance
// models in discrete element simulations", Powder Technology 206:269-282, section 2.3, the
// elastic-plastic spring-dashpot): a rolling spring torque built up incrementally from the
// relative rolling rotation and capped at full mobilisation, plus a viscous damping torque while
// it is not fully mobilised:
//
//   M_r = M_r^k + M_r^d
//   dM_r^k = -k_r dtheta_r,  dtheta_r = omega_r dt,  M_r^k(t + dt) = M_r^k(t) + dM_r^k
//   |M_r^k| <= M_r^m = mu_r R_r F_n                                  (full mobilisation)
//   k_r = 2.25 k_n mu_r^2 R_r^2
//   M_r^d = -C_r omega_rel while |M_r^k| < M_r^m, 0 once it is reached (their f = 0)
//   C_r = eta_r C_r^crit,  C_r^crit = 2 sqrt(I_r k_r)
//   1 / I_r = 1 / (I_1 + m_1 r_1^2) + 1 / (I_2 + m_2 r_2^2)
//
// In three dimensions the spring takes omega_r, the rolling part of omega_rel = omega_1 - omega_2
// (its component along the normal is twisting); it lives in the contact plane and is carried into
// the current plane each step as the Mindlin spring is. The dashpot takes the whole omega_rel, as
// Ai et al. write it: with the spring alone nothing would resist twisting, and a particle held by
// one (adhesive) contact would spin about its normal for ever, so a packing never came to rest.
// Rolling model A resists twisting too (it takes the whole omega_rel).
#include "dem/contact/contact_geometry.hpp"
#include "dem/contact/plane_spring.hpp"
#include "dem/types.hpp"

#include <array>
#include <cmath>
#include <string_view>

namespace dem {

struct RollingModelC {
  double damping_ratio = 0; // eta_r, 1: fraction of the critical damping 2 sqrt(I_r k_r)

  struct History {
    Vec3 torque = Vec3::Zero(); // N m, the spring torque M_r^k on body 1
    /// The same contact seen with bodies 1 and 2 exchanged: the torque on the other body.
    History swapped() const { return {-torque}; }
    // Named values, for checkpoints.
    static constexpr std::array<std::string_view, 3> value_names{"torque_x", "torque_y", "torque_z"};
    void to_values(double* out) const {
      for (int k = 0; k < 3; ++k) out[k] = torque[k];
    }
    static History from_values(const double* in) { return {Vec3(in[0], in[1], in[2])}; }
  };
  struct Result {
    Vec3 torque; // N m, on body 1 (body 2 gets the opposite)
    History history;
    bool mobilised; // the spring is at its limit mu_r R_r F_n (no damping then)
  };

  /// k_r (N m/rad) for the normal stiffness k_n (N/m), mu_r (1) and R_r (m).
  static double stiffness(double normal_stiffness, double rolling_friction, double rolling_radius) {
    const double mr = rolling_friction * rolling_radius;
    return 2.25 * normal_stiffness * mr * mr;
  }

  /// I_r (kg m^2), the equivalent moment of inertia about the contact point, for solid spheres
  /// (I = 2/5 m r^2, so I + m r^2 = 7/5 m r^2). A sphere of a clump counts with its body's mass:
  /// I_r sets only the damping coefficient, and the body's own inertia about a contact point on
  /// one of its spheres has no single value. A wall (infinite mass and radius) adds nothing.
  static double inertia(const ContactGeometry& g) {
    const double i1 = 1.4 * g.mass_1 * g.radius_1 * g.radius_1;
    const double i2 = 1.4 * g.mass_2 * g.radius_2 * g.radius_2;
    return 1 / (1 / i1 + 1 / i2);
  }

  /// g: the contact (R_r = g.effective_radius, masses for I_r). load: F_n (N), the compressive
  /// load that also sets the Coulomb limit (NormalForce::load). normal_stiffness: k_n (N/m).
  /// normal: unit normal from body 1 to body 2. relative_omega: omega_1 - omega_2 (rad/s).
  /// rolling_friction: mu_r (1). dt: time step (s).
  DEM_ALWAYS_INLINE Result evaluate(const ContactGeometry& g, double load, double normal_stiffness,
                                    const Vec3& normal, const Vec3& relative_omega, double rolling_friction,
                                    double dt, const History& h) const {
    if (rolling_friction == 0) return {Vec3::Zero(), {}, true};
    Vec3 spring = into_contact_plane(h.torque, normal); // the plane turns with the bodies
    const Vec3 rolling_omega = relative_omega - normal * normal.dot(relative_omega);
    const double rr = g.effective_radius;
    const double kr = stiffness(normal_stiffness, rolling_friction, rr);
    spring -= kr * dt * rolling_omega; // incremental: k_r changes with the overlap

    const double limit = rolling_friction * rr * load;
    const double spring_norm2 = spring.squaredNorm();
    if (spring_norm2 >= limit * limit) {
      // Fully mobilised: the spring holds the limit, with no damping (Ai et al.'s f = 0).
      spring *= spring_norm2 > 0 ? limit / std::sqrt(spring_norm2) : 0.0;
      return {spring, {spring}, true};
    }
    if (damping_ratio == 0) return {spring, {spring}, false};
    const double cr = damping_ratio * 2 * std::sqrt(inertia(g) * kr);
    return {spring - cr * relative_omega, {spring}, false};
  }
};

} // namespace dem

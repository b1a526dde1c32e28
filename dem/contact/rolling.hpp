#pragma once
// Rolling friction model A of Ai, Chen, Rotter & Ooi (2011, Powder Technology 206): a constant
// directional torque of magnitude mu_r R_r |F_n| opposing the relative rotation. It remembers
// nothing, so its history is empty and takes no room in a contact's history.
#include "dem/types.hpp"

#include <array>
#include <string_view>

namespace dem {

struct RollingModelA {
  struct History {
    History swapped() const { return {}; }
    static constexpr std::array<std::string_view, 0> value_names{};
    void to_values(double*) const {}
    static History from_values(const double*) { return {}; }
  };

  /// Torque on body 1 (N m). relative_omega = omega_1 - omega_2 (rad/s); rolling_radius R_r = R* (m);
  /// load: the normal load of the contact (N), the same one that sets the Coulomb limit.
  DEM_ALWAYS_INLINE static Vec3 torque(double rolling_friction, double rolling_radius, double load,
                                       const Vec3& relative_omega) {
    if (rolling_friction == 0) return Vec3::Zero();
    const double w2 = relative_omega.squaredNorm();
    if (w2 == 0) return Vec3::Zero();
    return (-rolling_friction * rolling_radius * load / std::sqrt(w2)) * relative_omega;
  }
};

} // namespace dem

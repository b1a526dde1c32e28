#pragma once
// A spring that lives in the contact plane (the tangential spring force, the rolling spring
// torque) must follow the plane as the bodies turn.
#include "dem/types.hpp"

#include <cmath>

namespace dem {

/// `spring` brought into the plane normal to `normal` (unit), keeping its magnitude, so that
/// rotation alone neither creates nor destroys load.
DEM_ALWAYS_INLINE Vec3 into_contact_plane(Vec3 spring, const Vec3& normal) {
  const double old_norm2 = spring.squaredNorm();
  if (old_norm2 > 0) {
    spring -= normal * normal.dot(spring);
    const double new_norm2 = spring.squaredNorm();
    if (new_norm2 > 0) spring *= std::sqrt(old_norm2 / new_norm2);
  }
  return spring;
}

} // namespace dem

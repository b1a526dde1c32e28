#pragma once
// Random loose placement of bodies in a vertical cylindrical region without overlaps between
// their bounding spheres: the starting state of a rainfall fill.
#include "dem/clump.hpp"
#include "dem/random.hpp"
#include "dem/types.hpp"

#include <vector>

namespace dem {

struct CylinderRegion {
  double centre_x = 0, centre_y = 0; // m
  double radius;                     // m, bodies lie wholly inside
  double z_min, z_max;               // m, range of body centres
};

struct Placement {
  Vec3 position;
  Quat orientation;
};

/// Height of the column of a cylinder of `radius` in which `count` bodies fill a fraction
/// `packing_fraction` of the volume with their bounding spheres (random placement succeeds
/// reliably up to about 0.25; the jamming limit of random sequential addition is 0.38).
inline double loose_column_height(const BodyTemplate& t, std::size_t count, double radius,
                                  double packing_fraction) {
  const double ring = radius - t.bounding_radius;
  const double bounding_volume = 4.0 / 3.0 * pi * t.bounding_radius * t.bounding_radius * t.bounding_radius;
  return static_cast<double>(count) * bounding_volume / packing_fraction / (pi * ring * ring);
}

/// Places up to `count` bodies of bounding radius `template_.bounding_radius` at random in
/// the region, rejecting overlaps of bounding spheres (plus `gap`, m). Returns fewer if the
/// region fills up after `max_attempts_per_body` failed tries for one body.
std::vector<Placement> random_placements(const CylinderRegion& region, const BodyTemplate& body_template,
                                         std::size_t count, double gap, Rng& rng,
                                         int max_attempts_per_body = 2000);

} // namespace dem

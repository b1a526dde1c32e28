#pragma once
// Clumps: rigid bodies made of overlapping spheres. The mass properties are those of the union
// of the spheres (overlaps counted once), so a clump of given density weighs what the solid it
// represents weighs, not the sum of its spheres.
#include "dem/types.hpp"

#include <vector>

namespace dem {

struct ClumpSphere {
  Vec3 offset;   // m, body frame; in a BodyTemplate relative to the centre of mass, principal frame
  double radius; // m
};

struct MassProperties {
  double volume;            // m^3, of the union
  Vec3 centroid;            // m, input frame
  Mat3 inertia_per_density; // m^5, about the centroid, input frame axes
};

/// Grid cells along the larger horizontal extent of a clump part that needs numerical
/// integration (see union_mass_properties).
inline constexpr int default_union_resolution = 512;

/// Volume, centroid and inertia of the union of the spheres. Exact (to roundoff) for one sphere,
/// for two spheres in any configuration, for any number of spheres with collinear centres, and
/// for any clump in which no three spheres share an interior point (inclusion-exclusion over
/// pairs); spheres inside another sphere are ignored, disjoint groups add. A group of spheres in
/// which three share a point and whose centres are not collinear is integrated numerically:
/// exactly along z, by the midpoint rule on a grid of `resolution` cells across its larger x-y
/// extent. The error falls as 1/resolution^2; at the default the relative errors of volume,
/// centroid (relative to the clump size) and inertia are below 2e-5 (largest over 100 random
/// clumps of 3 to 8 spheres: 1.7e-5), at a cost of milliseconds per body type (11 ms for 50).
/// Throws InputError naming "spheres", "spheres[i].radius", "spheres[i].offset" or "resolution".
MassProperties union_mass_properties(const std::vector<ClumpSphere>& spheres,
                                     int resolution = default_union_resolution);

struct BodyTemplate {
  std::vector<ClumpSphere> spheres; // offsets relative to the centre of mass, principal frame
  double mass;                      // kg
  Vec3 principal_inertia;           // kg m^2, I1 <= I2 <= I3 about the principal axes x, y, z
  double bounding_radius;           // m, max |offset| + radius
};

/// Body template of uniform density (kg/m^3). The principal axes are ordered by ascending moment
/// and form a right-handed frame; their signs are fixed deterministically (largest component of
/// the first two axes positive). Equal moments (relative 1e-10) are made exactly equal and their
/// axes chosen from the input axes, so a sphere keeps the input frame and a clump symmetric about
/// the input x axis keeps x as its axis. Spheres lying entirely inside another sphere of the clump
/// are dropped: they add no volume and would add spurious contacts.
BodyTemplate make_body_template(const std::vector<ClumpSphere>& spheres, double density);

BodyTemplate make_sphere(double radius, double density);

/// Two spheres of radius R whose length/width ratio is aspect_ratio in [1, 2]: centre distance
/// 2 R (AR - 1) along the body x axis (the symmetry axis, smallest moment I1). AR = 1 gives one
/// sphere, AR = 2 two touching spheres.
BodyTemplate make_paired_sphere(double radius, double aspect_ratio, double density);

} // namespace dem

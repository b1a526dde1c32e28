#include "dem/insertion.hpp"

#include "dem/input_error.hpp"

#include <array>
#include <cmath>
#include <unordered_map>

namespace dem {

std::vector<Placement> random_placements(const CylinderRegion& region, const BodyTemplate& body_template,
                                         std::size_t count, double gap, Rng& rng, int max_attempts_per_body) {
  const double r = body_template.bounding_radius;
  const double reach = 2 * r + gap; // minimum centre distance
  const double ring = region.radius - r;
  if (ring <= 0) throw InputError("insertion.radius", "region narrower than the body");
  if (region.z_max < region.z_min) throw InputError("insertion.z_max", "must be >= z_min");

  // Hash grid of accepted centres with cells of size `reach`.
  auto key = [&](const Vec3& x) {
    const auto ix = static_cast<std::int64_t>(std::floor(x.x() / reach));
    const auto iy = static_cast<std::int64_t>(std::floor(x.y() / reach));
    const auto iz = static_cast<std::int64_t>(std::floor(x.z() / reach));
    return std::array<std::int64_t, 3>{ix, iy, iz};
  };
  auto hash = [](const std::array<std::int64_t, 3>& k) {
    return static_cast<std::size_t>((k[0] * 73856093) ^ (k[1] * 19349663) ^ (k[2] * 83492791));
  };
  std::unordered_map<std::size_t, std::vector<std::size_t>> grid;
  std::vector<Placement> out;
  out.reserve(count);
  while (out.size() < count) {
    bool placed = false;
    for (int attempt = 0; attempt < max_attempts_per_body && !placed; ++attempt) {
      // Uniform in the disc: radius from the square root.
      const double rho = ring * std::sqrt(uniform01(rng)), phi = 2 * pi * uniform01(rng);
      const Vec3 x(region.centre_x + rho * std::cos(phi), region.centre_y + rho * std::sin(phi),
                   uniform(rng, region.z_min, region.z_max));
      const auto k = key(x);
      bool free = true;
      for (std::int64_t dz = -1; dz <= 1 && free; ++dz)
        for (std::int64_t dy = -1; dy <= 1 && free; ++dy)
          for (std::int64_t dx = -1; dx <= 1 && free; ++dx) {
            const auto it = grid.find(hash({k[0] + dx, k[1] + dy, k[2] + dz}));
            if (it == grid.end()) continue;
            for (const std::size_t j : it->second)
              if ((out[j].position - x).squaredNorm() < reach * reach) {
                free = false;
                break;
              }
          }
      if (!free) continue;
      grid[hash(k)].push_back(out.size());
      out.push_back({x, random_orientation(rng)});
      placed = true;
    }
    if (!placed) break;
  }
  return out;
}

} // namespace dem

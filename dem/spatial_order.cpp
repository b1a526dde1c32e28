#include "dem/spatial_order.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>

namespace dem {

std::vector<Index> spatial_order(const std::vector<Vec3>& position, double cell) {
  std::vector<Index> order(position.size());
  std::iota(order.begin(), order.end(), Index{0});
  if (position.empty()) return order;
  Vec3 lo = position[0];
  for (const auto& x : position) lo = lo.cwiseMin(x);
  std::vector<std::uint64_t> key(position.size());
  for (std::size_t i = 0; i < position.size(); ++i) {
    // 21 bits per axis: 2 million cells along each axis is far beyond any bed.
    const Vec3 c = ((position[i] - lo) / cell).array().floor().cwiseMin(2097151.0).cwiseMax(0.0);
    key[i] = (static_cast<std::uint64_t>(c.z()) << 42) | (static_cast<std::uint64_t>(c.y()) << 21) |
             static_cast<std::uint64_t>(c.x());
  }
  std::stable_sort(order.begin(), order.end(), [&](Index a, Index b) { return key[a] < key[b]; });
  return order;
}

std::vector<Index> inverse_permutation(const std::vector<Index>& order) {
  std::vector<Index> inv(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) inv[order[k]] = static_cast<Index>(k);
  return inv;
}

} // namespace dem

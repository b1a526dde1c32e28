#pragma once
// Ordering bodies by where they are, so that contact partners sit close together in memory and
// the force loop reads them from cache instead of main memory. Randomly inserted bodies start
// in random order; without this the cost per contact grows with the number of particles.
#include "dem/particles.hpp"
#include "dem/types.hpp"

#include <vector>

namespace dem {

/// order[k] = the index of the body that goes to place k: bodies sorted by the cell (edge
/// `cell`, m) that holds their centre, cells in z, y, x order, ties kept in index order.
std::vector<Index> spatial_order(const std::vector<Vec3>& position, double cell);

/// Inverse permutation: new_of_old[order[k]] = k.
std::vector<Index> inverse_permutation(const std::vector<Index>& order);

/// Applies order (new[k] = old[order[k]]) to one array.
template <class T> void permute(std::vector<T>& v, const std::vector<Index>& order) {
  std::vector<T> out;
  out.reserve(v.size());
  for (const Index o : order) out.push_back(v[o]);
  v = std::move(out);
}

} // namespace dem

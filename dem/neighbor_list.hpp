#pragma once
// Verlet list of sphere pairs built with linked cells. Pairs are stored row by row (CSR):
// row i holds the partners j > i of sphere i (spheres of one body excluded), sorted by j,
// so that contact history can be carried over a rebuild by merging sorted rows, and the
// transposed index lets each sphere sum its pair forces in a fixed order.
#include "dem/particles.hpp"
#include "dem/types.hpp"

#include <cstdint>
#include <vector>

namespace dem {

class NeighborList {
public:
  /// skin: extra distance (m) beyond contact within which pairs are listed.
  /// Loops over at most parallel_threshold spheres run on one thread.
  void build(const std::vector<Vec3>& position, const std::vector<double>& radius,
             const std::vector<Index>& body, double skin, std::int64_t parallel_threshold);

  /// True once some sphere has moved more than half the skin since the last build, so a
  /// pair not listed could now be in contact.
  bool needs_rebuild(const std::vector<Vec3>& position, std::int64_t parallel_threshold) const;

  std::size_t pair_count() const { return partner.size(); }
  std::size_t sphere_count() const { return row_start.empty() ? 0 : row_start.size() - 1; }
  double skin() const { return skin_; }

  // Row i: pairs [row_start[i], row_start[i + 1]) with partners partner[p] > i.
  std::vector<Index> row_start;
  std::vector<Index> partner;
  // Column j: the pairs col_pair[col_start[j] .. col_start[j + 1]) whose partner is j, in
  // increasing pair order.
  std::vector<Index> col_start;
  std::vector<Index> col_pair;

private:
  std::vector<Vec3> reference_position_;
  double skin_ = 0;
  // Cell scratch kept between builds to avoid reallocation.
  std::vector<Index> cell_of_, cell_start_, cell_items_;
};

/// Maps each pair of `now` to the index of the same pair in `before`, or -1 if new:
/// the basis for carrying contact history over a rebuild.
std::vector<std::int64_t> match_pairs(const NeighborList& before, const NeighborList& now,
                                      std::int64_t parallel_threshold);

} // namespace dem

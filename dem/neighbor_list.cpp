#include "dem/neighbor_list.hpp"

#include "dem/simulation_error.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dem {

namespace {

struct Grid {
  Vec3 origin;
  double cell;
  int nx, ny, nz;
  int index(int ix, int iy, int iz) const { return (iz * ny + iy) * nx + ix; }
  int clampi(double v, int n) const { return std::clamp(static_cast<int>(v), 0, n - 1); }
  void cell_of(const Vec3& x, int& ix, int& iy, int& iz) const {
    ix = clampi((x.x() - origin.x()) / cell, nx);
    iy = clampi((x.y() - origin.y()) / cell, ny);
    iz = clampi((x.z() - origin.z()) / cell, nz);
  }
};

Grid make_grid(const std::vector<Vec3>& position, double cell, std::size_t n) {
  Vec3 lo = position[0], hi = position[0];
  for (const auto& x : position) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  if (!lo.allFinite() || !hi.allFinite())
    throw SimulationError("neighbour search: a sphere position is not finite (the simulation has blown up)");
  // Bound the number of cells by the number of spheres: a stray sphere far away must not
  // make the grid huge; larger cells only cost more distance checks.
  const double max_cells = 2.0 * static_cast<double>(n) + 64;
  const Vec3 extent = (hi - lo).cwiseMax(Vec3::Constant(cell));
  while ((std::floor(extent.x() / cell) + 1) * (std::floor(extent.y() / cell) + 1) *
             (std::floor(extent.z() / cell) + 1) >
         max_cells)
    cell *= 1.26;
  Grid g{lo, cell, 0, 0, 0};
  g.nx = static_cast<int>(extent.x() / cell) + 1;
  g.ny = static_cast<int>(extent.y() / cell) + 1;
  g.nz = static_cast<int>(extent.z() / cell) + 1;
  return g;
}

} // namespace

void NeighborList::build(const std::vector<Vec3>& position, const std::vector<double>& radius,
                         const std::vector<Index>& body, double skin, std::int64_t parallel_threshold) {
  const std::size_t n = position.size();
  skin_ = skin;
  reference_position_ = position;
  row_start.assign(n + 1, 0);
  partner.clear();
  col_start.assign(n + 1, 0);
  col_pair.clear();
  if (n == 0) return;

  const double max_radius = *std::max_element(radius.begin(), radius.end());
  const Grid grid = make_grid(position, 2 * max_radius + skin, n);
  const std::size_t cells = static_cast<std::size_t>(grid.nx) * grid.ny * grid.nz;

  // Counting sort of spheres into cells; within a cell spheres keep increasing index.
  cell_of_.resize(n);
  cell_start_.assign(cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    int ix, iy, iz;
    grid.cell_of(position[i], ix, iy, iz);
    cell_of_[i] = static_cast<Index>(grid.index(ix, iy, iz));
    ++cell_start_[cell_of_[i] + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_items_.resize(n);
  {
    std::vector<Index> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) cell_items_[fill[cell_of_[i]]++] = static_cast<Index>(i);
  }

  // Two passes over the rows (count, then fill) so that rows land in order whatever the
  // number of threads.
  auto visit_row = [&](std::size_t i, auto&& emit) {
    const Vec3& xi = position[i];
    const double ri = radius[i];
    int cx, cy, cz;
    grid.cell_of(xi, cx, cy, cz);
    for (int iz = std::max(cz - 1, 0); iz <= std::min(cz + 1, grid.nz - 1); ++iz)
      for (int iy = std::max(cy - 1, 0); iy <= std::min(cy + 1, grid.ny - 1); ++iy)
        for (int ix = std::max(cx - 1, 0); ix <= std::min(cx + 1, grid.nx - 1); ++ix) {
          const auto c = static_cast<std::size_t>(grid.index(ix, iy, iz));
          for (Index k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
            const Index j = cell_items_[k];
            if (j <= i || body[j] == body[i]) continue;
            const double reach = ri + radius[j] + skin;
            if ((position[j] - xi).squaredNorm() < reach * reach) emit(j);
          }
        }
  };

  const auto ni = static_cast<std::int64_t>(n);
#pragma omp parallel for if (ni > parallel_threshold) schedule(static)
  for (std::int64_t i = 0; i < ni; ++i) {
    Index count = 0;
    visit_row(static_cast<std::size_t>(i), [&](Index) { ++count; });
    row_start[static_cast<std::size_t>(i) + 1] = count;
  }
  for (std::size_t i = 0; i < n; ++i) row_start[i + 1] += row_start[i];
  partner.resize(row_start[n]);
#pragma omp parallel for if (ni > parallel_threshold) schedule(static)
  for (std::int64_t i = 0; i < ni; ++i) {
    Index p = row_start[static_cast<std::size_t>(i)];
    visit_row(static_cast<std::size_t>(i), [&](Index j) { partner[p++] = j; });
    std::sort(partner.begin() + row_start[static_cast<std::size_t>(i)], partner.begin() + p);
  }

  // Transposed index by counting sort: pairs land in increasing order within each column.
  for (const Index j : partner) ++col_start[j + 1];
  for (std::size_t j = 0; j < n; ++j) col_start[j + 1] += col_start[j];
  col_pair.resize(partner.size());
  std::vector<Index> fill(col_start.begin(), col_start.end() - 1);
  for (std::size_t p = 0; p < partner.size(); ++p) col_pair[fill[partner[p]]++] = static_cast<Index>(p);
}

bool NeighborList::needs_rebuild(const std::vector<Vec3>& position, std::int64_t parallel_threshold) const {
  if (position.size() != reference_position_.size()) return true;
  const double limit2 = 0.25 * skin_ * skin_;
  const auto n = static_cast<std::int64_t>(position.size());
  bool moved = false;
#pragma omp parallel for if (n > parallel_threshold) schedule(dynamic, 2048) reduction(|| : moved)
  for (std::int64_t i = 0; i < n; ++i)
    moved = moved || (position[i] - reference_position_[i]).squaredNorm() > limit2;
  return moved;
}

std::vector<std::int64_t> match_pairs(const NeighborList& before, const NeighborList& now,
                                      std::int64_t parallel_threshold) {
  std::vector<std::int64_t> from(now.pair_count(), -1);
  const std::size_t rows = std::min(before.sphere_count(), now.sphere_count());
  const auto nr = static_cast<std::int64_t>(rows);
#pragma omp parallel for if (nr > parallel_threshold) schedule(static)
  for (std::int64_t ii = 0; ii < nr; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    Index a = before.row_start[i];
    const Index a_end = before.row_start[i + 1];
    for (Index b = now.row_start[i]; b < now.row_start[i + 1]; ++b) {
      while (a < a_end && before.partner[a] < now.partner[b]) ++a;
      if (a < a_end && before.partner[a] == now.partner[b]) from[b] = a;
    }
  }
  return from;
}

} // namespace dem

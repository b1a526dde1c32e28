#pragma once
// The kernel benchmark's harness (calidem bench): a dense bed in a cylinder, poured and settled
// (untimed), then compressed by a top platen at 25 mm/s and timed, so that contacts dominate
// the cost.
//   Workload A: spheres, Hertz-Mindlin (the case compared with LIGGGHTS-PUBLIC:
//               scripts/peer_bench.sh).
//   Workload B: paired particles, EEPA with the seed paper's Table 2.
// Its own library so that the command line only parses and prints, and so that profilers and
// other drivers reuse it.
#include "dem/world.hpp"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace calidem::bench {

struct Workload {
  char name;             // 'A' or 'B'
  std::size_t spheres;   // target number of spheres
  double surface_energy; // J/m^2 (B only)
  // A: the spheres' starting centres ("x y z" in m per line, at rest), e.g. the lattice another
  // code starts from (scripts/peer/gen_lattice.py), instead of the random pour. Empty: the pour.
  std::string positions;
};

/// The bed: its World, the mould radius (m) and the top platen's wall index once added.
struct Bed {
  dem::World world;
  double mould_radius;
  std::size_t platen = 0;
};

/// The settled bed: read from `path` when it holds this workload's bed, else poured, settled
/// (progress on stdout) and, with a path, saved there, so that repeated benchmarks and profiles
/// skip the pour. InputError if the file holds another workload's bed.
Bed settled_bed(const Workload& w, const std::string& path);

/// What the harness measures of a bed before timing it (scripts/peer_bench.sh compares it with
/// the other code's bed).
struct BedShape {
  std::size_t spheres;
  double contacts_per_sphere; // sphere-sphere contacts x 2 / spheres
  double highest_centre;      // m
  double top;                 // m, top of the highest sphere
};
BedShape bed_shape(const dem::World& world);

/// Sets the benchmark's time step (Table 2's) and skin (a fraction of the smallest radius; the
/// kernel's default if none), and adds the top platen at the bed top moving down at 25 mm/s.
void prepare_compression(Bed& bed, std::optional<double> skin_fraction);

struct TimedRun {
  double wall_s;
  double contacts_per_sphere;
  double platen_stress;      // Pa
  double resident_mb;        // resident memory at the end of the run
  std::uint64_t list_builds; // neighbour-list builds during the run
};

/// Compresses the bed for `steps` steps and times it: a copy of it, or (moved in) the bed
/// itself, so that the peak memory of a single run is that of one bed.
TimedRun timed_compression(Bed bed, std::uint64_t steps);

/// The time step of the timed compression (s): Table 2's.
double compression_time_step();

/// Peak resident memory of the process so far (MB).
double peak_memory_mb();

} // namespace calidem::bench

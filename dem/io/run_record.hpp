#pragma once
// RunRecord: one HDF5 file per simulation run, so a user can see what a simulation did (plots of
// energy and wall loads over time; particle snapshots to view in ParaView through write_xdmf).
//
// File layout (SI units; every numeric dataset has a string attribute "unit", "1" when
// dimensionless; rows are samples or bodies/spheres, columns x, y, z where there are three):
//
//   /config                          group
//       attributes: calidem_version (string), created (ISO 8601 UTC, e.g. 2024-05-01T12:00:00Z),
//                   sample_interval (s), snapshot_interval (s, 0: none)
//     json                           scalar string: the run's configuration as given by the caller
//   /timeseries                      one row per sample (see sample())
//     time                   (n)     s
//     step                   (n)     1, int64: World::step_count()
//     kinetic_energy         (n)     J, translational + rotational
//     coordination_number    (n)     1, sphere-sphere contacts per body (each counted twice)
//     sphere_contacts        (n)     1, int64
//     wall_contacts          (n)     1, int64, all walls
//     walls/<name>                   one group per wall, in the World's wall order
//         attributes: name (the Wall::name as given), index (position in World::walls()),
//                     kind ("plane" | "cylinder"); plane: normal (3, unit vector);
//                     cylinder: radius (m), height (m, z_max - z_min), band_z_min, band_z_max (m,
//                     its WallSensor)
//       position             (n, 3)  m, the plane's point, or the cylinder's (centre_x, centre_y, z_min)
//       force                (n, 3)  N, exerted by the particles on the wall
//       contacts             (n)     1, int64
//       band_pressure        (n)     Pa, cylinders only: Wall::sensed_pressure()
//   /snapshots/<000000, 000001...>   written by snapshot() (and by sample() if snapshot_interval > 0)
//       attributes: time (s), step (World::step_count(), as a double)
//     Rows are in the bodies' insertion order (Bodies::id), whatever order the kernel keeps them
//     in memory: body row i is the same body in every snapshot; its spheres follow in order.
//     body_position          (N, 3)  m, centre of mass
//     body_orientation       (N, 4)  1, unit quaternion w, x, y, z (body frame -> world frame)
//     body_velocity          (N, 3)  m/s
//     body_angular_velocity  (N, 3)  rad/s, world frame
//     body_template          (N)     1, int32: index of the BodyTemplate
//     body_id                (N)     1, int32: Bodies::id (equal to the row while no body is removed)
//     sphere_position        (M, 3)  m
//     sphere_radius          (M)     m
//     sphere_body            (M)     1, int32: row of the owning body in this snapshot
//     sphere_speed           (M)     m/s, magnitude of the sphere centre velocity (for colouring)
//
// Wall group names are Wall::name with '/' replaced by '_' (HDF5's path separator); an empty,
// "." or ".." name becomes "wall_<index>", a repeated one "<name>_<index>". The Wall::name itself
// is kept in the "name" attribute. Walls may not be added or removed after the first sample.
//
// Safe writing: time-series rows are buffered in memory and handed to HDF5 only by flush(),
// which ends with H5Fflush; a snapshot is written and flushed at once. So the file on disk only
// changes in short bursts (milliseconds) that end complete, and a run that is killed leaves a
// readable file holding everything up to the last flush. flush() runs after every snapshot,
// whenever a sample finds `flush_interval` seconds of wall time passed or `chunk_rows` rows
// pending, and on close. (H5Fflush hands the data to the operating system: it survives the
// process, not necessarily a power cut.) While the run is open HDF5 locks the file; to look at
// it meanwhile, copy it, or set HDF5_USE_FILE_LOCKING=FALSE for the reader (it then sees the
// state of the last flush).
//
// One thread only: the HDF5 library is the serial build.
#include "dem/world.hpp"

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

namespace dem::io {

struct RunRecordOptions {
  double sample_interval = 1e-3; // s simulated between time-series rows; 0: every sample() call
  double snapshot_interval = 0;  // s simulated between snapshots taken by sample(); 0: none
  double flush_interval = 5;     // s of wall time between flushes at most (checked at samples)
  std::size_t chunk_rows = 1024; // rows per HDF5 chunk; flushed at the latest when this many are pending
  bool overwrite = true;         // replace an existing file, else refuse
  std::string calidem_version;   // empty: the version this library was built as
};

class RunRecord {
public:
  /// Creates the file and writes /config. Throws Hdf5Error if the file cannot be created and
  /// InputError for bad options.
  RunRecord(const std::string& path, std::string_view config_json, RunRecordOptions options = {});
  RunRecord(RunRecord&&) noexcept;
  RunRecord& operator=(RunRecord&&) noexcept;
  RunRecord(const RunRecord&) = delete;
  RunRecord& operator=(const RunRecord&) = delete;
  /// Closes the file; an error there is printed to stderr (call close() to have it thrown).
  ~RunRecord();

  /// Call every step or every few steps. Records a time-series row when the World's time has
  /// reached the next multiple of sample_interval (within half a time step, so roundoff in the
  /// accumulated time does not skip a sample), and a snapshot likewise for snapshot_interval.
  /// The first call always records. A step is never recorded twice. Between samples this costs
  /// two comparisons. Returns whether a row was recorded.
  bool sample(const World& world);
  /// Records a time-series row now, whatever the interval (unless this step is recorded already).
  void record_row(const World& world);
  /// Writes a snapshot of all bodies and spheres and flushes. Returns its index; at a step that
  /// has a snapshot already, returns that one's index and writes nothing.
  std::size_t snapshot(const World& world);
  /// Writes pending rows and HDF5's buffers to disk.
  void flush();
  /// Flushes and closes the file; later calls of other members throw.
  void close();

  const std::string& path() const;
  std::size_t rows() const;      // time-series rows recorded (written or pending)
  std::size_t snapshots() const; // snapshots written

private:
  struct Impl;
  Impl& impl() const; // the open record; throws when closed or moved from
  std::unique_ptr<Impl> impl_;
};

} // namespace dem::io

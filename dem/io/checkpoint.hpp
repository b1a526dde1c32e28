#pragma once
// Checkpoints: the complete state of a World in one HDF5 file, so that a run can be stopped and
// continued with bitwise the same result as if it had never stopped (for any thread count).
//
// File layout (SI units; every (n, 3) dataset has columns x, y, z):
//   /  attributes: format = "calidem-checkpoint", format_version = 1, calidem_version,
//                  time (s), ready (1: forces consistent with the state)
//     run_config                      scalar string: the caller's run configuration (JSON)
//     rng_state                       scalar string: the caller's generator (operator<< text)
//     clock/step, clock/list_builds   (1) int64
//   /settings       attributes: every double WorldSettings field (gravity, domain_min/max: 3-arrays);
//                   datasets parallel_threshold, reorder_interval (1) int64
//   /templates      attribute count; <000000...>: sphere_offset (k, 3), sphere_radius (k);
//                   attributes mass, principal_inertia (3), bounding_radius
//   /bodies         body_state_columns (dem/particles.hpp), in memory order: id, template_id (N)
//                   int64; position, velocity, angular_momentum, angular_velocity, force, torque
//                   (N, 3); orientation (N, 4) w, x, y, z
//   /spheres        sphere_state_columns: position, velocity, omega, force, torque (M, 3); the
//                   rest follows from the bodies' templates
//   /walls          attribute count; <000000...>: attributes name, kind ("plane" | "cylinder"),
//                   the shape's fields, velocity (3), friction_sliding, friction_rolling, active,
//                   band_z_min, band_z_max (the sensor), load_force (3), load_contacts,
//                   load_band_radial_force (the load's sensed_normal_force)
//   /contacts       attributes value_names (comma-separated, e.g. "normal.max_overlap,..."),
//                   sphere_contacts, wall_contacts, max_relative_overlap (the last ContactStats);
//                   pairs (P, 2) int64 sphere indices i < j; pair_values (P, V);
//                   wall_contacts (Q, 2) int64 wall, sphere; wall_values (Q, V)
//
// The contact law's parameters are not stored: they belong to the run configuration, and the
// caller passes the law to load_checkpoint. The history's value names are stored, and a file
// whose names differ from the law's is refused.
//
// Safe writing: the file is built in memory and written with write_file_atomically
// (durable_file.hpp), so a run killed at any moment, or a full disk, leaves the previous
// checkpoint intact and no temporary file.
//
// One thread only: the HDF5 library is the serial build.
#include "dem/world.hpp"

#include <string>
#include <string_view>

namespace dem::io {

inline constexpr std::string_view checkpoint_format = "calidem-checkpoint";
inline constexpr int checkpoint_format_version = 1;

/// Writes the complete state of `w`. run_config_json and rng_state are stored verbatim for the
/// caller (rng_state: a std::mt19937_64 written with operator<<). Throws IoError (full disk, I/O
/// error) naming the file.
void save_checkpoint(const World& w, const std::string& path, std::string_view run_config_json = "",
                     std::string_view rng_state = "");

struct Restored {
  World world;
  std::string run_config_json;
  std::string rng_state;
};

/// Reads a checkpoint written by save_checkpoint; `model` must be the run's contact model.
/// A file that cannot be read (missing, a folder, an I/O error) is an IoError; a non-HDF5 or
/// truncated file an Hdf5Error; another format or version, an inconsistent file or a history of
/// another contact law an InputError; all name the file.
Restored load_checkpoint(const std::string& path, ContactModel model);

} // namespace dem::io

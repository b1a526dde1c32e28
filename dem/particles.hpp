#pragma once
// Rigid bodies and their element spheres, one array per quantity (structure of arrays), so
// that each kernel touches only the data it needs. Body b owns spheres
// [first_sphere[b], first_sphere[b + 1]); spheres of one body are contiguous.
#include "dem/types.hpp"

#include <cstdint>
#include <vector>

namespace dem {

using Index = std::uint32_t;

enum class RotationKind : std::uint8_t {
  general,        // three different moments, or spheres off the symmetry axis
  centred_sphere, // one sphere at the centre of mass, equal moments
  axial_x,        // axisymmetric about body axis x (or y, z), every sphere on that axis
  axial_y,
  axial_z,
};

struct Bodies {
  // State (what a checkpoint must hold).
  std::vector<Vec3> position;         // m, centre of mass
  std::vector<Quat> orientation;      // body frame -> world frame
  std::vector<Vec3> velocity;         // m/s
  std::vector<Vec3> angular_momentum; // kg m^2/s, world frame
  // Properties.
  std::vector<double> mass;            // kg
  std::vector<Vec3> principal_inertia; // kg m^2, body frame
  // Their inverses, so that the step multiplies instead of dividing (set with them).
  std::vector<double> inverse_mass;  // 1/kg
  std::vector<Vec3> inverse_inertia; // 1/(kg m^2), per principal axis
  std::vector<Index> id;             // insertion order: stable when bodies are reordered in memory
  std::vector<Index> template_id;    // which BodyTemplate it was made from
  std::vector<Index> first_sphere;   // size() + 1 entries
  // How the step moves the body's frame (fast paths, same result to roundoff): a single sphere at
  // the centre of mass needs no frame at all (omega = L / I); an axisymmetric body whose spheres
  // lie on its symmetry axis (paired particles) needs only that axis, one column of the rotation.
  std::vector<RotationKind> rotation_kind;
  // Derived each step.
  std::vector<Vec3> angular_velocity; // rad/s, world frame
  std::vector<Vec3> force;            // N
  std::vector<Vec3> torque;           // N m, about the centre of mass

  std::size_t size() const { return position.size(); }
};

struct Spheres {
  std::vector<Index> body;       // owning body
  std::vector<Vec3> offset;      // m, in the body frame
  std::vector<double> radius;    // m
  std::vector<double> body_mass; // kg, copied from the body: the pair kernel needs it next to the radius
  // Derived from the body state after each drift.
  std::vector<Vec3> position; // m, world
  std::vector<Vec3> velocity; // m/s, of the sphere centre
  std::vector<Vec3> omega;    // rad/s, the body's angular velocity
  // Accumulated by the force kernels.
  std::vector<Vec3> force;  // N
  std::vector<Vec3> torque; // N m, about the sphere centre

  std::size_t size() const { return radius.size(); }
};

} // namespace dem

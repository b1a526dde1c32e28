#pragma once
// Rigid bodies and their element spheres, one array per quantity (structure of arrays), so
// that each kernel touches only the data it needs. Body b owns spheres
// [first_sphere[b], first_sphere[b + 1]); spheres of one body are contiguous.
#include "dem/types.hpp"

#include <cstdint>
#include <string_view>
#include <tuple>
#include <type_traits>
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
  // Each array below (all but first_sphere) is listed once more, in body_state_columns or
  // body_template_columns: adding a body, re-sorting, restoring and checkpoints go by those lists.
  // State.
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
  // Listed once more in sphere_state_columns or sphere_template_columns (see Bodies).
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

/// One array of Bodies or Spheres (one entry per body or sphere) and its name, which is also its
/// checkpoint dataset's name.
template <class Owner, class T> struct Column {
  std::string_view name;
  std::vector<T> Owner::*array;
};

// The arrays in two lists: the state, which a checkpoint holds (in this order), and what follows
// from the body's template (BodyTemplate), which a restore makes again as add_body does. An array
// in neither list would be left out of adding, re-sorting and restoring: the static_asserts at the
// end check that each is listed, once.
inline constexpr std::tuple body_state_columns{
    Column<Bodies, Index>{"id", &Bodies::id},
    Column<Bodies, Index>{"template_id", &Bodies::template_id},
    Column<Bodies, Vec3>{"position", &Bodies::position},
    Column<Bodies, Quat>{"orientation", &Bodies::orientation},
    Column<Bodies, Vec3>{"velocity", &Bodies::velocity},
    Column<Bodies, Vec3>{"angular_momentum", &Bodies::angular_momentum},
    Column<Bodies, Vec3>{"angular_velocity", &Bodies::angular_velocity},
    Column<Bodies, Vec3>{"force", &Bodies::force},
    Column<Bodies, Vec3>{"torque", &Bodies::torque},
};
inline constexpr std::tuple body_template_columns{
    Column<Bodies, double>{"mass", &Bodies::mass},
    Column<Bodies, Vec3>{"principal_inertia", &Bodies::principal_inertia},
    Column<Bodies, double>{"inverse_mass", &Bodies::inverse_mass},
    Column<Bodies, Vec3>{"inverse_inertia", &Bodies::inverse_inertia},
    Column<Bodies, RotationKind>{"rotation_kind", &Bodies::rotation_kind},
};
inline constexpr std::tuple sphere_state_columns{
    Column<Spheres, Vec3>{"position", &Spheres::position},
    Column<Spheres, Vec3>{"velocity", &Spheres::velocity},
    Column<Spheres, Vec3>{"omega", &Spheres::omega},
    Column<Spheres, Vec3>{"force", &Spheres::force},
    Column<Spheres, Vec3>{"torque", &Spheres::torque},
};
inline constexpr std::tuple sphere_template_columns{
    Column<Spheres, Index>{"body", &Spheres::body},
    Column<Spheres, Vec3>{"offset", &Spheres::offset},
    Column<Spheres, double>{"radius", &Spheres::radius},
    Column<Spheres, double>{"body_mass", &Spheres::body_mass},
};

/// Calls f(column) for each column of the lists, in order.
template <class F, class... Lists> constexpr void for_each_column(F&& f, const Lists&... lists) {
  (std::apply([&](const auto&... c) { (f(c), ...); }, lists), ...);
}

/// Resizes every array of the lists to n entries; new entries are zero (orientations: identity).
template <class Owner, class... Lists>
void resize_columns(Owner& owner, std::size_t n, const Lists&... lists) {
  for_each_column(
      [&](const auto& c) {
        auto& v = owner.*c.array;
        using T = typename std::decay_t<decltype(v)>::value_type;
        if constexpr (std::is_same_v<T, Quat>)
          v.resize(n, Quat::Identity());
        else if constexpr (std::is_same_v<T, Vec3>)
          v.resize(n, Vec3::Zero());
        else
          v.resize(n, T{});
      },
      lists...);
}

namespace detail {
template <class... Lists> constexpr std::size_t column_count(const Lists&...) {
  return (std::tuple_size_v<Lists> + ...);
}
/// No array is listed twice.
template <class... Lists> constexpr bool listed_once(const Lists&... lists) {
  bool once = true;
  for_each_column(
      [&](const auto& a) {
        int seen = 0;
        for_each_column(
            [&](const auto& b) {
              if constexpr (std::is_same_v<decltype(a), decltype(b)>) seen += a.array == b.array ? 1 : 0;
            },
            lists...);
        once = once && seen == 1;
      },
      lists...);
  return once;
}
} // namespace detail

// Bodies and Spheres hold nothing but arrays of one size: the count of their arrays is the count
// of their members.
static_assert(sizeof(Bodies) == (detail::column_count(body_state_columns, body_template_columns) + 1) *
                                    sizeof(std::vector<Index>),
              "an array of Bodies (but first_sphere) is missing from its column lists");
static_assert(sizeof(Spheres) == detail::column_count(sphere_state_columns, sphere_template_columns) *
                                     sizeof(std::vector<Index>),
              "an array of Spheres is missing from its column lists");
static_assert(detail::listed_once(body_state_columns, body_template_columns));
static_assert(detail::listed_once(sphere_state_columns, sphere_template_columns));

} // namespace dem

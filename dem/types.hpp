#pragma once
// Vector types of the kernel. SI units throughout: m, kg, s, N, Pa, J.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace dem {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

inline constexpr double pi = 3.14159265358979323846;

} // namespace dem

// Marks the per-contact functions that must be inlined into the force loop: left to itself, GCC
// keeps them out of line, and each contact then passes its geometry and returns its force and
// history through memory (callgrind: ~1/3 of the loop's instructions).
#if defined(__GNUC__)
#define DEM_ALWAYS_INLINE [[gnu::always_inline]] inline
#else
#define DEM_ALWAYS_INLINE inline
#endif

namespace dem {} // namespace dem

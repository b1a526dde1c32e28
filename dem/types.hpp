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

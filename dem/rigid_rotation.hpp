#pragma once
// Torque-free rotation of a rigid body with a diagonal principal inertia, the drift of the
// velocity-Verlet step for orientations:
//   L += tau dt/2;  x += v dt;  q = rotate_free(q, L, I, dt);  forces;  L += tau dt/2.
// The state is the world angular momentum L, not omega: the free flow keeps L fixed, so the
// kicks stay exact and the whole step is symplectic and time-reversible (Dullweber, Leimkuhler
// & McLachlan 1997, J. Chem. Phys. 107, 5840; the NO_SQUISH scheme of LAMMPS fix rigid).
// q maps body (principal) coordinates to world coordinates and must be a unit quaternion
// (as returned by rotate_free). Moments in kg m^2, L in kg m^2/s, dt in s.
#include "dem/types.hpp"

#include <algorithm>
#include <cmath>

namespace dem {

namespace rigid_detail {

// Moments closer than this (relative) take the exact sphere / axisymmetric paths; the error of
// treating them as equal, ~1e-12 of the rotation per step, is far below the splitting error.
inline constexpr double equal_moment_tolerance = 1e-12;

inline bool equal_moments(double a, double b) {
  return std::abs(a - b) <= equal_moment_tolerance * std::max(a, b);
}

// sin and cos of x. Per-step rotation angles are small (|omega| dt << 1), where truncated Taylor
// series are exact to roundoff (first omitted terms x^11/11! and x^12/12! below 3e-19 for
// |x| < 0.1) and cheaper than the library calls.
DEM_ALWAYS_INLINE void sin_cos(double x, double& s, double& c) {
  if (std::abs(x) < 0.1) {
    const double x2 = x * x;
    s = x + x * x2 * (-1.0 / 6 + x2 * (1.0 / 120 + x2 * (-1.0 / 5040 + x2 * (1.0 / 362880))));
    c = 1 + x2 * (-0.5 + x2 * (1.0 / 24 + x2 * (-1.0 / 720 + x2 * (1.0 / 40320 + x2 * (-1.0 / 3628800)))));
  } else {
    s = std::sin(x);
    c = std::cos(x);
  }
}

// Unit quaternion of the rotation vector phi (angle |phi| about phi / |phi|).
DEM_ALWAYS_INLINE Quat rotation_quat(const Vec3& phi) {
  const double half = 0.5 * phi.norm();
  double s, c;
  sin_cos(half, s, c);
  // sin(half)/half by the series of sin_cos when small: no division by zero at phi = 0.
  const double x2 = half * half;
  const double sinc = half < 0.1
                          ? 1 + x2 * (-1.0 / 6 + x2 * (1.0 / 120 + x2 * (-1.0 / 5040 + x2 * (1.0 / 362880))))
                          : s / half;
  const Vec3 v = (0.5 * sinc) * phi;
  return Quat(c, v.x(), v.y(), v.z());
}

// Exact flow of H_k = pi_k^2 / (2 I_k) over a time h, given h_over_i = h / I_k: the body turns
// about its axis k by phi = pi_k h / I_k, so q <- q * rot_k(phi) and pi = R^T L turns by -phi;
// R(q) pi is unchanged. The axis is a template argument so that both products reduce to their
// few nonzero terms.
template <int k> void principal_substep(Quat& q, Vec3& body_l, double h_over_i) {
  constexpr int i = (k + 1) % 3, j = (k + 2) % 3;
  double s, c;
  sin_cos(0.5 * body_l[k] * h_over_i, s, c);
  const double cphi = c * c - s * s, sphi = 2 * s * c; // cos, sin of phi from the half angle
  const double li = body_l[i], lj = body_l[j];
  body_l[i] = cphi * li + sphi * lj;
  body_l[j] = cphi * lj - sphi * li;
  // q * (c, s e_k), using e_k x v components: (v x e_k)_i = v_j, (v x e_k)_j = -v_i.
  const double w = q.w(), vi = q.vec()[i], vj = q.vec()[j], vk = q.vec()[k];
  q.w() = c * w - s * vk;
  q.vec()[k] = c * vk + s * w;
  q.vec()[i] = c * vi + s * vj;
  q.vec()[j] = c * vj - s * vi;
}

// Brings a quaternion that is unit up to roundoff (a product of unit quaternions) back to unit
// length: one Newton step for 1/sqrt(n) about n = 1, exact to O((n - 1)^2) ~ 1e-32, with no
// square root or division (those dominated the cost of the whole rotation update).
inline Quat renormalized(const Quat& q) {
  Quat r = q;
  r.coeffs() *= 0.5 * (3.0 - q.squaredNorm());
  return r;
}

} // namespace rigid_detail

/// The symmetric splitting x dt/2, y dt/2, z dt, y dt/2, x dt/2 of the free rigid body
/// (second order, time-reversible, exactly conserves L and |pi|). rotate_free uses it for
/// bodies with three different moments; exposed for tests.
inline Quat rotate_free_splitting(const Quat& q, const Vec3& L_world, const Vec3& principal_inertia,
                                  double dt) {
  using rigid_detail::principal_substep;
  const double hx = 0.5 * dt / principal_inertia.x(), hy = 0.5 * dt / principal_inertia.y();
  Quat r = q;
  Vec3 body_l = q.conjugate() * L_world;
  principal_substep<0>(r, body_l, hx);
  principal_substep<1>(r, body_l, hy);
  principal_substep<2>(r, body_l, dt / principal_inertia.z());
  principal_substep<1>(r, body_l, hy);
  principal_substep<0>(r, body_l, hx);
  return rigid_detail::renormalized(r);
}

/// Body axis k in world coordinates: column k of the rotation matrix of the unit quaternion q
/// (9 multiplications instead of a full vector rotation).
DEM_ALWAYS_INLINE Vec3 body_axis(const Quat& q, int k) {
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  switch (k) {
  case 0:
    return {1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)};
  case 1:
    return {2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)};
  default:
    return {2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)};
  }
}

/// Exact torque-free step of an axisymmetric body: inverse moment inv_s = 1/I_s about body axis
/// s, inv_t = 1/I_t across it (inverses, precomputed once per body: the step then divides by
/// nothing). H = |pi|^2 / (2 I_t) + pi_s^2 (1/I_s - 1/I_t) / 2. The two terms commute (|pi|^2 is
/// a Casimir), so the exact flow is a world rotation about L by |L| dt / I_t composed with a body
/// rotation about s by pi_s (1/I_s - 1/I_t) dt (pi_s = L . axis_s is constant under both).
DEM_ALWAYS_INLINE Quat rotate_axisymmetric(const Quat& q, const Vec3& L_world, int s, double inv_s,
                                           double inv_t, double dt) {
  const double spin = body_axis(q, s).dot(L_world) * (inv_s - inv_t) * dt;
  double sn, cs;
  rigid_detail::sin_cos(0.5 * spin, sn, cs);
  Quat body(cs, 0, 0, 0);
  body.vec()[s] = sn;
  return rigid_detail::renormalized(rigid_detail::rotation_quat(L_world * (dt * inv_t)) * q * body);
}

/// omega = R I^-1 R^T L for an axisymmetric body whose symmetry axis is `axis` (world, unit):
/// I^-1 = 1/I_t + (1/I_s - 1/I_t) axis axis^T, no frame rotations needed. inv_s = 1/I_s,
/// inv_t = 1/I_t.
DEM_ALWAYS_INLINE Vec3 axisymmetric_angular_velocity(const Vec3& axis, const Vec3& L_world, double inv_s,
                                                     double inv_t) {
  return L_world * inv_t + ((inv_s - inv_t) * axis.dot(L_world)) * axis;
}

/// Advances orientation q (body->world) over dt with the world angular momentum L held fixed
/// (torque-free); returns the new unit quaternion. principal_inertia in kg m^2.
/// Spheres and axisymmetric bodies (two equal moments, e.g. paired spheres) are advanced by the
/// exact free flow; bodies with three different moments by rotate_free_splitting.
inline Quat rotate_free(const Quat& q, const Vec3& L_world, const Vec3& principal_inertia, double dt) {
  using rigid_detail::equal_moments;
  using rigid_detail::rotation_quat;
  const Vec3& m = principal_inertia;
  const double lo = m.minCoeff(), hi = m.maxCoeff();
  if (hi - lo <= rigid_detail::equal_moment_tolerance * hi) {
    // Sphere: omega = L / I is constant in the world frame.
    return rigid_detail::renormalized(rotation_quat(L_world * (3.0 * dt / m.sum())) * q);
  }
  const bool eq12 = equal_moments(m.y(), m.z()), eq02 = equal_moments(m.x(), m.z());
  if (eq12 || eq02 || equal_moments(m.x(), m.y())) {
    const int s = eq12 ? 0 : (eq02 ? 1 : 2);
    return rotate_axisymmetric(q, L_world, s, 1 / m[s], 2 / (m.sum() - m[s]), dt);
  }
  return rotate_free_splitting(q, L_world, principal_inertia, dt);
}

/// World-frame angular velocity from the world angular momentum: omega = R I^-1 R^T L.
inline Vec3 angular_velocity(const Quat& q, const Vec3& L_world, const Vec3& principal_inertia) {
  return q * (q.conjugate() * L_world).cwiseQuotient(principal_inertia);
}

/// Rotational kinetic energy 0.5 L . omega, in J.
inline double rotational_energy(const Quat& q, const Vec3& L_world, const Vec3& principal_inertia) {
  const Vec3 body_l = q.conjugate() * L_world;
  return 0.5 * (body_l.array().square() / principal_inertia.array()).sum();
}

} // namespace dem

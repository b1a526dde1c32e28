// Free rigid-body rotation against the analytic solutions: steady spin about a principal axis,
// the torque-free symmetric top (Landau & Lifshitz, Mechanics, sec. 33), and the invariants and
// second-order convergence of the splitting for an asymmetric body.
#include "dem/rigid_rotation.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <vector>

using dem::Quat;
using dem::Vec3;

namespace {

Quat axis_angle(double angle, const Vec3& axis) {
  return Quat(Eigen::AngleAxisd(angle, axis.normalized()));
}

// Rotation angle between two orientations (sign of the quaternion irrelevant).
double angle_between(const Quat& a, const Quat& b) {
  const Quat d = a.conjugate() * b;
  return 2 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

// Advances n steps of dt with the free-rotation function f; returns the final orientation.
template <class F> Quat integrate(F f, Quat q, const Vec3& L, const Vec3& I, double dt, int n) {
  for (int k = 0; k < n; ++k) q = f(q, L, I, dt);
  return q;
}

Quat free_step(const Quat& q, const Vec3& L, const Vec3& I, double dt) {
  return dem::rotate_free(q, L, I, dt);
}
Quat split_step(const Quat& q, const Vec3& L, const Vec3& I, double dt) {
  return dem::rotate_free_splitting(q, L, I, dt);
}

// Torque-free symmetric top (I1 = I2, symmetry axis body z), L along world z, symmetry axis tilted
// by theta about world x at t = 0. Euler angles (z-x-z): theta constant, precession
// phi' = |L| / I1, spin psi' = |L| cos(theta) (1/I3 - 1/I1) (Landau & Lifshitz sec. 33).
Quat symmetric_top(double L, double theta, double I1, double I3, double t) {
  const double phi = L / I1 * t, psi = L * std::cos(theta) * (1 / I3 - 1 / I1) * t;
  return axis_angle(phi, Vec3::UnitZ()) * axis_angle(theta, Vec3::UnitX()) * axis_angle(psi, Vec3::UnitZ());
}

} // namespace

TEST_CASE("rigid rotation: steady spin about a principal axis turns by exactly omega t") {
  const Quat q0 = axis_angle(0.7, Vec3(1, 2, -1));
  for (const Vec3& I : {Vec3(1, 2, 3), Vec3(2, 2, 2), Vec3(1, 3, 3), Vec3(2, 2, 0.5)}) {
    for (int k = 0; k < 3; ++k) {
      CAPTURE(I.transpose());
      CAPTURE(k);
      const double omega = 1.3;
      const Vec3 axis = q0 * Vec3::Unit(k); // world direction of body axis k
      const Vec3 L = I[k] * omega * axis;
      const double dt = 0.01;
      const int n = 1000;
      Quat q = q0;
      for (int s = 0; s < n; ++s) {
        q = dem::rotate_free(q, L, I, dt);
        if (s % 100 == 0) CHECK((dem::angular_velocity(q, L, I) - omega * axis).norm() < 1e-12);
      }
      const Quat exact = axis_angle(omega * n * dt, axis) * q0;
      CHECK(angle_between(q, exact) < 1e-11);
    }
  }
}

TEST_CASE("rigid rotation: sphere rotates about the constant omega = L / I, exactly") {
  const Vec3 I = Vec3::Constant(0.4), L(0.3, -0.2, 0.5);
  const Quat q0 = axis_angle(1.1, Vec3(0, 1, 1));
  const double dt = 0.05;
  const int n = 2000;
  const Quat q = integrate(free_step, q0, L, I, dt, n);
  const Quat exact = axis_angle(L.norm() / 0.4 * n * dt, L) * q0;
  CHECK(angle_between(q, exact) < 1e-11);
  CHECK((dem::angular_velocity(q, L, I) - L / 0.4).norm() < 1e-14);
  CHECK(dem::rotational_energy(q, L, I) == doctest::Approx(L.squaredNorm() / 0.8).epsilon(1e-14));
}

TEST_CASE("rigid rotation: axisymmetric body follows the torque-free symmetric top") {
  const double I1 = 1.0, I3 = 1.8, Lm = 2.0, theta = 0.6;
  const Vec3 I(I1, I1, I3), L(0, 0, Lm);
  const Quat q0 = axis_angle(theta, Vec3::UnitX());
  const double dt = 0.01;
  const int n = 5000;
  const double omega3 = Lm * std::cos(theta) / I3;                  // body z component of omega, constant
  const double Omega = (I3 - I1) / I1 * omega3;                     // body-frame precession of omega
  const Vec3 w0 = q0.conjugate() * dem::angular_velocity(q0, L, I); // body-frame omega at t = 0
  const Vec3 w0_world = dem::angular_velocity(q0, L, I);

  Quat q = q0;
  for (int s = 1; s <= n; ++s) {
    q = dem::rotate_free(q, L, I, dt);
    if (s % 500) continue;
    const double t = s * dt;
    CAPTURE(t);
    // The exact free flow: orientation to roundoff.
    CHECK(angle_between(q, symmetric_top(Lm, theta, I1, I3, t)) < 1e-11);
    // Body-frame omega turns about the symmetry axis at Omega = (I3 - I1)/I1 omega3.
    const Vec3 w = q.conjugate() * dem::angular_velocity(q, L, I);
    const Vec3 w_exact = axis_angle(Omega * t, Vec3::UnitZ()) * w0;
    CHECK((w - w_exact).norm() < 1e-11);
    // World omega and the symmetry axis precess about L at |L| / I1.
    const Quat precession = axis_angle(Lm / I1 * t, L);
    CHECK((dem::angular_velocity(q, L, I) - precession * w0_world).norm() < 1e-11);
    CHECK((q * Vec3::UnitZ() - precession * (q0 * Vec3::UnitZ())).norm() < 1e-11);
  }
}

TEST_CASE("rigid rotation: prolate body with its symmetry axis along body x (paired sphere)") {
  // Ascending moments put the symmetry axis of a paired sphere on x: I = (Is, It, It).
  const double Is = 0.35, It = 1.0;
  const Vec3 I(Is, It, It), L = Vec3(0.4, -0.9, 1.3);
  const Quat q0 = axis_angle(0.9, Vec3(2, 1, 0));
  const Vec3 w0 = q0.conjugate() * dem::angular_velocity(q0, L, I);
  const double Omega = (Is - It) / It * w0.x();
  const double dt = 0.02;
  const int n = 3000;
  const Quat q = integrate(free_step, q0, L, I, dt, n);
  const double t = n * dt;
  const Vec3 w = q.conjugate() * dem::angular_velocity(q, L, I);
  CHECK((w - axis_angle(Omega * t, Vec3::UnitX()) * w0).norm() < 1e-11);
  const Quat precession = axis_angle(L.norm() / It * t, L);
  CHECK((q * Vec3::UnitX() - precession * (q0 * Vec3::UnitX())).norm() < 1e-11);
}

TEST_CASE("rigid rotation: the splitting is second order against the symmetric top") {
  const double I1 = 1.0, I3 = 1.8, Lm = 2.0, theta = 0.6, T = 4.0;
  const Vec3 I(I1, I1, I3), L(0, 0, Lm);
  const Quat q0 = axis_angle(theta, Vec3::UnitX());
  const Quat exact = symmetric_top(Lm, theta, I1, I3, T);
  double err[3];
  for (int k = 0; k < 3; ++k) {
    const int n = 100 << k;
    err[k] = angle_between(integrate(split_step, q0, L, I, T / n, n), exact);
  }
  INFO("splitting orientation errors at dt, dt/2, dt/4: " << err[0] << ", " << err[1] << ", " << err[2]);
  CHECK(err[0] < 1e-2);
  CHECK(err[0] / err[1] == doctest::Approx(4).epsilon(0.05));
  CHECK(err[1] / err[2] == doctest::Approx(4).epsilon(0.05));
}

TEST_CASE("rigid rotation: asymmetric body conserves energy without drift, second order") {
  const Vec3 I(1, 2, 3);
  const Quat q0 = axis_angle(0.4, Vec3(1, 1, 0));
  const Vec3 L = q0 * Vec3(1.0, 0.3, 0.5); // not along a principal axis; tumbles about axis 1
  const double E0 = dem::rotational_energy(q0, L, I);
  const double dt = 0.05; // |omega| dt ~ 0.05
  const int n = 100000, window = 1000;
  Quat q = q0;
  double first = 0, last = 0, worst = 0, norm_dev = 0;
  for (int s = 1; s <= n; ++s) {
    q = dem::rotate_free(q, L, I, dt);
    const double e = std::abs(dem::rotational_energy(q, L, I) / E0 - 1);
    worst = std::max(worst, e);
    if (s <= window) first = std::max(first, e);
    if (s > n - window) last = std::max(last, e);
    norm_dev = std::max(norm_dev, std::abs(q.norm() - 1));
  }
  INFO("energy error: max " << worst << ", first 1000 steps " << first << ", last 1000 " << last);
  CHECK(worst < 1e-4);
  CHECK(last < 1.5 * first); // bounded oscillation, no secular drift over 10^5 steps
  CHECK(norm_dev < 1e-14);
  // |pi| = |R^T L| and L itself are untouched (L is held; pi is rotated only by exact rotations).
  CHECK((q.conjugate() * L).norm() == doctest::Approx(L.norm()).epsilon(1e-14));

  // Second order: errors against a fine-step reference fall 4x per halving of dt.
  const double T = 3.0;
  const Quat ref = integrate(split_step, q0, L, I, T / 6400, 6400);
  double err[3];
  for (int k = 0; k < 3; ++k) {
    const int m = 50 << k;
    err[k] = angle_between(integrate(free_step, q0, L, I, T / m, m), ref);
  }
  CHECK(err[0] / err[1] == doctest::Approx(4).epsilon(0.1));
  CHECK(err[1] / err[2] == doctest::Approx(4).epsilon(0.1));
}

TEST_CASE("rigid rotation: stepping back by -dt retraces the path (time reversibility)") {
  const Quat q0 = axis_angle(1.2, Vec3(-1, 0.5, 2));
  for (const Vec3& I : {Vec3(1, 2, 3), Vec3(1, 1, 2.5), Vec3(0.4, 0.4, 0.4)}) {
    CAPTURE(I.transpose());
    const Vec3 L(0.7, -1.1, 0.4);
    const Quat q = integrate(free_step, q0, L, I, 0.03, 1000);
    CHECK(angle_between(q, q0) > 0.1);
    CHECK(angle_between(integrate(free_step, q, L, I, -0.03, 1000), q0) < 1e-11);
  }
}

TEST_CASE("rigid rotation: angular velocity and energy in an arbitrary orientation") {
  const Vec3 I(0.5, 1.5, 2.5), L(1.0, -2.0, 0.5);
  const Quat q = axis_angle(0.8, Vec3(3, -1, 2));
  const Eigen::Matrix3d R = q.toRotationMatrix();
  const Vec3 omega = R * I.cwiseInverse().asDiagonal() * R.transpose() * L;
  CHECK((dem::angular_velocity(q, L, I) - omega).norm() < 1e-14);
  CHECK(dem::rotational_energy(q, L, I) == doctest::Approx(0.5 * L.dot(omega)).epsilon(1e-14));
  // Zero angular momentum: the orientation stays.
  CHECK(angle_between(dem::rotate_free(q, Vec3::Zero(), I, 0.1), q) < 1e-15);
}

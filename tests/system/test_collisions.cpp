// Binary collisions against their analytic outcomes.
#include "tests/system/world_fixtures.hpp"

#include <doctest/doctest.h>

#include <cmath>

using namespace dem;
using namespace testing_worlds;

namespace {

/// Two equal spheres approaching head-on at +-v along x; runs until they separate.
World head_on(ContactModel model, double radius, double density, double v, double dt) {
  World w(std::move(model), settings(dt));
  const Index t = w.add_template(make_sphere(radius, density));
  w.add_body(t, Vec3(-radius - 1e-5, 0, 0), Quat::Identity(), Vec3(v, 0, 0));
  w.add_body(t, Vec3(radius + 1e-5, 0, 0), Quat::Identity(), Vec3(-v, 0, 0));
  return w;
}

void run_through_collision(World& w) {
  bool touched = false;
  for (int i = 0; i < 2000000; ++i) {
    w.step();
    const bool touching = w.contact_stats().sphere_contacts + w.contact_stats().wall_contacts > 0;
    touched = touched || touching;
    if (touched && !touching) return;
  }
  FAIL("the collision did not end");
}

} // namespace

TEST_CASE("elastic EEPA collision (k1 = k2, no adhesion, no damping) conserves energy") {
  const double R = 1e-3, rho = 2500, v = 0.2;
  World w = head_on({eepa(1e5, 1e5, 0.0), {0.5, 0.0}}, R, rho, v, 2e-7);
  const double e0 = w.kinetic_energy();
  run_through_collision(w);
  CHECK(w.kinetic_energy() == doctest::Approx(e0).epsilon(1e-6));
  // Momentum: equal and opposite velocities stay so; the rebound reverses them.
  CHECK(w.bodies().velocity[0].x() == doctest::Approx(-v).epsilon(1e-5));
  CHECK(w.bodies().velocity[1].x() == doctest::Approx(v).epsilon(1e-5));
}

TEST_CASE("plastic EEPA collision dissipates, and the rebound follows from the loop energy") {
  // Without adhesion, loading on k1 to dmax and unloading on k2 returns the elastic energy
  // stored on the k2 branch: E_out / E_in = k1/k2 ... for n = 1.5 the ratio of the integrals
  // int_dp^dmax k2 (d^n - dp^n) dd / int_0^dmax k1 d^n dd, computed here in closed form.
  const double R = 1e-3, rho = 2500, v = 0.2, k1 = 1e5, k2 = 4e5, n = 1.5;
  World w = head_on({eepa(k1, k2, 0.0), {0.5, 0.0}}, R, rho, v, 1e-7);
  const double m = w.bodies().mass[0], ms = m / 2, e0 = w.kinetic_energy();
  // Energy in = 1/2 m* (2v)^2 = int_0^dmax k1 d^n dd = k1 dmax^(n+1)/(n+1).
  const double dmax = std::pow(0.5 * ms * 4 * v * v * (n + 1) / k1, 1 / (n + 1));
  const double dp = std::pow(1 - k1 / k2, 1 / n) * dmax;
  const double back =
      k2 * ((std::pow(dmax, n + 1) - std::pow(dp, n + 1)) / (n + 1) - std::pow(dp, n) * (dmax - dp));
  run_through_collision(w);
  CHECK(w.kinetic_energy() == doctest::Approx(e0 * back / (0.5 * ms * 4 * v * v)).epsilon(2e-3));
}

TEST_CASE("Hertz-Mindlin collisions reproduce the target restitution within 1 %") {
  const double R = 0.85e-3, rho = 4150;
  for (const double e : {0.3, 0.5, 0.8}) {
    for (const double v : {0.05, 0.5}) {
      CAPTURE(e);
      CAPTURE(v);
      World w = head_on({hertz_mindlin(e), {0.5, 0.0}}, R, rho, v, 2e-7);
      run_through_collision(w);
      CHECK(-w.bodies().velocity[0].x() / v == doctest::Approx(e).epsilon(0.01));
      // Sphere on a wall: the same law with R* = R and m* = m.
      World ww(ContactModel{hertz_mindlin(e), {0.5, 0.0}}, settings(2e-7));
      ww.add_template(make_sphere(R, rho));
      ww.add_wall(plane_wall("wall", Vec3::Zero(), Vec3::UnitZ(), {0.5, 0.0}));
      ww.add_body(0, Vec3(0, 0, R + 1e-6), Quat::Identity(), Vec3(0, 0, -v));
      run_through_collision(ww);
      CHECK(ww.bodies().velocity[0].z() / v == doctest::Approx(e).epsilon(0.01));
    }
  }
}

TEST_CASE("an elastic oblique impact: tangential force, spin and energy") {
  // Sphere hits a frictional wall at 45 degrees with Hertz-Mindlin and no damping. Energy
  // is conserved up to what sliding dissipates; a no-slip (mu large) impact conserves energy
  // to the integration error, since the Mindlin spring is elastic.
  const double R = 1e-3, rho = 2500, v = 0.1;
  World w(ContactModel{hertz_mindlin(1.0), {10.0, 0.0}}, settings(1e-7));
  w.add_template(make_sphere(R, rho));
  w.add_wall(plane_wall("wall", Vec3::Zero(), Vec3::UnitZ(), {10.0, 0.0}));
  w.add_body(0, Vec3(0, 0, R + 1e-7), Quat::Identity(), Vec3(v, 0, -v));
  const double e0 = w.kinetic_energy();
  run_through_collision(w);
  CHECK(w.kinetic_energy() == doctest::Approx(e0).epsilon(1e-4));
  CHECK(w.bodies().angular_velocity[0].y() != 0.0); // friction set it spinning about y
  CHECK(w.bodies().velocity[0].z() == doctest::Approx(v).epsilon(1e-3));
}

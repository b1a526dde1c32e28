// Static equilibria and rigid-body motion in the full World.
#include "tests/system/world_fixtures.hpp"

#include "dem/input_error.hpp"
#include "dem/simulation_error.hpp"

#include <doctest/doctest.h>

#include <cmath>

using namespace dem;
using namespace testing_worlds;

TEST_CASE("a sphere resting on a plane settles at the Hertz static overlap") {
  const double R = 0.85e-3, rho = 4150, g = 9.81;
  World w(ContactModel{hertz_mindlin(0.3), {0.5, 0.0}}, settings(2e-6, Vec3(0, 0, -g)));
  w.add_template(make_sphere(R, rho));
  const std::size_t base = w.add_wall(plane_wall("base", Vec3::Zero(), Vec3::UnitZ(), {0.5, 0.0}));
  w.add_body(0, Vec3(0, 0, R + 1e-5));
  w.run(100000); // 0.2 s: many damped oscillations
  const double m = w.bodies().mass[0];
  const double es = effective_youngs_modulus(table2_material);
  // m g = 4/3 E* sqrt(R) d^1.5 against a plane (R* = R).
  const double overlap = std::pow(3 * m * g / (4 * es * std::sqrt(R)), 2.0 / 3.0);
  CHECK(R - w.bodies().position[0].z() == doctest::Approx(overlap).epsilon(1e-4));
  CHECK(w.wall(base).load.force.z() == doctest::Approx(-m * g).epsilon(1e-6));
  CHECK(w.kinetic_energy() < 1e-15);
}

TEST_CASE("a paired particle dropped on a plane comes to rest lying flat, carried by the base") {
  const double R = 0.85e-3, rho = 4150, g = 9.81;
  World w(ContactModel{hertz_mindlin(0.3), {0.5, 0.0}}, settings(2e-6, Vec3(0, 0, -g)));
  w.add_template(make_paired_sphere(R, 1.5, rho));
  const std::size_t base = w.add_wall(plane_wall("base", Vec3::Zero(), Vec3::UnitZ(), {0.5, 0.0}));
  // Tilted by 20 degrees about y: one sphere lands first and the body tips over.
  w.add_body(0, Vec3(0, 0, 2 * R), Quat(Eigen::AngleAxisd(20 * pi / 180, Vec3::UnitY())));
  w.run(200000);
  const Vec3 axis = w.bodies().orientation[0] * Vec3::UnitX(); // the pair's symmetry axis
  CHECK(std::abs(axis.z()) < 1e-3);
  CHECK(w.wall(base).load.contacts == 2);
  CHECK(w.wall(base).load.force.z() == doctest::Approx(-w.bodies().mass[0] * g).epsilon(1e-6));
}

TEST_CASE("torque-free rotation of a paired particle conserves angular momentum and energy") {
  World w(ContactModel{hertz_mindlin(0.5), {0.5, 0.0}}, settings(1e-5));
  w.add_template(make_paired_sphere(0.85e-3, 1.5, 4150));
  w.add_body(0, Vec3::Zero(), Quat(Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized())), Vec3(0.01, 0, 0),
             Vec3(30.0, -50.0, 80.0));
  const Vec3 l0 = w.bodies().angular_momentum[0];
  const double e0 = w.rotational_kinetic_energy();
  w.run(20000);
  CHECK((w.bodies().angular_momentum[0] - l0).norm() < 1e-14 * l0.norm());
  CHECK(w.rotational_kinetic_energy() == doctest::Approx(e0).epsilon(1e-6));
  CHECK(w.bodies().position[0].x() == doctest::Approx(0.01 * w.time()).epsilon(1e-12));
  // The body actually turned: the symmetry axis is not where it started.
  const Vec3 a0 = Quat(Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized())) * Vec3::UnitX();
  CHECK((w.bodies().orientation[0] * Vec3::UnitX() - a0).norm() > 0.1);
}

TEST_CASE("a moving platen compresses and a removed wall stops acting") {
  const double R = 1e-3;
  World w(ContactModel{hertz_mindlin(0.5), {0.5, 0.0}}, settings(1e-6));
  w.add_template(make_sphere(R, 2500));
  w.add_wall(plane_wall("base", Vec3::Zero(), Vec3::UnitZ(), {0.5, 0.0}));
  const std::size_t top =
      w.add_wall(plane_wall("top", Vec3(0, 0, 2 * R + 1e-6), -Vec3::UnitZ(), {0.5, 0.0}, Vec3(0, 0, -0.01)));
  w.add_body(0, Vec3(0, 0, R));
  w.run(2000);                           // the platen moves 20 um, squeezing the sphere
  CHECK(w.wall(top).load.force.z() > 0); // the sphere pushes the top platen up
  const double platen_z = std::get<PlaneWall>(w.wall(top).shape).point.z();
  CHECK(platen_z == doctest::Approx(2 * R + 1e-6 - 0.01 * w.time()).epsilon(1e-12));
  w.wall(top).active = false;
  w.run(5000);
  CHECK(w.wall(top).load.contacts == 0);
  CHECK(w.bodies().velocity[0].z() > 0); // released, the compressed sphere springs off the base
  CHECK(w.bodies().position[0].z() > R);
}

TEST_CASE("the cylinder wall confines and reports its radial pressure") {
  const double R = 1e-3;
  World w(ContactModel{hertz_mindlin(0.5), {0.5, 0.0}}, settings(1e-6));
  w.add_template(make_sphere(R, 2500));
  Wall c = cylinder_wall("mould", {0, 0, 5e-3, -1, 1}, {0.0, 0.0});
  c.sensor.z_min = -1e-3;
  c.sensor.z_max = 1e-3;
  const std::size_t cyl = w.add_wall(c);
  w.add_body(0, Vec3(5e-3 - R + 1e-5, 0, 0)); // pressed 10 um into the wall at +x
  w.step();
  const double es = effective_youngs_modulus(table2_material);
  const double fn = 4.0 / 3.0 * es * std::sqrt(R) * std::pow(1e-5, 1.5);
  CHECK(w.wall(cyl).load.force.x() == doctest::Approx(fn).epsilon(1e-3));
  CHECK(w.wall(cyl).sensed_pressure() ==
        doctest::Approx(w.wall(cyl).load.sensed_normal_force / (2 * pi * 5e-3 * 2e-3)));
  CHECK(w.bodies().velocity[0].x() < 0); // pushed back towards the axis
}

TEST_CASE("a time step above the safe limit is refused with advice") {
  World w(ContactModel{eepa(1e5, 4e6, 8.0), {0.5, 0.005}}, settings(1e-4));
  w.add_template(make_paired_sphere(0.85e-3, 1.5, 4150));
  w.add_body(0, Vec3::Zero());
  try {
    w.step();
    FAIL("expected an InputError");
  } catch (const InputError& e) {
    CHECK(e.where() == "time_step");
    CHECK(std::string(e.what()).find("Reduce time_step") != std::string::npos);
  }
  // The paper's 2.5e-6 s passes.
  World ok(ContactModel{eepa(1e5, 4e6, 8.0), {0.5, 0.005}}, settings(2.5e-6));
  ok.add_template(make_paired_sphere(0.85e-3, 1.5, 4150));
  ok.add_body(0, Vec3::Zero());
  CHECK_NOTHROW(ok.step());
  CHECK_THROWS_AS(World(ContactModel{eepa(1e5, 4e6, 8.0), {0.5, 0.005}}, settings(-1.0)), InputError);
}

TEST_CASE("a body placed outside a wall is refused, not integrated into nonsense") {
  World w(ContactModel{hertz_mindlin(0.5), {0.5, 0.0}}, settings(1e-6));
  w.add_template(make_sphere(1e-3, 2500));
  w.add_wall(cylinder_wall("mould", {0, 0, 5e-3, -1, 1}, {0.0, 0.0}));
  w.add_body(0, Vec3(5.5e-3, 0, 0)); // centre beyond the cylinder wall
  CHECK_THROWS_WITH_AS(w.step(), doctest::Contains("outside a wall"), dem::SimulationError);
}

TEST_CASE("a body leaving the domain stops the run with an error") {
  WorldSettings s = settings(1e-5);
  s.domain_min = Vec3::Constant(-0.01);
  s.domain_max = Vec3::Constant(0.01);
  World w(ContactModel{hertz_mindlin(0.5), {0.5, 0.0}}, s);
  w.add_template(make_sphere(1e-3, 2500));
  w.add_body(0, Vec3::Zero(), Quat::Identity(), Vec3(100.0, 0, 0));
  CHECK_THROWS_WITH_AS(w.run(100), doctest::Contains("left the domain"), dem::SimulationError);
}

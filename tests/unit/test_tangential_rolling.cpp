// Mindlin tangential spring, Coulomb limit, restitution damping and rolling model A, each
// tested alone against its closed form.
#include "dem/contact/contact_law.hpp"
#include "dem/contact/material.hpp"

#include <doctest/doctest.h>

#include <cmath>

using namespace dem;

namespace {

const ElasticMaterial table2{6.13e6, 0.225};
const double R = 0.85e-3;

ContactGeometry pair_geometry(double overlap) {
  return {overlap, R, R, R / 2, 1e-5};
}

NormalForce normal_load(double f) {
  return {f, 0.0, 1.0};
}

} // namespace

TEST_CASE("effective moduli of two bodies of one material") {
  // E* = E / (2 (1 - nu^2)), G = E / (2 (1 + nu)), G* = G / (2 (2 - nu)): Table 2's G is 2.5 MPa.
  CHECK(table2.shear_modulus() == doctest::Approx(2.5e6).epsilon(1e-3));
  CHECK(effective_youngs_modulus(table2) == doctest::Approx(6.13e6 / (2 * (1 - 0.225 * 0.225))));
  CHECK(effective_shear_modulus(table2) == doctest::Approx(2.5e6 / (2 * 1.775)).epsilon(1e-3));
}

TEST_CASE("Mindlin: a small imposed displacement gives kt times it, opposing it") {
  const MindlinTangential m{effective_shear_modulus(table2), 1, {}};
  const auto g = pair_geometry(1e-5);
  const double kt = 8 * effective_shear_modulus(table2) * std::sqrt(R / 2 * 1e-5);
  const Vec3 n = Vec3::UnitZ();
  const Vec3 v(1e-3, 2e-3, 0); // m/s in the contact plane
  const double dt = 1e-6;
  const auto r = m.evaluate(g, normal_load(10.0), n, v, 0.5, dt, {});
  CHECK_FALSE(r.sliding);
  for (int k = 0; k < 3; ++k) CHECK(r.force[k] == doctest::Approx(-kt * v[k] * dt).epsilon(1e-12));
  // Two increments add up (incremental spring), and the stiffness multiplier scales it.
  const auto r2 = m.evaluate(g, normal_load(10.0), n, v, 0.5, dt, r.history);
  CHECK(r2.force.x() == doctest::Approx(-2 * kt * v.x() * dt).epsilon(1e-12));
  const MindlinTangential m2{effective_shear_modulus(table2), 0.5, {}};
  CHECK(m2.evaluate(g, normal_load(10.0), n, v, 0.5, dt, {}).force.x() ==
        doctest::Approx(-0.5 * kt * v.x() * dt));
}

TEST_CASE("Mindlin: a sliding contact saturates at the Coulomb limit of the repulsive load") {
  const MindlinTangential m{effective_shear_modulus(table2), 1, {}};
  const auto g = pair_geometry(1e-5);
  const Vec3 n = Vec3::UnitZ(), v(0.1, 0, 0);
  MindlinTangential::History h;
  MindlinTangential::Result r{};
  // Adhesion raises the limit: force 1 N of which -0.5 N adhesive -> load 1.5 N.
  const NormalForce nf{1.0, -0.5, 1.0};
  for (int i = 0; i < 2000; ++i) {
    r = m.evaluate(g, nf, n, v, 0.3, 1e-5, h);
    h = r.history;
  }
  CHECK(r.sliding);
  CHECK(r.force.norm() == doctest::Approx(0.3 * 1.5).epsilon(1e-12));
  CHECK(r.force.x() < 0); // opposes the slip
  CHECK(std::abs(r.force.y()) < 1e-15);
}

TEST_CASE("Mindlin: the spring turns with the contact plane and keeps its magnitude") {
  const MindlinTangential m{effective_shear_modulus(table2), 1, {}};
  MindlinTangential::History h;
  h.spring_force = Vec3(0.2, 0, 0);
  // New normal tilted in the x-z plane: the spring is projected back into the plane.
  const Vec3 n = Vec3(0.1, 0, 1).normalized();
  const auto r = m.evaluate(pair_geometry(1e-5), normal_load(10.0), n, Vec3::Zero(), 0.5, 1e-6, h);
  CHECK(r.force.norm() == doctest::Approx(0.2).epsilon(1e-12));
  CHECK(std::abs(r.force.dot(n)) < 1e-15);
}

TEST_CASE("restitution damping: beta and coefficient") {
  CHECK(damping_ratio(1.0) == 0.0);
  const double e = 0.5, l = std::log(e);
  CHECK(damping_ratio(e) == doctest::Approx(l / std::sqrt(l * l + pi * pi)));
  const RestitutionDamping d{damping_ratio(e)};
  CHECK(d.coefficient(100.0, 2.0) == doctest::Approx(-2 * std::sqrt(5.0 / 6.0) * d.beta * std::sqrt(200.0)));
  CHECK(d.coefficient(100.0, 2.0) > 0);
}

TEST_CASE("Hertz: force, stiffness and damping sign") {
  const HertzNormal h{effective_youngs_modulus(table2), {damping_ratio(0.5)}};
  const auto g = pair_geometry(2e-5);
  const double es = effective_youngs_modulus(table2);
  const NormalForce f0 = h.evaluate(g, 0.0);
  CHECK(f0.force == doctest::Approx(4.0 / 3.0 * es * std::sqrt(R / 2) * std::pow(2e-5, 1.5)).epsilon(1e-12));
  CHECK(f0.stiffness == doctest::Approx(2 * es * std::sqrt(R / 2 * 2e-5)).epsilon(1e-12));
  CHECK(h.evaluate(g, 0.1).force > f0.force);  // approaching: damping repels
  CHECK(h.evaluate(g, -0.1).force < f0.force); // separating: damping holds back
}

TEST_CASE("rolling model A: magnitude mu_r R_r |F_n|, opposing the relative rotation") {
  const Vec3 w(3.0, -4.0, 0.0); // |w| = 5
  const Vec3 t = RollingModelA::torque(0.005, R / 2, 2.0, w);
  CHECK(t.norm() == doctest::Approx(0.005 * R / 2 * 2.0).epsilon(1e-12));
  CHECK(t.dot(w) == doctest::Approx(-t.norm() * w.norm()).epsilon(1e-12));
  CHECK(RollingModelA::torque(0.005, R / 2, 2.0, Vec3::Zero()).norm() == 0.0);
  CHECK(RollingModelA::torque(0.0, R / 2, 2.0, w).norm() == 0.0);
}

TEST_CASE("contact law: torque and force of the composed Hertz-Mindlin law") {
  const HertzMindlinLaw law{HertzNormal{effective_youngs_modulus(table2), {}},
                            MindlinTangential{effective_shear_modulus(table2), 1, {}}};
  const auto g = pair_geometry(1e-5);
  const Vec3 n = Vec3::UnitZ();
  // Pure approach: force on body 1 points away from body 2 (along -n).
  const auto r = law.evaluate(g, n, Vec3(0, 0, 0.01), Vec3(0, 1, 0), {0.5, 0.01}, 1e-6, {});
  const double fn = 4.0 / 3.0 * effective_youngs_modulus(table2) * std::sqrt(R / 2) * std::pow(1e-5, 1.5);
  CHECK(r.force.z() == doctest::Approx(-fn).epsilon(1e-12));
  CHECK(r.rolling_torque.y() == doctest::Approx(-0.01 * R / 2 * fn).epsilon(1e-12));
}

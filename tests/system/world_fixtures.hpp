#pragma once
// Small worlds shared by the system tests.
#include "dem/contact/material.hpp"
#include "dem/world.hpp"

namespace testing_worlds {

using namespace dem;

inline const ElasticMaterial table2_material{6.13e6, 0.225};

inline HertzMindlinLaw hertz_mindlin(double restitution, const ElasticMaterial& m = table2_material) {
  const double beta = damping_ratio(restitution);
  return {HertzNormal{effective_youngs_modulus(m), {beta}},
          MindlinTangential{effective_shear_modulus(m), 1, {beta}}};
}

inline EepaLaw eepa(double k1, double k2, double surface_energy, const ElasticMaterial& m = table2_material) {
  EepaParams p;
  p.k1 = k1;
  p.k2 = k2;
  p.surface_energy = surface_energy;
  return {EepaDampedNormal{EepaNormal(p), {}}, MindlinTangential{effective_shear_modulus(m), 1, {}}};
}

inline WorldSettings settings(double dt, const Vec3& gravity = Vec3::Zero()) {
  WorldSettings s;
  s.time_step = dt;
  s.gravity = gravity;
  return s;
}

} // namespace testing_worlds

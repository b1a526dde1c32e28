#pragma once
// Small worlds shared by the system tests.
#include "dem/contact/material.hpp"
#include "dem/world.hpp"

#include <cstring>
#include <vector>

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

/// The state that must be identical between two runs that should agree bitwise.
inline std::vector<double> state_bytes(const World& w) {
  std::vector<double> out;
  const Bodies& b = w.bodies();
  for (std::size_t i = 0; i < b.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      out.push_back(b.position[i][k]);
      out.push_back(b.velocity[i][k]);
      out.push_back(b.angular_momentum[i][k]);
      out.push_back(b.angular_velocity[i][k]);
      out.push_back(b.force[i][k]);
      out.push_back(b.torque[i][k]);
    }
    out.insert(out.end(), b.orientation[i].coeffs().data(), b.orientation[i].coeffs().data() + 4);
    out.push_back(static_cast<double>(b.id[i]));
  }
  for (const auto& wall : w.walls()) {
    for (int k = 0; k < 3; ++k) out.push_back(wall.load.force[k]);
    out.push_back(wall.load.sensed_normal_force);
  }
  out.push_back(w.time());
  return out;
}

inline bool same_bytes(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

} // namespace testing_worlds

#pragma once
// Elastic constants of the particle material and the effective moduli of a contact.
#include "dem/param_fields.hpp"

#include <array>

namespace dem {

struct ElasticMaterial {
  double youngs_modulus; // Pa
  double poisson_ratio;  // 1

  static const std::array<Field<ElasticMaterial>, 2>& fields() {
    static const std::array<Field<ElasticMaterial>, 2> f{{
        {"youngs_modulus", "Pa", &ElasticMaterial::youngs_modulus, 0, unbounded, true, std::nullopt,
         "Young's modulus E"},
        {"poisson_ratio", "1", &ElasticMaterial::poisson_ratio, -1, 0.5, true, std::nullopt,
         "Poisson's ratio"},
    }};
    return f;
  }
  double shear_modulus() const { return youngs_modulus / (2 * (1 + poisson_ratio)); }
};

/// E* of two bodies of the same material: 1/E* = 2 (1 - nu^2) / E. Walls are taken as the
/// particle material too (a rigid wall would double E*); the choice is documented in the README.
inline double effective_youngs_modulus(const ElasticMaterial& m) {
  return m.youngs_modulus / (2 * (1 - m.poisson_ratio * m.poisson_ratio));
}

/// G* of two bodies of the same material: 1/G* = 2 (2 - nu) / G.
inline double effective_shear_modulus(const ElasticMaterial& m) {
  return m.shear_modulus() / (2 * (2 - m.poisson_ratio));
}

} // namespace dem

#include "dem/contact/eepa.hpp"

namespace dem {

const std::array<Field<EepaParams>, 6>& EepaParams::fields() {
  static const std::array<Field<EepaParams>, 6> f{{
      {"k1", "N/m^n", &EepaParams::k1, 0, unbounded, true, std::nullopt, "virgin loading stiffness"},
      {"k2", "N/m^n", &EepaParams::k2, 0, unbounded, true, std::nullopt,
       "unloading/reloading stiffness, >= k1"},
      {"f0", "N", &EepaParams::f0, -unbounded, 0, false, 0.0, "constant pull-off force, <= 0 attractive"},
      {"n", "1", &EepaParams::n, 1, 3, false, 1.5, "stiffness exponent"},
      {"x", "1", &EepaParams::x, 1, 3, false, 1.5, "adhesive branch exponent"},
      {"surface_energy", "J/m^2", &EepaParams::surface_energy, 0, unbounded, false, 0.0,
       "surface energy setting the pull-off force"},
  }};
  return f;
}

void EepaParams::validate(const std::string& path) const {
  check_fields(*this, path, fields());
  // k2 < k1 would give lambda_p < 0: unloading would climb above the loading curve.
  if (k2 < k1)
    throw InputError(path + ".k2", "unloading stiffness k2 = " + format_number(k2) +
                                       " N/m^n must be >= the loading stiffness k1 = " + format_number(k1));
}

EepaParams parse_eepa_params(const nlohmann::json& j, const std::string& path) {
  const EepaParams p = parse_fields(j, path, EepaParams::fields());
  p.validate(path);
  return p;
}

std::string_view to_string(EepaBranch b) {
  switch (b) {
  case EepaBranch::loading:
    return "loading";
  case EepaBranch::unloading:
    return "unloading";
  case EepaBranch::adhesive:
    return "adhesive";
  case EepaBranch::separated:
    return "separated";
  }
  return "unknown";
}

namespace {
const EepaParams& validated(const EepaParams& p) {
  p.validate("eepa");
  return p;
}
} // namespace

EepaNormal::EepaNormal(const EepaParams& p)
    : p_(validated(p)), lambda_p_(1 - p.k1 / p.k2), lambda_p_root_n_(std::pow(lambda_p_, 1 / p.n)),
      x_over_n_(p.x / p.n), n_minus_1_(p.n - 1), n_k1_(p.n * p.k1), n_k2_(p.n * p.k2),
      pull_off_per_radius_(1.5 * pi * p.surface_energy), n_is_1_5_(p.n == 1.5), x_is_1_5_(p.x == 1.5),
      x_is_n_(p.x == p.n) {}

} // namespace dem

#include "dem/contact/eepa.hpp"

#include <string>
#include <string_view>
#include <utility>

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
  if (!j.is_object()) throw InputError(path, "must be a JSON object");
  nlohmann::json numbers = j;
  numbers.erase("rules");
  EepaParams p = parse_fields(numbers, path, EepaParams::fields());
  if (j.contains("rules")) p.rules = parse_eepa_rules(j["rules"], path + ".rules");
  p.validate(path);
  return p;
}

namespace {
constexpr std::array<std::pair<EepaRules::CappedMinimum, std::string_view>, 2> capped_minimum_names{{
    {EepaRules::CappedMinimum::on_unloading_branch, "on_unloading_branch"},
    {EepaRules::CappedMinimum::half_plastic_overlap, "half_plastic_overlap"},
}};
constexpr std::array<std::pair<EepaRules::Reload, std::string_view>, 2> reload_names{{
    {EepaRules::Reload::from_max_overlap, "from_max_overlap"},
    {EepaRules::Reload::from_adhesive_branch, "from_adhesive_branch"},
}};
/// The rule `j` names among `names`; an InputError naming `where` and `allowed` otherwise.
template <class Rule, std::size_t N>
Rule rule_named(const nlohmann::json& j, const std::array<std::pair<Rule, std::string_view>, N>& names,
                const std::string& where, const char* allowed) {
  if (j.is_string())
    for (const auto& [rule, name] : names)
      if (j.get<std::string>() == name) return rule;
  throw InputError(where, std::string("must be ") + allowed + ", got " + j.dump());
}

template <class Rule, std::size_t N>
std::string name_of(Rule r, const std::array<std::pair<Rule, std::string_view>, N>& names) {
  for (const auto& [rule, name] : names)
    if (rule == r) return std::string(name);
  return "unknown";
}

} // namespace

EepaRules parse_eepa_rules(const nlohmann::json& j, const std::string& path) {
  if (!j.is_object()) throw InputError(path, "must be a JSON object");
  EepaRules r;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string where = path + "." + it.key();
    if (it.key() == "capped_minimum") {
      r.capped_minimum = rule_named(*it, capped_minimum_names, where,
                                    "\"on_unloading_branch\" (dmin^n = dp^n / 2, the seed's) or "
                                    "\"half_plastic_overlap\" (dmin = dp / 2, LIGGGHTS's)");
    } else if (it.key() == "reload") {
      r.reload = rule_named(*it, reload_names, where,
                            "\"from_max_overlap\" (the seed's) or \"from_adhesive_branch\" (LIGGGHTS's)");
    } else if (it.key() == "wall_adhesion") {
      if (!it->is_boolean()) throw InputError(where, "must be true or false, got " + it->dump());
      r.wall_adhesion = it->get<bool>();
    } else {
      throw InputError(where, "unknown key (allowed: capped_minimum, reload, wall_adhesion)");
    }
  }
  return r;
}

nlohmann::json to_json(const EepaRules& r) {
  return {{"capped_minimum", name_of(r.capped_minimum, capped_minimum_names)},
          {"reload", name_of(r.reload, reload_names)},
          {"wall_adhesion", r.wall_adhesion}};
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
      x_is_n_(p.x == p.n), reload_from_adhesive_(p.rules.reload == EepaRules::Reload::from_adhesive_branch) {}

} // namespace dem

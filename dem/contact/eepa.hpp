#pragma once
// EEPA normal contact (Edinburgh Elasto-Plastic Adhesive model, Thakur et al. 2014): virgin
// loading on k1, unloading and reloading on k2 about a plastic overlap, and an adhesive branch
// down to a pull-off force set by the surface energy.
//
// It runs for every contact every step, so whatever depends only on the parameters is
// precomputed in the constructor, and whatever depends only on the maximum overlap (dp^n, kadh)
// is cached in the contact's history and recomputed only while that maximum grows.
#include "dem/contact/contact_geometry.hpp"
#include "dem/param_fields.hpp"
#include "dem/types.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace dem {

/// Where published EEPA implementations part ways for weakly loaded contacts (issue 28). The
/// defaults are the seed paper's; the alternatives are those of LIGGGHTS-PUBLIC's `edinburgh`
/// model, so that a study can measure what each does to a bulk test.
struct EepaRules {
  /// Where the adhesive branch ends when the pull-off drop is capped at 0.5 k2 dp^n (light
  /// loads). on_unloading_branch: where the unloading branch reaches the capped force,
  /// dmin^n = dp^n / 2 (the seed's eq. (1): every branch meets the next). half_plastic_overlap:
  /// dmin = dp / 2 (LIGGGHTS): the same pull-off force reached at a smaller overlap, on an
  /// adhesive branch 2^(x (1 - 1/n)) times as steep (1.41 for n = x = 1.5).
  enum class CappedMinimum : std::uint8_t { on_unloading_branch, half_plastic_overlap };
  CappedMinimum capped_minimum = CappedMinimum::on_unloading_branch;
  /// Adhesion of a sphere against a wall (platen, mould). LIGGGHTS's model has none.
  bool wall_adhesion = true;
  /// A contact whose overlap grows again after a step on the adhesive branch. from_max_overlap:
  /// it climbs the adhesive branch back to dmin, then the unloading line of dp (the seed's).
  /// from_adhesive_branch (LIGGGHTS): the plastic overlap moves so that the reloading line on
  /// k2 starts at the adhesive branch's last point, and the adhesive branch follows the new dp.
  enum class Reload : std::uint8_t { from_max_overlap, from_adhesive_branch };
  Reload reload = Reload::from_max_overlap;

  bool is_default() const { return *this == EepaRules{}; }
  bool operator==(const EepaRules&) const = default;
};

/// The rules as a JSON object ({"capped_minimum": "on_unloading_branch" | "half_plastic_overlap",
/// "reload": "from_max_overlap" | "from_adhesive_branch", "wall_adhesion": true | false}); every
/// key optional. Unknown keys and values are errors
/// naming `path`.
EepaRules parse_eepa_rules(const nlohmann::json& j, const std::string& path);
nlohmann::json to_json(const EepaRules& r);

struct EepaParams {
  double k1 = 0;             // N/m^n, virgin loading stiffness
  double k2 = 0;             // N/m^n, unloading/reloading stiffness, >= k1
  double f0 = 0;             // N, constant pull-off force, <= 0 (attractive)
  double n = 1.5;            // 1, stiffness exponent
  double x = 1.5;            // 1, adhesive branch exponent
  double surface_energy = 0; // J/m^2
  EepaRules rules;           // pull-off rules of weakly loaded contacts (not a number: no Field)

  static const std::array<Field<EepaParams>, 6>& fields();
  /// Every field's range, then the cross-field rule k2 >= k1 (reported at path + ".k2").
  void validate(const std::string& path) const;
};

/// Reads EepaParams from a JSON object (unknown keys, missing k1/k2 and bad ranges are errors);
/// an optional "rules" object sets EepaParams::rules.
EepaParams parse_eepa_params(const nlohmann::json& j, const std::string& path);

enum class EepaBranch : std::uint8_t { loading, unloading, adhesive, separated };

std::string_view to_string(EepaBranch b);

/// Per-contact state. Only max_overlap is history proper; the other two are functions of it (and
/// of the contact's radii, which are fixed for a contact), cached because they cost a pow and a
/// sqrt and change only while the overlap exceeds its previous maximum.
struct EepaHistory {
  double max_overlap = 0;           // m, dmax
  double plastic_overlap_pow_n = 0; // m^n, dp^n = lambda_p dmax^n
  double kadh = 0;                  // N/m^x, adhesive branch coefficient, 0 without adhesion

  // Named values, so that a checkpoint can store them and refuse a file of another law.
  static constexpr std::array<std::string_view, 3> value_names{"max_overlap", "plastic_overlap_pow_n",
                                                               "kadh"};
  void to_values(double* out) const {
    out[0] = max_overlap;
    out[1] = plastic_overlap_pow_n;
    out[2] = kadh;
  }
  static EepaHistory from_values(const double* in) { return {in[0], in[1], in[2]}; }
};

/// Radius of the circle in which the surfaces of two spheres (radius_2 = wall_radius: a sphere
/// and a plane) intersect when they overlap by `plastic_overlap`.
inline double plastic_contact_radius(double plastic_overlap, double radius_1, double radius_2) {
  const double dp = plastic_overlap;
  if (radius_2 == wall_radius) return std::sqrt(std::max(0.0, dp * (2 * radius_1 - dp)));
  // a = sqrt(4 dd^2 r1^2 - (dd^2 - r2^2 + r1^2)^2) / (2 dd) with dd = r1 + r2 - dp, its difference
  // of squares factored (Heron's formula): unfactored, it cancels catastrophically for dp << r,
  // the usual case. The clamp only matters for the non-physical dp > 2 r.
  const double dd = radius_1 + radius_2 - dp;
  const double a2 = dp * (2 * radius_1 - dp) * (2 * radius_2 - dp) * (2 * (radius_1 + radius_2) - dp);
  return std::sqrt(std::max(0.0, a2)) / (2 * dd);
}

class EepaNormal {
public:
  /// Validates `p` (throws InputError) and precomputes its derived constants.
  explicit EepaNormal(const EepaParams& p);

  struct Result {
    NormalForce normal;
    EepaHistory history; // to store for the contact's next step
    EepaBranch branch;
  };

  /// Force at overlap g.overlap given the contact's history; pure, so that a step can be
  /// evaluated (and retried) without side effects.
  ///
  /// normal.adhesive is f0 - kadh d^x on every branch, so that load() = force - adhesive is
  /// continuous across branch switches and >= 0 while in contact. normal.stiffness is n k2 d^(n-1)
  /// on the adhesive branch, not the branch's own tangent: it feeds damping and time-step
  /// estimates, which need the stiffest physically relevant value.
  DEM_ALWAYS_INLINE Result evaluate(const ContactGeometry& g, const EepaHistory& h) const {
    const double d = g.overlap;
    if (!(d > 0)) return {{0, 0, 0}, EepaHistory{}, EepaBranch::separated}; // the next contact starts virgin
    const double d_pow_n_1 = pow_n_minus_1(d);
    const double d_pow_n = d_pow_n_1 * d;
    const EepaHistory next = d > h.max_overlap ? grown_history(d, d_pow_n, g) : h;
    const double d_pow_x = next.kadh == 0 ? 0 : x_is_n_ ? d_pow_n : pow_x(d);

    const double virgin = p_.k1 * d_pow_n;                                   // (a) - f0
    const double unloading = p_.k2 * (d_pow_n - next.plastic_overlap_pow_n); // (b) - f0
    const double adhesive = -next.kadh * d_pow_x;                            // (c) - f0
    const double attractive = p_.f0 + adhesive;
    // At d == dmax, (a) holds with equality only up to roundoff, hence the test on the overlap.
    if (d >= next.max_overlap || unloading >= virgin)
      return {{p_.f0 + virgin, attractive, n_k1_ * d_pow_n_1}, next, EepaBranch::loading};
    if (unloading > adhesive) {
      // After a reload from the adhesive branch dp has moved: the adhesive branch follows it.
      const EepaHistory kept = reload_from_adhesive_ ? with_adhesive_branch(next, g) : next;
      return {{p_.f0 + unloading, attractive, n_k2_ * d_pow_n_1}, kept, EepaBranch::unloading};
    }
    if (reload_from_adhesive_ && lambda_p_ > 0) {
      // Should the overlap grow next step, the reloading line starts here: k2 (d^n - dp^n) =
      // -kadh d^x. dmax moves with dp (dp^n = lambda_p dmax^n); kadh stays until the reload.
      EepaHistory at_reload = next;
      at_reload.plastic_overlap_pow_n = d_pow_n - adhesive / p_.k2;
      at_reload.max_overlap = std::pow(at_reload.plastic_overlap_pow_n / lambda_p_, 1 / p_.n);
      return {{p_.f0 + adhesive, attractive, n_k2_ * d_pow_n_1}, at_reload, EepaBranch::adhesive};
    }
    return {{p_.f0 + adhesive, attractive, n_k2_ * d_pow_n_1}, next, EepaBranch::adhesive};
  }

  /// n k2 d^(n-1) (N/m): the elastic (unloading and reloading) tangent stiffness at overlap d > 0.
  double elastic_stiffness(double d) const { return n_k2_ * pow_n_minus_1(d); }

  /// dp = lambda_p^(1/n) dmax.
  double plastic_overlap(const EepaHistory& h) const { return lambda_p_root_n_ * h.max_overlap; }

  /// fmin = f0 - min(1.5 pi surface_energy a, 0.5 k2 dp^n): the most attractive force on the
  /// unloading path of a contact with history h (the cap included).
  double pull_off_force(const EepaHistory& h, const ContactGeometry& g) const {
    return p_.f0 - adhesive_drop(h, g).value;
  }

  const EepaParams& params() const { return p_; }

private:
  double pow_n_minus_1(double d) const { return n_is_1_5_ ? std::sqrt(d) : std::pow(d, n_minus_1_); }
  double pow_x(double d) const { return x_is_1_5_ ? d * std::sqrt(d) : std::pow(d, p_.x); }
  // d^x from d^n: no root needed, and no pow at all when x == n (the default).
  double pow_x_from_pow_n(double v) const { return x_is_n_ ? v : std::pow(v, x_over_n_); }

  struct Drop {
    double value; // N, f0 - fmin
    bool capped;  // at 0.5 k2 dp^n
  };
  /// f0 - fmin, capped at 0.5 k2 dp^n so that lightly loaded contacts keep dmin > 0.
  Drop adhesive_drop(const EepaHistory& h, const ContactGeometry& g) const {
    // pull_off_per_radius_ == 0 saves the sqrt when there is no adhesion
    if (pull_off_per_radius_ == 0 || (!p_.rules.wall_adhesion && g.radius_2 == wall_radius))
      return {0, false};
    const double a = plastic_contact_radius(plastic_overlap(h), g.radius_1, g.radius_2);
    const double uncapped = pull_off_per_radius_ * a, cap = 0.5 * p_.k2 * h.plastic_overlap_pow_n;
    return uncapped > cap ? Drop{cap, true} : Drop{uncapped, false};
  }

  /// The history after the overlap has reached a new maximum dmax (with dmax^n already known).
  EepaHistory grown_history(double dmax, double dmax_pow_n, const ContactGeometry& g) const {
    return with_adhesive_branch({dmax, lambda_p_ * dmax_pow_n, 0}, g);
  }

  /// h with kadh set from its dmax and dp^n.
  EepaHistory with_adhesive_branch(EepaHistory h, const ContactGeometry& g) const {
    h.kadh = 0;
    const Drop drop = adhesive_drop(h, g);
    if (drop.value > 0) { // then dp > 0
      if (drop.capped && p_.rules.capped_minimum == EepaRules::CappedMinimum::half_plastic_overlap) {
        h.kadh = drop.value / pow_x(0.5 * plastic_overlap(h)); // (c) reaches fmin at dp / 2
      } else {
        const double dmin_pow_n = h.plastic_overlap_pow_n - drop.value / p_.k2; // where (b) reaches fmin
        h.kadh = drop.value / pow_x_from_pow_n(dmin_pow_n);                     // so that (c) does too
      }
    }
    return h;
  }

  EepaParams p_;
  double lambda_p_;            // 1 - k1/k2
  double lambda_p_root_n_;     // lambda_p^(1/n)
  double x_over_n_;            // x/n
  double n_minus_1_;           // n - 1
  double n_k1_;                // n k1
  double n_k2_;                // n k2
  double pull_off_per_radius_; // 1.5 pi surface_energy
  bool n_is_1_5_;
  bool x_is_1_5_;
  bool x_is_n_;
  bool reload_from_adhesive_;
};

} // namespace dem

#pragma once
// A contact law is a composition of sub-models in fixed slots: normal (with its damping),
// tangential (Mindlin) and rolling (model A, or the spring of model C). The law is chosen once
// per run (a template argument of the force loop), never by a virtual call per contact, and its
// history holds only what its sub-models remember (model A: nothing).
#include "dem/contact/contact_geometry.hpp"
#include "dem/contact/damping.hpp"
#include "dem/contact/eepa.hpp"
#include "dem/contact/hertz.hpp"
#include "dem/contact/mindlin.hpp"
#include "dem/contact/rolling.hpp"
#include "dem/contact/rolling_spring.hpp"
#include "dem/types.hpp"

#include <string>
#include <vector>

namespace dem {

struct FrictionCoefficients {
  double sliding = 0; // mu_s, 1
  double rolling = 0; // mu_r, 1
};

template <class H> struct NormalStage {
  NormalForce force;
  H history;
};

DEM_ALWAYS_INLINE NormalStage<HertzNormal::History> evaluate_normal(const HertzNormal& m,
                                                                    const ContactGeometry& g,
                                                                    double overlap_rate,
                                                                    const HertzNormal::History&) {
  return {m.evaluate(g, overlap_rate), {}};
}
inline double peak_stiffness(const HertzNormal& m, const ContactGeometry& g) {
  return 2 * m.effective_youngs_modulus * std::sqrt(g.effective_radius * g.overlap);
}

/// EEPA with the optional viscous damping slot (off by default: the hysteresis dissipates).
struct EepaDampedNormal {
  EepaNormal model;
  RestitutionDamping damping;
  using History = EepaHistory;
};

DEM_ALWAYS_INLINE NormalStage<EepaHistory> evaluate_normal(const EepaDampedNormal& m,
                                                           const ContactGeometry& g, double overlap_rate,
                                                           const EepaHistory& h) {
  auto r = m.model.evaluate(g, h);
  if (m.damping.active() && r.branch != EepaBranch::separated)
    r.normal.force += m.damping.coefficient(r.normal.stiffness, g.effective_mass) * overlap_rate;
  return {r.normal, r.history};
}
/// The stiffest branch (unloading, k2) sets the time step.
inline double peak_stiffness(const EepaDampedNormal& m, const ContactGeometry& g) {
  const auto& p = m.model.params();
  return p.n * p.k2 * std::pow(g.overlap, p.n - 1);
}

// The normal stiffness k_n of the rolling spring (model C): the elastic one, whatever the
// branch. For EEPA that is the unloading/reloading tangent n k2 d^(n-1), not the virgin n k1
// d^(n-1): rolling deforms an already formed contact elastically, and k_r must not jump by k2/k1
// each time a contact passes its largest overlap. For Hertz it is the tangent 2 E* sqrt(R* d).
inline double elastic_stiffness(const HertzNormal& m, const ContactGeometry& g) {
  return peak_stiffness(m, g);
}
DEM_ALWAYS_INLINE double elastic_stiffness(const EepaDampedNormal& m, const ContactGeometry& g) {
  return m.model.elastic_stiffness(g.overlap);
}

template <class H> struct RollingStage {
  Vec3 torque; // N m, on body 1
  H history;
};

// Both rolling models take F_n = NormalForce::load(), the compressive load without the adhesive
// pull, as the Coulomb limit does: an adhesive contact at zero net force still presses its
// contact area together and still resists rolling (as in JKR), where the net force would
// give it none.
template <class Normal>
DEM_ALWAYS_INLINE RollingStage<RollingModelA::History>
evaluate_rolling(const RollingModelA&, const Normal&, const ContactGeometry& g, const NormalForce& nf,
                 const Vec3&, const Vec3& relative_omega, double rolling_friction, double,
                 const RollingModelA::History&) {
  return {RollingModelA::torque(rolling_friction, g.effective_radius, nf.load(), relative_omega), {}};
}
template <class Normal>
DEM_ALWAYS_INLINE RollingStage<RollingModelC::History>
evaluate_rolling(const RollingModelC& m, const Normal& normal, const ContactGeometry& g,
                 const NormalForce& nf, const Vec3& n, const Vec3& relative_omega, double rolling_friction,
                 double dt, const RollingModelC::History& h) {
  if (rolling_friction == 0) return {Vec3::Zero(), {}}; // k_r = 0: no stiffness to evaluate
  const auto r =
      m.evaluate(g, nf.load(), elastic_stiffness(normal, g), n, relative_omega, rolling_friction, dt, h);
  return {r.torque, r.history};
}

template <class Normal, class Rolling = RollingModelA> struct ContactLaw {
  Normal normal;
  MindlinTangential tangential;
  [[no_unique_address]] Rolling rolling{};

  struct History {
    // Hertz and rolling model A remember nothing: without no_unique_address their empty
    // histories would still take 8 bytes (1, padded) each of every listed pair's history.
    [[no_unique_address]] typename Normal::History normal{};
    MindlinTangential::History tangential{};
    [[no_unique_address]] typename Rolling::History rolling{};
    /// The same contact seen with bodies 1 and 2 exchanged (renumbering can swap them): the
    /// normal histories are symmetric, the tangential and rolling springs change sign.
    History swapped() const { return {normal, tangential.swapped(), rolling.swapped()}; }

    // The history as named doubles (normal, tangential, rolling), for checkpoints.
    static constexpr std::size_t normal_count = Normal::History::value_names.size();
    static constexpr std::size_t rolling_offset =
        normal_count + MindlinTangential::History::value_names.size();
    static constexpr std::size_t value_count = rolling_offset + Rolling::History::value_names.size();
    static std::vector<std::string> value_names() {
      std::vector<std::string> names;
      for (const auto n : Normal::History::value_names) names.push_back("normal." + std::string(n));
      for (const auto n : MindlinTangential::History::value_names)
        names.push_back("tangential." + std::string(n));
      for (const auto n : Rolling::History::value_names) names.push_back("rolling." + std::string(n));
      return names;
    }
    void to_values(double* out) const {
      normal.to_values(out);
      tangential.to_values(out + normal_count);
      rolling.to_values(out + rolling_offset);
    }
    static History from_values(const double* in) {
      return {Normal::History::from_values(in), MindlinTangential::History::from_values(in + normal_count),
              Rolling::History::from_values(in + rolling_offset)};
    }
  };
  struct Result {
    Vec3 force;          // N, on body 1
    Vec3 rolling_torque; // N m, on body 1 (body 2 gets the opposite)
    History history;
  };

  /// n: unit normal from body 1 to body 2. relative_velocity: v1 - v2 at the contact point.
  /// relative_omega: omega1 - omega2. dt: time step (s), for the incremental spring.
  DEM_ALWAYS_INLINE Result evaluate(const ContactGeometry& g, const Vec3& n, const Vec3& relative_velocity,
                                    const Vec3& relative_omega, const FrictionCoefficients& mu, double dt,
                                    const History& h) const {
    const double approach_speed = relative_velocity.dot(n); // = d(overlap)/dt
    const auto ns = evaluate_normal(normal, g, approach_speed, h.normal);
    const Vec3 vt = relative_velocity - approach_speed * n;
    const auto ts = tangential.evaluate(g, ns.force, n, vt, mu.sliding, dt, h.tangential);
    const auto rs =
        evaluate_rolling(rolling, normal, g, ns.force, n, relative_omega, mu.rolling, dt, h.rolling);
    return {-ns.force.force * n + ts.force, rs.torque, {ns.history, ts.history, rs.history}};
  }

  /// Largest normal or tangential stiffness (N/m) at this geometry, for the time-step check.
  double max_stiffness(const ContactGeometry& g) const {
    return std::max(peak_stiffness(normal, g), tangential.stiffness(g));
  }
};

using HertzMindlinLaw = ContactLaw<HertzNormal>;
using EepaLaw = ContactLaw<EepaDampedNormal>;
using EepaRollingCLaw = ContactLaw<EepaDampedNormal, RollingModelC>;

} // namespace dem

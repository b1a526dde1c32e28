// Rolling resistance model C (elastic-plastic spring-dashpot, Ai et al. 2011) against its closed
// forms for one contact: the spring k_r theta up to the step where it caps at mu_r R_r F_n, the
// unloading slope and the hysteresis loop after full mobilisation, and the period and damping
// ratio of a sphere rocking on a flat; then the history through checkpoints, renumbering and
// thread counts in a small bed.
#include "dem/contact/contact_law.hpp"
#include "dem/contact/material.hpp"
#include "dem/insertion.hpp"
#include "dem/io/checkpoint.hpp"
#include "dem/world.hpp"
#include "tests/system/world_fixtures.hpp"
#include "tests/temp_dir.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <omp.h>
#include <vector>

using namespace dem;
using namespace testing_worlds;

namespace {

const double R = 0.85e-3;                                     // m, sphere radius
const double sphere_mass = 4150 * 4.0 / 3.0 * pi * R * R * R; // kg
const double k1 = 1e5, k2 = 4e6;                              // N/m^1.5

EepaRollingCLaw rolling_c_law(double k1_, double k2_, double surface_energy, double eta_r,
                              const ElasticMaterial& m = table2_material) {
  EepaParams p;
  p.k1 = k1_;
  p.k2 = k2_;
  p.surface_energy = surface_energy;
  return {EepaDampedNormal{EepaNormal(p), {}}, MindlinTangential{effective_shear_modulus(m), 1, {}},
          RollingModelC{eta_r}};
}

/// Two equal spheres at a fixed overlap (relative rotation imposed, no relative translation).
ContactGeometry sphere_pair(double overlap) {
  return {overlap, R, R, R / 2, sphere_mass / 2, sphere_mass, sphere_mass};
}

} // namespace

TEST_CASE("rolling model C: the history is stored only for model C, as named values") {
  // Model A and Hertz remember nothing: the histories keep their size from before model C.
  static_assert(sizeof(HertzMindlinLaw::History) == sizeof(Vec3));
  static_assert(sizeof(EepaLaw::History) == sizeof(EepaHistory) + sizeof(Vec3));
  static_assert(sizeof(EepaRollingCLaw::History) == sizeof(EepaHistory) + 2 * sizeof(Vec3));
  CHECK(EepaLaw::History::value_names().size() == 6);
  const auto names = EepaRollingCLaw::History::value_names();
  REQUIRE(names.size() == 9);
  CHECK(names[6] == "rolling.torque_x");
  CHECK(names[8] == "rolling.torque_z");
  EepaRollingCLaw::History h;
  h.normal.max_overlap = 1e-5;
  h.tangential.spring_force = Vec3(1, 2, 3);
  h.rolling.torque = Vec3(4e-7, -5e-7, 6e-7);
  double v[9];
  h.to_values(v);
  const auto back = EepaRollingCLaw::History::from_values(v);
  CHECK(back.rolling.torque == h.rolling.torque);
  CHECK(back.tangential.spring_force == h.tangential.spring_force);
  CHECK(back.normal.max_overlap == h.normal.max_overlap);
  // Bodies 1 and 2 exchanged: the torque on the other body.
  CHECK(h.swapped().rolling.torque == -h.rolling.torque);
  CHECK(h.swapped().tangential.spring_force == -h.tangential.spring_force);
}

TEST_CASE("rolling model C (a): constant rolling rate: torque k_r theta + C_r omega until the step where "
          "k_r theta reaches mu_r R_r F_n, then the cap") {
  const double mu_r = 0.3, eta_r = 0.3, d = 1e-5, dt = 2.5e-6, w = 1.0; // 1, 1, m, s, rad/s
  const auto law = rolling_c_law(k1, k2, 0, eta_r);
  const auto g = sphere_pair(d);
  const Vec3 n = Vec3::UnitZ();
  // Closed forms. k_n: EEPA's elastic (unloading) stiffness n k2 d^(n-1), not k1's.
  const double kn = 1.5 * k2 * std::sqrt(d), rr = R / 2, fn = k1 * std::pow(d, 1.5); // virgin loading
  const double kr = 2.25 * kn * mu_r * mu_r * rr * rr;
  const double limit = mu_r * rr * fn;
  const double ir = 1 / (2 / (1.4 * sphere_mass * R * R)); // two equal spheres: 7/10 m R^2
  const double cr = eta_r * 2 * std::sqrt(ir * kr);
  const double steps_to_cap = limit / (kr * w * dt);
  const int cap_step = static_cast<int>(std::floor(steps_to_cap)) + 1;
  // The cap falls inside a step, not on a step boundary, so the step is unambiguous.
  REQUIRE(steps_to_cap - std::floor(steps_to_cap) > 0.05);
  REQUIRE(steps_to_cap - std::floor(steps_to_cap) < 0.95);
  REQUIRE(cap_step > 100);
  // A twisting part (along n) is not rolling: the spring ignores it, the dashpot damps it.
  const double twist = 0.7; // rad/s
  const Vec3 omega(0, w, twist);
  EepaRollingCLaw::History h;
  int first_capped = -1;
  for (int k = 1; k <= cap_step + 50; ++k) {
    const auto r = law.evaluate(g, n, Vec3::Zero(), omega, {0.5, mu_r}, dt, h);
    h = r.history;
    CHECK(r.rolling_torque.x() == 0.0);
    CHECK(h.rolling.torque.z() == 0.0);
    if (k < cap_step) {
      CHECK(h.rolling.torque.y() == doctest::Approx(-kr * w * dt * k).epsilon(1e-11));
      CHECK(r.rolling_torque.y() == doctest::Approx(-kr * w * dt * k - cr * w).epsilon(1e-11));
      CHECK(r.rolling_torque.z() == doctest::Approx(-cr * twist).epsilon(1e-12));
    } else {
      CHECK(r.rolling_torque.z() == 0.0);
      if (first_capped < 0 && std::abs(r.rolling_torque.y()) <= limit * (1 + 1e-14)) first_capped = k;
      CHECK(r.rolling_torque.y() == doctest::Approx(-limit).epsilon(1e-13)); // no damping once mobilised
    }
  }
  CHECK(first_capped == cap_step);
}

TEST_CASE("rolling model C: adhesion raises the cap to mu_r R_r (F - F_adh), the Coulomb limit's load") {
  const double mu_r = 0.3, d = 1e-5, dt = 2.5e-6, gamma = 8; // 1, m, s, J/m^2
  const auto law = rolling_c_law(k1, k2, gamma, 0);
  const auto g = sphere_pair(d);
  // On virgin loading at a fixed overlap; the normal stage alone gives the force and its adhesive part.
  const auto nf = EepaNormal(law.normal.model.params()).evaluate(g, {}).normal;
  REQUIRE(nf.adhesive < -0.5 * nf.force); // adhesion matters here: the cap is twice mu_r R_r F at least
  EepaRollingCLaw::History h;
  EepaRollingCLaw::Result r{};
  for (int k = 0; k < 5000; ++k) { // 0.125 rad: far past full mobilisation
    r = law.evaluate(g, Vec3::UnitZ(), Vec3::Zero(), Vec3(10.0, 0, 0), {0.5, mu_r}, dt, h);
    h = r.history;
  }
  CHECK(r.rolling_torque.x() == doctest::Approx(-mu_r * R / 2 * (nf.force - nf.adhesive)).epsilon(1e-12));
  CHECK(std::abs(r.rolling_torque.x()) > 2 * mu_r * R / 2 * nf.force);
}

TEST_CASE("rolling model C (b): after full mobilisation the torque unloads with slope k_r, and a cycle "
          "dissipates the elastic-perfectly-plastic loop area 4 M_m (Theta - theta_y)") {
  const double mu_r = 0.3, d = 1e-5, dt = 2.5e-6, w = 1.0;
  const auto law = rolling_c_law(k1, k2, 0, 0); // the spring alone
  const auto g = sphere_pair(d);
  const Vec3 n = Vec3::UnitZ();
  const double kn = 1.5 * k2 * std::sqrt(d), rr = R / 2, fn = k1 * std::pow(d, 1.5);
  const double kr = 2.25 * kn * mu_r * mu_r * rr * rr, limit = mu_r * rr * fn;
  const double theta_y = limit / kr; // rad, rotation that mobilises the spring from zero
  const int amplitude_steps = static_cast<int>(std::round(3 * theta_y / (w * dt)));
  const double big_theta = amplitude_steps * w * dt; // rad, Theta: the cycle runs -Theta .. +Theta

  EepaRollingCLaw::History h;
  double theta = 0, dissipated = 0; // rad; J, the work of the resisting torque over the cycle
  auto step = [&](double rate) {
    const auto r = law.evaluate(g, n, Vec3::Zero(), Vec3(0, rate, 0), {0.5, mu_r}, dt, h);
    h = r.history;
    theta += rate * dt;
    return r.rolling_torque.y();
  };
  for (int k = 0; k < amplitude_steps; ++k) step(w); // to +Theta: mobilised
  CHECK(h.rolling.torque.y() == doctest::Approx(-limit).epsilon(1e-13));
  // The cycle from +Theta down to -Theta and back, the work by the trapezoidal rule. On the way
  // down the torque first unloads from the cap on the elastic slope k_r.
  double previous = h.rolling.torque.y();
  for (int k = 1; k <= 2 * amplitude_steps; ++k) {
    const double m = step(-w);
    if (k <= 100) CHECK(m == doctest::Approx(-limit + kr * w * dt * k).epsilon(1e-11));
    dissipated += -0.5 * (m + previous) * (-w * dt);
    previous = m;
  }
  CHECK(h.rolling.torque.y() == doctest::Approx(limit).epsilon(1e-13));
  for (int k = 1; k <= 2 * amplitude_steps; ++k) {
    const double m = step(w);
    dissipated += -0.5 * (m + previous) * (w * dt);
    previous = m;
  }
  CHECK(std::abs(theta - big_theta) < 1e-12);
  const double area = 4 * limit * (big_theta - theta_y);
  // The discrete path leaves the parallelogram only within one step of its four corners.
  CHECK(std::abs(dissipated - area) < 4 * limit * w * dt);
  CHECK(dissipated > 0.6 * 4 * limit * big_theta); // a real loop, not a sliver
}

namespace {

struct Oscillation {
  double period;        // s, mean of the intervals between downward zero crossings
  double damping_ratio; // 1, from the mean log decrement of successive maxima
  double peak_rotation; // rad, the largest |theta| reached, to show the spring stayed elastic
};

/// A sphere resting on a plane under gravity, set rolling about x at omega0 without slip, then
/// free: the rolling spring is the only restoring torque.
Oscillation rock_on_flat(double mu_r, double eta_r, double omega0, double dt, int periods_expected,
                         double period_guess) {
  // k1 = k2: an elastic normal contact; a stiff material so that the tangential spring is far
  // stiffer than k_r / R^2 and the sphere rolls about its contact point (inertia I_r).
  const ElasticMaterial stiff{6.13e7, 0.225};
  WorldSettings s = settings(dt, Vec3(0, 0, -9.81));
  World w(ContactModel{rolling_c_law(k1, k1, 0, eta_r, stiff), {0.5, mu_r}}, s);
  const Index t = w.add_template(make_sphere(R, 4150));
  w.add_wall(plane_wall("flat", Vec3::Zero(), Vec3::UnitZ(), {10.0, mu_r}));
  const double d0 = std::pow(sphere_mass * 9.81 / k1, 2.0 / 3.0); // m, static overlap
  // Rolling without slip: v = omega x (R z).
  w.add_body(t, Vec3(0, 0, R - d0), Quat::Identity(), Vec3(0, -R * omega0, 0), Vec3(omega0, 0, 0));
  std::vector<double> crossings, maxima; // s, downward zero crossings of omega_x; rad/s, lobe maxima
  double theta = 0, peak = 0, lobe_max = 0, previous = w.bodies().angular_velocity[0].x();
  bool in_lobe = false; // the first lobe starts at its maximum: it is left out
  const auto steps = static_cast<int>(periods_expected * period_guess / dt);
  for (int k = 1; k <= steps; ++k) {
    w.step();
    const double now = w.bodies().angular_velocity[0].x();
    theta += 0.5 * (now + previous) * dt;
    peak = std::max(peak, std::abs(theta));
    if (previous <= 0 && now > 0) {
      in_lobe = true;
      lobe_max = now;
    }
    if (in_lobe) lobe_max = std::max(lobe_max, now);
    if (previous > 0 && now <= 0) {
      crossings.push_back(w.time() - dt * now / (now - previous));
      if (in_lobe) maxima.push_back(lobe_max);
      in_lobe = false;
    }
    previous = now;
  }
  REQUIRE(crossings.size() >= 3);
  const double period = (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
  double ratio = 0;
  if (maxima.size() >= 3) {
    const double decrement =
        std::log(maxima.front() / maxima.back()) / static_cast<double>(maxima.size() - 1); // per period
    ratio = decrement / std::sqrt(4 * pi * pi + decrement * decrement);
  }
  return {period, ratio, peak};
}

} // namespace

TEST_CASE("rolling model C (c): a sphere rocking on a flat on the rolling spring: period 2 pi sqrt(I_r/k_r) "
          "and damping ratio eta_r") {
  const double mu_r = 0.1, dt = 1e-6;
  const double d0 = std::pow(sphere_mass * 9.81 / k1, 2.0 / 3.0);
  const double kn = 1.5 * k1 * std::sqrt(d0);                // N/m
  const double kr = 2.25 * kn * mu_r * mu_r * R * R;         // N m/rad, R_r = R against a wall
  const double ir = 1.4 * sphere_mass * R * R;               // kg m^2, I + m R^2 about the contact point
  const double period = 2 * pi * std::sqrt(ir / kr);         // s
  const double theta_y = mu_r * R * sphere_mass * 9.81 / kr; // rad, where the spring would cap
  const double omega0 = 0.25 * theta_y * 2 * pi / period;    // an amplitude of a quarter of theta_y

  // Tolerances: the tangential spring's compliance and the contact arm R - d0/2 move the period
  // by about 1e-4 (a two-degree-of-freedom model of the same contact; measured: 8e-5), and the
  // undamped tangential oscillation they excite blurs the maxima; a wrong inertia (I instead of
  // I_r: 1.87 times the frequency) or stiffness factor would be off by tens of per cent.
  const auto free = rock_on_flat(mu_r, 0, omega0, dt, 5, period);
  CHECK(free.peak_rotation < 0.3 * theta_y); // elastic throughout
  CHECK(free.peak_rotation > 0.2 * theta_y);
  CHECK(free.period == doctest::Approx(period).epsilon(1e-3));
  CHECK(std::abs(free.damping_ratio) < 2e-3); // the undamped spring keeps its amplitude

  const double eta_r = 0.1;
  const auto damped = rock_on_flat(mu_r, eta_r, omega0, dt, 5, period);
  CHECK(damped.period == doctest::Approx(period / std::sqrt(1 - eta_r * eta_r)).epsilon(1e-3));
  CHECK(damped.damping_ratio == doctest::Approx(eta_r).epsilon(0.01));
}

namespace {

ContactModel bed_model() {
  return {rolling_c_law(k1, k2, 8.0, 0.3), {0.5, 0.3}};
}

/// 60 adhesive paired particles with model C rolling (mu_r 0.3, also against the base) dropped
/// into a cylinder of 8 mm radius, then 20,000 steps (50 ms) on one thread: they have landed.
World rolling_c_bed() {
  omp_set_num_threads(1);
  WorldSettings s = settings(2.5e-6, Vec3(0, 0, -9.81));
  s.skin = 0.05e-3;         // frequent list rebuilds: the history must survive them
  s.reorder_interval = 500; // and re-sorting, which swaps bodies 1 and 2 of some pairs
  s.parallel_threshold = 0; // small as it is, this bed must run on every thread
  World w(bed_model(), s);
  const Index t = w.add_template(make_paired_sphere(0.85e-3, 1.5, 4150));
  w.add_wall(plane_wall("base", Vec3::Zero(), Vec3::UnitZ(), {0.5, 0.3}));
  w.add_wall(cylinder_wall("mould", {0, 0, 8e-3, -1, 1}, {0.2, 0.0}));
  Rng rng(17);
  const auto placements = random_placements({0, 0, 8e-3, 1.3e-3, 1.6e-2}, w.templates()[t], 60, 1e-5, rng);
  REQUIRE(placements.size() == 60);
  for (const auto& p : placements) w.add_body(t, p.position, p.orientation, Vec3(0, 0, -0.6));
  w.run(20000);
  return w;
}

/// The landed bed, 600 steps further on `threads` threads (0: 1, 2, 3 in turn every 100 steps).
std::vector<double> continue_bed(World w, int threads) {
  for (int k = 0; k < 6; ++k) {
    omp_set_num_threads(threads == 0 ? 1 + k % 3 : threads);
    w.run(100);
  }
  omp_set_num_threads(omp_get_num_procs());
  return state_bytes(w);
}

} // namespace

TEST_CASE("rolling model C (d): a bed gives identical bytes on 1, 2, 3 and changing thread counts") {
  const World bed = rolling_c_bed();
  REQUIRE(bed.contact_stats().sphere_contacts > 40);
  const auto one = continue_bed(bed, 1);
  CHECK(same_bytes(one, continue_bed(bed, 2)));
  CHECK(same_bytes(one, continue_bed(bed, 3)));
  CHECK(same_bytes(one, continue_bed(bed, 0)));
}

TEST_CASE("rolling model C (d): checkpoint round trip of the rolling history, and another law is refused") {
  calidem::test::TempDir dir;
  World w = rolling_c_bed(); // on one thread: the thread counts are the test above
  const ContactHistoryState before = w.state().contacts;
  REQUIRE(before.value_names.size() == 9);
  CHECK(before.value_names[6] == "rolling.torque_x");
  // The rolling springs are loaded.
  double largest = 0;
  for (std::size_t p = 0; p < before.pairs.size(); ++p)
    largest = std::max(largest, Vec3(before.pair_values[9 * p + 6], before.pair_values[9 * p + 7],
                                     before.pair_values[9 * p + 8])
                                    .norm());
  CHECK(largest > 0);
  double largest_wall = 0; // the base has mu_r 0.3 too
  for (std::size_t c = 0; c < before.wall_contacts.size(); ++c)
    largest_wall = std::max(largest_wall, std::abs(before.wall_values[9 * c + 6]) +
                                              std::abs(before.wall_values[9 * c + 7]));
  CHECK(largest_wall > 0);
  World straight = w;
  straight.run(1000);

  const std::string path = dir.file("rolling_c.h5");
  io::save_checkpoint(w, path);
  io::Restored r = io::load_checkpoint(path, bed_model());
  const ContactHistoryState after = r.world.state().contacts;
  CHECK(after.pairs == before.pairs);
  CHECK(after.pair_values == before.pair_values);
  CHECK(after.wall_values == before.wall_values);
  r.world.run(1000);
  CHECK(same_bytes(state_bytes(r.world), state_bytes(straight)));
  // A model-A law cannot continue a model-C history.
  CHECK_THROWS_AS((void)io::load_checkpoint(path, ContactModel{eepa(k1, k2, 8.0), {0.5, 0.3}}), InputError);
  omp_set_num_threads(omp_get_num_procs());
}

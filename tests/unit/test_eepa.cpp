// Verification of the EEPA normal contact against closed-form values computed here by hand
// (plain std::pow on the equations, or literals computed to 40 digits), never against a second
// call of the code under test.
#include "dem/contact/eepa.hpp"
#include "dem/input_error.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

using namespace dem;

namespace {

double rel_err(double got, double want) {
  return std::abs(got - want) / std::max(std::abs(want), std::numeric_limits<double>::min());
}

ContactGeometry spheres(double d, double r1 = 1e-3, double r2 = 2e-3) {
  return {d, r1, r2, effective(r1, r2), 1e-6};
}

// A glass-bead-like set: lambda_p = 0.8, small constant pull-off force, moderate surface energy.
EepaParams base() {
  EepaParams p;
  p.k1 = 1e5;
  p.k2 = 5e5;
  p.f0 = -1e-5;
  p.n = 1.5;
  p.x = 1.5;
  p.surface_energy = 0.5;
  return p;
}

// The plastic quantities for a maximum overlap dmax, straight from the equations.
struct Hand {
  double lambda, dp, dpn, a, drop_uncapped, drop, fmin, dmin, kadh;
};

Hand hand(const EepaParams& p, double dmax, double r1, double r2) {
  Hand h{};
  h.lambda = 1 - p.k1 / p.k2;
  h.dp = std::pow(h.lambda, 1 / p.n) * dmax;
  h.dpn = std::pow(h.dp, p.n);
  if (r2 == wall_radius) {
    h.a = std::sqrt(2 * r1 * h.dp - h.dp * h.dp);
  } else {
    const double dd = r1 + r2 - h.dp;
    h.a = std::sqrt(4 * dd * dd * r1 * r1 - std::pow(dd * dd - r2 * r2 + r1 * r1, 2)) / (2 * dd);
  }
  h.drop_uncapped = 1.5 * pi * p.surface_energy * h.a;
  h.drop = std::min(h.drop_uncapped, 0.5 * p.k2 * h.dpn);
  h.fmin = p.f0 - h.drop;
  h.dmin = std::pow(h.dpn + (h.fmin - p.f0) / p.k2, 1 / p.n);
  h.kadh = h.drop > 0 ? h.drop / std::pow(h.dmin, p.x) : 0;
  return h;
}

// Drives a contact from its history along `overlaps` and returns the last result.
EepaNormal::Result drive(const EepaNormal& m, EepaHistory& h, const std::vector<double>& overlaps,
                         double r1 = 1e-3, double r2 = 2e-3) {
  EepaNormal::Result r{};
  for (const double d : overlaps) {
    r = m.evaluate(spheres(d, r1, r2), h);
    h = r.history;
  }
  return r;
}

EepaHistory loaded_to(const EepaNormal& m, double dmax, double r1 = 1e-3, double r2 = 2e-3) {
  EepaHistory h;
  drive(m, h, {0.25 * dmax, 0.5 * dmax, 0.75 * dmax, dmax}, r1, r2);
  return h;
}

} // namespace

TEST_CASE("eepa: virgin loading follows f0 + k1 d^n") {
  const EepaParams p = base();
  const EepaNormal m(p);
  EepaHistory h;
  for (const double d : {1e-9, 1e-7, 3e-6, 1e-5, 2e-5}) {
    CAPTURE(d);
    const auto r = m.evaluate(spheres(d), h);
    CHECK(r.branch == EepaBranch::loading);
    CHECK(rel_err(r.normal.force, p.f0 + p.k1 * std::pow(d, 1.5)) < 1e-12);
    CHECK(rel_err(r.normal.stiffness, 1.5 * p.k1 * std::pow(d, 0.5)) < 1e-12);
    CHECK(r.history.max_overlap == d);
    CHECK(rel_err(r.history.plastic_overlap_pow_n, 0.8 * std::pow(d, 1.5)) < 1e-12);
    h = r.history;
  }
}

TEST_CASE("eepa: unloading follows f0 + k2 (d^n - dp^n) with dp = lambda_p^(1/n) dmax") {
  const EepaParams p = base();
  const EepaNormal m(p);
  const double dmax = 1e-5;
  const EepaHistory h = loaded_to(m, dmax);
  const Hand H = hand(p, dmax, 1e-3, 2e-3);
  CHECK(rel_err(m.plastic_overlap(h), H.dp) < 1e-12);
  for (const double d : {0.99 * dmax, 0.95 * dmax, 0.9 * dmax}) {
    CAPTURE(d);
    REQUIRE(d > H.dmin);
    const auto r = m.evaluate(spheres(d), h);
    CHECK(r.branch == EepaBranch::unloading);
    CHECK(rel_err(r.normal.force, p.f0 + p.k2 * (std::pow(d, 1.5) - std::pow(H.dp, 1.5))) < 1e-12);
    CHECK(rel_err(r.normal.stiffness, 1.5 * p.k2 * std::pow(d, 0.5)) < 1e-12);
    CHECK(rel_err(r.normal.adhesive, p.f0 - H.kadh * std::pow(d, 1.5)) < 1e-12);
    // The history is a function of dmax only, so it passes through unchanged.
    CHECK(r.history.max_overlap == h.max_overlap);
    CHECK(r.history.plastic_overlap_pow_n == h.plastic_overlap_pow_n);
    CHECK(r.history.kadh == h.kadh);
  }
}

TEST_CASE("eepa: below dmin the adhesive branch gives f0 - kadh d^x") {
  const EepaParams p = base();
  const EepaNormal m(p);
  const double dmax = 1e-5;
  const EepaHistory h = loaded_to(m, dmax);
  const Hand H = hand(p, dmax, 1e-3, 2e-3);
  REQUIRE(H.drop_uncapped < 0.5 * p.k2 * H.dpn); // the uncapped case
  CHECK(rel_err(h.kadh, H.kadh) < 1e-12);
  CHECK(rel_err(m.pull_off_force(h, spheres(0.5 * dmax)), H.fmin) < 1e-12);
  for (const double d : {0.99 * H.dmin, 0.5 * H.dmin, 0.01 * H.dmin}) {
    CAPTURE(d);
    const auto r = m.evaluate(spheres(d), h);
    CHECK(r.branch == EepaBranch::adhesive);
    CHECK(rel_err(r.normal.force, p.f0 - H.kadh * std::pow(d, 1.5)) < 1e-12);
    CHECK(r.normal.adhesive == r.normal.force);
    CHECK(r.normal.load() == 0);
    // Documented choice: the unloading stiffness, not the adhesive branch's own tangent.
    CHECK(rel_err(r.normal.stiffness, 1.5 * p.k2 * std::pow(d, 0.5)) < 1e-12);
  }
}

TEST_CASE("eepa: separation gives zero force and resets the history") {
  const EepaParams p = base();
  const EepaNormal m(p);
  const double dmax = 1e-5;
  EepaHistory h = loaded_to(m, dmax);
  const double d_small = 2e-6; // below dmin for this history: adhesive if the history were kept
  REQUIRE(m.evaluate(spheres(d_small), h).branch == EepaBranch::adhesive);
  for (const double d : {0.0, -1e-6}) {
    CAPTURE(d);
    const auto r = m.evaluate(spheres(d), h);
    CHECK(r.branch == EepaBranch::separated);
    CHECK(r.normal.force == 0);
    CHECK(r.normal.adhesive == 0);
    CHECK(r.normal.stiffness == 0);
    CHECK(r.history.max_overlap == 0);
    CHECK(r.history.plastic_overlap_pow_n == 0);
    CHECK(r.history.kadh == 0);
    CHECK(m.plastic_overlap(r.history) == 0);
  }
  h = m.evaluate(spheres(0.0), h).history;
  const auto r = m.evaluate(spheres(d_small), h);
  CHECK(r.branch == EepaBranch::loading);
  CHECK(rel_err(r.normal.force, p.f0 + p.k1 * std::pow(d_small, 1.5)) < 1e-12);
}

TEST_CASE("eepa: reloading along k2 rejoins virgin loading at the previous maximum") {
  const EepaParams p = base();
  const EepaNormal m(p);
  const double dmax = 1e-5;
  EepaHistory h = loaded_to(m, dmax);
  const Hand H = hand(p, dmax, 1e-3, 2e-3);
  drive(m, h, {0.95 * dmax});

  auto r = drive(m, h, {0.99 * dmax}); // reloading
  CHECK(r.branch == EepaBranch::unloading);
  CHECK(rel_err(r.normal.force, p.f0 + p.k2 * (std::pow(0.99 * dmax, 1.5) - H.dpn)) < 1e-12);

  const double virgin_at_max = p.f0 + p.k1 * std::pow(dmax, 1.5);
  r = m.evaluate(spheres(dmax * (1 - 1e-12)), h); // just below: still on k2, already at the k1 value
  CHECK(r.branch == EepaBranch::unloading);
  CHECK(rel_err(r.normal.force, virgin_at_max) < 1e-10);
  r = drive(m, h, {dmax});
  CHECK(r.branch == EepaBranch::loading);
  CHECK(rel_err(r.normal.force, virgin_at_max) < 1e-12);
  CHECK(r.history.max_overlap == dmax);

  r = drive(m, h, {1.2 * dmax}); // beyond: k1 again, and dmax grows
  CHECK(r.branch == EepaBranch::loading);
  CHECK(rel_err(r.normal.force, p.f0 + p.k1 * std::pow(1.2 * dmax, 1.5)) < 1e-12);
  CHECK(h.max_overlap == 1.2 * dmax);
  const Hand H2 = hand(p, 1.2 * dmax, 1e-3, 2e-3);
  CHECK(rel_err(m.plastic_overlap(h), H2.dp) < 1e-12);

  r = drive(m, h, {1.1 * dmax}); // and unloading now runs about the new plastic overlap
  CHECK(r.branch == EepaBranch::unloading);
  CHECK(rel_err(r.normal.force, p.f0 + p.k2 * (std::pow(1.1 * dmax, 1.5) - H2.dpn)) < 1e-12);
}

TEST_CASE("eepa: plastic overlap and pull-off force, unequal spheres and a wall") {
  // Literals computed with 40-digit arithmetic from dp = 0.8^(2/3) dmax and the brief's
  // formulas for a; fmin = f0 - 1.5 pi gamma a (uncapped here).
  const EepaParams p = base();
  const EepaNormal m(p);
  const double dmax = 2e-5;

  SUBCASE("sphere-sphere, r1 = 1 mm, r2 = 3 mm") {
    const EepaHistory h = loaded_to(m, dmax, 1e-3, 3e-3);
    CHECK(rel_err(m.plastic_overlap(h), 1.7235477520255069774e-5) < 1e-14);
    CHECK(rel_err(plastic_contact_radius(1.7235477520255069774e-5, 1e-3, 3e-3), 1.6038369636760721128e-4) <
          1e-13);
    CHECK(rel_err(m.pull_off_force(h, spheres(dmax, 1e-3, 3e-3)), -3.8789518169803811637e-4) < 1e-13);
    // and against the unfactored textbook formula at this (moderate) overlap
    CHECK(rel_err(plastic_contact_radius(1.7235477520255069774e-5, 1e-3, 3e-3), hand(p, dmax, 1e-3, 3e-3).a) <
          1e-10);
  }
  SUBCASE("sphere r1 = 1 mm against a wall") {
    const EepaHistory h = loaded_to(m, dmax, 1e-3, wall_radius);
    ContactGeometry g{dmax, 1e-3, wall_radius, effective(1e-3, wall_radius), 1e-6};
    CHECK(g.effective_radius == 1e-3);
    CHECK(rel_err(m.plastic_overlap(h), 1.7235477520255069774e-5) < 1e-14);
    CHECK(rel_err(plastic_contact_radius(1.7235477520255069774e-5, 1e-3, wall_radius),
                  1.8486182232997412952e-4) < 1e-13);
    CHECK(rel_err(m.pull_off_force(h, g), -4.4557040722080123987e-4) < 1e-13);
  }
}

TEST_CASE("eepa: small-overlap limit a^2 = 2 R* dp") {
  for (const double r2 : {1e-3, 3e-3, 1.0, wall_radius}) {
    const double r1 = 1e-3;
    const double rstar = effective(r1, r2);
    CAPTURE(r2);
    // The correction is O(dp / r); the factored formula keeps it visible down to dp / r = 1e-12,
    // where the unfactored one would have cancelled away most of its digits.
    for (const double dp : {1e-9 * r1, 1e-12 * r1}) {
      CAPTURE(dp);
      const double a = plastic_contact_radius(dp, r1, r2);
      CHECK(std::abs(a * a / (2 * rstar * dp) - 1) < 10 * dp / r1 + 1e-14);
    }
    const double dp = 1e-3 * r1; // and the correction is really of that order
    const double a = plastic_contact_radius(dp, r1, r2);
    CHECK(std::abs(a * a / (2 * rstar * dp) - 1) < 3 * dp / r1);
  }
  CHECK(plastic_contact_radius(0, 1e-3, 2e-3) == 0);
  CHECK(plastic_contact_radius(0, 1e-3, wall_radius) == 0);
}

TEST_CASE("eepa: lightly loaded contact: the adhesive drop is capped at 0.5 k2 dp^n") {
  EepaParams p = base();
  p.surface_energy = 50;
  const EepaNormal m(p);
  const double dmax = 1e-7;
  const EepaHistory h = loaded_to(m, dmax);
  const Hand H = hand(p, dmax, 1e-3, 2e-3);
  REQUIRE(H.drop_uncapped > 0.5 * p.k2 * H.dpn); // the cap is active

  const double drop = p.f0 - m.pull_off_force(h, spheres(dmax));
  CHECK(rel_err(drop, 0.5 * p.k2 * std::pow(H.dp, 1.5)) < 1e-12);
  const double dmin = std::pow(0.5, 1 / 1.5) * H.dp; // dp^n - 0.5 dp^n = dmin^n
  CHECK(dmin > 0);
  CHECK(rel_err(h.kadh, drop / std::pow(dmin, 1.5)) < 1e-12);

  // Offsets of +-eps dmin move the force by at most eps dmin |df/dd|: a jump would be O(drop).
  const double eps = 1e-9, change = 2 * eps * (1.5 * p.k2 * std::pow(dmin, 1.5) + 1.5 * drop);
  const auto above = m.evaluate(spheres(dmin * (1 + eps)), h);
  const auto below = m.evaluate(spheres(dmin * (1 - eps)), h);
  CHECK(above.branch == EepaBranch::unloading);
  CHECK(below.branch == EepaBranch::adhesive);
  CHECK(change < 1e-5 * drop);
  CHECK(std::abs(above.normal.force - below.normal.force) < change);
  CHECK(std::abs(below.normal.force - (p.f0 - drop)) < change);

  const auto near_zero = m.evaluate(spheres(1e-12 * dmin), h); // f -> f0 as d -> 0 on (c)
  CHECK(near_zero.branch == EepaBranch::adhesive);
  CHECK(std::abs(near_zero.normal.force - p.f0) < 1e-15 * drop);
}

TEST_CASE("eepa: force continuous at the unloading/adhesive switch (uncapped)") {
  for (const double f0 : {0.0, -1e-5}) {
    EepaParams p = base();
    p.f0 = f0;
    const EepaNormal m(p);
    const double dmax = 1e-5;
    const EepaHistory h = loaded_to(m, dmax);
    const Hand H = hand(p, dmax, 1e-3, 2e-3);
    REQUIRE(H.drop_uncapped < 0.5 * p.k2 * H.dpn);
    // Offsets of +-eps dmin move the force by at most eps dmin |df/dd|: a jump would be O(drop).
    const double eps = 1e-9, change = 2 * eps * (1.5 * p.k2 * std::pow(H.dmin, 1.5) + 1.5 * H.drop);
    const auto above = m.evaluate(spheres(H.dmin * (1 + eps)), h);
    const auto below = m.evaluate(spheres(H.dmin * (1 - eps)), h);
    CHECK(above.branch == EepaBranch::unloading);
    CHECK(below.branch == EepaBranch::adhesive);
    CHECK(change < 1e-5 * H.drop);
    CHECK(std::abs(above.normal.force - below.normal.force) < change);
    CHECK(std::abs(above.normal.force - H.fmin) < change);
    // load() = force - adhesive is continuous there too (0 on the adhesive side).
    CHECK(std::abs(above.normal.load() - below.normal.load()) < change);
  }
}

TEST_CASE("eepa: energy dissipated in a closed loop equals the analytic loop area") {
  // With f0 = 0 the work done on the contact over 0 -> dmax -> 0 is
  //   W = int_0^dmax k1 d^n dd - int_0^dmax f_unload dd
  //     = k1 dmax^(n+1)/(n+1)
  //       - k2 [(dmax^(n+1) - dmin^(n+1))/(n+1) - dp^n (dmax - dmin)]   (branch b, dmin..dmax)
  //       + kadh dmin^(x+1)/(x+1)                                        (branch c, 0..dmin)
  struct Exponents {
    double n, x;
  };
  for (const Exponents e :
       {Exponents{1.5, 1.5}, Exponents{1.3, 2.0}, Exponents{1.0, 1.0}, Exponents{2.5, 1.2}}) {
    CAPTURE(e.n);
    CAPTURE(e.x);
    EepaParams p = base();
    p.f0 = 0;
    p.n = e.n;
    p.x = e.x;
    const EepaNormal m(p);
    const double dmax = 1e-5;
    const Hand H = hand(p, dmax, 1e-3, 2e-3);
    REQUIRE(H.kadh > 0);

    const int steps = 100000;
    EepaHistory h;
    double work = 0, d_prev = 0, f_prev = 0;
    std::set<EepaBranch> seen;
    auto step = [&](double d) {
      const auto r = m.evaluate(spheres(d), h);
      h = r.history;
      seen.insert(r.branch);
      work += 0.5 * (f_prev + r.normal.force) * (d - d_prev);
      d_prev = d;
      f_prev = r.normal.force;
    };
    for (int i = 1; i <= steps; ++i) step(dmax * i / steps);
    for (int i = steps - 1; i >= 0; --i) step(dmax * i / steps);
    const std::set<EepaBranch> all{EepaBranch::loading, EepaBranch::unloading, EepaBranch::adhesive,
                                   EepaBranch::separated};
    CHECK(seen == all);

    const double n = e.n, x = e.x;
    const double area =
        p.k1 * std::pow(dmax, n + 1) / (n + 1) -
        p.k2 * ((std::pow(dmax, n + 1) - std::pow(H.dmin, n + 1)) / (n + 1) - H.dpn * (dmax - H.dmin)) +
        H.kadh * std::pow(H.dmin, x + 1) / (x + 1);
    CHECK(area > 0);
    CHECK(rel_err(work, area) < 1e-8); // trapezoid error here is ~1e-10
  }
}

TEST_CASE("eepa: linear branches (n = 1, x = 1) on the general pow path") {
  EepaParams p = base();
  p.n = 1;
  p.x = 1;
  const EepaNormal m(p);
  const double dmax = 1e-5;
  const double lambda = 0.8, dp = lambda * dmax;
  EepaHistory h;
  auto r = drive(m, h, {0.5 * dmax, dmax});
  CHECK(r.branch == EepaBranch::loading);
  CHECK(rel_err(r.normal.force, p.f0 + p.k1 * dmax) < 1e-12);
  CHECK(rel_err(r.normal.stiffness, p.k1) < 1e-12);
  CHECK(rel_err(m.plastic_overlap(h), dp) < 1e-12);

  // Hand values for the linear model: a from the unfactored formula, dmin = dp - drop / k2.
  const double r1 = 1e-3, r2 = 2e-3, dd = r1 + r2 - dp;
  const double a = std::sqrt(4 * dd * dd * r1 * r1 - std::pow(dd * dd - r2 * r2 + r1 * r1, 2)) / (2 * dd);
  const double drop = 1.5 * pi * p.surface_energy * a;
  REQUIRE(drop < 0.5 * p.k2 * dp);
  const double dmin = dp - drop / p.k2;
  const double kadh = drop / dmin;

  r = m.evaluate(spheres(0.9 * dmax), h);
  CHECK(r.branch == EepaBranch::unloading);
  CHECK(rel_err(r.normal.force, p.f0 + p.k2 * (0.9 * dmax - dp)) < 1e-10);
  CHECK(rel_err(r.normal.stiffness, p.k2) < 1e-12);
  r = m.evaluate(spheres(0.5 * dmin), h);
  CHECK(r.branch == EepaBranch::adhesive);
  CHECK(rel_err(r.normal.force, p.f0 - kadh * 0.5 * dmin) < 1e-10);
}

TEST_CASE("eepa: general exponents (n = 1.3, x = 2.2) on every branch") {
  EepaParams p = base();
  p.n = 1.3;
  p.x = 2.2;
  const EepaNormal m(p);
  const double dmax = 1e-5;
  EepaHistory h;
  auto r = drive(m, h, {0.3 * dmax, dmax});
  CHECK(r.branch == EepaBranch::loading);
  CHECK(rel_err(r.normal.force, p.f0 + p.k1 * std::pow(dmax, 1.3)) < 1e-12);
  CHECK(rel_err(r.normal.stiffness, 1.3 * p.k1 * std::pow(dmax, 0.3)) < 1e-12);
  const Hand H = hand(p, dmax, 1e-3, 2e-3);
  r = m.evaluate(spheres(0.97 * dmax), h);
  CHECK(r.branch == EepaBranch::unloading);
  CHECK(rel_err(r.normal.force, p.f0 + p.k2 * (std::pow(0.97 * dmax, 1.3) - H.dpn)) < 1e-12);
  r = m.evaluate(spheres(0.5 * H.dmin), h);
  CHECK(r.branch == EepaBranch::adhesive);
  CHECK(rel_err(r.normal.force, p.f0 - H.kadh * std::pow(0.5 * H.dmin, 2.2)) < 1e-12);
}

TEST_CASE("eepa: the n = x = 1.5 fast path agrees with std::pow") {
  const EepaParams p = base();
  EepaParams q = p; // one ulp off 1.5: the same model on the pow path
  q.n = std::nextafter(1.5, 2.0);
  q.x = std::nextafter(1.5, 2.0);
  const EepaNormal fast(p), slow(q);
  const double dmax = 1e-5;
  const Hand H = hand(p, dmax, 1e-3, 2e-3);
  EepaHistory hf, hs;
  // loading, then unloading and adhesive points away from the branch switches
  for (const double d :
       {1e-8, 1e-6, 5e-6, dmax, 0.97 * dmax, 0.9 * dmax, 0.8 * H.dmin, 0.3 * H.dmin, 1e-3 * H.dmin}) {
    CAPTURE(d);
    const auto rf = fast.evaluate(spheres(d), hf);
    const auto rs = slow.evaluate(spheres(d), hs);
    hf = rf.history;
    hs = rs.history;
    REQUIRE(rf.branch == rs.branch);
    CHECK(rel_err(rf.normal.force, rs.normal.force) < 1e-12);
    CHECK(rel_err(rf.normal.adhesive, rs.normal.adhesive) < 1e-12);
    CHECK(rel_err(rf.normal.stiffness, rs.normal.stiffness) < 1e-12);
    CHECK(rel_err(rf.history.kadh, rs.history.kadh) < 1e-12);
    CHECK(rel_err(rf.history.plastic_overlap_pow_n, rs.history.plastic_overlap_pow_n) < 1e-12);
    // and against the equations with std::pow(., 1.5)
    const double dn = std::pow(d, 1.5);
    const double want = rf.branch == EepaBranch::loading     ? p.f0 + p.k1 * dn
                        : rf.branch == EepaBranch::unloading ? p.f0 + p.k2 * (dn - H.dpn)
                                                             : p.f0 - H.kadh * dn;
    CHECK(rel_err(rf.normal.force, want) < 1e-12);
  }
}

TEST_CASE("eepa: k1 == k2 is elastic, and no surface energy means no adhesive pull") {
  SUBCASE("k1 == k2: no plastic overlap, loading and unloading coincide") {
    EepaParams p = base();
    p.k2 = p.k1;
    const EepaNormal m(p);
    EepaHistory h = loaded_to(m, 1e-5);
    CHECK(m.plastic_overlap(h) == 0);
    CHECK(h.kadh == 0);
    const auto r = m.evaluate(spheres(0.5e-5), h);
    CHECK(r.branch == EepaBranch::loading); // (a) holds with equality
    CHECK(rel_err(r.normal.force, p.f0 + p.k1 * std::pow(0.5e-5, 1.5)) < 1e-12);
  }
  SUBCASE("surface_energy = 0: kadh = 0, the adhesive branch is f = f0 below dp") {
    EepaParams p = base();
    p.surface_energy = 0;
    const EepaNormal m(p);
    const EepaHistory h = loaded_to(m, 1e-5);
    CHECK(h.kadh == 0);
    CHECK(m.pull_off_force(h, spheres(1e-5)) == p.f0);
    const auto r = m.evaluate(spheres(0.5 * m.plastic_overlap(h)), h);
    CHECK(r.branch == EepaBranch::adhesive);
    CHECK(r.normal.force == p.f0);
  }
}

TEST_CASE("eepa: the plastic quantities come from the history's cache") {
  // They are recomputed only when dmax grows; below it the stored kadh is what is used.
  const EepaParams p = base();
  const EepaNormal m(p);
  EepaHistory h = loaded_to(m, 1e-5);
  const Hand H = hand(p, 1e-5, 1e-3, 2e-3);
  h.kadh *= 2;
  const double d = 0.5 * H.dmin;
  const auto r = m.evaluate(spheres(d), h);
  CHECK(r.history.kadh == h.kadh);
  CHECK(rel_err(r.normal.force, p.f0 - 2 * H.kadh * std::pow(d, 1.5)) < 1e-12);
}

TEST_CASE("eepa: parameters are parsed with defaults and bad ones name their field") {
  const EepaParams p = parse_eepa_params({{"k1", 1e5}, {"k2", 2e5}}, "contact.eepa");
  CHECK(p.k1 == 1e5);
  CHECK(p.k2 == 2e5);
  CHECK(p.f0 == 0);
  CHECK(p.n == 1.5);
  CHECK(p.x == 1.5);
  CHECK(p.surface_energy == 0);

  auto error_of = [](const nlohmann::json& j) -> std::string {
    try {
      parse_eepa_params(j, "contact.eepa");
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  };
  const nlohmann::json good = {{"k1", 1e5}, {"k2", 2e5}};
  auto with = [&](const char* key, const nlohmann::json& v) {
    nlohmann::json j = good;
    j[key] = v;
    return j;
  };
  CHECK(error_of(with("k2", 5e4)).find("contact.eepa.k2:") != std::string::npos); // k2 < k1
  CHECK(error_of(with("k1", -1.0)).find("contact.eepa.k1:") != std::string::npos);
  CHECK(error_of(with("k1", 0.0)).find("contact.eepa.k1:") != std::string::npos);
  CHECK(error_of(with("k1", "1e5")).find("contact.eepa.k1:") != std::string::npos);
  CHECK(error_of(with("k3", 1.0)).find("contact.eepa.k3:") != std::string::npos);
  CHECK(error_of({{"k2", 2e5}}).find("contact.eepa.k1:") != std::string::npos);
  CHECK(error_of(with("n", 3.5)).find("contact.eepa.n:") != std::string::npos);
  CHECK(error_of(with("n", 0.5)).find("contact.eepa.n:") != std::string::npos);
  CHECK(error_of(with("x", 0.9)).find("contact.eepa.x:") != std::string::npos);
  CHECK(error_of(with("f0", 1e-3)).find("contact.eepa.f0:") != std::string::npos);
  CHECK(error_of(with("surface_energy", -0.1)).find("contact.eepa.surface_energy:") != std::string::npos);
  CHECK(error_of(nlohmann::json::array()).find("contact.eepa:") != std::string::npos);

  EepaParams bad = base();
  bad.k2 = 0.5 * bad.k1;
  CHECK_THROWS_WITH_AS(EepaNormal{bad}, doctest::Contains("eepa.k2"), InputError);
  bad = base();
  bad.k1 = std::nan("");
  CHECK_THROWS_WITH_AS(EepaNormal{bad}, doctest::Contains("eepa.k1"), InputError);
}

TEST_CASE("eepa: branch names") {
  CHECK(to_string(EepaBranch::loading) == "loading");
  CHECK(to_string(EepaBranch::unloading) == "unloading");
  CHECK(to_string(EepaBranch::adhesive) == "adhesive");
  CHECK(to_string(EepaBranch::separated) == "separated");
}

TEST_CASE("eepa rules: a capped light-load well ends at dp/2 with half_plastic_overlap, 17 % deeper") {
  // n = x = 1.5, capped drop D = 0.5 k2 P with P = dp^n. Seed's rule: the adhesive branch meets
  // the unloading one at fmin, dmin^n = P/2. LIGGGHTS's: it reaches fmin at dp/2, so
  // kadh = D / (dp/2)^1.5 = sqrt(2) k2, and it crosses the unloading branch k2 (u - P) at
  // u = P / (1 + sqrt(2)) (u = d^1.5), below fmin: f = f0 - sqrt(2) k2 P / (1 + sqrt(2)).
  EepaParams p = base();
  p.surface_energy = 50; // a large surface energy: the cap binds
  const double dmax = 1e-6;
  const Hand H = hand(p, dmax, 1e-3, 2e-3);
  REQUIRE(H.drop_uncapped > 0.5 * p.k2 * H.dpn);
  const double k2P = p.k2 * H.dpn;

  const EepaNormal seed(p);
  EepaHistory hs = loaded_to(seed, dmax);
  CHECK(rel_err(hs.kadh, 0.5 * k2P / (0.5 * H.dpn)) < 1e-12); // kadh = D / dmin^1.5 = k2
  auto r = seed.evaluate(spheres(std::pow(0.5 * H.dpn, 1 / 1.5)), hs);
  CHECK(rel_err(r.normal.force, p.f0 - 0.5 * k2P) < 1e-10);

  p.rules.capped_minimum = EepaRules::CappedMinimum::half_plastic_overlap;
  const EepaNormal peer(p);
  EepaHistory h = loaded_to(peer, dmax);
  CHECK(rel_err(h.kadh, 0.5 * k2P / std::pow(0.5 * H.dp, 1.5)) < 1e-12);
  CHECK(rel_err(h.kadh, std::sqrt(2.0) * p.k2) < 1e-12);
  CHECK(rel_err(peer.pull_off_force(h, spheres(dmax)), p.f0 - 0.5 * k2P) < 1e-12); // same fmin
  r = peer.evaluate(spheres(0.5 * H.dp), h);
  CHECK(r.branch == EepaBranch::adhesive);
  CHECK(rel_err(r.normal.force, p.f0 - 0.5 * k2P) < 1e-10);
  // The deepest point of the path, where the branches cross.
  const double u_star = H.dpn / (1 + std::sqrt(2.0));
  const double well = p.f0 - std::sqrt(2.0) * k2P / (1 + std::sqrt(2.0));
  r = peer.evaluate(spheres(std::pow(u_star, 1 / 1.5)), h);
  CHECK(rel_err(r.normal.force, well) < 1e-9);
  CHECK((well - p.f0) / (-0.5 * k2P) == doctest::Approx(1.1716).epsilon(1e-4));
  for (const double f : {0.9, 0.99, 1.01, 1.1}) { // the force is higher either side of it
    CAPTURE(f);
    CHECK(peer.evaluate(spheres(std::pow(f * u_star, 1 / 1.5)), h).normal.force > well);
  }
  // Uncapped contacts (a heavy load) are the same under both rules.
  const double heavy = 2e-4;
  const Hand Hh = hand(p, heavy, 1e-3, 2e-3);
  REQUIRE(Hh.drop_uncapped < 0.5 * p.k2 * Hh.dpn);
  CHECK(loaded_to(peer, heavy).kadh == loaded_to(seed, heavy).kadh);
}

TEST_CASE("eepa rules: wall_adhesion false removes the pull-off against walls only") {
  EepaParams p = base();
  p.rules.wall_adhesion = false;
  const EepaNormal m(p);
  const double dmax = 1e-5;
  const auto wall = [](double d) { return ContactGeometry{d, 1e-3, wall_radius, 1e-3, 1e-6}; };
  EepaHistory h;
  for (const double d : {0.5 * dmax, dmax}) h = m.evaluate(wall(d), h).history;
  CHECK(h.kadh == 0);
  CHECK(m.pull_off_force(h, wall(dmax)) == p.f0);
  const auto r = m.evaluate(wall(0.5 * m.plastic_overlap(h)), h);
  CHECK(r.branch == EepaBranch::adhesive);
  CHECK(r.normal.force == p.f0); // f0 is a constant of the law and stays
  // Against a sphere the same law adheres as the seed's.
  const EepaNormal seed(base());
  CHECK(loaded_to(m, dmax).kadh == loaded_to(seed, dmax).kadh);
  CHECK(loaded_to(m, dmax).kadh > 0);
  // And the seed's law adheres to walls.
  EepaHistory hw;
  for (const double d : {0.5 * dmax, dmax}) hw = seed.evaluate(wall(d), hw).history;
  CHECK(hw.kadh > 0);
}

TEST_CASE("eepa rules: parsed by name, and bad ones name their field") {
  const EepaParams p =
      parse_eepa_params({{"k1", 1e5},
                         {"k2", 2e5},
                         {"rules", {{"capped_minimum", "half_plastic_overlap"}, {"wall_adhesion", false}}}},
                        "contact");
  CHECK(p.rules.capped_minimum == EepaRules::CappedMinimum::half_plastic_overlap);
  CHECK_FALSE(p.rules.wall_adhesion);
  CHECK(parse_eepa_params({{"k1", 1e5}, {"k2", 2e5}}, "c").rules.is_default());
  CHECK(parse_eepa_rules(to_json(p.rules), "r") == p.rules);
  auto error_of = [](const nlohmann::json& j) -> std::string {
    try {
      (void)parse_eepa_rules(j, "spec.eepa_rules");
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  CHECK(error_of({{"capped_minimum", "dp/2"}}).find("spec.eepa_rules.capped_minimum") != std::string::npos);
  CHECK(error_of({{"capped_minimum", "dp/2"}}).find("half_plastic_overlap") != std::string::npos);
  CHECK(error_of({{"wall_adhesion", 0}}).find("spec.eepa_rules.wall_adhesion: must be true or false") !=
        std::string::npos);
  CHECK(error_of({{"reload", "x"}}).find("spec.eepa_rules.reload: must be") != std::string::npos);
  CHECK(error_of({{"reloads", "x"}}).find("spec.eepa_rules.reloads: unknown key") != std::string::npos);
  CHECK(error_of(nlohmann::json::array()).find("must be a JSON object") != std::string::npos);
}

TEST_CASE("eepa rules: reload from_adhesive_branch starts the k2 line at the adhesive branch's last point") {
  EepaParams p = base();
  const double dmax = 1e-5;
  const Hand H = hand(p, dmax, 1e-3, 2e-3);
  const double da = 0.5 * H.dmin, db = 0.55 * H.dmin; // on the adhesive branch, then a little up
  const double dan = std::pow(da, 1.5), dbn = std::pow(db, 1.5);

  const EepaNormal seed(p);
  EepaHistory hs = loaded_to(seed, dmax);
  REQUIRE(seed.evaluate(spheres(da), hs).branch == EepaBranch::adhesive);
  hs = seed.evaluate(spheres(da), hs).history;
  auto r = seed.evaluate(spheres(db), hs); // the seed's: back up the adhesive branch
  CHECK(r.branch == EepaBranch::adhesive);
  CHECK(rel_err(r.normal.force, p.f0 - H.kadh * dbn) < 1e-12);

  p.rules.reload = EepaRules::Reload::from_adhesive_branch;
  const EepaNormal peer(p);
  EepaHistory h = loaded_to(peer, dmax);
  r = peer.evaluate(spheres(da), h);
  CHECK(r.branch == EepaBranch::adhesive);
  CHECK(rel_err(r.normal.force, p.f0 - H.kadh * dan) < 1e-12); // unloading is the seed's
  h = r.history;
  r = peer.evaluate(spheres(db), h);
  const double dp_new_n = dan + H.kadh / p.k2 * dan; // k2 (da^n - dp^n) = -kadh da^x, x = n
  CHECK(r.branch == EepaBranch::unloading);
  CHECK(rel_err(r.normal.force, p.f0 + p.k2 * (dbn - dp_new_n)) < 1e-10);
  CHECK(r.normal.force > p.f0 - H.kadh * dbn); // stiffer than climbing the adhesive branch
  // The adhesive branch now follows the new plastic overlap (hand: its contact radius and dmin).
  const double dp_new = std::pow(dp_new_n, 1 / 1.5);
  const double dd = 1e-3 + 2e-3 - dp_new;
  const double a = std::sqrt(4 * dd * dd * 1e-6 - std::pow(dd * dd - 4e-6 + 1e-6, 2)) / (2 * dd);
  const double drop = std::min(1.5 * pi * p.surface_energy * a, 0.5 * p.k2 * dp_new_n);
  CHECK(rel_err(r.history.kadh, drop / (dp_new_n - drop / p.k2)) < 1e-9);
  CHECK(rel_err(r.history.max_overlap, std::pow(dp_new_n / H.lambda, 1 / 1.5)) < 1e-12);
  // Virgin loading resumes where the new k2 line meets it, below the old dmax.
  const double d_meet = std::pow(dp_new_n / H.lambda, 1 / 1.5);
  REQUIRE(d_meet < dmax);
  h = r.history;
  CHECK(peer.evaluate(spheres(1.01 * d_meet), h).branch == EepaBranch::loading);
}

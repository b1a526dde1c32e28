// The virtual K0 test at small scale: friction lowers the lateral pressure ratio.
#include "calibration/lab/k0.hpp"
#include "tests/lab/lab_fixtures.hpp"
#include "tests/temp_dir.hpp"

#include <doctest/doctest.h>

using namespace calidem::lab;

TEST_CASE("a frictionless packing gives a high K0 and friction lowers it") {
  calidem::test::TempDir tmp;
  RunOptions o;
  o.quiet = true;
  o.records = false;
  TestSpec frictionless = calidem::test::small_cell(0);
  frictionless.contact.sliding_friction = 0;
  frictionless.contact.rolling_friction = 0;
  frictionless.contact.platen_friction = 0;
  o.output_dir = tmp.path("frictionless");
  const auto a = run_k0(frictionless, o);
  o.output_dir = tmp.path("friction");
  const auto b = run_k0(calidem::test::small_cell(0), o);
  const double k_free = a.k0, k_friction = b.k0;
  CAPTURE(k_free);
  CAPTURE(k_friction);
  CHECK(k_free > 0.55);
  CHECK(k_friction < k_free - 0.2);
  CHECK(k_friction > 0.1);
  // The target was reached on loading, and unloading ends with the platen free.
  CHECK(a.at_target.top_stress >= 50e3);
  CHECK(b.unloading.back().top <= 0);
  // Locked-in lateral stress: K on unloading exceeds K0 (seed paper: ~0.6 at 5 kPa).
  double k_late = 0;
  for (const auto& p : b.unloading)
    if (const double v = 0.5 * (p.top + p.bottom); v > 10e3) k_late = p.lateral / v;
  CHECK(k_late > k_friction);
}

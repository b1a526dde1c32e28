// A very small virtual EPT (40 paired particles, one level): fast enough to run under the
// sanitizers with the unit tests, so every stage's code is checked for memory errors and
// undefined behaviour, not only for its results (those are the "lab" tests).
#include "calibration/lab/ept.hpp"
#include "tests/temp_dir.hpp"

#include <doctest/doctest.h>

TEST_CASE("lab smoke: a 40-particle EPT runs every stage and yields a positive sigma_u") {
  calidem::test::TempDir tmp;
  calidem::lab::TestSpec s = calidem::lab::full_fidelity();
  s.name = "smoke";
  s.particles.count = 40;
  s.cell.diameter = 0.007;
  s.scaling.speed_factor = 4;
  s.sigma_1 = {10e3};
  s.k0_stress = 5e3;
  calidem::lab::RunOptions o;
  o.output_dir = tmp.path("run");
  o.quiet = true;
  o.records = true; // exercise the HDF5 records too
  const auto summary = calidem::lab::run_ept(s, o);
  REQUIRE(summary.levels.size() == 1);
  CHECK(summary.levels[0].sigma_u > 0);
  CHECK(summary.levels[0].sigma_u < 10e3);
  CHECK(summary.k0_from_loading.has_value());
}

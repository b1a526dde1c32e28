// The virtual EPT at small scale: every stage keeps every particle, the platens agree in
// equilibrium, a cohesionless sample has no unconfined strength, sigma_u grows with sigma_1
// and with surface energy, a resumed run gives the same result, failures name the stage.
#include "calibration/lab/cell.hpp"
#include "calibration/lab/ept.hpp"
#include "calibration/lab/procedures.hpp"
#include "tests/lab/lab_fixtures.hpp"
#include "tests/temp_dir.hpp"

#include <cmath>
#include <doctest/doctest.h>
#include <filesystem>
#include <string>

using namespace calidem::lab;
using calidem::test::small_cell;

namespace {

struct Census {
  std::size_t bodies;
  double mass;
  bool inside_mould; // every sphere centre within the mould, by more than half a radius
};

Census census(const Cell& c) {
  const auto& s = c.world().spheres();
  bool inside = true;
  for (std::size_t i = 0; i < s.size(); ++i)
    inside = inside && std::hypot(s.position[i].x(), s.position[i].y()) + 0.5 * s.radius[i] <= c.radius();
  return {c.world().bodies().size(), c.mass(), inside};
}

RunOptions quiet(const std::string& dir) {
  RunOptions o;
  o.output_dir = dir;
  o.quiet = true;
  o.records = false;
  return o;
}

} // namespace

TEST_CASE("every stage keeps every particle and the platens agree at rest") {
  const TestSpec spec = small_cell(8).scaled();
  Cell cell(spec);
  StageRunner runner("test", spec.protocol, true);
  fill_and_rest(cell, spec, runner);
  const double body_mass = cell.world().templates()[0].mass;
  const Census filled = census(cell);
  CHECK(filled.bodies == 150);
  CHECK(filled.mass == doctest::Approx(150 * body_mass).epsilon(1e-12));
  CHECK(filled.inside_mould);

  Curve curve;
  ConfinedState reached{};
  // Slowly, so that the load that remains when the platen stops is static, not inertial.
  TestSpec slow = spec;
  slow.protocol.consolidation_speed = 0.005;
  confined_load(cell, slow, runner, 20e3, curve, reached);
  CHECK(reached.top_stress >= 20e3);
  CHECK(census(cell).bodies == 150);
  CHECK(census(cell).inside_mould);
  // Hold the platen still and let the sample come to rest: with a frictionless mould the base
  // carries the platen load plus the weight.
  cell.world().run(4000);
  StressAverage avg;
  for (int i = 0; i < 2000; ++i) {
    cell.world().step();
    avg.add(cell);
  }
  const double weight_stress = cell.mass() * 9.81 / cell.area();
  CAPTURE(avg.mean_top());
  CAPTURE(avg.mean_bottom());
  CAPTURE(weight_stress);
  CHECK(avg.mean_top() > 0.1 * 20e3); // the platen still carries load
  CHECK(std::abs(avg.mean_bottom() - avg.mean_top() - weight_stress) < 1e-3 * avg.mean_top());

  Curve unloading, crushing;
  confined_unload(cell, spec, runner, unloading);
  CHECK(unloading.back().top <= 0);
  CHECK(census(cell).mass == filled.mass);
  remove_mould_and_relax(cell, spec, runner);
  CHECK(!cell.mould_present());
  CrushResult r;
  crush(cell, spec, runner, crushing, r);
  CHECK(census(cell).bodies == 150);
  CHECK(census(cell).mass == filled.mass);
  CHECK(r.peak_stress > 0);
}

TEST_CASE("flow function: no strength without cohesion and sigma_u growing with sigma_1 and surface energy") {
  calidem::test::TempDir tmp;
  const auto none = run_ept(small_cell(0), quiet(tmp.path("g0")));
  const auto weak = run_ept(small_cell(8), quiet(tmp.path("g8")));
  const auto strong = run_ept(small_cell(20), quiet(tmp.path("g20")));
  const auto su = [](const nlohmann::json& s, int k) { return s["levels"][k]["sigma_u_kPa"].get<double>(); };
  for (int k = 0; k < 2; ++k) {
    CAPTURE(k);
    CHECK(su(none, k) < 0.02 * su(weak, k));
    CHECK(su(strong, k) > su(weak, k));
  }
  CHECK(su(weak, 1) > su(weak, 0));
  CHECK(su(strong, 1) > su(strong, 0));
  CHECK(weak["flow_function"]["slope"].get<double>() > 0);
  // Denser under more stress, and a looser packing with more adhesion.
  const auto rho = [](const nlohmann::json& s, int k) {
    return s["levels"][k]["bulk_density_kg_m3"].get<double>();
  };
  CHECK(rho(weak, 1) > rho(weak, 0));
  CHECK(rho(strong, 0) < rho(none, 0));

  SUBCASE("a run resumed from its last checkpoint gives the same result") {
    namespace fs = std::filesystem;
    const std::string copy = tmp.path("resumed");
    fs::copy(tmp.path("g8"), copy, fs::copy_options::recursive);
    fs::remove(copy + "/level_1.json");
    fs::remove(copy + "/summary.json");
    const auto again = run_ept(small_cell(8), quiet(copy));
    CHECK(su(again, 1) == su(weak, 1));
    CHECK(again["levels"][1]["crushing"] == weak["levels"][1]["crushing"]);
    // Finished: a third call reads the results without simulating.
    const auto third = run_ept(small_cell(8), quiet(copy));
    CHECK(third["flow_function"] == weak["flow_function"]);
  }
}

TEST_CASE("a stage that cannot reach its target fails naming the stage and time") {
  calidem::test::TempDir tmp;
  TestSpec s = small_cell(8);
  s.protocol.consolidation_max_time = 1e-3; // the platen cannot reach 15 kPa in 1 ms
  try {
    run_ept(s, quiet(tmp.path("run")));
    FAIL("no error");
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    CAPTURE(what);
    CHECK(what.find("stage 'consolidation 0'") != std::string::npos);
    CHECK(what.find("did not reach its end") != std::string::npos);
    CHECK(what.find("t = ") != std::string::npos);
  }
}

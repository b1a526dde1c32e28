// The moisture map (linear and saturating fits, refusal to extrapolate), SHA-256 against the
// FIPS test vectors, and Morris / LHS on analytic functions with known sensitivities.
#include "calibration/calib/map_fit.hpp"
#include "calibration/calib/sensitivity.hpp"
#include "calibration/calib/sensitivity_study.hpp"
#include "calibration/calib/standin_model.hpp"
#include "dem/input_error.hpp"
#include "dem/io/sha256.hpp"
#include "tests/temp_dir.hpp"

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <string>

using namespace calidem::calib;

TEST_CASE("sha256: FIPS 180-4 test vectors") {
  CHECK(dem::io::sha256_hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(dem::io::sha256_hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(dem::io::sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  CHECK(dem::io::sha256_hex(std::string(1000000, 'a')) ==
        "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST_CASE("map: exact data of either form are fitted exactly with R^2 and range reported") {
  std::vector<MapPoint> sat, lin;
  for (const double mc : {1.0, 2.0, 4.0, 6.0}) {
    sat.push_back({mc, 30 * (1 - std::exp(-mc / 2.5))});
    lin.push_back({mc, 3 * mc + 5});
  }
  const auto s = fit_surface_energy_map(sat);
  CHECK(s.a == doctest::Approx(30).epsilon(1e-4));
  CHECK(s.b == doctest::Approx(2.5).epsilon(1e-4));
  CHECK(s.saturating_r2 == doctest::Approx(1).epsilon(1e-8));
  CHECK(s.linear_r2 < 1);
  CHECK(s.mc_min == 1);
  CHECK(s.mc_max == 6);
  const auto l = fit_surface_energy_map(lin);
  CHECK(l.slope == doctest::Approx(3));
  CHECK(l.intercept == doctest::Approx(5));
  CHECK(l.linear_r2 == doctest::Approx(1));
  // Prediction inside the range, refusal outside unless allowed (then flagged).
  CHECK(predict_surface_energy(s, "saturating", 3, false).surface_energy ==
        doctest::Approx(30 * (1 - std::exp(-3 / 2.5))).epsilon(1e-4));
  CHECK(predict_surface_energy(l, "linear", 5, false).surface_energy == doctest::Approx(20));
  CHECK_THROWS_AS(predict_surface_energy(s, "saturating", 8, false), dem::InputError);
  const auto p = predict_surface_energy(l, "linear", 8, true);
  CHECK(p.extrapolated);
  CHECK(p.surface_energy == doctest::Approx(29));
  CHECK_THROWS_AS(fit_surface_energy_map({{1, 8}}), dem::InputError);
  // A map round-trips through its JSON.
  const auto r = read_map(s.to_json(), "map.json");
  CHECK(r.a == doctest::Approx(s.a));
}

TEST_CASE("morris: y = a x1 + b x2^2 + 0 x3 gives mu_star(x1) = a with sigma 0 and mu_star(x3) = 0") {
  const double a = 3, b = 2;
  const VectorFunction f = [&](const std::vector<double>& x) {
    return std::vector<double>{a * x[0] + b * x[1] * x[1] + 0 * x[2]};
  };
  const auto m = morris(f, 3, {20, 4, 42});
  CHECK(m.evaluations == 20 * 4);
  CHECK(m.mu_star[0][0] == doctest::Approx(a));
  CHECK(m.sigma[0][0] == doctest::Approx(0).epsilon(1e-12));
  CHECK(m.mu_star[0][2] == 0);
  CHECK(m.sigma[0][2] == 0);
  // x2: the effect of a step delta = 2/3 from x = 0 or 1/3 is b (2 x + delta): between b delta and b (2/3 +
  // delta).
  CHECK(m.mu_star[0][1] > b * 2.0 / 3 - 1e-12);
  CHECK(m.mu_star[0][1] < b * 4.0 / 3 + 1e-12);
  CHECK(m.sigma[0][1] > 0); // nonlinear
  // Same seed, same design.
  const auto m2 = morris(f, 3, {20, 4, 42});
  CHECK(m2.mu_star == m.mu_star);
}

TEST_CASE("morris: outputs a failed point lacks (NaN) are left out of the effects that end at them") {
  // y0 = 3 x1 - 2 x2, missing wherever x1 is at its top level; y1 = x3, never missing; y2 always
  // missing.
  std::vector<std::vector<double>> seen;
  const VectorFunction f = [&](const std::vector<double>& x) {
    seen.push_back(x);
    const double none = std::nan("");
    return std::vector<double>{x[0] > 0.99 ? none : 3 * x[0] - 2 * x[1], x[2], none};
  };
  const auto m = morris(f, 3, {12, 4, 5});
  REQUIRE(seen.size() == 12 * 4);
  // Count, from the design itself, the steps whose two ends both have x1 below its top level.
  std::vector<int> complete(3, 0);
  for (std::size_t t = 0; t < 12; ++t)
    for (std::size_t step = 0; step < 3; ++step) {
      const auto& a = seen[t * 4 + step];
      const auto& b = seen[t * 4 + step + 1];
      std::size_t moved = 0;
      while (a[moved] == b[moved]) ++moved;
      if (a[0] < 0.99 && b[0] < 0.99) ++complete[moved];
    }
  for (std::size_t p = 0; p < 3; ++p) {
    CHECK(m.effects_used[0][p] == complete[p]);
    CHECK(m.effects_used[1][p] == 12);
    CHECK(m.effects_used[2][p] == 0);
    CHECK(std::isnan(m.mu_star[2][p]));
  }
  REQUIRE(complete[0] > 0);
  REQUIRE(complete[0] < 12); // the design reaches x1's top level in some trajectories
  CHECK(m.mu_star[0][0] == doctest::Approx(3));
  CHECK(m.mu[0][1] == doctest::Approx(-2));
  CHECK(m.mu_star[0][2] == 0);
  CHECK(m.mu_star[1][2] == doctest::Approx(1));
}

TEST_CASE("lhs: a sample with a missing output is left out of that output's correlations only") {
  const VectorFunction f = [](const std::vector<double>& x) {
    return std::vector<double>{x[0] > 0.5 ? std::nan("") : -x[1], x[0], x[2] > 0.1 ? std::nan("") : x[2]};
  };
  const auto r = latin_hypercube(f, 3, {20, 9});
  CHECK(r.samples_used[0] == 10); // one sample per stratum: 10 of the 20 strata of x1 are below 0.5
  CHECK(r.samples_used[1] == 20);
  CHECK(r.samples_used[2] == 2);
  CHECK(r.spearman[0][1] == doctest::Approx(-1));
  CHECK(r.spearman[1][0] == doctest::Approx(1));
  CHECK(std::isnan(r.spearman[2][2])); // fewer than 3 samples: no correlation
}

TEST_CASE("lhs: stratified samples and Spearman correlations of a monotone function") {
  const VectorFunction f = [](const std::vector<double>& x) {
    return std::vector<double>{std::exp(3 * x[0]), -x[1] * x[1] * x[1], 0.0 * x[2] + 1};
  };
  const auto r = latin_hypercube(f, 3, {40, 7});
  REQUIRE(r.x.size() == 40);
  // One sample in each of the 40 strata of every parameter.
  for (std::size_t j = 0; j < 3; ++j) {
    std::vector<int> seen(40, 0);
    for (const auto& x : r.x) ++seen[static_cast<std::size_t>(x[j] * 40)];
    for (const int s : seen) CHECK(s == 1);
  }
  CHECK(r.spearman[0][0] == doctest::Approx(1));  // monotone increasing in x1
  CHECK(r.spearman[1][1] == doctest::Approx(-1)); // monotone decreasing in x2
  CHECK(r.spearman[2][0] == 0);                   // a constant output correlates with nothing
  CHECK(std::abs(r.spearman[0][2]) < 0.4);        // independent sampling: weak spurious correlation
  CHECK(spearman({1, 2, 3, 4}, {10, 20, 20, 40}) == doctest::Approx(0.9486833).epsilon(1e-6));
}

TEST_CASE("a sensitivity study evaluates its design points at once with the same result") {
  calidem::test::TempDir dir;
  const nlohmann::json j = nlohmann::json::parse(R"({
    "name": "sens", "model": "standin", "seed": 1, "sigma_1_kPa": [20, 60], "k0_stress_kPa": 10,
    "outputs": ["sigma_u", "bulk_density", "k0"],
    "parameters": [
      {"name": "surface_energy", "unit": "J/m^2", "lower": 4, "upper": 30},
      {"name": "sliding_friction", "unit": "1", "lower": 0.2, "upper": 1.0},
      {"name": "k1", "unit": "N/m^1.5", "lower": 3e4, "upper": 3e5, "scale": "log"}
    ],
    "morris": {"trajectories": 4, "levels": 4, "seed": 3}, "lhs": {"samples": 9, "seed": 4}
  })");
  const std::string file = dir.write("sens.json", j.dump());
  const SensitivityStudy s = parse_sensitivity_study(j, file);
  const StandinModel model;
  const auto one = run_sensitivity(s, model, 1);
  const auto two = run_sensitivity(s, model, 2);
  CHECK(one["concurrency"]["points_at_once"] == 1);
  CHECK(two["concurrency"]["points_at_once"] == 2);
  CHECK(two["morris"] == one["morris"]);
  CHECK(two["lhs"] == one["lhs"]);
  CHECK(one["morris"]["evaluations"] == 4 * (3 + 1));
  // With an MPI pool its workers are the cores (one evaluation each), whatever --cores says.
  const auto pooled = run_sensitivity(s, model, 1, false, PoolShape{3, 2});
  CHECK(pooled["concurrency"]["points_at_once"] == 3);
  CHECK(pooled["concurrency"]["dem_threads_each"] == 1);
  CHECK(pooled["concurrency"]["pool"] == nlohmann::json{{"workers", 3}, {"threads_per_worker", 2}});
  CHECK_FALSE(one["concurrency"].contains("pool"));
  CHECK(pooled["morris"] == one["morris"]);
  CHECK(pooled["lhs"] == one["lhs"]);
}

namespace {
// The stand-in, failing where sliding friction is above 0.9: the second stress's outputs missing,
// as a lab run that failed in its second level.
class FailingModel : public Model {
public:
  ModelOutputs evaluate(const ModelInput& in, std::uint64_t seed) const override {
    ModelOutputs out = standin_.evaluate(in, seed);
    if (in.contact.sliding_friction <= 0.9) return out;
    out.sigma_u.back() = out.bulk_density.back() = std::nan("");
    out.k0.reset();
    throw EvaluationFailed("stage 'consolidation 1' failed: too frictional", out);
  }
  std::string name() const override { return "failing stand-in"; }

private:
  StandinModel standin_;
};
} // namespace

TEST_CASE("a sensitivity study keeps going past failed design points and reports them") {
  calidem::test::TempDir dir;
  const nlohmann::json j = nlohmann::json::parse(R"({
    "name": "sens", "model": "standin", "seed": 1, "sigma_1_kPa": [20, 60], "k0_stress_kPa": 10,
    "outputs": ["sigma_u", "k0"],
    "parameters": [
      {"name": "surface_energy", "unit": "J/m^2", "lower": 4, "upper": 30},
      {"name": "sliding_friction", "unit": "1", "lower": 0.2, "upper": 1.0}
    ],
    "morris": {"trajectories": 6, "levels": 4, "seed": 3}, "lhs": {"samples": 10, "seed": 4}
  })");
  const SensitivityStudy s = parse_sensitivity_study(j, dir.write("sens.json", j.dump()));
  const FailingModel model;
  const auto one = run_sensitivity(s, model, 1, false);
  const auto two = run_sensitivity(s, model, 2, false);
  CHECK(two["failures"] == one["failures"]); // in point order, whichever worker finished first
  CHECK(two["morris"] == one["morris"]);
  const auto& failures = one["failures"];
  REQUIRE(failures.size() > 0);
  std::size_t previous = 0;
  for (const auto& fl : failures) {
    CHECK(fl["point"].get<std::size_t>() >= previous);
    previous = fl["point"].get<std::size_t>();
    CHECK(fl["error"].get<std::string>().find("too frictional") != std::string::npos);
    CHECK(fl["outputs_missing"] == nlohmann::json::array({"sigma_u_kPa@60kPa", "k0@10kPa"}));
  }
  // The first stress's output has every sample and effect; the second's lacks the failed ones.
  const auto& lhs = one["lhs"]["samples_used"];
  CHECK(lhs["sigma_u_kPa@20kPa"] == 10);
  CHECK(lhs["sigma_u_kPa@60kPa"].get<int>() < 10);
  const auto& e = one["morris"]["effects"];
  CHECK(e["sigma_u_kPa@20kPa"]["surface_energy"]["effects"] == 6);
  CHECK(e["sigma_u_kPa@60kPa"]["sliding_friction"]["effects"].get<int>() < 6);
}

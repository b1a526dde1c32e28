// The uncertainty of a prediction (calib/predict_interval.hpp): a linear moisture map refitted
// to Gaussian draws of the per-moisture surface energies against the closed-form propagation (the
// least-squares line is linear in the data, so each draw's value is a fixed weighted sum and the
// interval is the mean -/+ 1.96 of its sd), and the flow-function band of a stand-in calibration at
// the interval's three surface energies against the model evaluated there independently.
#include "calibration/calib/calibrate.hpp"
#include "calibration/calib/predict.hpp"
#include "calibration/calib/predict_interval.hpp"
#include "calibration/report/calibration_report.hpp"
#include "calibration/report/posterior_samples.hpp"
#include "dem/input_error.hpp"
#include "dem/random.hpp"
#include "tests/calib/calib_fixtures.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

using namespace calidem;
using nlohmann::json;

namespace {

double standard_normal(dem::Rng& rng) { // Box-Muller
  const double u1 = 1 - dem::uniform01(rng), u2 = dem::uniform01(rng);
  return std::sqrt(-2 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2);
}

} // namespace

TEST_CASE(
    "surface-energy interval: a linear map through Gaussian draws matches the closed-form propagation") {
  const std::vector<double> mc{1, 2, 4, 6}, mu{8, 13, 19, 24}, sd{0.5, 1.0, 0.8, 2.0};
  json report = {{"moisture", json::array()}};
  for (std::size_t i = 0; i < mc.size(); ++i)
    report["moisture"].push_back({{"mc_percent", mc[i]}, {"parameters", {{"surface_energy_J_m2", mu[i]}}}});
  report::ProblemSamples s;
  s.problem = "joint";
  s.parameters.push_back({"k1", "N/m^1.5", std::nullopt, true, 1e4, 1e6}); // a shared column, ignored
  for (const double m : mc) s.parameters.push_back({"surface_energy", "J/m^2", m, false, 0.5, 60});
  s.rows = 4000;
  dem::Rng rng(7);
  for (std::size_t r = 0; r < s.rows; ++r) {
    s.physical.push_back(1e5);
    for (std::size_t i = 0; i < mc.size(); ++i) s.physical.push_back(mu[i] + sd[i] * standard_normal(rng));
  }
  s.unit_box = s.physical; // not read by the interval
  const double x = 3;
  // Least-squares line through (mc_i, gamma_i) at x: sum_i w_i gamma_i.
  const double n = double(mc.size()), xbar = (1 + 2 + 4 + 6) / n;
  double sxx = 0;
  for (const double m : mc) sxx += (m - xbar) * (m - xbar);
  std::vector<double> w;
  for (const double m : mc) w.push_back(1 / n + (x - xbar) * (m - xbar) / sxx);
  double mean = 0, var = 0;
  for (std::size_t i = 0; i < mc.size(); ++i) {
    mean += w[i] * mu[i];
    var += w[i] * w[i] * sd[i] * sd[i];
  }
  const double sigma = std::sqrt(var);
  const auto iv = calib::surface_energy_interval(report, {s}, "linear", x, "test report");
  REQUIRE(iv.draws.size() == s.rows);
  // Each draw: exactly the weighted sum of its surface energies.
  for (std::size_t r = 0; r < s.rows; r += 97) {
    double v = 0;
    for (std::size_t i = 0; i < mc.size(); ++i) v += w[i] * s.value(r, i + 1);
    CHECK(iv.draws[r].surface_energy == doctest::Approx(v).epsilon(1e-9));
  }
  MESSAGE("closed form " << mean - 1.96 * sigma << " / " << mean << " / " << mean + 1.96 * sigma
                         << " J/m^2; from the draws " << iv.lower95 << " / " << iv.median << " / "
                         << iv.upper95);
  // The sampling error of a 2.5 % quantile of 4000 draws is about 0.04 sd.
  CHECK(std::abs(iv.median - mean) < 0.1 * sigma);
  CHECK(std::abs(iv.lower95 - (mean - 1.959964 * sigma)) < 0.15 * sigma);
  CHECK(std::abs(iv.upper95 - (mean + 1.959964 * sigma)) < 0.15 * sigma);
  // Independent problems (one per moisture content) paired row by row give the same draws.
  std::vector<report::ProblemSamples> per_mc;
  for (std::size_t i = 0; i < mc.size(); ++i) {
    report::ProblemSamples one;
    one.problem = "mc_" + std::to_string(i);
    one.parameters = {s.parameters[i + 1]};
    one.rows = s.rows;
    for (std::size_t r = 0; r < s.rows; ++r) one.physical.push_back(s.value(r, i + 1));
    one.unit_box = one.physical;
    per_mc.push_back(one);
  }
  const auto split = calib::surface_energy_interval(report, per_mc, "linear", x, "test report");
  CHECK(split.lower95 == iv.lower95);
  CHECK(split.median == iv.median);
  CHECK(split.upper95 == iv.upper95);
  // The saturating form brackets its own median too, and needs per-moisture surface energies.
  const auto sat = calib::surface_energy_interval(report, {s}, "saturating", x, "test report");
  CHECK(sat.lower95 < sat.median);
  CHECK(sat.median < sat.upper95);
  report::ProblemSamples shared_only = s;
  shared_only.parameters.resize(1);
  CHECK_THROWS_AS(calib::surface_energy_interval(report, {shared_only}, "linear", x, "test report"),
                  dem::InputError);
}

TEST_CASE("flow-function band: at the interval's three surface energies, or at posterior draws") {
  test::TempDir dir;
  json j = json::parse(test::read_text(test::source_path("studies/quickstart_standin.json")));
  j["lab_data"] = test::source_path("experiments_data/kprs.json");
  j["replicates"] = 1;
  j["search"] = {
      {"method", "bayes"},
      {"bayes", {{"max_evaluations", 24}, {"posterior", {{"steps", 400}, {"predictive_draws", 50}}}}}};
  const std::string study_file = dir.write("s.json", j.dump(2));
  const calib::StandinModel model(0.01);
  const auto r = calib::calibrate(calib::load_study(study_file), model, {dir.path("runs"), -1, false});
  REQUIRE(r.complete);
  const json report = report::to_json(r.report);
  const std::vector<report::ProblemSamples> samples{*r.report.problems.at(0).posterior_samples};
  const auto iv = calib::surface_energy_interval(report, samples, "saturating", 3, "report");
  // The virtual EPT's way: three runs, each the model at a quantile's surface energy with the other
  // parameters at the fit, evaluated here independently.
  const auto three =
      calib::simulate_band(report, "report", 3, iv, samples, false, 50, {}, dir.path("p"), model);
  REQUIRE(three.surface_energy.size() == 3);
  const double q[3] = {iv.lower95, iv.median, iv.upper95};
  const std::vector<double>* band[3] = {&three.lower, &three.median, &three.upper};
  const calib::Study s = calib::prediction_study(report, "report");
  for (int k = 0; k < 3; ++k) {
    calib::ModelInput in{calib::predicted_parameters(report, q[k], "report"), s.moisture[1].sigma_1,
                         s.moisture[1].k0_stress, "independent"};
    CHECK(*band[k] == model.evaluate(in, s.seed).sigma_u); // MC 2 % is the nearest to 3 %
  }
  for (std::size_t l = 0; l < three.sigma_1.size(); ++l) { // sigma_u grows with surface energy
    CHECK(three.lower[l] < three.median[l]);
    CHECK(three.median[l] < three.upper[l]);
  }
  // At draws: the quantiles of the draws' sigma_u.
  const auto draws =
      calib::simulate_band(report, "report", 3, iv, samples, true, 50, {}, dir.path("p"), model);
  CHECK(draws.surface_energy.size() + std::size_t(draws.draws_failed) == 50);
  for (std::size_t l = 0; l < draws.sigma_1.size(); ++l) {
    CHECK(draws.lower[l] <= draws.median[l]);
    CHECK(draws.median[l] <= draws.upper[l]);
  }
}

// The uncertainty of a prediction (calib/predict_interval.hpp): a linear moisture map refitted
// to Gaussian draws of the per-moisture surface energies against the closed-form propagation (the
// least-squares line is linear in the data, so each draw's value is a fixed weighted sum and the
// interval is the mean -/+ 1.96 of its sd).
#include "calibration/calib/predict_interval.hpp"
#include "calibration/report/posterior_samples.hpp"
#include "dem/input_error.hpp"
#include "dem/random.hpp"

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
  // The saturating form brackets its own median too, and needs per-moisture surface energies.
  const auto sat = calib::surface_energy_interval(report, {s}, "saturating", x, "test report");
  CHECK(sat.lower95 < sat.median);
  CHECK(sat.median < sat.upper95);
  report::ProblemSamples shared_only = s;
  shared_only.parameters.resize(1);
  CHECK_THROWS_AS(calib::surface_energy_interval(report, {shared_only}, "linear", x, "test report"),
                  dem::InputError);
}

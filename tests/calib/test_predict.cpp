// Prediction from a moisture map (calibration/calib/predict.hpp) on the analytic stand-in: a
// calibration on synthetic data at known surface energies, its map, and the flow function the
// calibrated model predicts, checked against the stand-in at the true parameters.
#include "calibration/calib/calibrate.hpp"
#include "calibration/calib/map_fit.hpp"
#include "calibration/calib/predict.hpp"
#include "calibration/calib/standin_model.hpp"
#include "dem/input_error.hpp"
#include "tests/calib/calib_fixtures.hpp"

#include <doctest/doctest.h>

using namespace calidem;
using nlohmann::json;

TEST_CASE("predict: the calibrated model at a mapped moisture content reproduces the truth there") {
  test::TempDir dir;
  const test::TruePoint truth; // surface energy 9 and 14 J/m^2 at MC 1 and 2 %
  json j = test::synthetic_study(test::write_synthetic_data(dir, truth));
  j["parameters"] = json::array({j["parameters"][0]}); // surface energy per moisture content only
  j["fixed"]["sliding_friction"] = truth.sliding_friction;
  j["fixed"]["k1"] = truth.k1;
  j["search"]["local"]["algorithm"] = "SBPLX";
  const auto study = calib::load_study(dir.write("study.json", j.dump(2)));
  const auto r = calib::calibrate(study, calib::StandinModel{}, {dir.path("runs"), -1, false});
  REQUIRE(r.complete);
  const auto map = calib::read_map(report::to_json(r.report), "report.json");
  // Halfway between the calibrated moisture contents the line gives the mean surface energy.
  const double mc = 1.5;
  const double gamma = calib::predict_surface_energy(map, "linear", mc, false).surface_energy;
  CHECK(gamma == doctest::Approx(0.5 * (truth.gamma_1 + truth.gamma_2)).epsilon(0.02));

  const auto p =
      calib::simulate_prediction(report::to_json(r.report), "report.json", mc, gamma, {}, dir.path("runs"));
  CHECK(p.nearest_calibrated_mc == 1); // a tie between 1 and 2 keeps the first
  CHECK(p.parameters.sliding_friction == truth.sliding_friction);
  CHECK(p.parameters.k1 == truth.k1);
  REQUIRE(p.sigma_1.size() == 5); // the lab stresses of MC 1 %
  CHECK(p.sigma_1[0] == doctest::Approx(17.9e3));
  // The stand-in at the true parameters and the mean surface energy, written independently.
  calib::ModelInput truth_in;
  truth_in.contact.surface_energy = 0.5 * (truth.gamma_1 + truth.gamma_2);
  truth_in.contact.sliding_friction = truth.sliding_friction;
  truth_in.contact.k1 = truth.k1;
  truth_in.sigma_1 = p.sigma_1;
  const auto expected = calib::StandinModel{}.evaluate(truth_in, 1);
  for (std::size_t i = 0; i < p.sigma_1.size(); ++i)
    CHECK(p.outputs.sigma_u[i] == doctest::Approx(expected.sigma_u[i]).epsilon(0.02));
  const json out = p.to_json();
  CHECK(out["flow_function"].size() == 5);
  CHECK(out["flow_function_line"]["r2"].get<double>() > 0.99);
  // Stress levels of the user's choice, in Pa.
  const auto q = calib::simulate_prediction(report::to_json(r.report), "report.json", mc, gamma, {25e3, 50e3},
                                            dir.path("runs"));
  CHECK(q.outputs.sigma_u.size() == 2);
}

TEST_CASE("predict: a calibration whose other parameters differ per moisture content is refused") {
  json report = {{"format", "calidem-calibration-report"},
                 {"moisture",
                  {{{"mc_percent", 1},
                    {"parameters",
                     {{"surface_energy_J_m2", 9},
                      {"k1_N_m1_5", 1e5},
                      {"k2_N_m1_5", 4e6},
                      {"sliding_friction", 0.5},
                      {"rolling_friction", 0.005},
                      {"f0_N", 0}}}},
                   {{"mc_percent", 2},
                    {"parameters",
                     {{"surface_energy_J_m2", 14},
                      {"k1_N_m1_5", 2e5},
                      {"k2_N_m1_5", 4e6},
                      {"sliding_friction", 0.5},
                      {"rolling_friction", 0.005},
                      {"f0_N", 0}}}}}}};
  try {
    (void)calib::predicted_parameters(report, 11, "r.json");
    FAIL("expected an InputError");
  } catch (const dem::InputError& e) {
    CHECK(std::string(e.what()).find("r.json.moisture[1].parameters.k1_N_m1_5") != std::string::npos);
  }
  report["moisture"][1]["parameters"]["k1_N_m1_5"] = 1e5;
  CHECK(calib::predicted_parameters(report, 11, "r.json").surface_energy == 11);
  CHECK_THROWS_AS(calib::predicted_parameters({{"format", "other"}}, 11, "r.json"), dem::InputError);
}

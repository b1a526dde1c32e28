// The study's density_measure (issue 28, finding 3): bulk-density terms compare densities
// (kg/m3, the default) or solid fractions (each side's density over its own particle density).
// Checked against the closed form of the terms on synthetic data, and the solid fractions beside
// the densities in the report's points.
#include "calibration/calib/misfit.hpp"
#include "calibration/calib/study.hpp"
#include "calibration/report/calibration_report.hpp"
#include "dem/input_error.hpp"
#include "tests/calib/calib_fixtures.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <string>

using namespace calidem;
using nlohmann::json;

namespace {

constexpr double lab_solid_density = 3700; // kg/m3, kprs.json (the seed's section 2.1)

// The synthetic study on stand-in data whose bulk densities lie at the flow function's stresses,
// so that each model level meets one lab point (no interpolation).
json study_on(const test::TempDir& dir) {
  return test::synthetic_study(test::write_synthetic_data(dir, {}));
}

// Outputs that meet every flow-function point and K0 exactly and miss every compared bulk
// density by the factor (1 + e).
calib::ModelOutputs outputs_off_by(const calib::MoistureTarget& t, double e) {
  calib::ModelOutputs out;
  for (const double s1 : t.sigma_1) {
    double su = 0;
    for (const auto& p : t.flow_function)
      if (p.sigma_1 == s1) su = p.sigma_u;
    out.sigma_u.push_back(su);
    double rho = 0;
    for (const auto& p : t.bulk_density)
      if (p.sigma_1 == s1) rho = p.density;
    REQUIRE(rho > 0);
    out.bulk_density.push_back((1 + e) * rho);
  }
  out.k0 = t.k0->k0;
  return out;
}

std::string error_of(const json& j) {
  try {
    (void)calib::parse_study(j, "study.json");
  } catch (const dem::InputError& e) {
    return e.what();
  }
  return "";
}

} // namespace

TEST_CASE("density_measure: bulk_density by default, solid_fraction on request, anything else refused") {
  const test::TempDir dir;
  json j = study_on(dir);
  const auto plain = calib::parse_study(j, "study.json");
  CHECK(plain.density_measure == calib::DensityMeasure::bulk_density);
  CHECK(plain.model_particle_density == 4150); // Table 2's, the test spec's default
  j["density_measure"] = "solid_fraction";
  j["test_spec"] = {{"particles", {{"density", 3900}}}};
  const auto sf = calib::parse_study(j, "study.json");
  CHECK(sf.density_measure == calib::DensityMeasure::solid_fraction);
  CHECK(sf.model_particle_density == 3900);

  j["density_measure"] = "porosity";
  const std::string bad = error_of(j);
  CHECK(bad.find("study.json.density_measure") != std::string::npos);
  CHECK(bad.find("\"bulk_density\"") != std::string::npos);
  CHECK(bad.find("\"solid_fraction\"") != std::string::npos);
  CHECK(bad.find("porosity") != std::string::npos);

  j["density_measure"] = "solid_fraction";
  j["measurements"] = json::array({"flow_function", "k0"});
  for (auto& m : j["moisture"]) m.erase("bulk_density_mc_percent");
  CHECK(error_of(j).find("bulk_density is not among the measurements") != std::string::npos);
}

TEST_CASE("comparing solid fractions needs the lab's solid density: the error names the file and field") {
  const test::TempDir dir;
  auto data = nlohmann::ordered_json::parse(test::read_text(test::write_synthetic_data(dir, {})));
  data.erase("solid_density_kg_m3");
  data.erase("solid_density_reference");
  const std::string file = dir.write("no_solid_density.json", data.dump(2));
  json j = test::synthetic_study(file);
  CHECK(error_of(j).empty()); // densities compare without it
  j["density_measure"] = "solid_fraction";
  const std::string message = error_of(j);
  CHECK(message.find("study.json.density_measure") != std::string::npos);
  CHECK(message.find("no_solid_density.json has no solid_density_kg_m3") != std::string::npos);
}

TEST_CASE("solid-fraction terms: the closed-form ratio to the density terms, equal at equal densities") {
  // Model densities (1 + e) times the lab's: a density term sums (e lab / u)^2; a solid-fraction
  // term ((1 + e) k - 1)^2 (lab / u)^2 with k = lab solid density / model particle density, the
  // uncertainty scaled as the lab value. Their ratio is ((1 + e) k - 1)^2 / e^2 for every point.
  const test::TempDir dir;
  const double e = 0.2;
  for (const double particle_density : {4150.0, 3700.0, 3300.0}) {
    CAPTURE(particle_density);
    json j = study_on(dir);
    j["test_spec"] = {{"particles", {{"density", particle_density}}}};
    const auto bd = calib::parse_study(j, "study.json");
    j["density_measure"] = "solid_fraction";
    const auto sf = calib::parse_study(j, "study.json");
    const double k = lab_solid_density / particle_density;
    for (std::size_t m = 0; m < bd.moisture.size(); ++m) {
      CAPTURE(m);
      const auto out = outputs_off_by(bd.moisture[m], e);
      const auto a = calib::compute_misfit(bd, bd.moisture[m], out);
      const auto b = calib::compute_misfit(sf, sf.moisture[m], out);
      REQUIRE(a.terms.bulk_density > 0);
      CHECK(a.terms.flow_function == 0);
      CHECK(a.terms.k0 == 0);
      // Only the bulk-density term changes.
      CHECK(b.terms.flow_function == a.terms.flow_function);
      CHECK(b.terms.k0 == a.terms.k0);
      const double ratio = std::pow((1 + e) * k - 1, 2) / (e * e);
      CHECK(b.terms.bulk_density == doctest::Approx(ratio * a.terms.bulk_density).epsilon(1e-12));
      if (particle_density == lab_solid_density)
        CHECK(b.terms.bulk_density == doctest::Approx(a.terms.bulk_density).epsilon(1e-12));
      // The points keep their densities (kg/m3) whichever measure is compared.
      REQUIRE(a.points.size() == b.points.size());
      for (std::size_t i = 0; i < a.points.size(); ++i) {
        CHECK(a.points[i].lab == b.points[i].lab);
        CHECK(a.points[i].model == b.points[i].model);
        CHECK(a.points[i].uncertainty == b.points[i].uncertainty);
      }
    }
  }
}

TEST_CASE("the report's bulk-density points give both solid fractions and what the misfit compared") {
  report::PointResidual p{"bulk_density", 20e3, 2200, 2600, 20};
  p.lab_solid_density = 3700;
  p.model_particle_density = 4150;
  report::CalibrationReport r;
  report::MoistureReport m;
  m.residuals = {p, report::PointResidual{"k0", 50e3, 0.25, 0.4, 0.0125}};
  r.moisture.push_back(m);
  const auto point = [&](std::size_t i) { return report::to_json(r)["moisture"][0]["residuals"][i]; };

  json q = point(0);
  CHECK(q["compared_as"] == "bulk_density");
  CHECK(q["lab_kg_m3"].get<double>() == 2200);
  CHECK(q["model_kg_m3"].get<double>() == 2600);
  CHECK(q["normalised_residual"].get<double>() == doctest::Approx((2600 - 2200) / 20.0));
  CHECK(q["lab_solid_density_kg_m3"].get<double>() == 3700);
  CHECK(q["model_particle_density_kg_m3"].get<double>() == 4150);
  CHECK(q["lab_solid_fraction"].get<double>() == doctest::Approx(2200 / 3700.0));
  CHECK(q["model_solid_fraction"].get<double>() == doctest::Approx(2600 / 4150.0));
  CHECK(q["uncertainty_solid_fraction"].get<double>() == doctest::Approx(20 / 3700.0));
  CHECK(q["residual_solid_fraction"].get<double>() == doctest::Approx(2600 / 4150.0 - 2200 / 3700.0));
  CHECK_FALSE(point(1).contains("compared_as")); // other kinds are as they were

  r.moisture[0].residuals[0].as_solid_fraction = true;
  q = point(0);
  CHECK(q["compared_as"] == "solid_fraction");
  CHECK(q["lab_kg_m3"].get<double>() == 2200); // the densities stay
  CHECK(q["normalised_residual"].get<double>() ==
        doctest::Approx((2600 / 4150.0 - 2200 / 3700.0) / (20 / 3700.0)));

  // Without the lab's solid density: the model's solid fraction alone.
  r.moisture[0].residuals[0].as_solid_fraction = false;
  r.moisture[0].residuals[0].lab_solid_density.reset();
  q = point(0);
  CHECK(q.contains("model_solid_fraction"));
  CHECK_FALSE(q.contains("lab_solid_fraction"));
  CHECK_FALSE(q.contains("residual_solid_fraction"));
}

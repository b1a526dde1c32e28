// Study files: a good one parses (with the moisture contents resolved against the lab data);
// each kind of mistake fails with dem::InputError naming the field.
#include "calibration/calib/misfit.hpp"
#include "calibration/calib/study.hpp"
#include "dem/input_error.hpp"
#include "tests/calib/calib_fixtures.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <string>

using namespace calidem;
using nlohmann::json;

namespace {

json base_study() {
  return test::synthetic_study(test::source_path("experiments_data/kprs.json"));
}

// The InputError's where() for a study, or "" if it parsed.
std::string error_where(const json& j) {
  try {
    (void)calib::parse_study(j, "study.json");
  } catch (const dem::InputError& e) {
    MESSAGE(std::string(e.what()));
    return e.where();
  }
  return "";
}

} // namespace

TEST_CASE("a valid study parses: moisture targets, bulk density and K0 sources, free parameters") {
  const auto s = calib::parse_study(base_study(), "study.json");
  CHECK(s.name == "synthetic");
  REQUIRE(s.moisture.size() == 2);
  CHECK(s.moisture[0].flow_function.size() == 5);
  CHECK(s.moisture[0].sigma_1.size() == 5);
  CHECK(*s.moisture[0].bulk_density_mc == 1.33);
  CHECK(*s.moisture[1].k0_mc == 0.2);
  CHECK(s.moisture[0].k0_stress == doctest::Approx(53.2e3));
  CHECK(s.joint()); // friction and k1 are shared
  CHECK(s.free[0].per_moisture);
  CHECK_FALSE(s.free[1].per_moisture);
  CHECK(s.free[2].log);
  CHECK(s.fixed.k2 == 4e6);
  // "nearest" picks the closest moisture content that has the measurement.
  json j = base_study();
  j["moisture"][0].erase("bulk_density_mc_percent");
  j["moisture"][1]["k0_mc_percent"] = "nearest";
  const auto n = calib::parse_study(j, "study.json");
  CHECK(*n.moisture[0].bulk_density_mc == 1.33);
  CHECK(*n.moisture[1].k0_mc == 0.2);
}

TEST_CASE("the stand-in's delay: seconds per evaluation in [0, 3600], default 0") {
  json j = base_study();
  CHECK(calib::parse_study(j, "study.json").standin_delay_s == 0);
  j["standin"] = {{"delay_s", 2.5}};
  CHECK(calib::parse_study(j, "study.json").standin_delay_s == 2.5);
  for (const double bad : {-1.0, 3600.5}) {
    j["standin"] = {{"delay_s", bad}};
    CHECK(error_where(j) == "study.json.standin.delay_s");
  }
  j["standin"] = {{"delay_s", "2"}};
  CHECK(error_where(j) == "study.json.standin.delay_s");
  j["standin"] = {{"delay", 2}};
  CHECK(error_where(j).find("study.json.standin") == 0);
}

TEST_CASE("bad study files fail with InputError naming the field") {
  json j = base_study();
  SUBCASE("unknown parameter") {
    j["parameters"][1]["name"] = "youngs_modulus";
    CHECK(error_where(j) == "study.json.parameters[1].name");
  }
  SUBCASE("bounds reversed") {
    j["parameters"][0]["lower"] = 30;
    j["parameters"][0]["upper"] = 10;
    CHECK(error_where(j) == "study.json.parameters[0].upper");
  }
  SUBCASE("missing moisture content in the data") {
    j["moisture"][1]["mc_percent"] = 3; // KPRS has no flow function at 3 %
    CHECK(error_where(j) == "study.json.moisture[1].mc_percent");
  }
  SUBCASE("bulk density source that does not exist") {
    j["moisture"][0]["bulk_density_mc_percent"] = 1.5;
    CHECK(error_where(j) == "study.json.moisture[0].bulk_density_mc_percent");
  }
  SUBCASE("a per-moisture start of a shared parameter, or out of bounds") {
    j["moisture"][0]["start"] = {{"sliding_friction", 0.5}};
    CHECK(error_where(j) == "study.json.moisture[0].start.sliding_friction");
    j["moisture"][0]["start"] = {{"surface_energy", 1000}};
    CHECK(error_where(j) == "study.json.moisture[0].start.surface_energy");
  }
  SUBCASE("wrong units") {
    j["parameters"][0]["unit"] = "mJ/m^2";
    CHECK(error_where(j) == "study.json.parameters[0].unit");
  }
  SUBCASE("a stress key in the wrong unit is unknown") {
    j["moisture"][0]["k0_stress_Pa"] = 50000;
    CHECK(error_where(j) == "study.json.moisture[0].k0_stress_Pa");
  }
  SUBCASE("missing unit") {
    j["parameters"][2].erase("unit");
    CHECK(error_where(j) == "study.json.parameters[2].unit");
  }
  SUBCASE("start outside the bounds") {
    j["parameters"][1]["start"] = 2.0;
    CHECK(error_where(j) == "study.json.parameters[1].start");
  }
  SUBCASE("log scale needs positive bounds") {
    j["parameters"][1]["scale"] = "log";
    j["parameters"][1]["lower"] = 0;
    CHECK(error_where(j) == "study.json.parameters[1].lower");
  }
  SUBCASE("a parameter both free and fixed") {
    j["fixed"]["k1"] = 1e5;
    CHECK(error_where(j) == "study.json.fixed.k1");
  }
  SUBCASE("k2 and lambda_p both free") {
    j["parameters"].push_back({{"name", "k2"}, {"unit", "N/m^1.5"}, {"lower", 1e6}, {"upper", 1e7}});
    j["parameters"].push_back({{"name", "lambda_p"}, {"unit", "1"}, {"lower", 0.5}, {"upper", 0.99}});
    j["fixed"].erase("k2");
    CHECK(error_where(j) == "study.json.parameters");
  }
  SUBCASE("unknown algorithm") {
    j["search"]["global"]["algorithm"] = "NELDER_MEAD";
    CHECK(error_where(j) == "study.json.search.global.algorithm");
  }
  SUBCASE("unknown top-level key") {
    j["budget"] = 3;
    CHECK(error_where(j) == "study.json.budget");
  }
  SUBCASE("missing lab data file") {
    j["lab_data"] = "/nonexistent/kprs.json";
    CHECK(error_where(j).find("/nonexistent/kprs.json") != std::string::npos);
  }
}

TEST_CASE("bulk densities compared: those at the flow function's end stresses exactly, none beyond") {
  // The stresses are the file's kPa times 1e3 on both sides, so equal text gives equal doubles;
  // the next double beyond either end is outside (no tolerance).
  calib::MoistureTarget t;
  t.sigma_1 = {17.9e3, 37.8e3, 96.7e3};
  for (const double s1 : {std::nextafter(17.9e3, 0.0), 17.9e3, 50e3, 96.7e3, std::nextafter(96.7e3, 1e6)})
    t.bulk_density.push_back({s1, 1200, 10, {}});
  const auto in = calib::bulk_density_in_range(t);
  REQUIRE(in.size() == 3);
  CHECK(in[0].sigma_1 == 17.9e3);
  CHECK(in[1].sigma_1 == 50e3);
  CHECK(in[2].sigma_1 == 96.7e3);
}

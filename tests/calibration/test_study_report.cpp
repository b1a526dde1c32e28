// Study reports from run folders: comparison with lab data and with a reference run, and an
// unfinished case reported as such.
#include "calibration/lab/ept.hpp"
#include "calibration/report/study_report.hpp"
#include "tests/temp_dir.hpp"

#include <doctest/doctest.h>
#include <filesystem>

using nlohmann::json;

namespace {

json level(double s1, double su, double rho) {
  return {{"sigma_1_kPa", s1},    {"sigma_u_kPa", su},   {"bulk_density_kg_m3", rho}, {"peak_strain", 0.01},
          {"lateral_ratio", 0.4}, {"aspect_ratio", 1.3}, {"confined_strain", 0.2},    {"crush_ended", "x"}};
}

json summary(double scale, double k0, double wall) {
  json levels = json::array();
  for (double s1 : {20.0, 60.0, 100.0}) levels.push_back(level(s1, scale * (0.1 * s1 + 1), 2000 + 5 * s1));
  return {{"fidelity", "full"},
          {"particles", 100},
          {"spec", {{"contact", {{"surface_energy", 8}}}}},
          {"simulated", {{"particles", {{"density", 4000}}}}},
          {"flow_function", json::object()},
          {"levels", levels},
          {"k0_from_loading", {{"K", k0}, {"vertical_stress_kPa", 50}}},
          {"cost", {{"wall_s", wall}}},
          {"built_by_commits", json::array({"abc"})}};
}

} // namespace

TEST_CASE("interpolation is linear and extends the end segments") {
  const std::vector<double> x{20, 60, 100}, y{3, 7, 11};
  CHECK(calidem::report::interpolate(x, y, 40) == doctest::Approx(5));
  CHECK(calidem::report::interpolate(x, y, 10) == doctest::Approx(2));
  CHECK(calidem::report::interpolate(x, y, 120) == doctest::Approx(13));
}

TEST_CASE("a study report compares with the lab and the reference and flags unfinished cases") {
  calidem::test::TempDir tmp;
  namespace fs = std::filesystem;
  fs::create_directories(tmp.path("runs/full"));
  fs::create_directories(tmp.path("runs/reduced"));
  fs::create_directories(tmp.path("runs/unfinished"));
  calidem::lab::output::write_json(tmp.path("runs/full/summary.json"), summary(1.0, 0.40, 100));
  calidem::lab::output::write_json(tmp.path("runs/reduced/summary.json"), summary(1.1, 0.44, 10));
  json unfinished_level = level(20, 3, 2100);
  unfinished_level["solid_fraction"] = 2100.0 / 4000;
  calidem::lab::output::write_json(tmp.path("runs/unfinished/level_0.json"), unfinished_level);
  const std::string lab = std::string(CALIDEM_SOURCE_DIR) + "/experiments_data/kprs.json";
  const json study = {{"cases",
                       {{{"name", "full"}, {"compare", {{"lab_data", lab}, {"mc_percent", 1}}}},
                        {{"name", "reduced"}, {"reference", tmp.path("runs/full")}},
                        {{"name", "unfinished"}}}}};
  const json r = calidem::report::study_report(study, "s.json", tmp.path("runs"));
  CHECK_FALSE(r["complete"].get<bool>());
  const auto& full = r["cases"][0];
  // KPRS MC 1 %: lab sigma_u 6.6 kPa at 57.9 kPa; simulated 0.1 sigma_1 + 1 = 6.79 there.
  const auto& p = full["lab"]["flow_function"]["points"][2];
  CHECK(p["sigma_1_kPa"].get<double>() == doctest::Approx(57.9));
  CHECK(p["sim_sigma_u_kPa"].get<double>() == doctest::Approx(6.79));
  CHECK(p["residual_kPa"].get<double>() == doctest::Approx(0.19));
  CHECK(full["lab"]["k0"]["lab_k0"].get<double>() == doctest::Approx(0.241)); // nearest MC 0.2 %
  // Solid fractions beside the bulk densities (issue 28): the run's over its particle density
  // (4000 kg/m^3 here), the lab's over the KPRS solid density the seed states (3700 kg/m^3).
  CHECK(full["particle_density_kg_m3"].get<double>() == 4000);
  CHECK(full["levels"][1]["solid_fraction"].get<double>() == doctest::Approx((2000 + 5 * 60.0) / 4000));
  const auto& bd = full["lab"]["bulk_density"];
  CHECK(bd["lab_solid_density_kg_m3"].get<double>() == 3700);
  CHECK(bd["lab_solid_density_reference"].get<std::string>().find("section 2.1") != std::string::npos);
  for (const auto& q : bd["points"]) {
    const double sim = q["sim_kg_m3"], lab_rho = q["lab_kg_m3"];
    CHECK(q["sim_solid_fraction"].get<double>() == doctest::Approx(sim / 4000));
    CHECK(q["lab_solid_fraction"].get<double>() == doctest::Approx(lab_rho / 3700));
    CHECK(q["solid_fraction_relative_deviation"].get<double>() ==
          doctest::Approx((sim / 4000 - lab_rho / 3700) / (lab_rho / 3700)));
  }
  const auto& fc = r["cases"][1]["fidelity_check"];
  CHECK(fc["max_abs_sigma_u_deviation"].get<double>() == doctest::Approx(0.1));
  CHECK(fc["max_abs_bulk_density_deviation"].get<double>() == doctest::Approx(0.0));
  CHECK(fc["k0"]["deviation"].get<double>() == doctest::Approx(0.1));
  CHECK(fc["cost"]["fraction_of_reference"].get<double>() == doctest::Approx(0.1));
  const auto& u = r["cases"][2];
  CHECK_FALSE(u["complete"].get<bool>());
  CHECK(u["finished_levels"].size() == 1);
  CHECK(u["finished_levels"][0]["solid_fraction"].get<double>() == 2100.0 / 4000);
  CHECK_FALSE(u.contains("flow_function"));
}

TEST_CASE("replicates of a case against one reference: mean, spread, bias in units of the spread") {
  calidem::test::TempDir tmp;
  namespace fs = std::filesystem;
  const auto with_steps = [](json s, double steps, double particles) {
    s["cost"]["steps"] = steps;
    s["particles"] = particles;
    return s;
  };
  for (const char* d : {"runs/full", "runs/r1", "runs/r2", "runs/r3", "runs/other"})
    fs::create_directories(tmp.path(d));
  calidem::lab::output::write_json(tmp.path("runs/full/summary.json"),
                                   with_steps(summary(1.0, 0.40, 100), 1e6, 10000));
  // sigma_u of the replicates: 1.1, 1.2, 1.3 times the reference at every level.
  calidem::lab::output::write_json(tmp.path("runs/r1/summary.json"),
                                   with_steps(summary(1.1, 0.42, 10), 4e5, 3000));
  calidem::lab::output::write_json(tmp.path("runs/r2/summary.json"),
                                   with_steps(summary(1.2, 0.44, 10), 4e5, 3000));
  calidem::lab::output::write_json(tmp.path("runs/r3/summary.json"),
                                   with_steps(summary(1.3, 0.46, 10), 4e5, 3000));
  calidem::lab::output::write_json(tmp.path("runs/other/summary.json"), summary(2.0, 0.5, 10));
  const std::string ref = tmp.path("runs/full");
  const json study = {
      {"cases",
       {{{"name", "r1"}, {"reference", ref}, {"contact", {{"surface_energy", 8}}}},
        {{"name", "r2"}, {"reference", ref}, {"contact", {{"surface_energy", 8}}}, {"seed", 2}},
        {{"name", "r3"}, {"reference", ref}, {"contact", {{"surface_energy", 8}}}, {"seed", 3}},
        // Another configuration against the same reference is not a replicate.
        {{"name", "other"}, {"reference", ref}, {"contact", {{"surface_energy", 9}}}}}}};
  const json r = calidem::report::study_report(study, "s.json", tmp.path("runs"));
  CHECK(r["cases"][0]["fidelity_check"]["cost"]["particle_steps_fraction"].get<double>() ==
        doctest::Approx(4e5 * 3000 / (1e6 * 10000)));
  CHECK_FALSE(r["cases"][3]["fidelity_check"]["cost"].contains("particle_steps_fraction"));
  REQUIRE(r["replicate_groups"].size() == 1);
  const auto& g = r["replicate_groups"][0];
  CHECK(g["cases"] == json::array({"r1", "r2", "r3"}));
  const auto& l = g["levels"][1]; // sigma_1 = 60 kPa: reference 7 kPa
  CHECK(l["sigma_1_kPa"].get<double>() == 60);
  CHECK(l["sigma_u_mean_kPa"].get<double>() == doctest::Approx(1.2 * 7));
  CHECK(l["sigma_u_sd_kPa"].get<double>() == doctest::Approx(0.1 * 7));
  CHECK(l["sigma_u_mean_deviation"].get<double>() == doctest::Approx(0.2));
  CHECK(l["sigma_u_mean_deviation_in_sd"].get<double>() == doctest::Approx(2.0));
  CHECK(g["k0"]["mean"].get<double>() == doctest::Approx(0.44));
  CHECK(g["k0"]["sd"].get<double>() == doctest::Approx(0.02));
}

// The posterior samples file (report/posterior_samples.hpp) of a stand-in calibration with the
// Bayesian search: it holds the very samples the report's posterior quantiles were taken from
// (thinned by whole steps to at most about 4000), their physical values are the unit-box ones
// through the study's scales, and the same samples give the same bytes.
#include "calibration/calib/calibrate.hpp"
#include "calibration/calib/problems.hpp"
#include "calibration/data/sample_statistics.hpp"
#include "calibration/report/calibration_report.hpp"
#include "calibration/report/posterior_samples.hpp"
#include "dem/io/durable_file.hpp"
#include "tests/calib/calib_fixtures.hpp"

#include <doctest/doctest.h>

#include <algorithm>

using namespace calidem;
using nlohmann::json;

TEST_CASE("posterior samples file: the report's quantiles are of its samples, written the same twice") {
  test::TempDir dir;
  json j = json::parse(test::read_text(test::source_path("studies/quickstart_standin.json")));
  j["lab_data"] = test::source_path("experiments_data/kprs.json");
  j["replicates"] = 1;
  j["search"] = {{"method", "bayes"},
                 {"bayes", {{"max_evaluations", 24}, {"posterior", {{"steps", 600}, {"walkers", 24}}}}}};
  const auto s = calib::load_study(dir.write("s.json", j.dump(2)));
  const auto r = calib::calibrate(s, calib::StandinModel(0.01), {dir.path("runs"), -1, false});
  REQUIRE(r.complete);
  const auto& problem = r.report.problems.at(0);
  REQUIRE(problem.posterior_samples);
  const std::string file = dir.path("posterior_samples.h5");
  report::write_posterior_samples(file, s.name, {*problem.posterior_samples});
  const std::string bytes = dem::io::read_file(file);
  report::write_posterior_samples(file, s.name, {*problem.posterior_samples});
  CHECK(dem::io::read_file(file) == bytes);
  const auto back = report::read_posterior_samples(file);
  REQUIRE(back.size() == 1);
  const report::ProblemSamples& p = back[0];
  const json post = problem.search_sections.at("posterior");
  // 24 walkers x 300 steps after burn-in = 7200 > 4000: every second step.
  CHECK(p.thin == 2);
  CHECK(p.rows == 24 * 150);
  CHECK(post["sampler"]["samples"] == p.rows);
  REQUIRE(p.parameters.size() == post["parameters"].size());
  const auto coordinates = calib::make_problems(s).at(0).coordinates;
  for (std::size_t k = 0; k < p.parameters.size(); ++k) {
    const json& q = post["parameters"][k];
    CHECK(p.parameters[k].parameter == q["parameter"]);
    std::vector<double> v;
    for (std::size_t row = 0; row < p.rows; ++row) {
      v.push_back(p.value(row, k));
      // The physical value is the unit-box coordinate mapped through the study's scale.
      CHECK(p.value(row, k) == calib::from_unit(s.free[coordinates[k].parameter], p.unit(row, k)));
    }
    std::sort(v.begin(), v.end());
    CHECK(data::quantile_of_sorted(v, 0.025) == q["lower_95"].get<double>());
    CHECK(data::quantile_of_sorted(v, 0.5) == q["median"].get<double>());
    CHECK(data::quantile_of_sorted(v, 0.975) == q["upper_95"].get<double>());
  }
}

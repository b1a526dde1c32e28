// The Bayesian search method and its posterior on the analytic stand-in: settings validated,
// as low a misfit as the NLopt study of the same problem with fewer evaluations, determinism
// (two runs, one core or two), resume in pieces, the feasibility model keeping proposals out of a
// failed region, the warm start, and a twin test of the posterior's 95 % intervals.
//
// The twin test's size: CALIDEM_TWIN_SETS data sets (5 by default, the unit test); with
// CALIDEM_TWIN_OUT it writes its coverage as JSON (scripts/twin_test.sh runs the 20 of issue 30).
#include "calibration/calib/bayes_search.hpp"
#include "calibration/calib/calibrate.hpp"
#include "calibration/calib/history.hpp"
#include "calibration/calib/status.hpp"
#include "calibration/lab/provenance.hpp"
#include "calibration/report/calibration_report.hpp"
#include "dem/input_error.hpp"
#include "dem/random.hpp"
#include "tests/calib/calib_fixtures.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>

using namespace calidem;
using nlohmann::json;

namespace {

/// The report as its file would hold it.
nlohmann::json rj(const calidem::calib::CalibrationResult& r) {
  return calidem::report::to_json(r.report);
}

calib::Study study_of(const json& j, const test::TempDir& dir, const std::string& name = "study.json") {
  return calib::load_study(dir.write(name, j.dump(2)));
}

/// studies/quickstart_standin.json (the stand-in on the KPRS data, a joint 6-D problem) with its
/// NLopt search, or with the Bayesian search of `evaluations`.
json quickstart(bool bayes, int evaluations = 100) {
  json j = json::parse(test::read_text(test::source_path("studies/quickstart_standin.json")));
  j["lab_data"] = test::source_path("experiments_data/kprs.json");
  if (bayes)
    j["search"] = {
        {"method", "bayes"},
        {"bayes", {{"max_evaluations", evaluations}, {"batch_size", 4}, {"posterior", {{"steps", 600}}}}}};
  return j;
}

/// Fails every evaluation whose surface energy is above a threshold.
class FlakyModel : public calib::Model {
public:
  explicit FlakyModel(double max_gamma) : max_gamma_(max_gamma) {}
  calib::ModelOutputs evaluate(const calib::ModelInput& in, std::uint64_t seed) const override {
    if (in.contact.surface_energy > max_gamma_) throw dem::SimulationError("simulated blow-up");
    return inner_.evaluate(in, seed);
  }
  std::string name() const override { return "flaky stand-in"; }

private:
  double max_gamma_;
  calib::StandinModel inner_;
};

} // namespace

TEST_CASE("bayes settings: defaults, and every bad value named with its field") {
  test::TempDir dir;
  json j = test::synthetic_study(test::write_synthetic_data(dir, test::TruePoint{}));
  j["search"] = {{"method", "bayes"}, {"bayes", {{"max_evaluations", 30}}}};
  const auto s = study_of(j, dir);
  CHECK(s.search_method == "bayes");
  CHECK(s.bayes.batch_size == 4);
  CHECK(s.bayes.kernel == search::Kernel::matern52);
  CHECK(s.bayes.seed == s.seed);
  CHECK_FALSE(s.bayes.initial_design.has_value()); // 2 d + 2 points
  const auto rejects = [&](json bad, const std::string& field) {
    try {
      study_of(bad, dir, "bad.json");
      FAIL("accepted a bad " << field);
    } catch (const dem::InputError& e) {
      CHECK_MESSAGE(std::string(e.what()).find(field) != std::string::npos, e.what());
    }
  };
  json b = j;
  b["search"]["bayes"].erase("max_evaluations");
  rejects(b, "search.bayes.max_evaluations");
  b = j;
  b["search"]["bayes"]["batch_size"] = 0;
  rejects(b, "search.bayes.batch_size");
  b = j;
  b["search"]["bayes"]["kernel"] = "rbf";
  rejects(b, "search.bayes.kernel");
  b = j;
  b["search"]["bayes"]["discrepancy"] = {{"k0", -1}};
  rejects(b, "search.bayes.discrepancy.k0");
  b = j;
  b["search"]["global"] = {{"algorithm", "DIRECT_L"}, {"max_evaluations", 5}};
  rejects(b, "search.global");
  b = j;
  b["search"]["method"] = "cmaes";
  rejects(b, "search.method");
  b = j;
  b["search"]["bayes"]["initial_design"] = 31;
  rejects(b, "search.bayes.initial_design");
  b = j;
  b["search"]["bayes"]["initial_design"] = 0;
  CHECK(study_of(b, dir, "none.json").bayes.initial_design == 0);
}

TEST_CASE("latin hypercube: one point per stratum in every dimension, seeded") {
  const auto x = calib::latin_hypercube(10, 3, 7);
  for (int k = 0; k < 3; ++k) {
    std::set<int> strata;
    for (const auto& p : x) strata.insert(static_cast<int>(p[static_cast<std::size_t>(k)] * 10));
    CHECK(strata.size() == 10);
  }
  CHECK(calib::latin_hypercube(10, 3, 7) == x);
  CHECK(calib::latin_hypercube(10, 3, 8) != x);
}

TEST_CASE("bayes search on the stand-in: the NLopt study's misfit with under a third of its evaluations, "
          "the same result on one core or two") {
  test::TempDir dir;
  const calib::StandinModel model(0.01);
  const auto nlopt =
      calib::calibrate(study_of(quickstart(false), dir, "n.json"), model, {dir.path("n"), -1, false});
  const auto s = study_of(quickstart(true), dir, "b.json");
  const auto a = calib::calibrate(s, model, {dir.path("b1"), -1, false, 2});
  const auto b = calib::calibrate(s, model, {dir.path("b2"), -1, false, 1});
  REQUIRE(nlopt.complete);
  REQUIRE(a.complete);
  MESSAGE("NLopt: misfit " << nlopt.misfit << " in " << nlopt.evaluations
                           << " evaluations; bayes: " << a.misfit << " in " << a.evaluations);
  CHECK(a.evaluations * 3 <= nlopt.evaluations);
  // The NLopt optimum lies on two bounds; the surrogate reaches it to 1e-6 relative (a packing
  // replicate moves the misfit by thousands: the report's misfit_sd).
  CHECK(a.misfit <= nlopt.misfit * (1 + 1e-6));
  CHECK(rj(a)["misfit"] == rj(b)["misfit"]);
  CHECK(rj(a)["moisture"] == rj(b)["moisture"]);
  CHECK(rj(a)["problems"][0]["posterior"] == rj(b)["problems"][0]["posterior"]);
  CHECK(rj(a)["problems"][0]["bayes"] == rj(b)["problems"][0]["bayes"]);
  const json post = rj(a)["problems"][0]["posterior"];
  CHECK(post["parameters"].size() == 6);
  CHECK(post["sampler"]["acceptance_fraction"].get<double>() > 0.1);
  CHECK(post["predictive"].size() == 4 * 3); // flow function, bulk density, K0 per moisture content
}

TEST_CASE("bayes search resumes: stopped every 13 new evaluations, the same report as one run") {
  test::TempDir dir;
  json j = test::synthetic_study(test::write_synthetic_data(dir, test::TruePoint{}));
  j["standin"] = {{"noise_relative", 0.02}};
  j["search"] = {{"method", "bayes"}, {"bayes", {{"max_evaluations", 40}, {"batch_size", 3}}}};
  j["replicates"] = 2;
  const auto s = study_of(j, dir);
  const calib::StandinModel model(0.02);
  const auto whole = calib::calibrate(s, model, {dir.path("whole"), -1, false});
  REQUIRE(whole.complete);
  calib::CalibrationResult r;
  long computed = 0, runs = 0;
  do {
    r = calib::calibrate(s, model, {dir.path("pieces"), 13, false});
    computed += r.computed;
    ++runs;
  } while (!r.complete && runs < 20);
  REQUIRE(r.complete);
  CHECK(runs == 4); // 41 evaluations: 40 and one replicate
  CHECK(computed == whole.evaluations);
  CHECK(rj(r)["misfit"] == rj(whole)["misfit"]);
  CHECK(rj(r)["moisture"] == rj(whole)["moisture"]);
  CHECK(rj(r)["problems"][0]["posterior"] == rj(whole)["problems"][0]["posterior"]);
  CHECK(rj(r)["problems"][0]["bayes"] == rj(whole)["problems"][0]["bayes"]);
  // The stages are recorded: the design, then the rounds, then the replicate.
  const auto recs = calib::read_history(dir.path("pieces/history.h5")).at("joint");
  CHECK(recs.front().stage == calib::Stage::initial);
  CHECK(recs[recs.size() - 2].stage == calib::Stage::bayes);
  CHECK(recs.back().stage == calib::Stage::replicate);
  // calidem status counts the new stages.
  const json st = calib::calibration_status(s, dir.path("pieces"));
  CHECK(st["problems"][0]["bayes"] == json{{"recorded", 40}, {"at_most", 40}});
  CHECK(st["problems"][0]["replicate"]["recorded"] == 1);
  CHECK(st["evaluations"]["left_at_most"] == 0);
}

TEST_CASE(
    "bayes search: failures feed the feasibility model and the proposals stay out of the failed region") {
  test::TempDir dir;
  json j = test::synthetic_study(test::write_synthetic_data(dir, test::TruePoint{}));
  j["search"] = {{"method", "bayes"}, {"bayes", {{"max_evaluations", 48}}}};
  const auto s = study_of(j, dir);
  const FlakyModel model(26); // surface energy above 26 of [2, 40] fails: 37 % of the box per coordinate
  const auto r = calib::calibrate(s, model, {dir.path("runs"), -1, false});
  REQUIRE(r.complete);
  const auto recs = calib::read_history(dir.path("runs/history.h5")).at("joint");
  long design = 0, design_failed = 0, rounds = 0, rounds_failed = 0;
  for (const auto& e : recs) {
    (e.stage == calib::Stage::initial ? design : rounds) += 1;
    if (!e.ok) (e.stage == calib::Stage::initial ? design_failed : rounds_failed) += 1;
  }
  MESSAGE("failed: " << design_failed << " of " << design << " design points, " << rounds_failed << " of "
                     << rounds << " proposals");
  CHECK(design_failed >= 2);           // the design meets the region ...
  CHECK(rounds_failed * 10 <= rounds); // ... the search hardly does
  // ... and still fits: the truth is at 9 and 14 J/m^2, and a misfit of 10 is an error of about
  // one lab uncertainty over the 22 points.
  double design_best = 1e300;
  for (const auto& e : recs)
    if (e.ok && e.stage == calib::Stage::initial) design_best = std::min(design_best, e.misfit);
  MESSAGE("misfit: best of the design " << design_best << ", fitted " << r.misfit);
  CHECK(r.misfit < 10);
  CHECK(r.misfit < design_best / 100);
}

TEST_CASE(
    "bayes search with the lower confidence bound and squared-exponential kernel improves on its design") {
  test::TempDir dir;
  json j = test::synthetic_study(test::write_synthetic_data(dir, test::TruePoint{}));
  j["search"] = {{"method", "bayes"},
                 {"bayes",
                  {{"max_evaluations", 30},
                   {"batch_size", 2},
                   {"acquisition", "lower_confidence_bound"},
                   {"kernel", "squared_exponential"}}}};
  const auto s = study_of(j, dir);
  const auto r = calib::calibrate(s, calib::StandinModel{}, {dir.path("runs"), -1, false});
  REQUIRE(r.complete);
  const auto recs = calib::read_history(dir.path("runs/history.h5")).at("joint");
  double design_best = 1e300;
  for (const auto& e : recs)
    if (e.stage == calib::Stage::initial) design_best = std::min(design_best, e.misfit);
  MESSAGE("misfit: best of the design " << design_best << ", fitted " << r.misfit);
  CHECK(recs.size() == 30);
  CHECK(rj(r)["problems"][0]["stages"][0]["algorithm"] == "GP-LCB");
  CHECK(r.misfit < design_best / 10);
}

TEST_CASE(
    "bayes warm start: a matching history's evaluations are data, not computed, another study's are not") {
  test::TempDir dir;
  json j = test::synthetic_study(test::write_synthetic_data(dir, test::TruePoint{}));
  j["search"] = {{"method", "bayes"}, {"bayes", {{"max_evaluations", 20}}}};
  const calib::StandinModel model;
  const auto first = calib::calibrate(study_of(j, dir, "a.json"), model, {dir.path("a"), -1, false});
  REQUIRE(first.complete);
  json k = j;
  k["search"]["bayes"]["warm_start"] = {dir.path("a/history.h5")};
  k["search"]["bayes"]["seed"] = 2;
  const auto warm = calib::calibrate(study_of(k, dir, "b.json"), model, {dir.path("b"), -1, false});
  REQUIRE(warm.complete);
  const json ws = rj(warm)["problems"][0]["warm_start"];
  CHECK(ws["evaluations"] == 20);
  CHECK(ws["files"][0]["used"] == 20);
  CHECK(warm.computed == 20); // its own budget; the warm ones are not recomputed
  CHECK(rj(warm)["problems"][0]["posterior"]["evaluations_used"] == 40);
  CHECK(rj(warm)["ept_runs_computed"] == 0); // the stand-in runs no EPT
  CHECK(rj(warm)["ept_runs_reused"] == 0);
  // Another fixed rolling friction: the same points would give other outputs.
  json o = k;
  o["fixed"]["rolling_friction"] = 0.01;
  const auto other = calib::calibrate(study_of(o, dir, "c.json"), model, {dir.path("c"), -1, false});
  const json wo = rj(other)["problems"][0]["warm_start"];
  CHECK(wo["evaluations"] == 0);
  CHECK(wo["files"][0]["rejected"]["other fixed parameters"] == 20);
}

TEST_CASE("bayes warm start without a design: every own evaluation is a proposal of the surrogate, and it "
          "improves on the warm data") {
  test::TempDir dir;
  json j = test::synthetic_study(test::write_synthetic_data(dir, test::TruePoint{}));
  j["search"] = {{"method", "bayes"}, {"bayes", {{"max_evaluations", 12}}}};
  const calib::StandinModel model;
  REQUIRE(calib::calibrate(study_of(j, dir, "a.json"), model, {dir.path("a"), -1, false}).complete);
  double warm_best = 1e300;
  const auto warm_history = calib::read_history(dir.path("a/history.h5")); // held: the loop reads into it
  for (const auto& e : warm_history.at("joint"))
    if (e.ok) warm_best = std::min(warm_best, e.misfit);
  json k = j;
  k["search"]["bayes"] = {
      {"max_evaluations", 8}, {"initial_design", 0}, {"seed", 2}, {"warm_start", {dir.path("a/history.h5")}}};
  const auto warm = calib::calibrate(study_of(k, dir, "b.json"), model, {dir.path("b"), -1, false});
  REQUIRE(warm.complete);
  const auto recs = calib::read_history(dir.path("b/history.h5")).at("joint");
  long proposals = 0;
  for (const auto& e : recs) proposals += e.stage == calib::Stage::bayes;
  CHECK(proposals == 8);
  CHECK(rj(warm)["problems"][0]["bayes"]["initial_design"] == 0);
  MESSAGE("best of the 12 warm evaluations " << warm_best << ", fitted after 8 proposals " << warm.misfit);
  CHECK(warm.misfit < warm_best);
}

TEST_CASE("twin test: the posterior's 95 % intervals cover the true parameters") {
  const char* sets_env = std::getenv("CALIDEM_TWIN_SETS");
  const int sets = sets_env ? std::atoi(sets_env) : 5;
  const test::TruePoint truth;
  std::vector<int> covered(3, 0);
  const std::vector<std::string> names{"surface_energy", "sliding_friction", "k1"};
  const std::vector<double> true_values{truth.gamma_1, truth.sliding_friction, truth.k1};
  json widths = json::array();
  for (int set = 0; set < sets; ++set) {
    test::TempDir dir;
    // Lab data at the truth plus Gaussian noise of each point's stated uncertainty (kprs.json's:
    // 0.2 kPa, 10 kg/m3, 0.01205), seeded by the set.
    auto data = json::parse(test::read_text(test::write_synthetic_data(dir, truth)));
    dem::Rng rng(1000 + static_cast<std::uint64_t>(set));
    const auto gauss = [&] {
      const double u1 = std::max(dem::uniform01(rng), 1e-300), u2 = dem::uniform01(rng);
      return std::sqrt(-2 * std::log(u1)) * std::cos(2 * 3.141592653589793 * u2);
    };
    for (auto& m : data["moisture"]) {
      const double mc = m["mc_percent"].get<double>();
      if (mc == 1)
        for (auto& v : m["flow_function"][0]["sigma_u_kPa"])
          v = v.get<double>() + m["flow_function"][0]["sigma_u_uncertainty_kPa"].get<double>() * gauss();
      if (mc == 1.33)
        for (auto& v : m["bulk_density"]["density_kg_m3"])
          v = v.get<double>() + m["bulk_density"]["density_uncertainty_kg_m3"].get<double>() * gauss();
      if (mc == 0.2)
        m["k0"]["k0"] = m["k0"]["k0"].get<double>() + m["k0"]["k0_uncertainty"].get<double>() * gauss();
    }
    json j = test::synthetic_study(dir.write("noisy.json", data.dump(2)));
    j["moisture"] = json::array({j["moisture"][0]});
    j["search"] = {{"method", "bayes"}, {"bayes", {{"max_evaluations", 60}, {"seed", set + 1}}}};
    const auto r = calib::calibrate(study_of(j, dir), calib::StandinModel{}, {dir.path("runs"), -1, false});
    REQUIRE(r.complete);
    const json ps = rj(r)["problems"][0]["posterior"]["parameters"];
    // The predictive flow function (the stand-in at posterior draws) follows the lab points to
    // within a few of their 0.2 kPa.
    const json predictive = rj(r)["problems"][0]["posterior"]["predictive"]; // held, not a temporary's part
    for (const auto& b : predictive)
      if (b["kind"] == "flow_function")
        for (std::size_t l = 0; l < b["lab_kPa"].size(); ++l)
          CHECK(std::abs(b["median_kPa"][l].get<double>() - b["lab_kPa"][l][1].get<double>()) < 0.8);
    json w = json::object();
    for (const auto& p : ps)
      for (std::size_t k = 0; k < names.size(); ++k)
        if (p["parameter"] == names[k]) {
          const bool in =
              p["lower_95"].get<double>() <= true_values[k] && true_values[k] <= p["upper_95"].get<double>();
          covered[k] += in ? 1 : 0;
          w[names[k]] = {p["lower_95"], p["upper_95"], in};
        }
    widths.push_back(w);
  }
  MESSAGE("covered of " << sets << ": surface energy " << covered[0] << ", sliding friction " << covered[1]
                        << ", k1 " << covered[2]);
  if (const char* out = std::getenv("CALIDEM_TWIN_OUT")) {
    json rep = {
        {"format", "calidem-twin-coverage"},
        {"format_version", 1},
        {"command", "scripts/twin_test.sh (CALIDEM_TWIN_SETS=" + std::to_string(sets) + ")"},
        {"provenance", calidem::lab::provenance()}, // the commit the test binary was built from
        {"study", "one moisture content (1 %) of tests/calib/calib_fixtures.hpp's synthetic study, Bayesian "
                  "search of 60 evaluations, seed = set + 1; data noise seed 1000 + set"},
        {"sets", sets},
        {"truth",
         {{"surface_energy_J_m2", truth.gamma_1},
          {"sliding_friction", truth.sliding_friction},
          {"k1_N_m1_5", truth.k1}}},
        {"covered", {{"surface_energy", covered[0]}, {"sliding_friction", covered[1]}, {"k1", covered[2]}}},
        {"intervals", widths}};
    std::ofstream(out) << rep.dump(1) << "\n";
  }
  // 95 % intervals: at least 17 of 20 (binomial P(X >= 17) = 0.98); of 5 at least 4 (0.977).
  for (const int c : covered) CHECK(c >= (sets >= 20 ? (17 * sets) / 20 : sets - 1));
}

// The calibration's parameters as descriptor paths into the lab spec (calibration/calib/
// parameters.hpp), and the run folder key of the lab model, which must not move: committed run
// folders and histories are found by it.
#include "calibration/calib/lab_test_model.hpp"
#include "calibration/calib/problems.hpp"
#include "calibration/calib/study.hpp"
#include "dem/input_error.hpp"
#include "tests/temp_dir.hpp"

#include <doctest/doctest.h>

#include <filesystem>

using namespace calidem;
using nlohmann::json;

TEST_CASE("lab model: the run folder of a fixed point is the one named before (quickstart's first point)") {
  // studies/quickstart.json's first DIRECT point (surface energy 16 J/m^2, the box centre): the
  // literal is the folder the binary before issue 27 made for it (runs/quickstart/evaluations).
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(test::source_path(""));
  const calib::Study study = calib::load_study("studies/quickstart.json");
  std::filesystem::current_path(cwd);
  const auto problems = calib::make_problems(study);
  REQUIRE(problems.size() == 1);
  const auto& t = study.moisture[0];
  calib::ModelInput in{calib::parameters_at(study, problems[0], 0, {0.5}), t.sigma_1, t.k0_stress,
                       "any label"};
  CHECK(in.contact.surface_energy == 16);
  test::TempDir tmp;
  const calib::LabTestModel model(study.fidelity, study.test_spec, study.threads, tmp.path("evals"), "test");
  CHECK(calib::run_folder_name(model.spec_json(in, study.seed)) == "eval_3c61a8f66a81566b");
  // Another point, every calibrated field moved from Table 2: the literal is the SHA-256 of the
  // JSON the code before issue 27 rendered (written out independently; it gives the one above too).
  in.contact.k1 = 2.5e5;
  in.contact.k2 = 3e6;
  in.contact.f0 = -1e-4;
  in.contact.sliding_friction = 0.3;
  in.contact.rolling_friction = 0.01;
  in.sigma_1 = {20e3, 40e3};
  in.k0_stress = 30e3;
  CHECK(calib::run_folder_name(model.spec_json(in, 7)) == "eval_699f59ba2caa3a6a");
}

TEST_CASE("parameters: every descriptor path sets and reads its own field of the lab spec, and only it") {
  for (const auto& p : calib::parameters()) {
    CAPTURE(p.path);
    CHECK(calib::find_parameter(p.path) == &p);
    CHECK(calib::find_parameter(p.name()) == &p);
    CHECK(p.path == "contact." + std::string(p.name()));
    if (p.derived()) continue;
    const lab::ContactSpec before;
    lab::ContactSpec c = before;
    const double v = p.get(before) == 0.25 ? 0.125 : 0.25; // inside every range, and a change
    p.set(c, v);
    CHECK(p.get(c) == v);
    CHECK(c.*(p.field.member) == v);
    // No other field moved (the descriptor's list of them, not this test's).
    for (const auto& f : lab::ContactSpec::fields())
      if (f.member != p.field.member) CHECK(c.*(f.member) == before.*(f.member));
  }
  CHECK(calib::find_parameter("youngs_modulus") == nullptr); // a field, but not one the history records
  CHECK(calib::find_parameter("contact.nonsense") == nullptr);
}

TEST_CASE("parameters: lambda_p sets k2 from k1, after k1 whatever the order given") {
  const calib::Parameter* lambda = calib::find_parameter("contact.lambda_p");
  const calib::Parameter* k1 = calib::find_parameter("k1");
  REQUIRE(lambda);
  REQUIRE(lambda->derived());
  const lab::ContactSpec c = calib::with_values(lab::ContactSpec{}, {{lambda, 0.75}, {k1, 2e5}});
  CHECK(c.k1 == 2e5);
  CHECK(c.k2 == 8e5); // 2e5 / (1 - 0.75), exact in binary
  CHECK(lambda->get(c) == 0.75);
  CHECK(calib::parameters_json(c)["lambda_p"] == 0.75);
  CHECK(calib::parameters_json(c)["k2_N_m1_5"] == 8e5);
}

namespace {
const json minimal_study = {
    {"name", "paths"},
    {"lab_data", "experiments_data/kprs.json"},
    {"measurements", {"flow_function"}},
    {"moisture", {{{"mc_percent", 1}}}},
    {"parameters",
     {{{"name", "contact.surface_energy"}, {"unit", "J/m^2"}, {"lower", 2}, {"upper", 30}},
      {{"name", "k1"}, {"unit", "N/m^1.5"}, {"lower", 5e4}, {"upper", 5e5}, {"scale", "log"}}}},
    {"fixed", {{"contact.lambda_p", 0.9}, {"sliding_friction", 0.4}}},
    {"search", {{"local", {{"algorithm", "SBPLX"}, {"max_evaluations", 3}}}}}};

calib::Study parse_in_source(const json& j) {
  const auto cwd = std::filesystem::current_path();
  std::filesystem::current_path(test::source_path(""));
  struct Back {
    std::filesystem::path to;
    ~Back() { std::filesystem::current_path(to); }
  } const back{cwd};
  return calib::parse_study(j, "studies/paths.json");
}
} // namespace

TEST_CASE("study: parameters by path or short name are the same parameter, and a fixed lambda_p follows a "
          "free k1") {
  const calib::Study s = parse_in_source(minimal_study);
  REQUIRE(s.free.size() == 2);
  CHECK(s.free[0].name == "surface_energy"); // reports and histories keep the short name
  CHECK(s.free[0].parameter == calib::find_parameter("surface_energy"));
  CHECK(s.free[0].per_moisture); // the surface energy's default scope, whichever name was written
  CHECK(s.fixed.sliding_friction == 0.4);
  const auto problems = calib::make_problems(s);
  // The shared k1 first, then the per-moisture surface energy (problems.hpp).
  const lab::ContactSpec c = calib::parameters_at(s, problems[0], 0, {1.0, 0.5});
  CHECK(c.surface_energy == 16);
  CHECK(c.k1 == doctest::Approx(5e5)); // through exp(log(.))
  CHECK(c.k2 == doctest::Approx(5e6));
  CHECK(c.lambda_p() == doctest::Approx(0.9));
  json twice = minimal_study;
  twice["fixed"]["lambda_p"] = 0.5;
  CHECK_THROWS_AS(parse_in_source(twice), dem::InputError);
}

TEST_CASE("study: a bound outside the physical range is refused, naming the file, the field and the range") {
  const auto message = [](json j) {
    try {
      (void)parse_in_source(j);
    } catch (const dem::InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  json j = minimal_study;
  j["parameters"][0]["lower"] = -1;
  const std::string m = message(j);
  CHECK(m.find("studies/paths.json.parameters[0].lower") != std::string::npos);
  CHECK(m.find("contact.surface_energy") != std::string::npos);
  CHECK(m.find("[0, inf) J/m^2") != std::string::npos);
  j = minimal_study;
  j["parameters"][1]["lower"] = 0; // k1 > 0
  CHECK(message(j).find("(0, inf) N/m^n") != std::string::npos);
  j = minimal_study;
  j["fixed"]["contact.lambda_p"] = 1; // k2 would be infinite
  const std::string l = message(j);
  CHECK(l.find("studies/paths.json.fixed.contact.lambda_p") != std::string::npos);
  CHECK(l.find("[0, 1)") != std::string::npos);
  j = minimal_study;
  j["parameters"][0]["upper"] = 2000; // inside the physical range (the calibration's own cap is gone)
  CHECK(message(j) == "accepted");
}

TEST_CASE(
    "lab model: the spec takes the calibrated fields from the point and the others from the test_spec") {
  // A sensitivity study's test_spec may set contact fields a calibration does not vary.
  const json overrides = {{"particles", {{"count", 150}}}, {"contact", {{"youngs_modulus", 5e6}, {"k1", 1}}}};
  test::TempDir tmp;
  const calib::LabTestModel model("reduced", overrides, 1, tmp.path("evals"), "test");
  calib::ModelInput in;
  in.contact.surface_energy = 12.5;
  in.contact.youngs_modulus = 1e9; // not a calibrated field: not the model's to take
  in.sigma_1 = {20e3, 40e3};
  const lab::TestSpec s = model.spec(in, 3);
  CHECK(s.contact.youngs_modulus == 5e6);
  CHECK(s.contact.surface_energy == 12.5);
  CHECK(s.contact.k1 == in.contact.k1); // the point's, over the test_spec's
  CHECK(s.sigma_1 == in.sigma_1);       // SI, as given
  CHECK(s.seed == 3);
  CHECK(s.scaling.coarse_grain == 1.5); // the reduced preset's
  in.contact.k2 = 0.5 * in.contact.k1;
  CHECK_THROWS_AS((void)model.spec(in, 3), dem::InputError);
}

TEST_CASE(
    "lab model: a test_spec with rolling model C keeps it at every point, which sets rolling_friction") {
  test::TempDir tmp;
  const json test_spec = {{"contact", {{"rolling_model", "C"}, {"rolling_damping", 0.2}}}};
  const calib::LabTestModel model_c("reduced", test_spec, 1, tmp.path("evals"), "study.json.test_spec");
  const calib::LabTestModel model_a("reduced", json::object(), 1, tmp.path("evals"), "study.json.test_spec");
  calib::ModelInput in;
  in.contact.rolling_friction = 0.3;
  in.sigma_1 = {20e3, 40e3};
  in.k0_stress = 50e3;
  const lab::TestSpec s = model_c.spec(in, 1);
  CHECK(s.contact.rolling_model == lab::RollingModel::C);
  CHECK(s.contact.rolling_damping == 0.2);
  CHECK(s.contact.rolling_friction == 0.3);
  const dem::ContactModel law = lab::contact_model(s.scaled().contact);
  CHECK(std::holds_alternative<dem::EepaRollingCLaw>(law.law));
  CHECK(law.particle_friction.rolling == 0.3);
  CHECK(model_c.spec_json(in, 1)["contact"]["rolling_model"] == "C");
  // The model is part of the run folder's key; model A's key is the one it always was.
  CHECK(calib::run_folder_name(model_c.spec_json(in, 1)) != calib::run_folder_name(model_a.spec_json(in, 1)));
  CHECK_FALSE(model_a.spec_json(in, 1)["contact"].contains("rolling_model"));
  CHECK(model_a.spec(in, 1).contact.rolling_model == lab::RollingModel::A);
}

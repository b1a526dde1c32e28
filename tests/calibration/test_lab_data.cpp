// The lab data files and their loader: the shipped files hold the shared digitised data (numbers
// copied here by hand from shared/data/iron_ore_fines_digitised.json and seed Table 1, in SI), and
// every validation rule rejects a small bad file with a message naming the file and the field.
#include "calibration/data/lab_data.hpp"
#include "dem/input_error.hpp"
#include "tests/temp_dir.hpp"

#include <doctest/doctest.h>

#include <functional>
#include <string>
#include <vector>

using namespace calidem::data;
using calidem::test::read_text;
using calidem::test::source_path;
using calidem::test::TempDir;
using Json = nlohmann::ordered_json;

namespace {

const MoistureData& at_mc(const LabDataset& d, double mc) {
  for (const auto& m : d.moisture)
    if (m.mc_percent == mc) return m;
  FAIL("no moisture entry at MC " << mc);
  throw std::logic_error("unreachable");
}

bool has_mc(const LabDataset& d, double mc) {
  for (const auto& m : d.moisture)
    if (m.mc_percent == mc) return true;
  return false;
}

const TestMethod& method(const LabDataset& d, const std::string& kind) {
  for (const auto& m : d.material.methods)
    if (m.kind == kind) return m;
  FAIL("no method " << kind);
  throw std::logic_error("unreachable");
}

bool any_contains(const std::vector<std::string>& v, const std::string& s) {
  for (const auto& e : v)
    if (e.find(s) != std::string::npos) return true;
  return false;
}

// A small valid file with every kind of measurement; each rule test breaks one thing in it.
Json valid() {
  return Json::parse(R"json({
    "format": "calidem-lab-data",
    "format_version": 1,
    "name": "TEST",
    "description": "a material for the tests",
    "provenance": {"source": "written by test_lab_data.cpp"},
    "units": {"stress": "kPa", "density": "kg/m3", "moisture_content": "percent, dry basis", "strain": "dimensionless"},
    "solid_density_kg_m3": 3700,
    "solid_density_reference": "a test's statement",
    "quoted_bulk_density_kg_m3": 2300,
    "methods": {"k0": {"test": "confined compression", "notes": ["a note"]}},
    "moisture": [
      {
        "mc_percent": 4,
        "flow_function": [{
          "source": "digitised", "reference": "figure A", "reading_uncertainty_kPa": 0.2,
          "sigma_1_kPa": [17.9, 37.8, 57.9, 77.5, 96.7], "sigma_u_kPa": [6.1, 11.0, 14.2, 18.7, 20.8],
          "sigma_u_uncertainty_kPa": [0.2, 0.2, 0.9, 0.2, 0.2],
          "sigma_u_uncertainty_origin": ["reading", "reading", "scatter", "reading", "reading"]
        }],
        "unconfined_peaks": {
          "source": "digitised", "reference": "figure B", "reading_uncertainty_kPa": 0.2,
          "sigma_1_kPa": [20, 40], "peak_sigma_u_kPa": [6.3, 10.7], "peak_sigma_u_uncertainty_kPa": 0.2,
          "peak_sigma_u_uncertainty_origin": "stated_default", "strain_at_peak": [0.03, 0.042]
        }
      },
      {
        "mc_percent": 5.68,
        "bulk_density": {
          "source": "digitised", "reference": "figure C", "reading_uncertainty_kg_m3": 10,
          "sigma_1_kPa": [10, 120], "density_kg_m3": [2149, 2751], "density_uncertainty_kg_m3": 10,
          "density_uncertainty_origin": "reading"
        },
        "k0": {
          "source": "table", "reference": "table 1", "reading_uncertainty": 0.0005, "vertical_stress_kPa": 51.6,
          "k0": 0.254, "k0_uncertainty": 0.0127, "k0_uncertainty_origin": "stated_default", "peak_strain": 0.106
        },
        "confined_strain": {
          "source": "exact", "reference": "lab book", "reading_uncertainty": 0.005, "vertical_stress_kPa": 115,
          "strain": 0.37, "strain_uncertainty": 0.005, "strain_uncertainty_origin": "reading"
        }
      }
    ]
  })json");
}

// Writes `j` as bad.json and returns the loader's message ("" if it loaded).
std::string error_of(const Json& j) {
  const TempDir dir;
  const std::string path = dir.write("bad.json", j.dump(2));
  try {
    load_lab_data(path);
  } catch (const dem::InputError& e) {
    return e.what();
  }
  return "";
}

Json& curve(Json& j) {
  return j["moisture"][0]["flow_function"][0];
}

} // namespace

TEST_CASE("shipped KPRS file loads and holds the shared data, in SI") {
  const LabDataset d = load_lab_data(source_path("experiments_data/kprs.json"));
  CHECK(d.material.name == "KPRS");
  CHECK(d.densities.solid == 3700);
  // The seed's own statement of it, which the lab's solid fraction rests on (issue 28).
  CHECK(d.densities.solid_reference.find("seed paper section 2.1") != std::string::npos);
  CHECK(d.densities.solid_reference.find("solid density of 3700 kg/m3") != std::string::npos);
  CHECK(d.densities.quoted_bulk == 2300);
  CHECK(d.material.particle_size_ept == "< 1.18 mm sieve fraction");
  CHECK(d.material.provenance.source.find("iron_ore_fines_digitised.json") != std::string::npos);
  CHECK(d.material.provenance.seed_paper.find("Thakur") != std::string::npos);
  CHECK(d.material.provenance.thesis.find("Morrissey") != std::string::npos);
  CHECK(d.material.provenance.thesis.find("2013") != std::string::npos);
  CHECK(any_contains(d.material.notes, "no cohesive strength up to 80 kPa"));
  // The union of the measurement kinds' own moisture contents, nothing interpolated.
  CHECK(d.moisture.size() == 16);

  // Flow function: shared flow_function.KPRS, sigma_1 [17.9 ... 96.7] kPa, reading uncertainty 0.2 kPa.
  const auto& mc4 = at_mc(d, 4);
  REQUIRE(mc4.flow_function.size() == 1);
  const auto& ff4 = mc4.flow_function[0];
  REQUIRE(ff4.points.size() == 5);
  CHECK(ff4.points[2].sigma_1 == doctest::Approx(57900));
  CHECK(ff4.points[2].sigma_u == doctest::Approx(14200));
  CHECK(ff4.points[2].sigma_u_uncertainty == doctest::Approx(200));
  CHECK(ff4.points[2].uncertainty_origin == UncertaintyOrigin::reading);
  CHECK(ff4.info.source == DataSource::digitised);
  CHECK(ff4.info.reading_uncertainty == doctest::Approx(200));
  CHECK(at_mc(d, 1).flow_function[0].points[0].sigma_u == doctest::Approx(2000));
  CHECK(at_mc(d, 6).flow_function[0].points[4].sigma_u == doctest::Approx(25400));
  CHECK(at_mc(d, 6).flow_function[0].points[4].sigma_1 == doctest::Approx(96700));
  CHECK(at_mc(d, 2).flow_function[0].points[3].sigma_u == doctest::Approx(13300));
  // MC 3 % has a confined strain but, deliberately, no flow function; the note says so.
  CHECK(at_mc(d, 3).flow_function.empty());
  CHECK(any_contains(method(d, "flow_function").notes, "MC 3 %, which is deliberately not included"));

  // Bulk density: shared bulk_density_confined.KPRS, transposed from by_sigma_1 to one curve per MC.
  const auto& bd_dry = *at_mc(d, 0.05).bulk_density;
  REQUIRE(bd_dry.points.size() == 8);
  CHECK(bd_dry.points[0].sigma_1 == doctest::Approx(10000));
  CHECK(bd_dry.points[0].density == 2484);
  CHECK(bd_dry.points[7].sigma_1 == doctest::Approx(120000));
  CHECK(bd_dry.points[7].density == 2587);
  CHECK(bd_dry.points[0].density_uncertainty == 15); // near-dry overlap: reading 10 + 5 extra
  CHECK(bd_dry.info.note.find("overlap") != std::string::npos);
  CHECK(at_mc(d, 3.5).bulk_density->points[4].density == 2438); // 60 kPa
  CHECK(at_mc(d, 3.5).bulk_density->points[4].density_uncertainty == 10);
  CHECK(at_mc(d, 8.1).bulk_density->points[7].density == 2928);

  // K0: seed Table 1, KPRS column.
  const auto& k0 = *at_mc(d, 5.68).k0;
  CHECK(k0.k0 == doctest::Approx(0.254));
  CHECK(k0.vertical_stress == doctest::Approx(51600));
  REQUIRE(k0.peak_strain.has_value());
  CHECK(*k0.peak_strain == doctest::Approx(0.106));
  CHECK(k0.info.source == DataSource::table);
  CHECK(k0.uncertainty_origin == UncertaintyOrigin::stated_default);
  CHECK(k0.k0_uncertainty == doctest::Approx(0.05 * 0.254));
  CHECK(at_mc(d, 0.2).k0->k0 == doctest::Approx(0.241));
  CHECK(at_mc(d, 8.63).k0->vertical_stress == doctest::Approx(49800));
  CHECK(any_contains(method(d, "k0").notes, "locked in"));

  // Confined strain at 115 kPa and the Figure 5 peaks at MC 4 %.
  CHECK(at_mc(d, 3).confined_strain->strain == doctest::Approx(0.370));
  CHECK(at_mc(d, 3).confined_strain->vertical_stress == doctest::Approx(115000));
  CHECK(at_mc(d, 0.05).confined_strain->strain == doctest::Approx(0.052));
  REQUIRE(mc4.unconfined_peaks.has_value());
  CHECK(mc4.unconfined_peaks->points[4].peak_sigma_u == doctest::Approx(22400));
  CHECK(mc4.unconfined_peaks->points[0].strain_at_peak == doctest::Approx(0.030));
  CHECK(mc4.unconfined_peaks->points[0].uncertainty_origin == UncertaintyOrigin::stated_default);
}

TEST_CASE("shipped KPBO file loads and holds the shared data, in SI") {
  const LabDataset d = load_lab_data(source_path("experiments_data/kpbo.json"));
  CHECK(d.material.name == "KPBO");
  CHECK(d.moisture.size() == 16);
  CHECK(at_mc(d, 5.66).k0->k0 == doctest::Approx(0.246));
  CHECK(at_mc(d, 7.91).k0->k0 == doctest::Approx(0.293));
  CHECK(at_mc(d, 7.91).k0->vertical_stress == doctest::Approx(50400));
  CHECK(*at_mc(d, 0.2).k0->peak_strain == doctest::Approx(0.016));

  // MC 1 %: the Figure 7 curve and the 20/100 kPa reading, kept apart with their own references.
  const auto& mc1 = at_mc(d, 1);
  REQUIRE(mc1.flow_function.size() == 2);
  CHECK(mc1.flow_function[0].points.size() == 5);
  CHECK(mc1.flow_function[0].points[4].sigma_1 == doctest::Approx(98000));
  CHECK(mc1.flow_function[0].points[4].sigma_u == doctest::Approx(15500));
  CHECK(mc1.flow_function[1].points.size() == 2);
  CHECK(mc1.flow_function[1].points[0].sigma_1 == doctest::Approx(20000));
  CHECK(mc1.flow_function[1].points[0].sigma_u == doctest::Approx(3600));
  CHECK(mc1.flow_function[0].info.reference != mc1.flow_function[1].info.reference);
  CHECK(at_mc(d, 3).flow_function.at(0).points[0].sigma_u == doctest::Approx(5800));
  CHECK(at_mc(d, 4).flow_function.at(0).points[1].sigma_u == doctest::Approx(18300));

  CHECK(at_mc(d, 0.04).bulk_density->points[0].density == 2691);
  CHECK(at_mc(d, 0.04).bulk_density->points[1].sigma_1 == doctest::Approx(120000));
  CHECK(at_mc(d, 0.04).bulk_density->points[1].density == 2890);
  CHECK(at_mc(d, 8.25).bulk_density->points[1].density == 2701);
  CHECK(!has_mc(d, 0.05)); // KPRS's moisture contents are not borrowed
  for (const auto& m : d.moisture) CHECK(!m.confined_strain);
  CHECK(any_contains(d.material.notes, "41 % at 2.6 % MC"));
}

TEST_CASE("describe names the material, its densities and the moisture contents of each kind") {
  const std::string s = describe(load_lab_data(source_path("experiments_data/kprs.json")));
  CHECK(s.find("KPRS") != std::string::npos);
  CHECK(s.find("solid density 3700 kg/m3") != std::string::npos);
  CHECK(s.find("flow function: 4 curves, 20 points, sigma_1 17.9-96.7 kPa, at MC 1, 2, 4, 6 %") !=
        std::string::npos);
  CHECK(s.find("K0: 3 tests, K0 0.241-0.302, at MC 0.2, 5.68, 8.63 %") != std::string::npos);
  CHECK(s.find("16 moisture contents, 0.05 to 8.63 %") != std::string::npos);
}

TEST_CASE("the C++ writer lays files out as convert_shared.py does") {
  // import-wpd rewrites a data file; with the same layout its diff shows only the added curve.
  for (const char* f : {"experiments_data/kprs.json", "experiments_data/kpbo.json"}) {
    CAPTURE(f);
    const std::string text = read_text(source_path(f));
    CHECK(format_lab_json(Json::parse(text)) == text);
  }
}

TEST_CASE("a valid file loads, with per-point and shared uncertainties, in SI") {
  const TempDir dir;
  const LabDataset d = load_lab_data(dir.write("good.json", valid().dump()));
  REQUIRE(d.moisture.size() == 2);
  const auto& ff = d.moisture[0].flow_function.at(0).points;
  CHECK(ff[0].sigma_1 == doctest::Approx(17900));
  CHECK(ff[2].sigma_u_uncertainty == doctest::Approx(900));
  CHECK(ff[2].uncertainty_origin == UncertaintyOrigin::scatter);
  CHECK(ff[3].uncertainty_origin == UncertaintyOrigin::reading);
  CHECK(d.moisture[1].bulk_density->points[1].density_uncertainty == 10);
  CHECK(d.moisture[1].confined_strain->info.source == DataSource::exact);
  CHECK(d.material.methods.at(0).kind == "k0");
  CHECK(d.file.find("good.json") != std::string::npos);
}

TEST_CASE("the solid density is optional: without it the data load and give no lab solid fraction") {
  const TempDir dir;
  Json j = valid();
  j.erase("solid_density_kg_m3");
  j.erase("solid_density_reference");
  const LabDataset d = load_lab_data(dir.write("no_solid.json", j.dump()));
  CHECK_FALSE(d.densities.solid.has_value());
  CHECK(d.densities.solid_reference.empty());
  CHECK(d.densities.quoted_bulk == 2300);
  CHECK(describe(d).find("solid density not stated") != std::string::npos);
  // Above the solid density it had, now allowed: no solid density bounds it.
  j["moisture"][1]["bulk_density"]["density_kg_m3"][1] = 3800;
  CHECK(error_of(j).empty());
}

TEST_CASE("each validation rule names the file and the field") {
  struct Case {
    const char* rule;
    std::function<void(Json&)> breakit;
    std::vector<std::string> expect; // substrings of the message
  };
  const std::vector<Case> cases = {
      {"unknown key at the top", [](Json& j) { j["colour"] = "red"; }, {"bad.json: colour: unknown key"}},
      {"unknown key in a curve",
       [](Json& j) { curve(j)["sigma_3_kPa"] = 1; },
       {"bad.json: moisture[0].flow_function[0].sigma_3_kPa: unknown key"}},
      {"unknown key in provenance",
       [](Json& j) { j["provenance"]["author"] = "x"; },
       {"provenance.author: unknown key"}},
      {"unknown measurement kind in methods",
       [](Json& j) {
         j["methods"]["shear"] = {{"test", "x"}};
       },
       {"methods.shear: unknown key"}},
      {"missing required field",
       [](Json& j) { j.erase("quoted_bulk_density_kg_m3"); },
       {"bad.json: quoted_bulk_density_kg_m3: missing required field"}},
      {"solid density without its source",
       [](Json& j) { j.erase("solid_density_reference"); },
       {"bad.json: solid_density_reference: missing: solid_density_kg_m3 needs the place"}},
      {"source of a solid density that is not given",
       [](Json& j) { j.erase("solid_density_kg_m3"); },
       {"bad.json: solid_density_reference: given without solid_density_kg_m3"}},
      {"without a solid density, densities are bounded by the densest element",
       [](Json& j) {
         j.erase("solid_density_kg_m3");
         j.erase("solid_density_reference");
         j["moisture"][1]["bulk_density"]["density_kg_m3"][1] = 26000;
       },
       {"moisture[1].bulk_density.density_kg_m3[1]: must be <= 25000 kg/m3 (the densest element), got "
        "26000"}},
      {"missing provenance source",
       [](Json& j) { j["provenance"].erase("source"); },
       {"provenance.source: missing required field"}},
      {"missing curve field",
       [](Json& j) { curve(j).erase("sigma_u_uncertainty_origin"); },
       {"moisture[0].flow_function[0].sigma_u_uncertainty_origin: missing required field"}},
      {"wrong format", [](Json& j) { j["format"] = "something"; }, {"bad.json: format: must be"}},
      {"unsupported version",
       [](Json& j) { j["format_version"] = 2; },
       {"format_version: unsupported version 2"}},
      {"units block contradicts the field names",
       [](Json& j) { j["units"]["stress"] = "MPa"; },
       {"bad.json: units.stress: must be \"kPa\"", "got \"MPa\""}},
      {"density unit",
       [](Json& j) { j["units"]["density"] = "g/cm3"; },
       {"units.density: must be \"kg/m3\""}},
      {"moisture unit",
       [](Json& j) { j["units"]["moisture_content"] = "fraction"; },
       {"units.moisture_content: must be"}},
      {"stress not positive",
       [](Json& j) { curve(j)["sigma_u_kPa"][1] = -2; },
       {"bad.json: moisture[0].flow_function[0].sigma_u_kPa[1]: must be > 0 kPa, got -2"}},
      {"sigma_1 zero",
       [](Json& j) { curve(j)["sigma_1_kPa"][0] = 0; },
       {"moisture[0].flow_function[0].sigma_1_kPa[0]: must be > 0"}},
      {"stress too large",
       [](Json& j) { curve(j)["sigma_1_kPa"][4] = 1e5; },
       {"moisture[0].flow_function[0].sigma_1_kPa[4]: must be < 100000 kPa"}},
      {"K0 vertical stress too large",
       [](Json& j) { j["moisture"][1]["k0"]["vertical_stress_kPa"] = 2e5; },
       {"moisture[1].k0.vertical_stress_kPa: must be < 100000 kPa"}},
      {"different lengths",
       [](Json& j) { curve(j)["sigma_u_kPa"].erase(4); },
       {"bad.json: moisture[0].flow_function[0]: sigma_1_kPa and sigma_u_kPa have different lengths (5 vs "
        "4)"}},
      {"uncertainty array length",
       [](Json& j) { curve(j)["sigma_u_uncertainty_kPa"].erase(0); },
       {"moisture[0].flow_function[0]: sigma_1_kPa and sigma_u_uncertainty_kPa have different lengths (5 vs "
        "4)"}},
      {"origin array length",
       [](Json& j) { curve(j)["sigma_u_uncertainty_origin"].erase(0); },
       {"sigma_1_kPa and sigma_u_uncertainty_origin have different lengths (5 vs 4)"}},
      {"peak strain length",
       [](Json& j) { j["moisture"][0]["unconfined_peaks"]["strain_at_peak"].erase(0); },
       {"moisture[0].unconfined_peaks: sigma_1_kPa and strain_at_peak have different lengths (2 vs 1)"}},
      {"density curve lengths",
       [](Json& j) { j["moisture"][1]["bulk_density"]["density_kg_m3"].push_back(2800); },
       {"moisture[1].bulk_density: sigma_1_kPa and density_kg_m3 have different lengths (2 vs 3)"}},
      {"empty curve",
       [](Json& j) { curve(j)["sigma_1_kPa"] = Json::array(); },
       {"moisture[0].flow_function[0].sigma_1_kPa: must hold at least one value"}},
      {"sigma_u not below sigma_1",
       [](Json& j) { curve(j)["sigma_u_kPa"][0] = 17.9; },
       {"moisture[0].flow_function[0].sigma_u_kPa[0]: must be below sigma_1_kPa[0] = 17.9 kPa"}},
      {"peak not below sigma_1",
       [](Json& j) { j["moisture"][0]["unconfined_peaks"]["peak_sigma_u_kPa"][1] = 50; },
       {"moisture[0].unconfined_peaks.peak_sigma_u_kPa[1]: must be below sigma_1_kPa[1] = 40 kPa"}},
      {"sigma_1 not increasing",
       [](Json& j) { curve(j)["sigma_1_kPa"][2] = 37.8; },
       {"moisture[0].flow_function[0].sigma_1_kPa[2]: must be greater than sigma_1_kPa[1] = 37.8"}},
      {"density sigma_1 decreasing",
       [](Json& j) {
         j["moisture"][1]["bulk_density"]["sigma_1_kPa"] = Json::array({120, 10});
       },
       {"moisture[1].bulk_density.sigma_1_kPa[1]: must be greater than"}},
      {"density above the solid density",
       [](Json& j) { j["moisture"][1]["bulk_density"]["density_kg_m3"][1] = 3800; },
       {"moisture[1].bulk_density.density_kg_m3[1]: must be <= 3700 kg/m3 (the solid density), got 3800"}},
      {"density not positive",
       [](Json& j) { j["moisture"][1]["bulk_density"]["density_kg_m3"][0] = 0; },
       {"moisture[1].bulk_density.density_kg_m3[0]: must be > 0 kg/m3"}},
      {"quoted bulk density above the solid density",
       [](Json& j) { j["quoted_bulk_density_kg_m3"] = 4000; },
       {"bad.json: quoted_bulk_density_kg_m3: must be <= 3700 kg/m3 (the solid density)"}},
      {"solid density not positive",
       [](Json& j) { j["solid_density_kg_m3"] = -1; },
       {"solid_density_kg_m3: must be > 0 kg/m3"}},
      {"K0 above 2",
       [](Json& j) { j["moisture"][1]["k0"]["k0"] = 2.5; },
       {"bad.json: moisture[1].k0.k0: must be <= 2, got 2.5"}},
      {"K0 not positive",
       [](Json& j) { j["moisture"][1]["k0"]["k0"] = 0; },
       {"moisture[1].k0.k0: must be > 0"}},
      {"moisture above 100 %",
       [](Json& j) { j["moisture"][0]["mc_percent"] = 101; },
       {"bad.json: moisture[0].mc_percent: must be <= 100 %"}},
      {"moisture negative",
       [](Json& j) { j["moisture"][0]["mc_percent"] = -0.5; },
       {"moisture[0].mc_percent: must be >= 0 %"}},
      {"point uncertainty not positive",
       [](Json& j) { curve(j)["sigma_u_uncertainty_kPa"][3] = 0; },
       {"moisture[0].flow_function[0].sigma_u_uncertainty_kPa[3]: must be > 0"}},
      {"shared uncertainty not positive",
       [](Json& j) { j["moisture"][1]["bulk_density"]["density_uncertainty_kg_m3"] = -10; },
       {"moisture[1].bulk_density.density_uncertainty_kg_m3: must be > 0"}},
      {"reading uncertainty not positive",
       [](Json& j) { curve(j)["reading_uncertainty_kPa"] = 0; },
       {"moisture[0].flow_function[0].reading_uncertainty_kPa: must be > 0"}},
      {"K0 uncertainty not positive",
       [](Json& j) { j["moisture"][1]["k0"]["k0_uncertainty"] = 0; },
       {"moisture[1].k0.k0_uncertainty: must be > 0"}},
      {"strain uncertainty not positive",
       [](Json& j) { j["moisture"][1]["confined_strain"]["strain_uncertainty"] = 0; },
       {"moisture[1].confined_strain.strain_uncertainty: must be > 0"}},
      {"strain of 1 or more",
       [](Json& j) { j["moisture"][1]["confined_strain"]["strain"] = 1.2; },
       {"moisture[1].confined_strain.strain: must be < 1"}},
      {"unknown uncertainty origin",
       [](Json& j) { curve(j)["sigma_u_uncertainty_origin"][1] = "guess"; },
       {"moisture[0].flow_function[0].sigma_u_uncertainty_origin[1]: must be one of \"reading\""}},
      {"unknown source",
       [](Json& j) { j["moisture"][1]["k0"]["source"] = "memory"; },
       {"moisture[1].k0.source: must be one of \"digitised\", \"table\", \"exact\""}},
      {"empty reference",
       [](Json& j) { curve(j)["reference"] = ""; },
       {"moisture[0].flow_function[0].reference: must be a non-empty string"}},
      {"number written as text",
       [](Json& j) { curve(j)["sigma_1_kPa"][0] = "17.9"; },
       {"moisture[0].flow_function[0].sigma_1_kPa[0]: must be a number (kPa)"}},
      {"duplicate moisture content",
       [](Json& j) { j["moisture"][1]["mc_percent"] = 4; },
       {"bad.json: moisture[1].mc_percent: duplicate moisture content 4 % (also moisture[0])"}},
      {"the same flow function twice at one moisture content",
       [](Json& j) { j["moisture"][0]["flow_function"].push_back(curve(j)); },
       {"moisture[0].flow_function[1].reference: same reference as flow_function[0]"}},
      {"moisture entry without measurements",
       [](Json& j) {
         j["moisture"].push_back({{"mc_percent", 7}});
       },
       {"bad.json: moisture[2]: holds no measurement"}},
      {"no moisture entries",
       [](Json& j) { j["moisture"] = Json::array(); },
       {"bad.json: moisture: must be a non-empty array"}},
      {"empty flow-function list",
       [](Json& j) { j["moisture"][0]["flow_function"] = Json::array(); },
       {"moisture[0].flow_function: must be a non-empty array of curves"}},
      {"a curve that is not an object",
       [](Json& j) { j["moisture"][0]["flow_function"][0] = 3; },
       {"moisture[0].flow_function[0]: must be a JSON object"}},
  };
  CHECK(error_of(valid()).empty());
  for (const auto& c : cases) {
    CAPTURE(c.rule);
    Json j = valid();
    c.breakit(j);
    const std::string message = error_of(j);
    CAPTURE(message);
    CHECK(!message.empty());
    for (const auto& e : c.expect) CHECK(message.find(e) != std::string::npos);
  }
}

TEST_CASE("unreadable files are input errors naming the file") {
  const TempDir dir;
  const std::string broken = dir.write("broken.json", "{\"format\": ");
  CHECK_THROWS_WITH_AS(load_lab_data(broken), doctest::Contains("broken.json: invalid JSON"),
                       dem::InputError);
  CHECK_THROWS_WITH_AS(load_lab_data(dir.path("missing.json")),
                       doctest::Contains("missing.json: cannot open file"), dem::InputError);
  const std::string array = dir.write("array.json", "[1, 2]");
  CHECK_THROWS_WITH_AS(load_lab_data(array), doctest::Contains("array.json: must be a JSON object"),
                       dem::InputError);
}

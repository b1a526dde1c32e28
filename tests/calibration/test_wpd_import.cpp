// The WebPlotDigitizer importer on the layouts WPD writes (one dataset; all datasets with the names
// and X,Y header lines; ';' with decimal commas), bad lines rejected with file:line, and the
// merge into a lab data file as `calidem import-wpd` does it.
#include "calibration/data/lab_data.hpp"
#include "calibration/data/wpd_import.hpp"
#include "dem/input_error.hpp"
#include "tests/temp_dir.hpp"

#include <doctest/doctest.h>

#include <filesystem>
#include <string>
#include <vector>

using namespace calidem::data;
using calidem::test::read_text;
using calidem::test::source_path;
using calidem::test::TempDir;

namespace {

// WPD's "export all" of two datasets of unequal length (the shorter padded with empty cells).
const char* const two_datasets = "KPRS 3%,,KPRS 5%,\n"
                                 "X,Y,X,Y\n"
                                 "57.9,12.1,18.0,6.9\n"
                                 "17.9,4.4,38.0,12.0\n"
                                 "37.8,8.0,,\n";

std::string error_of(const std::string& csv_text, const std::string& dataset = "") {
  const TempDir dir;
  const std::string path = dir.write("fig.csv", csv_text);
  try {
    import_wpd_flow_function(path, 3, 0.2, dataset);
  } catch (const dem::InputError& e) {
    return e.what();
  }
  return "";
}

const MoistureData* at_mc(const LabDataset& d, double mc) {
  for (const auto& m : d.moisture)
    if (m.mc_percent == mc) return &m;
  return nullptr;
}

/// import_wpd with the request's fields in order (those left out empty).
WpdImportResult import_into(const std::string& lab_data, const std::string& csv, double mc,
                            double uncertainty, const std::string& dataset = "",
                            const std::string& reference = "", const std::string& output = "") {
  WpdImportRequest r;
  r.lab_data = lab_data;
  r.csv = csv;
  r.mc_percent = mc;
  r.uncertainty_kPa = uncertainty;
  r.dataset = dataset;
  r.reference = reference;
  r.output = output;
  return import_wpd(r);
}

} // namespace

TEST_CASE("a single WPD dataset, clicked out of order, is sorted by sigma_1 and converted to Pa") {
  const TempDir dir;
  const std::string path = dir.write("fig6_mc3.csv", "57.9, 12.1\n17.9, 4.4\n\n37.8, 8.0\n");
  const WpdFlowFunction ff = import_wpd_flow_function(path, 3, 0.25);
  CHECK(ff.mc_percent == 3);
  CHECK(ff.dataset == "dataset 1");
  CHECK(ff.uncertainty == doctest::Approx(250));
  REQUIRE(ff.points.size() == 3);
  CHECK(ff.points[0].sigma_1 == doctest::Approx(17900));
  CHECK(ff.points[0].sigma_u == doctest::Approx(4400));
  CHECK(ff.points[1].sigma_1 == doctest::Approx(37800));
  CHECK(ff.points[2].sigma_u == doctest::Approx(12100));
  CHECK(ff.points[2].sigma_u_uncertainty == doctest::Approx(250));
  CHECK(ff.points[2].uncertainty_origin == UncertaintyOrigin::reading);
  // The figure's numbers and lines travel along, sorted the same way (line 3 is blank).
  CHECK(ff.figure[0].x == 17.9);
  CHECK(ff.figure[0].line == 2);
  CHECK(ff.figure[1].line == 4);
}

TEST_CASE("WPD with a comma decimal mark separates columns by semicolons") {
  const TempDir dir;
  const auto ff = import_wpd_flow_function(dir.write("de.csv", "17,9; 4,4\r\n37,8; 8\r\n"), 3, 0.2);
  REQUIRE(ff.points.size() == 2);
  CHECK(ff.points[0].sigma_1 == doctest::Approx(17900));
  CHECK(ff.points[1].sigma_u == doctest::Approx(8000));
}

TEST_CASE("one line of column labels and a byte order mark are accepted") {
  const TempDir dir;
  const auto ff =
      import_wpd_flow_function(dir.write("l.csv", "\xEF\xBB\xBFsigma_1,sigma_u\n17.9,4.4\n"), 3, 0.2);
  REQUIRE(ff.points.size() == 1);
  CHECK(ff.points[0].sigma_u == doctest::Approx(4400));
}

TEST_CASE("all datasets side by side, with the names and X,Y header lines") {
  const TempDir dir;
  const std::string path = dir.write("all.csv", two_datasets);
  const auto sets = read_wpd_csv(path);
  REQUIRE(sets.size() == 2);
  CHECK(sets[0].name == "KPRS 3%");
  CHECK(sets[1].name == "KPRS 5%");
  CHECK(sets[0].points.size() == 3);
  CHECK(sets[1].points.size() == 2);
  CHECK(sets[1].points[1].x == 38.0);
  CHECK(sets[1].points[1].line == 4);

  const auto ff = import_wpd_flow_function(path, 5, 0.2, "KPRS 5%");
  REQUIRE(ff.points.size() == 2);
  CHECK(ff.points[0].sigma_1 == doctest::Approx(18000));
  CHECK(ff.points[1].sigma_u == doctest::Approx(12000));
  CHECK(ff.dataset == "KPRS 5%");

  CHECK_THROWS_WITH_AS(import_wpd_flow_function(path, 5, 0.2),
                       doctest::Contains("all.csv: holds 2 datasets ('KPRS 3%', 'KPRS 5%'); name the one"),
                       dem::InputError);
  CHECK_THROWS_WITH_AS(import_wpd_flow_function(path, 5, 0.2, "KPRS 9%"),
                       doctest::Contains("has no dataset 'KPRS 9%'"), dem::InputError);
}

TEST_CASE("numeric dataset names are recognised by the X,Y line under them") {
  const TempDir dir;
  const auto sets = read_wpd_csv(dir.write("n.csv", "1,,6,\nX,Y,X,Y\n17.9,2.0,17.9,7.6\n"));
  REQUIRE(sets.size() == 2);
  CHECK(sets[0].name == "1");
  CHECK(sets[1].name == "6");
  CHECK(sets[1].points.at(0).y == 7.6);
}

TEST_CASE("bad lines are rejected with file:line") {
  CHECK(error_of("17.9,4.4\n37.8,8.0\n").empty());
  CHECK(error_of("17.9,4.4\n37.8,abc\n").find("fig.csv:2: column 2: expected a number, got 'abc'") !=
        std::string::npos);
  CHECK(error_of("17.9,4.4\n\n1e999,8.0\n").find("fig.csv:3: column 1: expected a number") !=
        std::string::npos);
  CHECK(error_of("17.9,4.4\n37.8\n").find("fig.csv:2: dataset 'dataset 1' has x but no y") !=
        std::string::npos);
  CHECK(error_of("17.9,4.4\n37.8,8.0,1,2\n").find("fig.csv:2: 4 values, but the file has 2 columns") !=
        std::string::npos);
  CHECK(error_of("17.9,4.4,1\n").find("fig.csv:1: 3 columns: WebPlotDigitizer writes x,y pairs") !=
        std::string::npos);
  CHECK(error_of("KPRS 3%,,KPRS 5%,\nX,Y,X,Y\n57.9,12.1,18.0,6.9\n17.9,4.4,,6.9\n", "KPRS 5%")
            .find("fig.csv:4: dataset 'KPRS 5%' has y but no x") != std::string::npos);
  CHECK(error_of("a,b\nc,d\n").find("fig.csv:2: column 1: expected a number, got 'c'") != std::string::npos);
  CHECK(error_of("").find("fig.csv: empty file") != std::string::npos);
  CHECK(error_of("x,y\n").find("fig.csv: no numeric rows") != std::string::npos);
  // The lab data rules, at the line of the offending point.
  CHECK(error_of("17.9,4.4\n37.8,40\n").find("fig.csv:2: sigma_u = 40 kPa is not below sigma_1 = 37.8 kPa") !=
        std::string::npos);
  CHECK(error_of("17.9,4.4\n-3,1\n").find("fig.csv:2: sigma_1 (x) must be in (0, 1e5) kPa") !=
        std::string::npos);
  CHECK(error_of("17.9,0\n").find("fig.csv:1: sigma_u (y) must be in (0, 1e5) kPa") != std::string::npos);
  CHECK(error_of("37.8,8\n17.9,4.4\n37.8,8.1\n").find("fig.csv:3: sigma_1 = 37.8 kPa also on line 1") !=
        std::string::npos);
  CHECK(error_of("17.9,4.4\n", "nope").find("fig.csv: has no dataset 'nope'") != std::string::npos);
}

TEST_CASE("import arguments are checked") {
  const TempDir dir;
  const std::string path = dir.write("f.csv", "17.9,4.4\n");
  CHECK_THROWS_WITH_AS(import_wpd_flow_function(path, 120, 0.2),
                       doctest::Contains("moisture content: must be in [0, 100]"), dem::InputError);
  CHECK_THROWS_WITH_AS(import_wpd_flow_function(path, 3, 0),
                       doctest::Contains("uncertainty: must be > 0 kPa"), dem::InputError);
  CHECK_THROWS_WITH_AS(import_wpd_flow_function(dir.path("none.csv"), 3, 0.2),
                       doctest::Contains("none.csv: cannot open file"), dem::InputError);
}

TEST_CASE("import-wpd merges a curve into a lab data file and keeps everything else") {
  const TempDir dir;
  const std::string data = dir.path("kprs.json");
  std::filesystem::copy_file(source_path("experiments_data/kprs.json"), data);
  const std::string csv = dir.write("fig6.csv", two_datasets);
  const LabDataset before = load_lab_data(data);

  // MC 3 % exists (confined strain only): the curve joins that entry.
  CHECK(import_into(data, csv, 3, 0.3, "KPRS 3%").points == 3);
  const LabDataset after = load_lab_data(data);
  CHECK(after.moisture.size() == before.moisture.size());
  const MoistureData* mc3 = at_mc(after, 3);
  REQUIRE(mc3);
  REQUIRE(mc3->flow_function.size() == 1);
  const auto& c = mc3->flow_function[0];
  CHECK(c.info.reference == "WebPlotDigitizer: fig6.csv, dataset 'KPRS 3%'");
  CHECK(c.info.source == DataSource::digitised);
  CHECK(c.info.note.find("fig6.csv") != std::string::npos);
  REQUIRE(c.points.size() == 3);
  CHECK(c.points[0].sigma_1 == doctest::Approx(17900));
  CHECK(c.points[2].sigma_u == doctest::Approx(12100));
  CHECK(c.points[2].sigma_u_uncertainty == doctest::Approx(300));
  CHECK(mc3->confined_strain->strain == doctest::Approx(0.370)); // untouched
  CHECK(at_mc(after, 4)->flow_function[0].points[2].sigma_u == doctest::Approx(14200));
  CHECK(read_text(data).find("\"sigma_1_kPa\": [17.9, 37.8, 57.9]") != std::string::npos); // figure's kPa

  // The same import again would count the points twice.
  CHECK_THROWS_WITH_AS(import_into(data, csv, 3, 0.3, "KPRS 3%"),
                       doctest::Contains("already has a curve with reference"), dem::InputError);

  // A new moisture content gets its own entry, in moisture order; --output leaves the input as it was.
  const std::string out = dir.path("kprs_more.json");
  const std::string text_before = read_text(data);
  CHECK(import_into(data, csv, 2.2, 0.2, "KPRS 5%", "thesis Figure 4.12", out).output == out);
  CHECK(read_text(data) == text_before);
  const LabDataset more = load_lab_data(out);
  CHECK(more.moisture.size() == before.moisture.size() + 1);
  for (std::size_t i = 1; i < more.moisture.size(); ++i)
    CHECK(more.moisture[i - 1].mc_percent < more.moisture[i].mc_percent);
  REQUIRE(at_mc(more, 2.2));
  CHECK(at_mc(more, 2.2)->flow_function.at(0).info.reference == "thesis Figure 4.12");

  // A second curve at an MC that has one already (another figure) is kept beside it.
  CHECK(import_into(data, csv, 4, 0.2, "KPRS 5%").output == data);
  CHECK(at_mc(load_lab_data(data), 4)->flow_function.size() == 2);
}

// The command line's own checks (--mc range, unknown options, argument count) are tested on the
// program itself in tests/cli.
TEST_CASE("import-wpd refuses bad arguments and bad files before writing anything") {
  const TempDir dir;
  const std::string data = dir.path("kprs.json");
  std::filesystem::copy_file(source_path("experiments_data/kprs.json"), data);
  const std::string original = read_text(data);
  const std::string csv = dir.write("one.csv", "17.9,4.4\n37.8,8.0\n");
  CHECK_THROWS_WITH_AS(import_into(data, csv, 300, 0.2),
                       doctest::Contains("moisture content: must be in [0, 100]"), dem::InputError);
  CHECK_THROWS_WITH_AS(import_into(data, csv, 3, 0), doctest::Contains("uncertainty: must be > 0 kPa"),
                       dem::InputError);
  const std::string bad_csv = dir.write("bad.csv", "17.9,4.4\n37.8,x\n");
  CHECK_THROWS_WITH_AS(import_into(data, bad_csv, 3, 0.2), doctest::Contains("bad.csv:2"), dem::InputError);
  // A data file that is already wrong is not merged into.
  const std::string broken = dir.write("broken.json", "{\"format\": \"calidem-lab-data\"}");
  CHECK_THROWS_WITH_AS(import_into(broken, csv, 3, 0.2),
                       doctest::Contains("broken.json: format_version: missing required field"),
                       dem::InputError);
  CHECK(read_text(data) == original);
  CHECK(!std::filesystem::exists(data + ".tmp"));
}

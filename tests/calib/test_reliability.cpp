// What a calibration does when something other than the simulation goes wrong: an I/O error
// stops it with nothing recorded and the same command then gives the uninterrupted answer; a
// damaged history is found (per-record and whole-file SHA-256), named, and never replayed; one
// writer per runs folder. The same guarantees are exercised on the program itself with injected
// kills and I/O errors in tests/faults/.
#include "calibration/calib/calibrate.hpp"
#include "calibration/calib/history.hpp"
#include "calibration/calib/runs_lock.hpp"
#include "dem/input_error.hpp"
#include "dem/io/durable_file.hpp"
#include "dem/io/sha256.hpp"
#include "dem/io/text_file.hpp"
#include "dem/simulation_error.hpp"
#include "tests/calib/calib_fixtures.hpp"

#include <doctest/doctest.h>

#include <atomic>
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

using namespace calidem;
using nlohmann::json;

namespace {

calib::Study small_study(const test::TempDir& dir) {
  json j = test::synthetic_study(test::write_synthetic_data(dir, test::TruePoint{}));
  j["search"]["global"]["max_evaluations"] = 40;
  j["search"]["local"]["max_evaluations"] = 40;
  return calib::load_study(dir.write("study.json", j.dump(2)));
}

/// The stand-in, except that call number `fail_at` (counting from 1) throws what an I/O error
/// throws, and a simulation failure for surface energies above 35 J/m^2.
class DiskFailsOnce : public calib::Model {
public:
  explicit DiskFailsOnce(long fail_at) : fail_at_(fail_at) {}
  calib::ModelOutputs evaluate(const calib::ModelInput& in, std::uint64_t seed) const override {
    if (++calls_ == fail_at_)
      throw dem::io::IoError("runs/evaluations/eval_x/summary.json", "cannot write", ENOSPC);
    if (in.contact.surface_energy > 35) throw dem::SimulationError("simulated blow-up");
    return inner_.evaluate(in, seed);
  }
  std::string name() const override { return "stand-in with a full disk"; }

private:
  long fail_at_;
  mutable std::atomic<long> calls_{0};
  calib::StandinModel inner_;
};

std::string bytes_of(const std::string& path) {
  return dem::io::read_file(path);
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
  REQUIRE(out.good());
}

/// Records compared value by value (NaN-free fields only: the stand-in's outputs are finite).
bool same_records(const std::vector<calib::EvaluationRecord>& a,
                  const std::vector<calib::EvaluationRecord>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto &x = a[i], &y = b[i];
    if (x.stage != y.stage || x.x != y.x || x.seed != y.seed || x.ok != y.ok || x.error != y.error ||
        x.misfit != y.misfit || x.wall_s != y.wall_s || x.moisture.size() != y.moisture.size())
      return false;
    for (std::size_t m = 0; m < x.moisture.size(); ++m)
      if (x.moisture[m].outputs.sigma_u != y.moisture[m].outputs.sigma_u ||
          x.moisture[m].outputs.bulk_density != y.moisture[m].outputs.bulk_density ||
          x.moisture[m].outputs.k0 != y.moisture[m].outputs.k0 ||
          x.moisture[m].parameters.surface_energy != y.moisture[m].parameters.surface_energy)
        return false;
  }
  return true;
}

} // namespace

TEST_CASE("an I/O error stops the calibration with nothing recorded, and the rerun gives the uninterrupted "
          "answer") {
  test::TempDir dir;
  const auto study = small_study(dir);
  const calib::StandinModel plain;
  const auto reference = calib::calibrate(study, plain, {dir.path("reference"), -1, false});
  REQUIRE(reference.complete);
  const long n = reference.report.evaluations;

  for (const long fail_at : {1L, 7L, 2 * n - 3}) { // two model calls per evaluation (two MCs)
    CAPTURE(fail_at);
    const std::string runs = dir.path("runs_" + std::to_string(fail_at));
    const DiskFailsOnce disk(fail_at);
    CHECK_THROWS_WITH_AS(calib::calibrate(study, disk, {runs, -1, false}),
                         doctest::Contains("No space left on device"), dem::io::IoError);
    // Nothing of the evaluation that met the error is in the history, and no failure either.
    const long before = (fail_at - 1) / 2;
    CHECK(std::filesystem::exists(runs + "/history.h5") == (before > 0));
    const auto recorded = before > 0
                              ? calib::read_history(runs + "/history.h5")
                              : std::map<std::string, std::vector<calib::EvaluationRecord>>{{"joint", {}}};
    const auto& joint = recorded.at("joint");
    CHECK(static_cast<long>(joint.size()) == before);
    for (const auto& r : joint) CHECK((r.ok || r.error.find("simulated blow-up") != std::string::npos));
    const auto again = calib::calibrate(study, plain, {runs, -1, false});
    REQUIRE(again.complete);
    CHECK(again.computed == n - static_cast<long>(joint.size()));
    CHECK(again.report.misfit == reference.report.misfit);
    CHECK(report::to_json(again.report)["moisture"] == report::to_json(reference.report)["moisture"]);
    CHECK(again.report.problems[0].failed == reference.report.problems[0].failed);
  }
}

TEST_CASE(
    "history: every record and the whole file carry a SHA-256, so a flipped bit anywhere is never replayed") {
  test::TempDir dir;
  const auto study = small_study(dir);
  const calib::StandinModel model;
  const std::string path = dir.path("runs/history.h5");
  REQUIRE(calib::calibrate(study, model, {dir.path("runs"), -1, false}).complete);
  const auto good = calib::read_history(path).at("joint");
  const std::string bytes = bytes_of(path);
  REQUIRE(bytes.size() > 1000);

  // Offsets spread over the file, the whole-file checksum line at its end included.
  std::vector<std::size_t> offsets;
  for (std::size_t k = 0; k < 150; ++k) offsets.push_back(k * (bytes.size() - 1) / 149);
  for (std::size_t k = 1; k <= 90; ++k) offsets.push_back(bytes.size() - k);
  long damaged = 0;
  for (const std::size_t at : offsets) {
    CAPTURE(at);
    std::string flipped = bytes;
    flipped[at] = static_cast<char>(flipped[at] ^ 0x10);
    const std::string copy = dir.path("flip.h5");
    write_bytes(copy, flipped);
    try {
      const auto read = calib::read_history(copy);
      CHECK(same_records(read.at("joint"), good)); // only if the flip changed nothing read
    } catch (const calib::HistoryDamaged& e) {
      ++damaged;
      CHECK(std::string(e.what()).find(copy) != std::string::npos);
    } catch (const dem::InputError& e) { // the flip hit the format name: not a history
      CHECK(std::string(e.what()).find(copy) != std::string::npos);
    }
    // Opened for a calibration, it is moved aside and what checks is kept: a prefix of the records.
    std::filesystem::remove(copy + ".damaged-1");
    try {
      const calib::History h(copy, "{}");
      const auto kept = h.records("joint");
      CHECK(kept.size() <= good.size());
      CHECK(same_records(kept, std::vector<calib::EvaluationRecord>(
                                   good.begin(), good.begin() + static_cast<long>(kept.size()))));
      if (std::filesystem::exists(copy + ".damaged-1")) CHECK(bytes_of(copy + ".damaged-1") == flipped);
      CHECK_NOTHROW(calib::read_history(copy)); // what is left under the name checks
    } catch (const dem::InputError&) {
    }
  }
  MESSAGE(damaged << " of " << offsets.size() << " flips found as damage; the others changed no value read");
  CHECK(damaged == static_cast<long>(offsets.size())); // the whole-file sum covers every byte
}

TEST_CASE(
    "history: a flipped bit in a stored misfit is named by its record and the records before are kept") {
  test::TempDir dir;
  const std::string path = dir.path("h/history.h5");
  const calib::ProblemShape shape{1, {2}};
  calib::History h(path, "{\"study\": 1}");
  for (int i = 0; i < 4; ++i) {
    calib::EvaluationRecord e;
    e.x = {0.1 * i};
    e.misfit = 100.0 + i;
    calib::MoistureRecord m;
    m.outputs.sigma_u = {1e3 * i, 2e3};
    m.outputs.bulk_density = {2000, 2100};
    e.moisture = {m};
    h.append("p", shape, e);
  }
  // Rewrite record 2's misfit in place, as a bit flip on the disk would, and fix the whole-file
  // sum (so that only the record's own checksum can tell).
  const std::string bytes = bytes_of(path);
  double v = 102.0, w = 0;
  std::string needle(reinterpret_cast<const char*>(&v), sizeof v);
  const auto at = bytes.find(needle);
  REQUIRE(at != std::string::npos);
  w = 102.5;
  std::string changed = bytes;
  changed.replace(at, sizeof w, std::string(reinterpret_cast<const char*>(&w), sizeof w));
  const std::string tag = "\ncalidem-history-sha256 ";
  const auto tail = changed.rfind(tag);
  REQUIRE(tail != std::string::npos);
  const std::string body = changed.substr(0, tail);
  changed = body + tag + dem::io::sha256_hex(body) + "\n";
  write_bytes(path, changed);
  CHECK_THROWS_WITH_AS(calib::read_history(path), doctest::Contains("problem p, evaluation 2"),
                       calib::HistoryDamaged);
  const calib::History reopened(path, "{}");
  const auto kept = reopened.records("p");
  REQUIRE(kept.size() == 2);
  CHECK(kept[1].misfit == 101.0);
  CHECK(std::filesystem::exists(path + ".damaged-1"));
}

TEST_CASE("history: opening and reading never write, and a folder where the file belongs is named") {
  test::TempDir dir;
  const auto study = small_study(dir);
  const calib::StandinModel model;
  REQUIRE(calib::calibrate(study, model, {dir.path("runs"), -1, false}).complete);
  const std::string path = dir.path("runs/history.h5");
  const std::string before = bytes_of(path);
  const auto mtime = std::filesystem::last_write_time(path);
  { const calib::History h(path, "{}"); }
  (void)calib::read_history(path);
  const auto again = calib::calibrate(study, model, {dir.path("runs"), -1, false});
  CHECK(again.computed == 0);
  CHECK(bytes_of(path) == before);
  CHECK(std::filesystem::last_write_time(path) == mtime);
  for (const auto& e : std::filesystem::directory_iterator(dir.path("runs")))
    CHECK(e.path().extension() != ".tmp");

  // A writer killed between its write and its rename left a temporary file: the next writer
  // (the one holding the lock) removes it; readers leave it.
  dir.write("runs/history.h5.tmp", "half a history");
  (void)calib::read_history(path);
  CHECK(std::filesystem::exists(path + ".tmp"));
  { const calib::History h(path, "{}"); }
  CHECK_FALSE(std::filesystem::exists(path + ".tmp"));
  CHECK(bytes_of(path) == before);

  std::filesystem::create_directories(dir.path("folder/history.h5"));
  CHECK_THROWS_WITH_AS(calib::read_history(dir.path("folder/history.h5")), doctest::Contains("is a folder"),
                       dem::InputError);
  CHECK_THROWS_WITH_AS(calib::History(dir.path("folder/history.h5"), "{}"), doctest::Contains("is a folder"),
                       dem::InputError);
  CHECK_THROWS_WITH_AS(calib::read_history(dir.path("none/history.h5")),
                       doctest::Contains("no calibration history there"), dem::InputError);
}

TEST_CASE("history: a format 1 file (no checksums) written by earlier calidem is still read") {
  const auto recs = calib::read_history(test::source_path("tests/cli/data/plot_calibration/history.h5"));
  REQUIRE(!recs.empty());
  std::size_t n = 0, failed = 0;
  for (const auto& [name, rs] : recs)
    for (const auto& r : rs) {
      ++n;
      failed += r.ok ? 0 : 1;
    }
  CHECK(n == 37); // as the plot test's summary says: "37 (2 failed)"
  CHECK(failed == 2);
}

TEST_CASE("runs lock: a second writer of a runs folder is refused with the holder's PID and host") {
  test::TempDir dir;
  const std::string runs = dir.path("runs");
  {
    const calib::RunsLock first(runs, "calidem calibrate study.json");
    CHECK(first.held());
    const std::string pid = "PID " + std::to_string(::getpid());
    CHECK_THROWS_WITH_AS(calib::RunsLock(runs, "calidem calibrate study.json"),
                         doctest::Contains(pid.c_str()), calib::RunsFolderBusy);
    CHECK_THROWS_WITH_AS(calib::RunsLock(runs, "x"), doctest::Contains("calidem calibrate study.json"),
                         calib::RunsFolderBusy);
    // The calibration itself takes it: a second calibration of the folder is refused before it
    // evaluates anything.
    const auto study = small_study(dir);
    CHECK_THROWS_AS(calib::calibrate(study, calib::StandinModel(), {runs, -1, false}), calib::RunsFolderBusy);
    CHECK_FALSE(std::filesystem::exists(runs + "/history.h5"));
  }
  // Released with its holder (the kernel drops an flock however the process ends).
  const calib::RunsLock again(runs, "y");
  CHECK(again.held());
}

TEST_CASE("durable files: a write replaces the whole file or nothing, and errors name the file and errno") {
  test::TempDir dir;
  const std::string p = dir.path("a.json");
  dem::io::write_file_atomically(p, "first");
  dem::io::write_file_atomically(p, "second, longer");
  CHECK(dem::io::read_file(p) == "second, longer");
  CHECK_FALSE(std::filesystem::exists(p + ".tmp"));
  try {
    dem::io::write_file_atomically(dir.path("no/such/folder/b.json"), "x");
    FAIL("no error");
  } catch (const dem::io::IoError& e) {
    CHECK(e.error() == ENOENT);
    CHECK(std::string(e.what()).find("no/such/folder/b.json.tmp") != std::string::npos);
  }
  // A folder squatting on the name: the rename fails, the temporary file goes.
  std::filesystem::create_directories(dir.path("c.json/inside"));
  CHECK_THROWS_AS(dem::io::write_file_atomically(dir.path("c.json"), "x"), dem::io::IoError);
  CHECK_FALSE(std::filesystem::exists(dir.path("c.json.tmp")));
  try {
    (void)dem::io::read_file(dir.path("c.json"));
    FAIL("no error");
  } catch (const dem::io::IoError& e) {
    CHECK(dem::io::is_missing_or_not_a_file(e));
  }
  try {
    (void)dem::io::read_file(dir.path("missing"));
    FAIL("no error");
  } catch (const dem::io::IoError& e) {
    CHECK(e.error() == ENOENT);
  }
}

TEST_CASE("history: every committed study's history reads back, and opening it changes nothing") {
  long files = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(test::source_path("reports"))) {
    if (e.path().filename() != "history.h5") continue;
    CAPTURE(e.path().string());
    const std::string before = bytes_of(e.path().string());
    const auto recs = calib::read_history(e.path().string());
    CHECK_FALSE(recs.empty());
    { const calib::History h(e.path().string(), "{}"); }
    CHECK(bytes_of(e.path().string()) == before);
    ++files;
  }
  CHECK(files >= 3); // kprs_surface_energy, kpbo_surface_energy, kprs_joint
}

TEST_CASE("input files: a key given twice in one object is refused, naming the file and the key") {
  test::TempDir dir;
  json j = test::synthetic_study(test::write_synthetic_data(dir, test::TruePoint{}));
  std::string text = j.dump(2);
  text.insert(text.find("\"seed\""), "\"seed\": 7,\n  "); // a second "seed" before the first
  const std::string file = dir.write("twice.json", text);
  CHECK_THROWS_WITH_AS(calib::load_study(file),
                       doctest::Contains("twice.json: the key \"seed\" appears twice"), dem::InputError);
  // The same key in two objects is fine.
  CHECK_NOTHROW(dem::io::read_json_file(dir.write("ok.json", R"({"a": {"x": 1}, "b": {"x": 2}, "x": 3})")));
  CHECK_THROWS_AS(dem::io::read_json_file(dir.write("nested.json", R"({"a": {"x": 1, "x": 2}})")),
                  dem::InputError);
}

// The virtual EPT as a calibration model (calibration/calib/lab_test_model.hpp) at small scale:
// outputs of the right shape from the run's summary, K0 from the loading path, and a second
// evaluation of the same spec read back from its folder instead of rerun; two searches asking for
// one spec at once compute it once, and only the one that computes holds a core; a run cut off
// earlier gets the next core before a new one.
#include "calibration/calib/lab_test_model.hpp"
#include "dem/input_error.hpp"
#include "tests/temp_dir.hpp"

#include <doctest/doctest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <omp.h>

using namespace calidem;

namespace {
// The small cell of tests/lab/lab_fixtures.hpp as a calibration's test_spec overrides.
const nlohmann::json overrides = {
    {"particles", {{"count", 150}}}, {"cell", {{"diameter", 0.010}}}, {"scaling", {{"speed_factor", 4}}}};
} // namespace

TEST_CASE("lab test model: a small EPT run gives sigma_u, bulk density and K0 and a repeat is read back") {
  test::TempDir tmp;
  const calib::LabTestModel model("full", overrides, 1, tmp.path("evals"), "study.json.test_spec");
  calib::ModelInput in;
  in.contact.surface_energy = 8;
  in.sigma_1 = {15e3, 45e3};
  in.k0_stress = 30e3;
  const auto out = model.evaluate(in, 1);
  REQUIRE(out.sigma_u.size() == 2);
  REQUIRE(out.bulk_density.size() == 2);
  CHECK(out.sigma_u[0] > 0);
  CHECK(out.bulk_density[1] >= out.bulk_density[0]);
  REQUIRE(out.k0.has_value());
  CHECK(*out.k0 > 0);
  const auto t0 = std::chrono::steady_clock::now();
  const auto again = model.evaluate(in, 1);
  CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 2.0);
  CHECK(again.sigma_u == out.sigma_u);
  // Overrides the calibration owns are refused when the model is made.
  CHECK_THROWS_AS(calib::LabTestModel("full", {{"particles", {{"count", 10.5}}}}, 1, tmp.path("x"), "s"),
                  dem::InputError);
}

TEST_CASE("lab test model: a run that fails is recorded, answered from its record, and keeps its levels") {
  test::TempDir tmp;
  const calib::LabTestModel model("full", overrides, 1, tmp.path("evals"), "study.json.test_spec");
  calib::ModelInput in;
  in.contact.surface_energy = 8;
  // 15 kPa is reached; 50 MPa over about 25 spheres of the 10 mm cell's cross-section needs
  // about 80 N per contact, which Table 2's k1 gives only past an overlap of the radius.
  in.sigma_1 = {15e3, 50e6};
  in.k0_stress = 10e3;
  std::string first_error;
  calib::ModelOutputs first;
  try {
    (void)model.evaluate(in, 1);
    FAIL("the run should fail");
  } catch (const calib::EvaluationFailed& e) {
    first_error = e.what();
    first = e.partial;
  }
  CHECK(first_error.find("stage 'consolidation 1' failed") != std::string::npos);
  REQUIRE(first.sigma_u.size() == 2);
  CHECK(first.sigma_u[0] > 0);
  CHECK(std::isnan(first.sigma_u[1]));
  CHECK(first.bulk_density[0] > 0);
  CHECK(std::isnan(first.bulk_density[1]));
  REQUIRE(first.k0.has_value()); // the path passed the K0 stress before it failed
  CHECK(*first.k0 > 0);
  // The record: asked again, it answers at once with the same outputs and does not rerun.
  const auto t0 = std::chrono::steady_clock::now();
  try {
    (void)model.evaluate(in, 1);
    FAIL("the recorded failure should be answered");
  } catch (const calib::EvaluationFailed& e) {
    CHECK(std::string(e.what()).find(first_error) != std::string::npos);
    CHECK(std::string(e.what()).find("failed.json") != std::string::npos);
    CHECK(e.partial.sigma_u[0] == first.sigma_u[0]);
    CHECK(e.partial.k0 == first.k0);
  }
  CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 2.0);
}

TEST_CASE("lab test model: only the search that computes a spec holds a core") {
  test::TempDir tmp;
  const calib::LabTestModel model("full", overrides, 1, tmp.path("evals"), "study.json.test_spec");
  REQUIRE(model.takes_core_itself());
  calib::ModelInput in;
  in.contact.surface_energy = 8;
  in.sigma_1 = {15e3};
  in.k0_stress = 10e3;
  // Two searches ask for the same spec at once, on two cores: one computes it, the other waits
  // without a core and reads it back.
  calib::CoreSlots cores(2);
  std::atomic<int> done{0};
  calib::ModelOutputs a, b;
  const auto search = [&](calib::ModelOutputs& out) {
    calib::CoreSlots::Held core(cores, false);
    calib::ModelInput mine = in;
    mine.core = &core;
    out = model.evaluate(mine, 1);
    ++done;
  };
  std::thread first(search, std::ref(a)), second(search, std::ref(b));
  // Once the run has started (its folder written; it lasts seconds), a third search gets the
  // free core while the spec is still being computed.
  while (!std::filesystem::exists(tmp.path("evals")))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  {
    const calib::CoreSlots::Held third(cores);
    CHECK(done.load() == 0);
  }
  first.join();
  second.join();
  REQUIRE(a.sigma_u.size() == 1);
  CHECK(b.sigma_u == a.sigma_u);
  CHECK(b.bulk_density == a.bulk_density);
  // A finished run is read back without a core: with none free, the evaluation still returns.
  const calib::CoreSlots::Held c1(cores), c2(cores);
  calib::CoreSlots::Held none(cores, false);
  calib::ModelInput again = in;
  again.core = &none;
  CHECK(model.evaluate(again, 1).sigma_u == a.sigma_u);
  CHECK_FALSE(none.held());
}

TEST_CASE(
    "lab test model: a lone evaluation borrows the idle core and gives it back when another is wanted") {
  test::TempDir tmp;
  // threads 0: the study leaves the thread count to calidem, so the run may borrow.
  const calib::LabTestModel lender("full", overrides, 0, tmp.path("evals"), "study.json.test_spec");
  const calib::LabTestModel fixed("full", overrides, 1, tmp.path("fixed"), "study.json.test_spec");
  calib::ModelInput in;
  in.contact.surface_energy = 8;
  in.sigma_1 = {15e3};
  in.k0_stress = 10e3;
  calib::CoreSlots cores(2);
  std::atomic<bool> done{false};
  calib::ModelOutputs borrowed;
  std::thread search([&] {
    omp_set_num_threads(1); // one thread per core token, as a calibration's search threads
    calib::CoreSlots::Held core(cores, false);
    calib::ModelInput mine = in;
    mine.core = &core;
    borrowed = lender.evaluate(mine, 1);
    CHECK(core.borrowed() == 0);       // given back at the end of the run
    CHECK(omp_get_max_threads() == 1); // and this thread's count restored
    done = true;
  });
  // Once it computes it holds both cores (borrowed at its first check); a second evaluation
  // waiting for one gets it back while the run goes on (the run lasts seconds).
  bool both_taken = false;
  while (!done && !both_taken) {
    {
      calib::CoreSlots::Held probe(cores, false); // given back at once, so the run can borrow it
      both_taken = std::filesystem::exists(tmp.path("evals")) && !probe.try_acquire();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  CHECK(both_taken);
  {
    const calib::CoreSlots::Held second(cores); // waits for the core the run gives back
    CHECK(second.held());
    CHECK_FALSE(done.load());
  }
  search.join();
  // Every core is free again, and the thread counts did not change the result.
  const calib::CoreSlots::Held c1(cores), c2(cores);
  calib::ModelInput plain = in; // no core sharing
  CHECK(fixed.evaluate(plain, 1).sigma_u == borrowed.sigma_u);
}

TEST_CASE("lab test model: a run cut off earlier computes before a new run that waited longer") {
  namespace fs = std::filesystem;
  test::TempDir tmp;
  const calib::LabTestModel model("full", overrides, 1, tmp.path("evals"), "study.json.test_spec");
  calib::ModelInput cut_off, fresh;
  cut_off.contact.surface_energy = 8;
  fresh.contact.surface_energy = 12;
  cut_off.sigma_1 = fresh.sigma_1 = {15e3};
  cut_off.k0_stress = fresh.k0_stress = 10e3;
  // The cut-off run: finished once, then its result removed, so its checkpoint is all it has.
  const auto whole = model.evaluate(cut_off, 1);
  const auto folder = fs::directory_iterator(tmp.path("evals"))->path();
  fs::remove(folder / "summary.json");
  fs::remove(folder / "level_0.json");
  REQUIRE_FALSE(fs::is_empty(folder / "checkpoints"));

  calib::CoreSlots cores(1);
  calib::CoreSlots::Held busy(cores);
  std::mutex m;
  std::vector<std::string> finished;
  const auto search = [&](calib::ModelInput in, std::string name) {
    calib::CoreSlots::Held core(cores, false);
    in.core = &core;
    (void)model.evaluate(in, 1);
    const std::lock_guard<std::mutex> lock(m);
    finished.push_back(std::move(name));
  };
  std::thread new_run(search, fresh, "new");
  while (cores.waiting() < 1) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  std::thread resumed(search, cut_off, "resumed");
  while (cores.waiting() < 2) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  busy.release(); // one core for both: the one served first finishes first
  new_run.join();
  resumed.join();
  REQUIRE(finished.size() == 2);
  CHECK(finished[0] == "resumed");
  CHECK(model.evaluate(cut_off, 1).sigma_u == whole.sigma_u);
}

TEST_CASE(
    "lab test model: a damaged run file is never scored: the folder is moved aside and the run made again") {
  test::TempDir tmp;
  const calib::LabTestModel model("full", overrides, 1, tmp.path("evals"), "study.json.test_spec");
  calib::ModelInput in;
  in.contact.surface_energy = 8;
  in.sigma_1 = {15e3, 45e3};
  in.k0_stress = 30e3;
  const auto reference = model.evaluate(in, 1);
  std::string dir;
  for (const auto& e : std::filesystem::directory_iterator(tmp.path("evals"))) dir = e.path().string();
  REQUIRE(!dir.empty());
  const auto same = [&](const calib::ModelOutputs& o) {
    CHECK(o.sigma_u == reference.sigma_u);
    CHECK(o.bulk_density == reference.bulk_density);
    CHECK(o.k0 == reference.k0);
  };
  // Each kind of damage in turn: garbage, JSON without the fields, a folder where a file
  // belongs, a flipped byte in the checkpoint of a run whose summary is gone (empty files and
  // the other files of the folder: tests/faults/).
  const auto damage_and_rerun = [&](const std::string& what, auto&& damage) {
    CAPTURE(what);
    damage();
    same(model.evaluate(in, 1));
    CHECK(std::filesystem::is_directory(dir + ".damaged-1"));
    std::filesystem::remove_all(dir + ".damaged-1");
  };
  damage_and_rerun("garbage summary",
                   [&] { std::ofstream(dir + "/summary.json", std::ios::trunc) << "{garbage"; });
  damage_and_rerun("summary without levels",
                   [&] { std::ofstream(dir + "/summary.json", std::ios::trunc) << "{}"; });
  damage_and_rerun("level file a folder", [&] {
    std::filesystem::remove(dir + "/summary.json");
    std::filesystem::remove(dir + "/level_0.json");
    std::filesystem::create_directories(dir + "/level_0.json");
  });
  damage_and_rerun("flipped checkpoint byte", [&] {
    std::filesystem::remove(dir + "/summary.json");
    std::filesystem::remove(dir + "/level_1.json");
    const std::string ck = dir + "/checkpoints/sigma_1_1.h5";
    REQUIRE(std::filesystem::exists(ck));
    std::string bytes = test::read_text(ck);
    bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 1);
    std::ofstream(ck, std::ios::binary | std::ios::trunc) << bytes;
  });
}

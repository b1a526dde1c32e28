// The calibration search on the analytic stand-in: identifiability (synthetic data at known
// parameters are recovered from another start), resume after an interruption (same result, no
// evaluation computed twice), failed evaluations (recorded with their error, penalised, the
// search goes on), replicates, and a history cut off in the middle of an evaluation.
#include "calibration/calib/calibrate.hpp"
#include "calibration/calib/concurrent.hpp"
#include "calibration/calib/core_slots.hpp"
#include "calibration/calib/history.hpp"
#include "dem/input_error.hpp"
#include "dem/io/hdf5_file.hpp"
#include "tests/calib/calib_fixtures.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

using namespace calidem;
using nlohmann::json;

namespace {

calib::Study study_of(const json& j, const test::TempDir& dir) {
  const std::string file = dir.write("study.json", j.dump(2));
  return calib::load_study(file);
}

double fitted(const report::CalibrationReport& report, double mc, const char* key) {
  for (const auto& m : report.moisture)
    if (m.mc_percent == mc) return m.parameters.at(key);
  FAIL("no moisture content " << mc);
  return 0;
}

/// Fails every evaluation whose surface energy is above a threshold, and counts its calls.
class FlakyModel : public calib::Model {
public:
  explicit FlakyModel(double max_gamma) : max_gamma_(max_gamma) {}
  calib::ModelOutputs evaluate(const calib::ModelInput& in, std::uint64_t seed) const override {
    ++calls;
    if (in.contact.surface_energy > max_gamma_) throw dem::SimulationError("simulated blow-up");
    return inner_.evaluate(in, seed);
  }
  std::string name() const override { return "flaky stand-in"; }
  mutable std::atomic<long> calls{0};

private:
  double max_gamma_;
  calib::StandinModel inner_;
};

/// The stand-in, counting the evaluations in flight; each sleeps a little so that overlapping
/// ones meet. `holds_no_core`: as the MPI pool's model on rank 0, it takes no core token itself.
class OverlapCounting : public calib::Model {
public:
  explicit OverlapCounting(bool holds_no_core = false) : holds_no_core_(holds_no_core) {}
  calib::ModelOutputs evaluate(const calib::ModelInput& in, std::uint64_t seed) const override {
    const int now = ++in_flight;
    int seen = most.load();
    while (now > seen && !most.compare_exchange_weak(seen, now)) {
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    --in_flight;
    return inner.evaluate(in, seed);
  }
  std::string name() const override { return holds_no_core_ ? inner.name() : "overlap-counting stand-in"; }
  bool takes_core_itself() const override { return holds_no_core_; }
  mutable std::atomic<int> in_flight{0}, most{0};
  calib::StandinModel inner;

private:
  bool holds_no_core_;
};

} // namespace

TEST_CASE("identifiability: synthetic stand-in data are recovered within 5 % from another start") {
  test::TempDir dir;
  const test::TruePoint truth;
  const auto study = study_of(test::synthetic_study(test::write_synthetic_data(dir, truth)), dir);
  const calib::StandinModel model;
  const auto r = calib::calibrate(study, model, {dir.path("runs"), -1, false});
  REQUIRE(r.complete);
  const report::CalibrationReport& rep = r.report;
  MESSAGE("evaluations: " << rep.evaluations << ", misfit " << rep.misfit << ", problems "
                          << report::to_json(rep)["problems"][0]["stages"].dump());
  CHECK(fitted(rep, 1, "surface_energy_J_m2") == doctest::Approx(truth.gamma_1).epsilon(0.05));
  CHECK(fitted(rep, 2, "surface_energy_J_m2") == doctest::Approx(truth.gamma_2).epsilon(0.05));
  CHECK(fitted(rep, 1, "sliding_friction") == doctest::Approx(truth.sliding_friction).epsilon(0.05));
  CHECK(fitted(rep, 2, "sliding_friction") == fitted(rep, 1, "sliding_friction")); // shared
  CHECK(fitted(rep, 1, "k1_N_m1_5") == doctest::Approx(truth.k1).epsilon(0.05));
  // A perfect fit: every term near zero, R^2 of the flow function 1.
  CHECK(rep.misfit < 1e-3);
  CHECK(rep.moisture[0].flow_function_r2 > 0.999);
  CHECK(rep.moisture[0].residuals.size() == 5 + 5 + 1);
  CHECK(rep.study_file.sha256.size() == 64);
  CHECK(rep.data_files[0].sha256.size() == 64);
  CHECK(rep.problems.size() == 1); // joint: friction and k1 are shared
}

TEST_CASE("per-moisture parameters only: one independent search per moisture content") {
  test::TempDir dir;
  const test::TruePoint truth;
  json j = test::synthetic_study(test::write_synthetic_data(dir, truth));
  j["parameters"] = json::array({j["parameters"][0]}); // keep surface energy only
  j["fixed"]["sliding_friction"] = truth.sliding_friction;
  j["fixed"]["k1"] = truth.k1;
  j["search"]["local"]["algorithm"] = "SBPLX"; // 1-D
  const auto study = study_of(j, dir);
  const auto r = calib::calibrate(study, calib::StandinModel{}, {dir.path("runs"), -1, false});
  REQUIRE(r.complete);
  CHECK(r.report.problems.size() == 2);
  CHECK(fitted(r.report, 1, "surface_energy_J_m2") == doctest::Approx(truth.gamma_1).epsilon(0.01));
  CHECK(fitted(r.report, 2, "surface_energy_J_m2") == doctest::Approx(truth.gamma_2).epsilon(0.01));
}

TEST_CASE("a local search starts each moisture content at its own start") {
  // Records the surface energy of every call (the moisture contents of one evaluation may run
  // concurrently, so the first evaluation is the first two calls in either order).
  class Recording : public calib::Model {
  public:
    calib::ModelOutputs evaluate(const calib::ModelInput& in, std::uint64_t seed) const override {
      {
        const std::lock_guard<std::mutex> lock(m);
        gammas.push_back(in.contact.surface_energy);
      }
      return inner.evaluate(in, seed);
    }
    std::string name() const override { return "recording stand-in"; }
    mutable std::mutex m;
    mutable std::vector<double> gammas;
    calib::StandinModel inner;
  };
  test::TempDir dir;
  const test::TruePoint truth;
  json j = test::synthetic_study(test::write_synthetic_data(dir, truth));
  j["moisture"][0]["start"] = {{"surface_energy", 7.0}};
  j["moisture"][1]["start"] = {{"surface_energy", 31.0}};
  j["search"]["global"] = {{"algorithm", "none"}, {"max_evaluations", 0}};
  j["search"]["local"]["max_evaluations"] = 5;
  const Recording model;
  const auto r = calib::calibrate(study_of(j, dir), model, {dir.path("runs"), -1, false});
  REQUIRE(model.gammas.size() >= 2);
  std::vector<double> first(model.gammas.begin(), model.gammas.begin() + 2);
  std::sort(first.begin(), first.end());
  CHECK(first[0] == doctest::Approx(7.0).epsilon(1e-12));
  CHECK(first[1] == doctest::Approx(31.0).epsilon(1e-12));
  CHECK(r.report.evaluations == 5);
}

TEST_CASE("independent problems run at once and give the same result as one after another") {
  test::TempDir dir;
  const test::TruePoint truth;
  json j = test::synthetic_study(test::write_synthetic_data(dir, truth));
  j["parameters"] = json::array({j["parameters"][0]}); // surface energy only: one problem per MC
  j["fixed"]["sliding_friction"] = truth.sliding_friction;
  j["fixed"]["k1"] = truth.k1;
  j["search"] = {{"global", {{"algorithm", "DIRECT_L"}, {"max_evaluations", 12}}},
                 {"local", {{"algorithm", "SBPLX"}, {"max_evaluations", 10}, {"initial_step", 0.05}}}};
  j["replicates"] = 2;
  const auto study = study_of(j, dir);
  const OverlapCounting one, two;
  const auto serial = calib::calibrate(study, one, {dir.path("serial"), -1, false, 1});
  const auto parallel = calib::calibrate(study, two, {dir.path("parallel"), -1, false, 2});
  REQUIRE(serial.complete);
  REQUIRE(parallel.complete);
  CHECK(one.most.load() == 1);
  CHECK(two.most.load() == 2);
  CHECK(parallel.report.concurrency.problems_at_once == 2);
  CHECK(report::to_json(parallel.report)["moisture"] == report::to_json(serial.report)["moisture"]);
  CHECK(parallel.report.misfit == serial.report.misfit);
  CHECK(parallel.report.evaluations == serial.report.evaluations);

  // In pieces that share one budget between the problems: nothing computed twice, same result.
  long computed = 0;
  int runs = 0;
  calib::CalibrationResult r;
  do {
    r = calib::calibrate(study, two, {dir.path("pieces"), 7, false, 2});
    computed += r.computed;
    if (!r.complete) CHECK(r.computed == 7);
  } while (!r.complete && ++runs < 100);
  REQUIRE(r.complete);
  CHECK(computed == serial.report.evaluations);
  CHECK(report::to_json(r.report)["moisture"] == report::to_json(serial.report)["moisture"]);
}

TEST_CASE(
    "with an MPI pool the workers are the plans' cores, the report names the pool, the result is the same") {
  test::TempDir dir;
  const test::TruePoint truth;
  json j = test::synthetic_study(test::write_synthetic_data(dir, truth));
  j["parameters"] = json::array({j["parameters"][0]}); // surface energy only: one problem per MC
  j["fixed"]["sliding_friction"] = truth.sliding_friction;
  j["fixed"]["k1"] = truth.k1;
  j["threads"] = 4; // a study's DEM threads are the workers' business, not rank 0's plan
  j["search"] = {{"global", {{"algorithm", "DIRECT_L"}, {"max_evaluations", 12}}},
                 {"local", {{"algorithm", "SBPLX"}, {"max_evaluations", 10}, {"initial_step", 0.05}}}};
  const auto study = study_of(j, dir);
  const OverlapCounting alone(true), one_worker(true), three_workers(true);
  const auto serial = calib::calibrate(study, alone, {dir.path("serial"), -1, false, 1});
  // --cores 1 is left to the local runs: with a pool, its workers decide.
  const auto pool1 = calib::calibrate(study, one_worker, {dir.path("pool1"), -1, false, 1, {1, 4}});
  const auto pool3 = calib::calibrate(study, three_workers, {dir.path("pool3"), -1, false, 1, {3, 4}});
  REQUIRE(serial.complete);
  REQUIRE(pool1.complete);
  REQUIRE(pool3.complete);
  CHECK(alone.most.load() == 1);
  CHECK(one_worker.most.load() == 1);
  CHECK(three_workers.most.load() == 2); // two problems: no more at once than there are
  const json serial_json = report::to_json(serial.report), pool3_json = report::to_json(pool3.report);
  CHECK_FALSE(serial_json["concurrency"].contains("pool"));
  CHECK(pool3_json["concurrency"]["pool"] == json{{"workers", 3}, {"threads_per_worker", 4}});
  CHECK(pool3_json["concurrency"]["problems_at_once"] == 2);
  CHECK(pool3_json["concurrency"]["dem_threads_each"] == 1);
  for (const auto* r : {&pool1, &pool3}) {
    const json pooled = report::to_json(r->report);
    CHECK(pooled["moisture"] == serial_json["moisture"]);
    CHECK(pooled["misfit"] == serial_json["misfit"]);
    CHECK(pooled["evaluations"] == serial_json["evaluations"]);
  }
}

TEST_CASE("a local stage after a global one searches its full budget of new points") {
  // NLopt starts Sbplx at the global stage's best point, which is read back, not counted.
  test::TempDir dir;
  const test::TruePoint truth;
  json j = test::synthetic_study(test::write_synthetic_data(dir, truth));
  j["parameters"] = json::array({j["parameters"][0]});
  j["fixed"]["sliding_friction"] = truth.sliding_friction;
  j["fixed"]["k1"] = truth.k1;
  j["search"] = {{"global", {{"algorithm", "DIRECT_L"}, {"max_evaluations", 8}}},
                 {"local", {{"algorithm", "SBPLX"}, {"max_evaluations", 6}, {"initial_step", 0.05}}}};
  const calib::StandinModel model;
  const auto r = calib::calibrate(study_of(j, dir), model, {dir.path("runs"), -1, false, 1});
  REQUIRE(r.complete);
  const json written = report::to_json(r.report); // held: a range over a temporary's part dangles
  for (const auto& problem : written["problems"]) {
    const auto& stages = problem["stages"];
    REQUIRE(stages.size() == 2);
    CHECK(stages[0]["evaluations"] == 8);
    CHECK(stages[1]["evaluations"] == 7); // the start point again, then 6 new ones
  }
  // Without a global stage the start point is new and counts.
  j["search"]["global"] = {{"algorithm", "none"}, {"max_evaluations", 0}};
  const auto alone = calib::calibrate(study_of(j, dir), model, {dir.path("alone"), -1, false, 1});
  const json written_alone = report::to_json(alone.report);
  for (const auto& problem : written_alone["problems"]) CHECK(problem["stages"][0]["evaluations"] == 6);
}

TEST_CASE("plan_concurrency: workers and DEM threads for the cores") {
  using calib::plan_concurrency;
  CHECK(plan_concurrency(4, 2, 0).workers == 2); // 0 threads per evaluation: one core each
  CHECK(plan_concurrency(4, 2, 0).dem_threads == 1);
  CHECK(plan_concurrency(1, 2, 0).workers == 1); // one problem: all cores to its DEM
  CHECK(plan_concurrency(1, 2, 0).dem_threads == 2);
  CHECK(plan_concurrency(4, 16, 0).workers == 4);
  CHECK(plan_concurrency(4, 16, 0).dem_threads == 4);
  CHECK(plan_concurrency(5, 16, 2).workers == 5); // the study's threads per evaluation kept
  CHECK(plan_concurrency(5, 16, 2).dem_threads == 2);
  CHECK(plan_concurrency(5, 2, 4).workers == 1);
}

TEST_CASE("core slots: no more evaluations compute than there are cores") {
  calib::CoreSlots cores(2);
  std::atomic<int> computing{0}, most{0};
  std::vector<std::thread> searches;
  for (int i = 0; i < 6; ++i)
    searches.emplace_back([&] {
      const calib::CoreSlots::Held core(cores);
      const int now = ++computing;
      int seen = most.load();
      while (now > seen && !most.compare_exchange_weak(seen, now)) {
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      --computing;
    });
  for (auto& t : searches) t.join();
  CHECK(most.load() == 2);
}

TEST_CASE("core slots: a search that gives its core back early lets a third compute") {
  // One core. The first search holds it, then waits for the second search's result: only if it
  // releases the core can the second compute (otherwise this test never ends); a core released
  // is acquired again before computing, and a Held made without one holds none.
  calib::CoreSlots cores(1);
  std::atomic<bool> first_holds{false}, second_done{false};
  std::thread first([&] {
    calib::CoreSlots::Held core(cores);
    first_holds = true;
    core.release();
    while (!second_done) std::this_thread::yield();
    core.acquire();
    CHECK(core.held());
  });
  while (!first_holds) std::this_thread::yield();
  std::thread second([&] {
    const calib::CoreSlots::Held core(cores);
    second_done = true;
  });
  second.join();
  first.join();
  const calib::CoreSlots::Held none(cores, false);
  CHECK_FALSE(none.held());
  const calib::CoreSlots::Held one(cores); // every core was given back
  CHECK(one.held());
}

TEST_CASE(
    "core slots: a computing evaluation borrows the idle cores and gives them back when one is wanted") {
  calib::CoreSlots cores(3);
  calib::CoreSlots::Held first(cores);
  CHECK(first.rebalance() == 3); // nobody else: all three cores
  CHECK(first.borrowed() == 2);
  std::atomic<bool> second_holds{false};
  std::thread second([&] {
    const calib::CoreSlots::Held core(cores); // waits: every core is taken
    second_holds = true;
    while (second_holds) std::this_thread::yield();
  });
  // The first gives its borrowed cores back at its next rebalance once the second waits (the
  // test would hang otherwise), then borrows only the one left over.
  while (!second_holds) {
    first.rebalance();
    std::this_thread::yield();
  }
  CHECK(first.rebalance() == 2);
  second_holds = false;
  second.join();
  first.release(); // the borrowed core goes back with the held one
  CHECK(first.borrowed() == 0);
  const calib::CoreSlots::Held a(cores), b(cores), c(cores); // all three are free again
  CHECK(c.held());
  calib::CoreSlots::Held none(cores, false);
  CHECK(none.rebalance() == 1); // holding no core, it borrows none
}

TEST_CASE("resume: an interrupted calibration continues from the history to the same result") {
  test::TempDir dir;
  json j = test::synthetic_study(test::write_synthetic_data(dir, test::TruePoint{}));
  j["search"]["global"]["algorithm"] = "CRS2"; // random: the replay must reseed NLopt
  j["search"]["global"]["max_evaluations"] = 120;
  const auto study = study_of(j, dir);
  const calib::StandinModel model;
  const auto whole = calib::calibrate(study, model, {dir.path("whole"), -1, false});
  REQUIRE(whole.complete);
  const long n = whole.report.evaluations;

  // The same study in pieces of at most 37 new evaluations (one piece ends inside the global
  // stage, others inside the local one).
  long computed = 0, runs = 0;
  calib::CalibrationResult r;
  do {
    r = calib::calibrate(study, model, {dir.path("pieces"), 37, false});
    computed += r.computed;
    ++runs;
    if (!r.complete) CHECK(r.computed == 37);
  } while (!r.complete && runs < 100);
  REQUIRE(r.complete);
  MESSAGE("whole: " << n << " evaluations; in " << runs << " runs of at most 37");
  CHECK(runs > 2);
  CHECK(computed == n); // nothing computed twice
  CHECK(r.replayed == n - r.computed);
  CHECK(r.report.evaluations == n);
  CHECK(r.report.misfit == whole.report.misfit);
  CHECK(r.report.moisture[0].parameters == whole.report.moisture[0].parameters);
  CHECK(r.report.moisture[1].parameters == whole.report.moisture[1].parameters);

  // A finished calibration rerun computes nothing.
  const auto again = calib::calibrate(study, model, {dir.path("pieces"), -1, false});
  CHECK(again.computed == 0);
  CHECK(again.report.misfit == whole.report.misfit);

  // A history written by another study is refused, not silently mixed in.
  json other = j;
  other["parameters"][0]["start"] = 5;
  const auto other_study = study_of(other, dir);
  CHECK_THROWS_AS(calib::calibrate(other_study, model, {dir.path("pieces"), -1, false}), dem::InputError);
}

TEST_CASE("failed evaluations are recorded with their error and penalised and the calibration goes on") {
  test::TempDir dir;
  const test::TruePoint truth;
  const auto study = study_of(test::synthetic_study(test::write_synthetic_data(dir, truth)), dir);
  const FlakyModel model(30); // the upper part of the surface-energy box always fails
  const auto r = calib::calibrate(study, model, {dir.path("runs"), -1, false});
  REQUIRE(r.complete);
  const long failed = r.report.problems[0].failed;
  CHECK(failed > 0);
  CHECK(r.report.problems[0].failures[0].error.find("simulated blow-up") != std::string::npos);
  CHECK(fitted(r.report, 1, "surface_energy_J_m2") == doctest::Approx(truth.gamma_1).epsilon(0.05));
  // The history holds the failures with the penalty and the message.
  calib::History h(dir.path("runs/history.h5"), "");
  const auto recs = h.records("joint");
  long in_history = 0, expected_calls = 0;
  for (const auto& e : recs) {
    // Both moisture contents run (at once) even when one fails.
    expected_calls += 2;
    if (!e.ok) {
      ++in_history;
      CHECK(e.misfit == study.failure_penalty);
      CHECK(e.error.find("simulated blow-up") != std::string::npos);
    }
  }
  CHECK(in_history == failed);
  CHECK(expected_calls == model.calls.load()); // every evaluation ran once: none repeated
}

TEST_CASE("replicates with other seeds estimate the noise of the fitted point") {
  test::TempDir dir;
  json j = test::synthetic_study(test::write_synthetic_data(dir, test::TruePoint{}));
  j["standin"] = {{"noise_relative", 0.02}};
  j["replicates"] = 4;
  j["search"]["global"]["max_evaluations"] = 60;
  j["search"]["local"]["max_evaluations"] = 60;
  const auto study = study_of(j, dir);
  const auto r = calib::calibrate(study, calib::StandinModel(0.02), {dir.path("runs"), -1, false});
  REQUIRE(r.complete);
  const json rep = report::to_json(r.report)["moisture"][0]["replicates"];
  CHECK(rep["seeds"] == json::array({1, 2, 3, 4}));
  CHECK(rep["misfit_sd"].get<double>() > 0);
  CHECK(rep["sigma_u_sd_kPa"][0].get<double>() > 0);
  // Common random numbers: the same point and seed give the same misfit again.
  const auto again = calib::calibrate(study, calib::StandinModel(0.02), {dir.path("runs2"), -1, false});
  CHECK(again.report.misfit == r.report.misfit);
}

TEST_CASE("history: an evaluation cut off half-written is dropped when the history is reopened") {
  test::TempDir dir;
  const std::string path = dir.path("h/history.h5");
  const calib::ProblemShape shape{2, {3}};
  calib::EvaluationRecord e;
  e.x = {0.25, 0.75};
  e.seed = 7;
  e.misfit = 1.5;
  e.terms = {1, 0.5, 0};
  calib::MoistureRecord m;
  m.outputs.sigma_u = {1, 2, 3};
  m.outputs.bulk_density = {4, 5, 6};
  m.outputs.k0 = 0.4;
  e.moisture = {m};
  {
    calib::History h(path, "{}");
    h.append("p", shape, e);
    e.ok = false;
    e.error = "boom";
    h.append("p", shape, e);
  }
  {
    // A kill between the rows and the commit: an extra row in some datasets only.
    auto f = dem::io::Hdf5File::open(path, true);
    f.dataset("problems/p/misfit").append<double>(std::vector<double>{9.0});
    f.dataset("problems/p/x").append<double>(std::vector<double>{0.1, 0.2});
    f.close();
  }
  calib::History h(path, "{}");
  auto recs = h.records("p");
  REQUIRE(recs.size() == 2);
  CHECK(recs[0].ok);
  CHECK(recs[0].x == std::vector<double>{0.25, 0.75});
  CHECK(recs[0].moisture[0].outputs.sigma_u == std::vector<double>{1, 2, 3});
  CHECK(*recs[0].moisture[0].outputs.k0 == 0.4);
  CHECK_FALSE(recs[1].ok);
  CHECK(recs[1].error == "boom");
  CHECK(recs[1].moisture[0].outputs.sigma_u.empty());
  e.ok = true;
  e.misfit = 2.5;
  h.append("p", shape, e);
  recs = calib::History(path, "{}").records("p");
  REQUIRE(recs.size() == 3);
  CHECK(recs[2].misfit == 2.5);
}

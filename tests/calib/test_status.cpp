// Where a calibration stands (calibration/calib/status.hpp): read while it is cut off half-way,
// the counts match what was computed, the file is left as it was, the best point is the one
// the finished calibration reports; unfinished EPT folders are listed with their progress.
#include "calibration/calib/calibrate.hpp"
#include "calibration/calib/history.hpp"
#include "calibration/calib/status.hpp"
#include "tests/calib/calib_fixtures.hpp"

#include <doctest/doctest.h>

#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sys/file.h>
#include <unistd.h>

using namespace calidem;
using nlohmann::json;

namespace {

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

} // namespace

TEST_CASE("status: counts by stage part-way, the file untouched, and the best point the report fits") {
  test::TempDir dir;
  json j = test::synthetic_study(test::write_synthetic_data(dir, test::TruePoint{}));
  j["search"]["global"]["max_evaluations"] = 30;
  j["search"]["local"]["max_evaluations"] = 20;
  j["replicates"] = 2;
  const calib::Study study = calib::load_study(dir.write("study.json", j.dump(2)));
  const calib::StandinModel model;

  const auto none = calib::calibration_status(study, dir.path("runs"));
  CHECK_FALSE(none["history_exists"].get<bool>());
  CHECK(none["evaluations"]["recorded"] == 0);
  CHECK(none["evaluations"]["planned_at_most"] == 30 + 21 + 1);

  // Cut off after 37 evaluations: the global stage full, the local one begun.
  REQUIRE_FALSE(calib::calibrate(study, model, {dir.path("runs"), 37, false}).complete);
  const std::string history = dir.path("runs/history.h5");
  const std::string before = bytes_of(history);
  const auto part = calib::calibration_status(study, dir.path("runs"));
  CHECK(bytes_of(history) == before);
  REQUIRE(part["problems"].size() == 1);
  const json& p = part["problems"][0];
  CHECK(p["name"] == "joint");
  CHECK(p["evaluations"] == 37);
  CHECK(p["global"]["recorded"] == 30);
  CHECK(p["local"]["recorded"] == 7);
  CHECK(p["replicate"]["recorded"] == 0);
  CHECK(p["last_stage"] == "local");
  CHECK(part["evaluations"]["recorded"] == 37);
  CHECK(part["evaluations"]["left_at_most"] == 52 - 37);
  CHECK_FALSE(part.contains("runs")); // the stand-in keeps no run folders
  const std::string text = calib::format_status(part);
  CHECK(text.find("joint") != std::string::npos);
  CHECK(text.find("30/30") != std::string::npos);

  // Finished: the best search point is the report's fitted one; the replicate is counted apart.
  const auto done = calib::calibrate(study, model, {dir.path("runs"), -1, false});
  REQUIRE(done.complete);
  const auto end = calib::calibration_status(study, dir.path("runs"));
  const json& q = end["problems"][0];
  CHECK(q["replicate"]["recorded"] == 1);
  CHECK(q["evaluations"] == done.report.evaluations);
  CHECK(q["best"]["misfit"].get<double>() == done.report.misfit);
}

TEST_CASE("status: without a global stage the local start is counted, so a finished search has none left") {
  test::TempDir dir;
  json j = test::synthetic_study(test::write_synthetic_data(dir, test::TruePoint{}));
  j["search"]["global"] = {{"algorithm", "none"}, {"max_evaluations", 0}};
  j["search"]["local"]["max_evaluations"] = 6; // well short of convergence: MAXEVAL ends it
  j["replicates"] = 2;
  const calib::Study study = calib::load_study(dir.write("study.json", j.dump(2)));
  const calib::StandinModel model;
  CHECK(calib::calibration_status(study, dir.path("runs"))["evaluations"]["planned_at_most"] == 6 + 1);

  const auto done = calib::calibrate(study, model, {dir.path("runs"), -1, false});
  REQUIRE(done.complete);
  REQUIRE(done.report.problems[0].stages[0].result == "MAXEVAL_REACHED");
  const auto end = calib::calibration_status(study, dir.path("runs"));
  const json& q = end["problems"][0];
  CHECK(q["local"]["recorded"] == 6);
  CHECK(q["local"]["at_most"] == 6);
  CHECK(end["evaluations"]["left_at_most"] == 0);
}

TEST_CASE("status: a lab study's unfinished and failed EPT runs with their levels and latest checkpoint") {
  namespace fs = std::filesystem;
  test::TempDir dir;
  calib::Study study = calib::load_study(
      dir.write("study.json", test::synthetic_study(test::write_synthetic_data(dir, {})).dump(2)));
  study.model = "lab"; // only the folders are read: none of them is run
  fs::create_directories(dir.path("runs/evaluations/eval_b/checkpoints"));
  dir.write("runs/evaluations/eval_b/config.json",
            R"({"spec": {"name": "joint_e4_mc_2", "sigma_1_kPa": [20, 40, 60]}})");
  dir.write("runs/evaluations/eval_b/level_0.json", "{}");
  dir.write("runs/evaluations/eval_b/checkpoints/sigma_1_0.h5", "");
  fs::create_directories(dir.path("runs/evaluations/eval_a"));
  dir.write("runs/evaluations/eval_a/summary.json", R"({"cost": {"steps": 1000, "wall_s": 120}})");
  fs::create_directories(dir.path("runs/evaluations/eval_c/checkpoints"));
  dir.write("runs/evaluations/eval_c/config.json",
            R"({"spec": {"name": "joint_e5_mc_2", "sigma_1_kPa": [20, 40]}})");
  dir.write("runs/evaluations/eval_c/level_0.json", "{}");
  dir.write("runs/evaluations/eval_c/failed.json",
            R"({"error": "stage 'consolidation 1' failed", "levels_finished": 1})");
  const auto st = calib::calibration_status(study, dir.path("runs"));
  REQUIRE(st.contains("runs"));
  CHECK(st["runs"]["finished"] == 1);
  CHECK(st["runs"]["mean_wall_s_finished"] == 120.0);
  REQUIRE(st["runs"]["unfinished"].size() == 1);
  const json& r = st["runs"]["unfinished"][0];
  CHECK(r["folder"] == "eval_b");
  CHECK(r["name"] == "joint_e4_mc_2");
  CHECK(r["levels"] == 3);
  CHECK(r["levels_done"] == 1);
  CHECK(r["checkpoint"] == "sigma_1_0.h5");
  CHECK(calib::format_status(st).find("eval_b joint_e4_mc_2: 1 of 3 levels, checkpoint sigma_1_0.h5") !=
        std::string::npos);
  // A failed run is final (not rerun): listed apart from the unfinished ones.
  REQUIRE(st["runs"]["failed"].size() == 1);
  CHECK(st["runs"]["failed"][0]["folder"] == "eval_c");
  CHECK(calib::format_status(st).find(
            "eval_c joint_e5_mc_2: failed after 1 of 2 levels: stage 'consolidation 1' failed") !=
        std::string::npos);
  CHECK(calib::format_status(st).find("1 finished, 1 failed, 1 unfinished") != std::string::npos);
}

TEST_CASE("status: a reader holding the history open does not stop the calibration's next append") {
  test::TempDir dir;
  const std::string path = dir.path("history.h5");
  calib::History history(path, "{}");
  const calib::ProblemShape shape{1, {2}};
  calib::EvaluationRecord r;
  r.x = {0.5};
  r.misfit = 3;
  calib::MoistureRecord m;
  m.outputs.sigma_u = {1e3, 2e3};
  m.outputs.bulk_density = {2000, 2100};
  r.moisture = {m};
  history.append("mc_1", shape, r);
  {
    // What `calidem status`, h5dump or h5py in another process do: HDF5 takes a shared lock on
    // the file while it reads (flock, as here), and h5py may keep it for a long time.
    const int fd = ::open(path.c_str(), O_RDONLY);
    REQUIRE(fd >= 0);
    REQUIRE(::flock(fd, LOCK_SH | LOCK_NB) == 0);
    r.misfit = 2;
    CHECK_NOTHROW(history.append("mc_1", shape, r));
    CHECK(calib::read_history(path).at("mc_1").size() == 2); // and a reader meanwhile
    ::close(fd);
  }
  CHECK(calib::read_history(path).at("mc_1").size() == 2);
}

TEST_CASE("status: a sensitivity study needs as many design points as its designs evaluate") {
  test::TempDir dir;
  // The shipped study on the stand-in (seconds): the count status gives is what the run does.
  auto j = nlohmann::json::parse(test::read_text(test::source_path("studies/sensitivity.json")));
  j["model"] = "standin";
  const auto s = calib::parse_sensitivity_study(j, dir.write("sens.json", j.dump()));
  const calib::StandinModel model;
  const auto report = calib::run_sensitivity(s, model, 1);
  const auto st = calib::sensitivity_status(s, dir.path("runs"));
  CHECK(st["design_points"]["morris"] == report["morris"]["evaluations"]);
  CHECK(st["design_points"]["lhs"] == report["lhs"]["samples"]);
  CHECK_FALSE(st.contains("runs"));
  const std::string m = std::to_string(st["design_points"]["morris"].get<long>()),
                    l = std::to_string(st["design_points"]["lhs"].get<long>());
  CHECK(calib::format_status(st).find("design points (Morris " + m + ", LHS " + l + ")") !=
        std::string::npos);
}

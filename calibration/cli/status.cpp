// calidem status STUDY.json: where a calibration (or a sensitivity study) stands
// (calibration/calib/status.hpp), read without changing its files, so it can be asked while the calibration
// runs.
#include "calibration/calib/status.hpp"
#include "calibration/calib/study.hpp"
#include "calibration/cli/commands.hpp"
#include "calibration/cli/options.hpp"
#include "dem/input_error.hpp"

#include <cstdio>
#include <filesystem>
#include <memory>

namespace calidem::cli {

namespace {

struct StatusOptions {
  std::string study;
  std::string runs; // empty: runs/<study>
  bool json = false;
};

int run_status(const StatusOptions& a) {
  namespace fs = std::filesystem;
  const std::string& file = a.study;
  // A sensitivity study is told by its designs; anything else is read as a calibration study.
  const nlohmann::json j = calib::read_json_file(file);
  nlohmann::json st;
  if (j.is_object() && (j.contains("morris") || j.contains("lhs"))) {
    const auto s = calib::parse_sensitivity_study(j, file);
    st = calib::sensitivity_status(s, a.runs.empty() ? (fs::path("runs") / s.name).string() : a.runs);
  } else {
    const calib::Study study = calib::parse_study(j, file);
    st = calib::calibration_status(study, a.runs.empty() ? (fs::path("runs") / study.name).string() : a.runs);
  }
  if (a.json)
    std::printf("%s\n", st.dump(2).c_str());
  else
    std::printf("%s", calib::format_status(st).c_str());
  return 0;
}

} // namespace

Command add_status(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "status", "where a calibration stands (evaluations per stage, best so far, unfinished "
                "EPT runs) or a sensitivity study (design points, EPT runs); safe while it runs");
  const auto o = std::make_shared<StatusOptions>();
  sub->add_option("STUDY.json", o->study, "the calibration or sensitivity study")
      ->type_name("FILE")
      ->required();
  // A folder not there yet is a study not started ("none yet"); a file there is a mistake.
  sub->add_option("--runs", o->runs, "its run folder")
      ->type_name("DIR")
      ->check(folder_path())
      ->default_str("runs/<study>");
  sub->add_option("--json", o->json, "1: the status as JSON")
      ->type_name("0|1")
      ->check(zero_or_one())
      ->default_str("0");
  return {sub, [o](const Args&) { return run_status(*o); }};
}

} // namespace calidem::cli

// calidem status STUDY.json: where a calibration (or a sensitivity study) stands
// (calibration/calib/status.hpp), read without changing its files, so it can be asked while the calibration
// runs.
#include "calibration/calib/status.hpp"
#include "calibration/calib/study.hpp"
#include "calibration/cli/args.hpp"
#include "calibration/cli/commands.hpp"
#include "dem/input_error.hpp"

#include <cstdio>
#include <filesystem>

namespace calidem::cli {

int status(const Args& args) {
  namespace fs = std::filesystem;
  const auto a = parse_args(args, {"runs", "json"});
  if (a.positional.size() != 1) throw dem::InputError("calidem status", "expects one STUDY.json argument");
  const std::string file = a.positional[0];
  // A sensitivity study is told by its designs; anything else is read as a calibration study.
  const nlohmann::json j = calib::read_json_file(file);
  nlohmann::json st;
  if (j.is_object() && (j.contains("morris") || j.contains("lhs"))) {
    const auto s = calib::parse_sensitivity_study(j, file);
    st = calib::sensitivity_status(s, a.get("runs", (fs::path("runs") / s.name).string()));
  } else {
    const calib::Study study = calib::parse_study(j, file);
    st = calib::calibration_status(study, a.get("runs", (fs::path("runs") / study.name).string()));
  }
  if (a.integer("json", 0, 0, 1) == 1)
    std::printf("%s\n", st.dump(2).c_str());
  else
    std::printf("%s", calib::format_status(st).c_str());
  return 0;
}

} // namespace calidem::cli

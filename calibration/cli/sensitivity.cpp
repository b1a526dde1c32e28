// calidem sensitivity STUDY.json: Morris elementary effects and Latin hypercube / Spearman rank
// correlations of model outputs to contact parameters (calibration/calib/sensitivity_study.hpp);
// writes reports/<study>/sensitivity.json.
#include "calibration/calib/lab_test_model.hpp"
#include "calibration/calib/runs_lock.hpp"
#include "calibration/calib/sensitivity_study.hpp"
#include "calibration/calib/standin_model.hpp"
#include "calibration/cli/commands.hpp"
#include "calibration/cli/options.hpp"
#include "calibration/lab/ept.hpp"

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

namespace calidem::cli {

namespace {

struct SensitivityOptions {
  std::string study;
  std::string runs;             // empty: runs/<study>
  std::string reports;          // empty: reports/<study>
  int cores = 0;                // 0: all
  std::optional<bool> progress; // not given: on for the lab model
};

int run_sensitivity(const SensitivityOptions& a, const Args& args) {
  namespace fs = std::filesystem;
  const std::string& file = a.study;
  const auto s = calib::parse_sensitivity_study(calib::read_json_file(file), file);
  // Lab runs last minutes each: by default a line per design point and per finished EPT level.
  const bool progress = a.progress.value_or(s.model == "lab");
  std::unique_ptr<calib::Model> model;
  const std::string runs = a.runs.empty() ? (fs::path("runs") / s.name).string() : a.runs;
  std::optional<calib::RunsLock> writer; // the stand-in writes no run folder
  if (s.model == "standin") {
    model = std::make_unique<calib::StandinModel>(s.standin_noise);
  } else {
    writer.emplace(runs, command_line("sensitivity", args));
    model = std::make_unique<calib::LabTestModel>(
        s.fidelity, s.test_spec, s.threads, (fs::path(runs) / "evaluations").string(), file + ".test_spec",
        progress ? calib::RunProgress::levels : calib::RunProgress::quiet, calib::store_in(runs));
  }
  auto r = calib::run_sensitivity(s, *model, a.cores, progress);
  r["command"] = command_line("sensitivity", args);
  const std::string out = a.reports.empty() ? (fs::path("reports") / s.name).string() : a.reports;
  fs::create_directories(out);
  const std::string f = (fs::path(out) / "sensitivity.json").string();
  lab::output::write_json(f, r);
  std::printf("sensitivity of %zu output(s) to %zu parameter(s) -> %s\n", r["outputs"].size(),
              s.parameters.size(), f.c_str());
  if (r.contains("morris"))
    for (const auto& [out_name, per] : r["morris"]["effects"].items()) {
      std::printf("  %s: mu*", out_name.c_str());
      for (const auto& [p, e] : per.items()) std::printf("  %s %.3g", p.c_str(), e["mu_star"].get<double>());
      std::printf("\n");
    }
  return plot_if_available(f, "sensitivity");
}

} // namespace

Command add_sensitivity(CLI::App& app) {
  auto* sub = app.add_subcommand("sensitivity", "Morris and LHS/Spearman sensitivity of model outputs to "
                                                "contact parameters");
  const auto o = std::make_shared<SensitivityOptions>();
  sub->add_option("STUDY.json", o->study, "the sensitivity study")->type_name("FILE")->required();
  sub->add_option("--runs", o->runs, "run folder of the design points' EPT runs (DIR/evaluations)")
      ->type_name("DIR")
      ->check(folder_path())
      ->default_str("runs/<study>");
  sub->add_option("--reports", o->reports, "folder of sensitivity.json and its figures")
      ->type_name("DIR")
      ->check(folder_path())
      ->default_str("reports/<study>");
  sub->add_option("--cores", o->cores, "cores for the design points run at once")
      ->type_name("N")
      ->transform(integer_in(0, 4096))
      ->default_str("0 (all)");
  sub->add_option_function<bool>(
         "--progress", [o](const bool& on) { o->progress = on; }, "1: a line per design point and EPT level")
      ->type_name("0|1")
      ->check(zero_or_one())
      ->default_str("1 for the lab model, 0 for the stand-in");
  return {sub, [o](const Args& typed) { return run_sensitivity(*o, typed); }};
}

} // namespace calidem::cli

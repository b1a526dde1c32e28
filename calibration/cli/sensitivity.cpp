// calidem sensitivity STUDY.json: Morris elementary effects and Latin hypercube / Spearman rank
// correlations of model outputs to contact parameters (calibration/calib/sensitivity_study.hpp);
// writes reports/<study>/sensitivity.json. Under `mpirun -np N` (N > 1) ranks 1 .. N-1 compute the
// design points (cli/evaluation_pool.hpp).
#include "calibration/calib/lab_test_model.hpp"
#include "calibration/calib/runs_lock.hpp"
#include "calibration/calib/sensitivity_study.hpp"
#include "calibration/calib/standin_model.hpp"
#include "calibration/cli/commands.hpp"
#include "calibration/cli/evaluation_pool.hpp"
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
  std::optional<int> threads_per_worker;
};

std::string runs_folder(const SensitivityOptions& a, const calib::SensitivityStudy& s) {
  return a.runs.empty() ? (std::filesystem::path("runs") / s.name).string() : a.runs;
}

/// The study's model; the lab model's runs in `runs`/evaluations.
std::unique_ptr<calib::Model> study_model(const calib::SensitivityStudy& s, const std::string& runs,
                                          bool progress) {
  if (s.model == "standin") return std::make_unique<calib::StandinModel>(s.standin_noise, s.standin_delay_s);
  return std::make_unique<calib::LabTestModel>(
      s.fidelity, s.test_spec, s.threads, (std::filesystem::path(runs) / "evaluations").string(),
      s.file + ".test_spec", progress ? calib::RunProgress::levels : calib::RunProgress::quiet,
      calib::store_in(runs));
}

int sensitivity_with(const SensitivityOptions& a, const Args& args, const ModelSource& source) {
  namespace fs = std::filesystem;
  const std::string& file = a.study;
  const auto s = calib::parse_sensitivity_study(calib::read_json_file(file), file);
  // Lab runs last minutes each: by default a line per design point and per finished EPT level.
  const bool progress = a.progress.value_or(s.model == "lab");
  const std::string runs = runs_folder(a, s);
  std::optional<calib::RunsLock> writer; // the stand-in writes no run folder
  if (s.model != "standin") writer.emplace(runs, command_line("sensitivity", args));
  const auto model = source.model(study_model(s, runs, progress));
  const calib::PoolShape pool = source.shape(threads_per_worker(a.threads_per_worker, s.threads));
  if (pool.workers > 0)
    std::printf("sensitivity %s: pool of %d worker(s) x %d thread(s)\n", s.name.c_str(), pool.workers,
                pool.threads_per_worker);
  auto r = calib::run_sensitivity(s, *model, a.cores, progress, pool);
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

int run_sensitivity(const SensitivityOptions& a, const Args& args) {
  return run_with_pool(
      a.threads_per_worker,
      [&] {
        auto s = calib::parse_sensitivity_study(calib::read_json_file(a.study), a.study);
        WorkerSetup w;
        w.threads = threads_per_worker(a.threads_per_worker, s.threads);
        s.threads = w.threads; // not in a run folder's name: results do not depend on it
        w.model = study_model(s, runs_folder(a, s), a.progress.value_or(s.model == "lab"));
        return w;
      },
      [&](const ModelSource& source) { return sensitivity_with(a, args, source); });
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
  add_pool_options(*sub, o->threads_per_worker);
  return {sub, [o](const Args& typed) { return run_sensitivity(*o, typed); }};
}

} // namespace calidem::cli

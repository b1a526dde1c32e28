// calidem calibrate STUDY.json: fits the study's free contact parameters to its lab data
// (calibration/calib/calibrate.hpp), recording every evaluation in runs/<study>/history.h5 and
// writing reports/<study>/report.json. Interrupted (or stopped by --max-evaluations), the same
// command resumes from the history. Under `mpirun -np N` (N > 1) rank 0 runs the calibration and
// ranks 1 .. N-1 compute its evaluations (cli/evaluation_pool.hpp).
#include "calibration/calib/calibrate.hpp"
#include "calibration/calib/problems.hpp"
#include "calibration/calib/status.hpp"
#include "calibration/cli/commands.hpp"
#include "calibration/cli/evaluation_pool.hpp"
#include "calibration/cli/options.hpp"
#include "calibration/lab/ept.hpp"
#include "calibration/report/posterior_samples.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

namespace calidem::cli {

namespace {

struct CalibrateOptions {
  std::string study;
  std::string runs;             // empty: runs/<study>
  std::string reports;          // empty: reports/<study>
  long max_evaluations = -1;    // -1: no limit
  std::optional<bool> progress; // not given: on for the lab model
  int cores = 0;                // 0: all
  std::optional<int> threads_per_worker;
};

std::string runs_folder(const CalibrateOptions& a, const calib::Study& study) {
  return a.runs.empty() ? (std::filesystem::path("runs") / study.name).string() : a.runs;
}

calib::RunProgress run_progress(const CalibrateOptions& a, const calib::Study& study) {
  return a.progress.value_or(study.model == "lab") ? calib::RunProgress::levels : calib::RunProgress::quiet;
}

int calibrate_with(const CalibrateOptions& a, const Args& args, const ModelSource& source) {
  namespace fs = std::filesystem;
  const calib::Study study = calib::load_study(a.study);
  calib::CalibrationOptions o;
  o.runs_dir = runs_folder(a, study);
  o.max_new_evaluations = a.max_evaluations;
  o.progress = a.progress.value_or(study.model == "lab");
  o.cores = a.cores;
  o.pool = source.shape(threads_per_worker(a.threads_per_worker, study.threads));
  const std::string out = a.reports.empty() ? (fs::path("reports") / study.name).string() : a.reports;
  const auto model = source.model(calib::make_model(study, o.runs_dir, run_progress(a, study)));
  // A per-moisture parameter is one coordinate per moisture content: say the search's dimension too.
  std::size_t dimension = 0;
  for (const auto& p : calib::make_problems(study)) dimension = std::max(dimension, p.coordinates.size());
  const std::string search = study.joint()
                                 ? "one joint " + std::to_string(dimension) + "-D search"
                                 : "one " + std::to_string(dimension) + "-D search per moisture content";
  const std::string pool = o.pool.workers > 0
                               ? "; pool of " + std::to_string(o.pool.workers) + " worker(s) x " +
                                     std::to_string(o.pool.threads_per_worker) + " thread(s)"
                               : "";
  std::printf("calibration %s: model %s, %zu moisture content(s), %zu free parameter(s) (%s); history %s%s\n",
              study.name.c_str(), model->name().c_str(), study.moisture.size(), study.free.size(),
              search.c_str(), (fs::path(o.runs_dir) / "history.h5").string().c_str(), pool.c_str());
  // A restart: say where it stands. A damaged history is not read here: calibrate moves it
  // aside and says so.
  const auto status = [&]() -> std::optional<nlohmann::json> {
    if (!fs::exists(fs::path(o.runs_dir) / "history.h5")) return std::nullopt;
    try {
      return calib::calibration_status(study, o.runs_dir);
    } catch (const calib::HistoryDamaged&) {
      return std::nullopt;
    }
  }();
  if (status) {
    const auto& st = *status;
    std::printf("  resuming: %ld evaluations recorded, at most %ld left",
                st["evaluations"]["recorded"].get<long>(), st["evaluations"]["left_at_most"].get<long>());
    if (st.contains("runs"))
      std::printf("; %ld EPT runs finished, %zu cut off%s", st["runs"]["finished"].get<long>(),
                  st["runs"]["unfinished"].size(),
                  st["runs"]["unfinished"].empty()
                      ? ""
                      : " (their evaluation is computed first, each run from its checkpoint if it has one)");
    std::printf(" (calidem status %s%s%s for more)\n", a.study.c_str(), a.runs.empty() ? "" : " --runs ",
                a.runs.empty() ? "" : o.runs_dir.c_str());
  }
  auto r = calib::calibrate(study, *model, o);
  if (!r.complete) {
    std::printf("stopped after %ld new evaluation(s) (%ld replayed from the history); run the same command "
                "again to continue\n",
                r.computed, r.replayed);
    return 3;
  }
  r.report.command = command_line("calibrate", args);
  fs::create_directories(out);
  const std::string file = (fs::path(out) / "report.json").string();
  // The posterior's samples first, so that a report.json that names them finds them; a report
  // without a posterior leaves no samples file of an earlier run beside it.
  std::vector<report::ProblemSamples> samples;
  for (const auto& p : r.report.problems)
    if (p.posterior_samples) samples.push_back(*p.posterior_samples);
  const fs::path samples_file = fs::path(out) / report::posterior_samples_file_name;
  if (samples.empty())
    fs::remove(samples_file);
  else
    report::write_posterior_samples(samples_file.string(), study.name, samples);
  lab::output::write_json(file, report::to_json(r.report));
  std::printf("%ld evaluation(s): %ld computed, %ld replayed from the history; misfit %.6g -> %s\n",
              r.evaluations, r.computed, r.replayed, r.misfit, file.c_str());
  if (study.model == "lab")
    std::printf("  EPT runs: %ld distinct of this study's evaluations, %ld more reused from the warm start\n",
                r.report.ept_runs_computed, r.report.ept_runs_reused);
  for (const auto& m : r.moisture) {
    const auto& p = m.parameters;
    std::printf("  MC %g %%: surface energy %.4g J/m^2, k1 %.4g, k2 %.4g, mu_s %.4g, mu_r %.4g; misfit %.4g "
                "(flow function %.4g, bulk density %.4g, K0 %.4g), flow function R^2 %.3f\n",
                m.mc_percent, p.surface_energy, p.k1, p.k2, p.sliding_friction, p.rolling_friction,
                m.terms.total(), m.terms.flow_function, m.terms.bulk_density, m.terms.k0, m.flow_function_r2);
  }
  return plot_if_available(file, "calibrate");
}

int run_calibrate(const CalibrateOptions& a, const Args& args) {
  return run_with_pool(
      a.threads_per_worker,
      [&] {
        calib::Study study = calib::load_study(a.study);
        WorkerSetup w;
        w.threads = threads_per_worker(a.threads_per_worker, study.threads);
        study.threads = w.threads; // not in a run folder's name: results do not depend on it
        w.model = calib::make_model(study, runs_folder(a, study), run_progress(a, study));
        return w;
      },
      [&](const ModelSource& source) { return calibrate_with(a, args, source); });
}

} // namespace

Command add_calibrate(CLI::App& app) {
  auto* sub = app.add_subcommand("calibrate",
                                 "fit contact parameters to lab data (resumable; exit 3 when stopped early)");
  const auto o = std::make_shared<CalibrateOptions>();
  sub->add_option("STUDY.json", o->study, "the calibration study")->type_name("FILE")->required();
  sub->add_option("--runs", o->runs, "run folder: history.h5 and the evaluations' EPT runs")
      ->type_name("DIR")
      ->check(folder_path())
      ->default_str("runs/<study>");
  sub->add_option("--reports", o->reports, "folder of report.json and its figures")
      ->type_name("DIR")
      ->check(folder_path())
      ->default_str("reports/<study>");
  sub->add_option("--max-evaluations", o->max_evaluations,
                  "stop after this many new evaluations (exit 3); the same command resumes")
      ->type_name("N")
      ->transform(integer_in(0, 1000000000))
      ->default_str("no limit");
  sub->add_option_function<bool>(
         "--progress", [o](const bool& on) { o->progress = on; }, "1: a line per evaluation and EPT level")
      ->type_name("0|1")
      ->check(zero_or_one())
      ->default_str("1 for the lab model, 0 for the stand-in");
  sub->add_option("--cores", o->cores, "cores for the problems and EPT runs run at once")
      ->type_name("N")
      ->transform(integer_in(0, 4096))
      ->default_str("0 (all)");
  add_pool_options(*sub, o->threads_per_worker);
  return {sub, [o](const Args& typed) { return run_calibrate(*o, typed); }};
}

} // namespace calidem::cli

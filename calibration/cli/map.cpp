// calidem map REPORT.json: surface energy against moisture content from a calibration report
// (calibration/calib/map_fit.hpp); calidem predict --map FILE --mc M: the surface energy at M and,
// with --simulate 1, the flow function the calibrated model predicts there (calib/predict.hpp),
// with their uncertainty where the calibration kept posterior samples (calib/predict_interval.hpp),
// under `mpirun -np N` computed by rank 1 (cli/evaluation_pool.hpp).
#include "calibration/calib/calibrate.hpp"
#include "calibration/calib/map_fit.hpp"
#include "calibration/calib/predict.hpp"
#include "calibration/calib/predict_interval.hpp"
#include "calibration/calib/study.hpp"
#include "calibration/cli/commands.hpp"
#include "calibration/cli/evaluation_pool.hpp"
#include "calibration/cli/options.hpp"
#include "calibration/lab/ept.hpp"
#include "calibration/lab/provenance.hpp"
#include "calibration/report/posterior_samples.hpp"

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

namespace calidem::cli {

namespace {

struct MapOptions {
  std::string report;
  std::string output; // empty: map.json beside the report
};

int run_map(const MapOptions& a, const Args& args) {
  namespace fs = std::filesystem;
  const std::string& file = a.report;
  const auto report = calib::read_json_file(file);
  const auto m = calib::fit_surface_energy_map(calib::map_points_from_report(report, file));
  nlohmann::json j = m.to_json();
  j["report"] = file;
  j["command"] = command_line("map", args);
  j["provenance"] = lab::provenance();
  const std::string out = a.output.empty() ? (fs::path(file).parent_path() / "map.json").string() : a.output;
  lab::output::write_json(out, j);
  std::printf("surface energy map from %zu moisture contents, supported on [%g, %g] %% -> %s\n",
              m.points.size(), m.mc_min, m.mc_max, out.c_str());
  std::printf("  linear:     gamma = %.4g mc + %.4g J/m^2, R^2 %.4f\n", m.slope, m.intercept, m.linear_r2);
  std::printf("  saturating: gamma = %.4g (1 - exp(-mc / %.4g)) J/m^2, R^2 %.4f%s\n", m.a, m.b,
              m.saturating_r2, m.b_at_bound ? " (b at its search bound: the data do not saturate)" : "");
  return plot_if_available(out, "map");
}

struct PredictOptions {
  std::string map;
  double mc = 0; // percent, dry basis
  std::string form = "saturating";
  bool extrapolate = false;
  bool simulate = false;
  std::string sigma1; // kPa list; empty: those of the nearest calibrated moisture content
  std::string runs;   // empty: runs/<study>
  std::string output; // empty: standard output only
  std::optional<int> threads_per_worker;
};

/// The calibration report a map came from: `file` itself, or the one a map.json names.
std::string report_of(const nlohmann::json& source, const std::string& file) {
  if (source.value("format", std::string()) == "calidem-calibration-report") return file;
  if (!source.contains("report") || !source["report"].is_string())
    throw dem::InputError(file + ".report", "missing: --simulate needs the calibration report the map came "
                                            "from (give the report itself as --map)");
  return source["report"].get<std::string>();
}

/// The posterior samples beside the calibration report a map came from, if there are any. A
/// report with a posterior but no samples file (written before calidem kept them) is said.
std::optional<std::vector<report::ProblemSamples>> posterior_samples_of(const nlohmann::json& source,
                                                                        const std::string& file) {
  namespace fs = std::filesystem;
  const bool is_report = source.value("format", std::string()) == "calidem-calibration-report";
  if (!is_report && !(source.contains("report") && source["report"].is_string())) return std::nullopt;
  const std::string report_file = report_of(source, file);
  // A map without its report still gives the surface energy, as before the report kept samples.
  if (!is_report && !fs::exists(report_file)) {
    std::fprintf(stderr,
                 "calidem predict: note: %s names the calibration report %s, which is not there: no "
                 "interval\n",
                 file.c_str(), report_file.c_str());
    return std::nullopt;
  }
  const fs::path samples = fs::path(report_file).parent_path() / report::posterior_samples_file_name;
  if (fs::exists(samples)) return report::read_posterior_samples(samples.string());
  const auto report = is_report ? source : calib::read_json_file(report_file);
  for (const auto& p : report.value("problems", nlohmann::json::array()))
    if (p.contains("posterior")) {
      std::fprintf(stderr,
                   "calidem predict: %s holds a posterior but no %s beside it (a report older than "
                   "the samples file; the same calidem calibrate command replays its history and writes "
                   "it): no interval\n",
                   report_file.c_str(), report::posterior_samples_file_name);
      break;
    }
  return std::nullopt;
}

std::string runs_folder(const PredictOptions& a, const nlohmann::json& report) {
  return a.runs.empty()
             ? (std::filesystem::path("runs") / report.value("study", std::string("study"))).string()
             : a.runs;
}

int predict_with(const PredictOptions& a, const Args& args, const ModelSource& pool) {
  namespace fs = std::filesystem;
  const std::string& file = a.map;
  const auto source = calib::read_json_file(file);
  const auto m = calib::read_map(source, file);
  const std::string& form = a.form;
  const double mc = a.mc;
  const auto p = calib::predict_surface_energy(m, form, mc, a.extrapolate);
  if (p.extrapolated)
    std::fprintf(stderr,
                 "calidem predict: warning: MC %g %% is outside the calibrated range [%g, %g] %%: "
                 "extrapolated\n",
                 mc, m.mc_min, m.mc_max);
  nlohmann::json j = {{"format", "calidem-prediction"},
                      {"format_version", 1},
                      {"mc_percent", mc},
                      {"surface_energy_J_m2", p.surface_energy},
                      {"form", form},
                      {"extrapolated", p.extrapolated},
                      {"supported_mc_percent", {m.mc_min, m.mc_max}}};
  // The uncertainty, where the calibration kept its posterior samples (calib/predict_interval.hpp).
  const auto samples = posterior_samples_of(source, file);
  std::optional<calib::SurfaceEnergyInterval> interval;
  if (samples) {
    const std::string report_file = report_of(source, file);
    interval =
        calib::surface_energy_interval(calib::read_json_file(report_file), *samples, form, mc, report_file);
    j["surface_energy_interval"] = interval->to_json();
  }
  if (a.simulate) {
    const std::string report_file = report_of(source, file);
    const auto report = calib::read_json_file(report_file);
    const std::string runs = runs_folder(a, report);
    std::vector<double> sigma_1; // Pa; the list was checked when parsed
    const auto kpa = a.sigma1.empty() ? std::vector<double>{} : number_list(a.sigma1).value();
    for (const double s : kpa) sigma_1.push_back(s * 1e3);
    std::printf("calidem predict: simulating MC %g %% (surface energy %.4g J/m^2) with the model of %s; run "
                "folder under %s/evaluations\n",
                mc, p.surface_energy, report_file.c_str(), runs.c_str());
    const auto model = pool.model(
        calib::make_model(calib::prediction_study(report, report_file), runs, calib::RunProgress::stages));
    const auto sim =
        calib::simulate_prediction(report, report_file, mc, p.surface_energy, sigma_1, runs, model.get());
    j["simulated"] = sim.to_json();
    if (interval) {
      const calib::Study study = calib::prediction_study(report, report_file);
      // A model that costs nothing runs at posterior draws; the virtual EPT at three quantiles.
      const bool at_draws = study.model == "standin";
      j["simulated_band"] =
          calib::simulate_band(report, report_file, mc, *interval, *samples, at_draws,
                               study.bayes.posterior.predictive_draws, sigma_1, runs, *model)
              .to_json();
    }
    j["report"] = report_file;
    j["model"] = report.value("model", std::string());
    j["fidelity"] = report.value("fidelity", nlohmann::json());
  }
  j["command"] = command_line("predict", args);
  j["provenance"] = lab::provenance();
  if (!a.output.empty()) lab::output::write_json(a.output, j);
  std::printf("%s\n", j.dump(2).c_str());
  return 0;
}

int run_predict(const PredictOptions& a, const Args& args) {
  return run_with_pool(
      a.threads_per_worker,
      [&] {
        // What --simulate evaluates (a worker gets requests only then).
        const auto report = calib::read_json_file(report_of(calib::read_json_file(a.map), a.map));
        calib::Study study = calib::prediction_study(report, a.map);
        WorkerSetup w;
        w.threads = threads_per_worker(a.threads_per_worker, study.threads);
        study.threads = w.threads; // not in a run folder's name: results do not depend on it
        w.model = calib::make_model(study, runs_folder(a, report), calib::RunProgress::stages);
        return w;
      },
      [&](const ModelSource& pool) { return predict_with(a, args, pool); });
}

} // namespace

Command add_map(CLI::App& app) {
  auto* sub = app.add_subcommand("map", "surface energy against moisture content from a calibration report");
  const auto o = std::make_shared<MapOptions>();
  sub->add_option("REPORT.json", o->report, "a calibration report")->type_name("FILE")->required();
  sub->add_option("--output", o->output, "the map file to write")
      ->type_name("FILE")
      ->check(output_file_path())
      ->default_str("map.json beside REPORT.json");
  return {sub, [o](const Args& typed) { return run_map(*o, typed); }};
}

Command add_predict(CLI::App& app) {
  auto* sub =
      app.add_subcommand("predict", "surface energy at a moisture content (with its 95 % interval where the "
                                    "calibration kept posterior samples) and, with --simulate 1, the flow "
                                    "function the calibrated model predicts there (and its band)");
  const auto o = std::make_shared<PredictOptions>();
  sub->add_option("--map", o->map, "a map.json or a calibration report")->type_name("FILE")->required();
  sub->add_option("--mc", o->mc, "the moisture content, dry basis")
      ->type_name("PCT")
      ->check(number_in({0, 100}, "%"))
      ->required();
  sub->add_option("--form", o->form, "the map's form")
      ->type_name("FORM")
      ->check(one_of({"saturating", "linear"}))
      ->capture_default_str();
  sub->add_option("--extrapolate", o->extrapolate, "1: allow a moisture content outside the calibrated range")
      ->type_name("0|1")
      ->check(zero_or_one())
      ->default_str("0");
  sub->add_option("--simulate", o->simulate,
                  "1: also run the EPT with the calibrated model at that surface energy (and, with posterior "
                  "samples, at the interval's: the predictive band)")
      ->type_name("0|1")
      ->check(zero_or_one())
      ->default_str("0");
  sub->add_option("--sigma1", o->sigma1, "consolidation stresses of the simulated flow function")
      ->type_name("KPA,...")
      ->check(number_list_in({0.1, 1e4}, "kPa"))
      ->default_str("the lab stresses of the nearest calibrated moisture content");
  sub->add_option("--runs", o->runs, "run folder of the simulation (under DIR/evaluations)")
      ->type_name("DIR")
      ->check(folder_path())
      ->default_str("runs/<study>");
  sub->add_option("--output", o->output, "also write the prediction (JSON) to this file")
      ->type_name("FILE")
      ->check(output_file_path())
      ->default_str("standard output only");
  add_pool_options(*sub, o->threads_per_worker);
  return {sub, [o](const Args& typed) { return run_predict(*o, typed); }};
}

} // namespace calidem::cli

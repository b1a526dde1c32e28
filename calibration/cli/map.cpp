// calidem map REPORT.json: surface energy against moisture content from a calibration report
// (calibration/calib/map_fit.hpp); calidem predict --map FILE --mc M: the surface energy at M and,
// with --simulate 1, the flow function the calibrated model predicts there (calib/predict.hpp).
#include "calibration/calib/map_fit.hpp"
#include "calibration/calib/predict.hpp"
#include "calibration/calib/study.hpp"
#include "calibration/cli/args.hpp"
#include "calibration/cli/commands.hpp"
#include "calibration/lab/ept.hpp"
#include "calibration/lab/provenance.hpp"

#include <cstdio>
#include <filesystem>

namespace calidem::cli {

int map(const Args& args) {
  namespace fs = std::filesystem;
  const auto a = parse_args(args, {"output"});
  if (a.positional.size() != 1) throw dem::InputError("calidem map", "expects one REPORT.json argument");
  const std::string file = a.positional[0];
  const auto report = calib::read_json_file(file);
  const auto m = calib::fit_surface_energy_map(calib::map_points_from_report(report, file));
  nlohmann::json j = m.to_json();
  j["report"] = file;
  j["command"] = command_line("map", args);
  j["provenance"] = lab::provenance();
  const std::string out = a.get("output", (fs::path(file).parent_path() / "map.json").string());
  lab::output::write_json(out, j);
  std::printf("surface energy map from %zu moisture contents, supported on [%g, %g] %% -> %s\n",
              m.points.size(), m.mc_min, m.mc_max, out.c_str());
  std::printf("  linear:     gamma = %.4g mc + %.4g J/m^2, R^2 %.4f\n", m.slope, m.intercept, m.linear_r2);
  std::printf("  saturating: gamma = %.4g (1 - exp(-mc / %.4g)) J/m^2, R^2 %.4f%s\n", m.a, m.b,
              m.saturating_r2, m.b_at_bound ? " (b at its search bound: the data do not saturate)" : "");
  return plot_if_available(out, "map");
}

int predict(const Args& args) {
  namespace fs = std::filesystem;
  const auto a =
      parse_args(args, {"map", "mc", "form", "extrapolate", "simulate", "sigma1", "runs", "output"});
  if (!a.positional.empty()) throw dem::InputError("calidem predict", "takes no positional arguments");
  if (!a.has("map")) throw dem::InputError("--map", "required: a map.json or a calibration report");
  if (!a.has("mc")) throw dem::InputError("--mc", "required: the moisture content in percent");
  const std::string file = a.get("map", "");
  const auto source = calib::read_json_file(file);
  const auto m = calib::read_map(source, file);
  const std::string form = a.get("form", "saturating");
  const double mc = a.number("mc", 0);
  const auto p = calib::predict_surface_energy(m, form, mc, a.integer("extrapolate", 0, 0, 1) == 1);
  if (p.extrapolated)
    std::fprintf(stderr,
                 "calidem predict: warning: MC %g %% is outside the calibrated range [%g, %g] %%: "
                 "extrapolated\n",
                 mc, m.mc_min, m.mc_max);
  nlohmann::json j = {{"mc_percent", mc},
                      {"surface_energy_J_m2", p.surface_energy},
                      {"form", form},
                      {"extrapolated", p.extrapolated},
                      {"supported_mc_percent", {m.mc_min, m.mc_max}}};
  if (a.integer("simulate", 0, 0, 1) == 1) {
    // The calibration the map came from: the report itself, or the one a map.json names.
    std::string report_file = file;
    if (source.value("format", std::string()) != "calidem-calibration-report") {
      if (!source.contains("report") || !source["report"].is_string())
        throw dem::InputError(file + ".report",
                              "missing: --simulate needs the calibration report the map came "
                              "from (give the report itself as --map)");
      report_file = source["report"].get<std::string>();
    }
    const auto report = calib::read_json_file(report_file);
    const std::string study = report.value("study", std::string("study"));
    const std::string runs = a.get("runs", (fs::path("runs") / study).string());
    std::vector<double> sigma_1;
    for (const double kpa : a.numbers("sigma1", 0.1, 1e4)) sigma_1.push_back(kpa * 1e3);
    std::printf("calidem predict: simulating MC %g %% (surface energy %.4g J/m^2) with the model of %s; run "
                "folder under %s/evaluations\n",
                mc, p.surface_energy, report_file.c_str(), runs.c_str());
    const auto sim = calib::simulate_prediction(report, report_file, mc, p.surface_energy, sigma_1, runs);
    j["simulated"] = sim.to_json();
    j["report"] = report_file;
    j["model"] = report.value("model", std::string());
    j["fidelity"] = report.value("fidelity", nlohmann::json());
  }
  j["command"] = command_line("predict", args);
  j["provenance"] = lab::provenance();
  if (a.has("output")) lab::output::write_json(a.get("output", ""), j);
  std::printf("%s\n", j.dump(2).c_str());
  return 0;
}

} // namespace calidem::cli

// calidem calibrate STUDY.json: fits the study's free contact parameters to its lab data
// (calibration/calib/calibrate.hpp), recording every evaluation in runs/<study>/history.h5 and
// writing reports/<study>/report.json. Interrupted (or stopped by --max-evaluations), the same
// command resumes from the history.
#include "calibration/calib/calibrate.hpp"
#include "calibration/calib/problems.hpp"
#include "calibration/calib/status.hpp"
#include "calibration/cli/args.hpp"
#include "calibration/cli/commands.hpp"
#include "calibration/lab/ept.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>

namespace calidem::cli {

int calibrate(const Args& args) {
  namespace fs = std::filesystem;
  const auto a = parse_args(args, {"runs", "reports", "max-evaluations", "progress", "cores"});
  if (a.positional.size() != 1) throw dem::InputError("calidem calibrate", "expects one STUDY.json argument");
  const calib::Study study = calib::load_study(a.positional[0]);
  calib::CalibrationOptions o;
  o.runs_dir = a.get("runs", (fs::path("runs") / study.name).string());
  o.max_new_evaluations = a.integer("max-evaluations", -1, -1, 1000000000);
  o.progress = a.integer("progress", study.model == "lab" ? 1 : 0, 0, 1) == 1;
  o.cores = static_cast<int>(a.integer("cores", 0, 0, 4096));
  const std::string out = a.get("reports", (fs::path("reports") / study.name).string());
  const auto model = calib::make_model(study, o.runs_dir,
                                       o.progress ? calib::RunProgress::levels : calib::RunProgress::quiet);
  // A per-moisture parameter is one coordinate per moisture content: say the search's dimension too.
  std::size_t dimension = 0;
  for (const auto& p : calib::make_problems(study)) dimension = std::max(dimension, p.coordinates.size());
  const std::string search = study.joint()
                                 ? "one joint " + std::to_string(dimension) + "-D search"
                                 : "one " + std::to_string(dimension) + "-D search per moisture content";
  std::printf("calibration %s: model %s, %zu moisture content(s), %zu free parameter(s) (%s); history %s\n",
              study.name.c_str(), model->name().c_str(), study.moisture.size(), study.free.size(),
              search.c_str(), (fs::path(o.runs_dir) / "history.h5").string().c_str());
  if (fs::exists(fs::path(o.runs_dir) / "history.h5")) { // a restart: say where it stands
    const auto st = calib::calibration_status(study, o.runs_dir);
    std::printf("  resuming: %ld evaluations recorded, at most %ld left",
                st["evaluations"]["recorded"].get<long>(), st["evaluations"]["left_at_most"].get<long>());
    if (st.contains("runs"))
      std::printf("; %ld EPT runs finished, %zu cut off%s", st["runs"]["finished"].get<long>(),
                  st["runs"]["unfinished"].size(),
                  st["runs"]["unfinished"].empty()
                      ? ""
                      : " (their evaluation is computed first, each run from its checkpoint if it has one)");
    std::printf(" (calidem status %s%s%s for more)\n", a.positional[0].c_str(),
                a.has("runs") ? " --runs " : "", a.has("runs") ? o.runs_dir.c_str() : "");
  }
  auto r = calib::calibrate(study, *model, o);
  if (!r.complete) {
    std::printf("stopped after %ld new evaluation(s) (%ld replayed from the history); run the same command "
                "again to continue\n",
                r.computed, r.replayed);
    return 3;
  }
  r.report["command"] = command_line("calibrate", args);
  fs::create_directories(out);
  const std::string file = (fs::path(out) / "report.json").string();
  lab::output::write_json(file, r.report);
  std::printf("%ld evaluation(s): %ld computed, %ld replayed from the history; misfit %.6g -> %s\n",
              r.report["evaluations"].get<long>(), r.computed, r.replayed, r.report["misfit"].get<double>(),
              file.c_str());
  for (const auto& m : r.report["moisture"]) {
    const auto& p = m["parameters"];
    std::printf("  MC %g %%: surface energy %.4g J/m^2, k1 %.4g, k2 %.4g, mu_s %.4g, mu_r %.4g; misfit %.4g "
                "(flow function %.4g, bulk density %.4g, K0 %.4g), flow function R^2 %.3f\n",
                m["mc_percent"].get<double>(), p["surface_energy_J_m2"].get<double>(),
                p["k1_N_m1_5"].get<double>(), p["k2_N_m1_5"].get<double>(),
                p["sliding_friction"].get<double>(), p["rolling_friction"].get<double>(),
                m["misfit"].get<double>(), m["misfit_terms"]["flow_function"].get<double>(),
                m["misfit_terms"]["bulk_density"].get<double>(), m["misfit_terms"]["k0"].get<double>(),
                m["flow_function_r2"].get<double>());
  }
  return plot_if_available(file, "calibrate");
}

} // namespace calidem::cli

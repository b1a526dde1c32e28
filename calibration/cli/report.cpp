// calidem report STUDY.json --runs DIR --output OUT: the report of a lab-test study, from the
// run folders that `calidem ept STUDY.json --output DIR` wrote. Keeps each finished case's
// summary next to the report (its curves in curves.h5), so the report folder holds every number
// it cites, and draws the
// figures and summary.md (calidem plot) when matplotlib is installed.
#include "calibration/cli/commands.hpp"
#include "calibration/cli/options.hpp"
#include "calibration/lab/ept.hpp"
#include "calibration/report/case_files.hpp"
#include "calibration/report/study_report.hpp"
#include "dem/io/text_file.hpp"

#include <cstdio>
#include <filesystem>
#include <memory>

namespace calidem::cli {

namespace {

struct ReportOptions {
  std::string study;
  std::string runs;   // empty: runs/<name>
  std::string output; // empty: reports/<name>
};

int run_report(const ReportOptions& a, const Args& args) {
  namespace fs = std::filesystem;
  const std::string& file = a.study;
  const auto study = dem::io::read_json_file(file);
  const std::string name = study.value("name", fs::path(file).stem().string());
  const std::string runs = a.runs.empty() ? (fs::path("runs") / name).string() : a.runs;
  const std::string out = a.output.empty() ? (fs::path("reports") / name).string() : a.output;
  auto r = report::study_report(study, file, runs);
  r["command"] = command_line("report", args);
  fs::create_directories(out);
  for (const auto& c : r["cases"])
    if (c["complete"].get<bool>())
      report::write_case_files(c["folder"].get<std::string>(),
                               (fs::path(out) / c["name"].get<std::string>()).string());
  lab::output::write_json((fs::path(out) / "report.json").string(), r);
  std::printf("report of %s (%s) -> %s/report.json\n", file.c_str(),
              r["complete"].get<bool>() ? "complete" : "INCOMPLETE", out.c_str());
  for (const auto& c : r["cases"]) {
    std::printf("  %s: %s\n", c["name"].get<std::string>().c_str(),
                c["complete"].get<bool>() ? "finished" : "not finished");
    if (c.contains("lab") && c["lab"].contains("flow_function"))
      std::printf("    flow function vs lab (MC %.2f %%): R^2 %.3f, rms residual %.2f kPa\n",
                  c["lab"]["flow_function"]["lab_mc_percent"].get<double>(),
                  c["lab"]["flow_function"]["r2_sim_vs_lab"].get<double>(),
                  c["lab"]["flow_function"]["rms_residual_kPa"].get<double>());
    if (c.contains("fidelity_check") && c["fidelity_check"]["complete"].get<bool>()) {
      const auto& f = c["fidelity_check"];
      // Particle-steps do not depend on the machine's load; old references may lack them.
      const auto& cost = f["cost"];
      std::printf("    vs reference: max |dev| sigma_u %.1f %%, bulk density %.1f %%, cost ",
                  100 * f["max_abs_sigma_u_deviation"].get<double>(),
                  100 * f["max_abs_bulk_density_deviation"].get<double>());
      if (cost.contains("particle_steps_fraction"))
        std::printf("%.3f of the reference in particle-steps, ",
                    cost["particle_steps_fraction"].get<double>());
      std::printf("%.3f in wall time\n", cost["fraction_of_reference"].get<double>());
    }
  }
  // The figures and summary.md, when matplotlib is there; the report itself stands without them.
  return plot_if_available((fs::path(out) / "report.json").string(), "report");
}

} // namespace

Command add_report(CLI::App& app) {
  auto* sub =
      app.add_subcommand("report", "report of a lab-test study: flow functions, bulk densities and K0 "
                                   "against the lab data and reference runs");
  const auto o = std::make_shared<ReportOptions>();
  sub->add_option("STUDY.json", o->study, "the lab-test study (the config given to calidem ept)")
      ->type_name("FILE")
      ->required();
  sub->add_option("--runs", o->runs, "the run folder calidem ept wrote")
      ->type_name("DIR")
      ->check(folder_path())
      ->default_str("runs/<name>");
  sub->add_option("--output", o->output, "folder of report.json, the cases' summaries and the figures")
      ->type_name("DIR")
      ->check(folder_path())
      ->default_str("reports/<name>");
  return {sub, [o](const Args& typed) { return run_report(*o, typed); }};
}

} // namespace calidem::cli

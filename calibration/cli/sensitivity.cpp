// calidem sensitivity STUDY.json: Morris elementary effects and Latin hypercube / Spearman rank
// correlations of model outputs to contact parameters (calibration/calib/sensitivity_study.hpp);
// writes reports/<study>/sensitivity.json.
#include "calibration/calib/lab_test_model.hpp"
#include "calibration/calib/sensitivity_study.hpp"
#include "calibration/calib/standin_model.hpp"
#include "calibration/cli/args.hpp"
#include "calibration/cli/commands.hpp"
#include "calibration/lab/ept.hpp"

#include <cstdio>
#include <filesystem>
#include <memory>

namespace calidem::cli {

int sensitivity(const Args& args) {
  namespace fs = std::filesystem;
  const auto a = parse_args(args, {"runs", "reports", "cores", "progress"});
  if (a.positional.size() != 1)
    throw dem::InputError("calidem sensitivity", "expects one STUDY.json argument");
  const std::string file = a.positional[0];
  const auto s = calib::parse_sensitivity_study(calib::read_json_file(file), file);
  // Lab runs last minutes each: by default a line per design point and per finished EPT level.
  const bool progress = a.integer("progress", s.model == "lab" ? 1 : 0, 0, 1) == 1;
  std::unique_ptr<calib::Model> model;
  if (s.model == "standin")
    model = std::make_unique<calib::StandinModel>(s.standin_noise);
  else
    model = std::make_unique<calib::LabTestModel>(
        s.fidelity, s.test_spec, s.threads,
        (fs::path(a.get("runs", (fs::path("runs") / s.name).string())) / "evaluations").string(),
        file + ".test_spec", progress ? calib::RunProgress::levels : calib::RunProgress::quiet);
  auto r = calib::run_sensitivity(s, *model, static_cast<int>(a.integer("cores", 0, 0, 4096)), progress);
  r["command"] = command_line("sensitivity", args);
  const std::string out = a.get("reports", (fs::path("reports") / s.name).string());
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

} // namespace calidem::cli

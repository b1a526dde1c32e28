// calidem import-wpd DATASET.json FLOW.csv --mc PCT --uncertainty KPA: merges a flow function
// digitised with WebPlotDigitizer into a lab data file (calibration/data/wpd_import.hpp).
#include "calibration/cli/commands.hpp"
#include "calibration/cli/options.hpp"
#include "calibration/data/wpd_import.hpp"
#include "dem/param_fields.hpp"

#include <cstdio>
#include <memory>

namespace calidem::cli {

Command add_import_wpd(CLI::App& app) {
  auto* sub = app.add_subcommand("import-wpd", "merge a WebPlotDigitizer flow function into a lab data file");
  const auto r = std::make_shared<data::WpdImportRequest>();
  sub->add_option("DATASET.json", r->lab_data,
                  "the lab data file, replaced (unless --output) once the merged "
                  "data validate")
      ->type_name("FILE")
      ->required();
  sub->add_option("FLOW.csv", r->csv, "WebPlotDigitizer CSV: sigma_1 (x) and sigma_u (y), kPa")
      ->type_name("FILE")
      ->required();
  sub->add_option("--mc", r->mc_percent, "moisture content of the curve, dry basis")
      ->type_name("PCT")
      ->check(number_in({0, 100}, "%"))
      ->required();
  // The lab data files' stresses are below 1e5 kPa: a larger reading uncertainty is a typo.
  sub->add_option("--uncertainty", r->uncertainty_kPa, "reading uncertainty of every digitised point")
      ->type_name("KPA")
      ->check(number_in({0, 1e5, true, true}, "kPa"))
      ->required();
  sub->add_option("--dataset", r->dataset, "the WPD dataset to import")
      ->type_name("NAME")
      ->default_str("the CSV's only dataset");
  sub->add_option("--reference", r->reference, "the curve's reference")
      ->type_name("TEXT")
      ->default_str("WebPlotDigitizer: FLOW.csv, dataset 'NAME'");
  sub->add_option("--output", r->output, "write the merged lab data here instead")
      ->type_name("FILE")
      ->check(output_file_path())
      ->default_str("DATASET.json, in place");
  return {sub, [r](const Args&) {
            const auto done = data::import_wpd(*r);
            std::printf("added %zu flow-function points at MC %s %% to %s (reference '%s')\n", done.points,
                        dem::format_number(r->mc_percent).c_str(), done.output.c_str(),
                        done.reference.c_str());
            return 0;
          }};
}

} // namespace calidem::cli

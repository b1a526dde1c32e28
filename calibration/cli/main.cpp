// calidem: calibration of DEM parameters against laboratory tests. Dispatches subcommands and
// is the one place where errors are caught, printed and turned into a non-zero exit code.
#include "calibration/cli/commands.hpp"
#include "calibration/data/wpd_import.hpp"
#include "dem/input_error.hpp"

#include <cstdio>
#include <exception>
#include <functional>
#include <string_view>

namespace {

struct Command {
  std::string_view name;
  std::string_view usage;
  std::function<int(const calidem::cli::Args&)> run;
};

const Command commands[] = {
    {"demo",
     "demo [--bodies N] [--time S] [--threads T] [--seed K]   short settling simulation of paired particles",
     calidem::cli::demo},
    {"ept",
     "ept CONFIG.json [--output DIR] [--case NAME] [--threads T] [--quiet 1] [--records 0] [--progress S]   "
     "virtual "
     "Edinburgh Powder Tester: flow function, bulk density (resumable)",
     calidem::cli::ept},
    {"k0",
     "k0 CONFIG.json [--output DIR] [--case NAME] [--threads T] [--quiet 1] [--records 0] [--progress S]   "
     "virtual K0 "
     "test (resumable)",
     calidem::cli::k0},
    {"report",
     "report STUDY.json [--runs DIR] [--output DIR]   report of a lab-test study: flow functions, "
     "bulk densities and K0 against the lab data and reference runs",
     calidem::cli::report},
    {"plot",
     "plot REPORT.json   figures (PNG, SVG) and summary.md of a study report, next to it (needs matplotlib)",
     calidem::cli::plot},
    {"calibrate",
     "calibrate STUDY.json [--runs DIR] [--reports DIR] [--max-evaluations N] [--progress 0|1] [--cores N]   "
     "fit contact parameters to lab data (resumable; exit 3 when stopped early)",
     calidem::cli::calibrate},
    {"status",
     "status STUDY.json [--runs DIR] [--json 1]   where a calibration stands (evaluations per stage, "
     "best so far, unfinished EPT runs) or a sensitivity study (design points, EPT runs); "
     "safe while it runs",
     calidem::cli::status},
    {"map",
     "map REPORT.json [--output FILE]   surface energy against moisture content from a calibration report",
     calidem::cli::map},
    {"predict",
     "predict --map FILE --mc PCT [--form saturating|linear] [--extrapolate 0|1] [--simulate 0|1] "
     "[--sigma1 KPA,...] [--runs DIR] [--output FILE]   surface energy at a moisture content and, with "
     "--simulate 1, the flow function the calibrated model predicts there",
     calidem::cli::predict},
    {"sensitivity",
     "sensitivity STUDY.json [--runs DIR] [--reports DIR] [--cores N] [--progress 0|1]   Morris and "
     "LHS/Spearman sensitivity",
     calidem::cli::sensitivity},
    {"contact-curve", "contact-curve PARAMS.json OVERLAPS.csv   EEPA force along an overlap history (CSV)",
     calidem::cli::contact_curve},
    {"import-wpd",
     "import-wpd DATASET.json FLOW.csv --mc PCT --uncertainty KPA [--dataset NAME] [--reference TXT] "
     "[--output F]   merge a WebPlotDigitizer flow function into a lab data file",
     calidem::data::import_wpd_command},
    {"bench",
     "bench [--workload A|B] [--steps N] [--threads T] [--spheres N] [--repeat R] [--surface-energy G]   "
     "kernel benchmark",
     calidem::cli::bench},
};

void print_usage() {
  std::fprintf(stderr, "usage: calidem COMMAND [ARGS]\ncommands:\n");
  for (const auto& c : commands) std::fprintf(stderr, "  %.*s\n", int(c.usage.size()), c.usage.data());
}

} // namespace

int main(int argc, char** argv) {
  // Long runs write their progress to a log file: line buffering shows each line as it happens
  // (a pipe or file would otherwise hold up to a block, lost if the run is killed).
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  if (argc < 2) {
    print_usage();
    return 2;
  }
  const std::string_view name = argv[1];
  if (name == "-h" || name == "--help") {
    print_usage();
    return 0;
  }
  for (const auto& c : commands) {
    if (c.name != name) continue;
    try {
      return c.run(calidem::cli::Args(argv + 2, argv + argc));
    } catch (const dem::InputError& e) {
      std::fprintf(stderr, "calidem %s: input error: %s\n", argv[1], e.what());
      return 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "calidem %s: error: %s\n", argv[1], e.what());
      return 1;
    }
  }
  std::fprintf(stderr, "calidem: unknown command '%s'\n", argv[1]);
  print_usage();
  return 2;
}

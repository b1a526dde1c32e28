#pragma once
// Subcommands of the `calidem` program. Each add_NAME registers its subcommand on the program's
// CLI11 app, with its positionals and options bound to a typed options struct, and returns the
// function that runs it once parsed. The run function gets the arguments as typed (for a report's
// `command` field) and returns the process exit code; bad input throws dem::InputError. main.cpp
// is the one place where errors are caught and printed.
#include <functional>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace calidem::cli {

using Args = std::vector<std::string>;

struct Command {
  CLI::App* app = nullptr;                   // the subcommand, owned by the program's app
  std::function<int(const Args& typed)> run; // after a successful parse
};

Command add_demo(CLI::App& app);
Command add_ept(CLI::App& app);
Command add_k0(CLI::App& app);
Command add_report(CLI::App& app);
Command add_plot(CLI::App& app);
Command add_calibrate(CLI::App& app);
Command add_status(CLI::App& app);
Command add_map(CLI::App& app);
Command add_predict(CLI::App& app);
Command add_sensitivity(CLI::App& app);
Command add_contact_curve(CLI::App& app);
Command add_import_wpd(CLI::App& app);
Command add_bench(CLI::App& app);
Command add_archive(CLI::App& app);

/// The Python interpreter for the figures: $CALIDEM_PYTHON, else /usr/bin/python3 if it exists,
/// else python3 on PATH.
std::string plot_python();
/// scripts/plot_report.py: in the source tree the program was built from, else beside or above
/// the executable. Throws when it is nowhere.
std::string plot_script();
/// Whether the plotting dependency (matplotlib, numpy) imports in plot_python().
bool plotting_available();
/// Writes the figures and summary.md of a study report next to it; returns the script's exit
/// status (0, or 2 for a malformed report).
int plot_report(const std::string& report_json);
/// plot_report when the plotting dependency is there (returning its status), else one line that
/// says how to get the figures (returning 0): the end of every command that writes a report.
int plot_if_available(const std::string& report_json, const std::string& command);

} // namespace calidem::cli

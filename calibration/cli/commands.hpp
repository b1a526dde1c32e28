#pragma once
// Subcommands of the `calidem` program. Each takes its own arguments (without the program
// and subcommand names) and returns the process exit code; bad input throws dem::InputError.
#include <string>
#include <vector>

namespace calidem::cli {

using Args = std::vector<std::string>;

int contact_curve(const Args& args);
int bench(const Args& args);
int demo(const Args& args);
int ept(const Args& args);
int k0(const Args& args);
int report(const Args& args);
int calibrate(const Args& args);
int status(const Args& args);
int map(const Args& args);
int predict(const Args& args);
int sensitivity(const Args& args);
int plot(const Args& args);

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

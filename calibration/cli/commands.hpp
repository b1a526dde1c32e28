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

} // namespace calidem::cli

#pragma once
// The help texts, all written from the subcommands' CLI11 definitions, so that the command list,
// `calidem help COMMAND` and docs/commands.md (`calidem help --markdown`) cannot disagree with
// what the parser accepts.
#include "calibration/cli/commands.hpp"

#include <string>
#include <vector>

namespace calidem::cli {

/// "usage: calidem COMMAND [ARGS]" and one line per command with its description.
std::string usage(const std::vector<Command>& commands);
/// One command's usage, description, positionals and options (value, meaning, allowed values,
/// default).
std::string command_help(const CLI::App& command);
/// Every command's help as Markdown: docs/commands.md.
std::string commands_markdown(const std::vector<Command>& commands);

/// `calidem help [COMMAND] [--markdown]`, over `commands` (which must outlive it; help itself is
/// appended to it by the caller).
Command add_help(CLI::App& app, const std::vector<Command>& commands);

} // namespace calidem::cli

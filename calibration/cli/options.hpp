#pragma once
// Checks for the subcommands' options, as CLI11 validators. Each runs on the text before CLI11
// converts it, so that nan, inf, "1e3" for an integer and a wrong type all get one message form:
// "--time: expected a number in (0, 1000] s, got 'nan'". Each one's description is the allowed
// range or set, which `calidem help COMMAND` and docs/commands.md show beside the option.
#include "calibration/cli/commands.hpp"

#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

namespace calidem::cli {

/// A numeric interval; an open end excludes its bound.
struct Interval {
  double lo;
  double hi;
  bool lo_open = false;
  bool hi_open = false;
};

/// "(0, 1000] s": the interval as the help and the messages write it.
std::string describe(const Interval& r, const std::string& unit);

/// A finite number in `r`; `unit` is named in the description ("s", "kPa", "" for none).
CLI::Validator number_in(const Interval& r, const std::string& unit);
/// An integer in [lo, hi]; accepts "4e4" (as the hand-written parser did) and rewrites it to
/// "40000" so that CLI11's integer conversion takes it: add it with ->transform(), since
/// ->check() keeps the text as typed.
CLI::Validator integer_in(long lo, long hi);
/// Comma-separated finite numbers, each in `r` ("20,40,60").
CLI::Validator number_list_in(const Interval& r, const std::string& unit);
/// Comma-separated integers, each in [lo, hi] ("1,2,1").
CLI::Validator integer_list_in(long lo, long hi);
/// "0" or "1": the documented form of the on/off options (--quiet 1, --json 1).
CLI::Validator zero_or_one();
/// One of the given words.
CLI::Validator one_of(const std::vector<std::string>& words);
/// A folder: one that exists, or a path where one may be created (nothing there yet). A regular
/// file is refused, so a typo does not read as an empty folder or fail deep inside a run.
CLI::Validator folder_path();
/// A file to write: anything but an existing folder.
CLI::Validator output_file_path();

/// "1,2.5" -> {1, 2.5}; nothing if an item is empty or not a number.
std::optional<std::vector<double>> number_list(const std::string& text);

/// The command as typed (for a report's `command` field): "calidem NAME" and the arguments.
std::string command_line(const std::string& name, const Args& args);

} // namespace calidem::cli

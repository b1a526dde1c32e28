#pragma once
// Tiny option parser for the subcommands: "--name value" pairs and positional arguments.
// Unknown options are errors that name the option.
#include "calibration/cli/commands.hpp"
#include "dem/input_error.hpp"
#include "dem/param_fields.hpp"

#include <algorithm>
#include <cstdlib>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace calidem::cli {

struct ParsedArgs {
  std::map<std::string, std::string> options;
  Args positional;

  bool has(const std::string& k) const { return options.count(k) != 0; }
  std::string get(const std::string& k, const std::string& fallback) const {
    const auto it = options.find(k);
    return it == options.end() ? fallback : it->second;
  }
  double number(const std::string& k, double fallback) const {
    const auto it = options.find(k);
    if (it == options.end()) return fallback;
    char* end = nullptr;
    const double v = std::strtod(it->second.c_str(), &end);
    if (end == it->second.c_str() || *end != '\0')
      throw dem::InputError("--" + k, "expected a number, got '" + it->second + "'");
    return v;
  }
  long integer(const std::string& k, long fallback, long lo, long hi) const {
    const double v = number(k, static_cast<double>(fallback));
    if (v != static_cast<double>(static_cast<long>(v)) || v < static_cast<double>(lo) ||
        v > static_cast<double>(hi))
      throw dem::InputError("--" + k, "expected an integer in [" + std::to_string(lo) + ", " +
                                          std::to_string(hi) + "]");
    return static_cast<long>(v);
  }
  /// "20,40,60" -> {20, 40, 60}; each in [lo, hi]; empty if the option is absent.
  std::vector<double> numbers(const std::string& k, double lo, double hi) const;
};

/// "1,2.5" -> {1, 2.5}; nothing if an item is empty or not a number.
inline std::optional<std::vector<double>> number_list(const std::string& text) {
  std::vector<double> out;
  for (std::size_t start = 0; start <= text.size();) {
    const std::size_t end = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, end - start);
    char* stop = nullptr;
    const double v = std::strtod(item.c_str(), &stop);
    if (item.empty() || *stop != '\0') return std::nullopt;
    out.push_back(v);
    start = end + 1;
  }
  return out;
}

inline std::vector<double> ParsedArgs::numbers(const std::string& k, double lo, double hi) const {
  const auto it = options.find(k);
  if (it == options.end()) return {};
  const auto v = number_list(it->second);
  if (!v || !std::all_of(v->begin(), v->end(), [&](double x) { return x >= lo && x <= hi; }))
    throw dem::InputError("--" + k, "expected comma-separated numbers in [" + dem::format_number(lo) + ", " +
                                        dem::format_number(hi) + "], got '" + it->second + "'");
  return *v;
}

inline ParsedArgs parse_args(const Args& args, const std::set<std::string>& known) {
  ParsedArgs p;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.rfind("--", 0) == 0) {
      const std::string key = a.substr(2);
      if (!known.count(key)) throw dem::InputError(a, "unknown option");
      if (i + 1 >= args.size()) throw dem::InputError(a, "needs a value");
      p.options[key] = args[++i];
    } else {
      p.positional.push_back(a);
    }
  }
  return p;
}

/// The command as typed (for a report's `command` field): "calidem NAME" and the arguments.
inline std::string command_line(const std::string& name, const Args& args) {
  std::string command = "calidem " + name;
  for (const auto& s : args) command += " " + s;
  return command;
}

} // namespace calidem::cli

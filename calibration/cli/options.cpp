#include "calibration/cli/options.hpp"
#include "dem/param_fields.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace calidem::cli {
namespace {

bool inside(const Interval& r, double v) {
  return std::isfinite(v) && (r.lo_open ? v > r.lo : v >= r.lo) && (r.hi_open ? v < r.hi : v <= r.hi);
}

/// The whole text as a double (strtod: also "1e3", "nan", "inf"); nothing if anything is left over.
std::optional<double> to_double(const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size()) return std::nullopt;
  return v;
}

/// The whole text as an integer: exact digits first (a seed near 2^62 must not round through a
/// double), else a double with an integral value ("4e4").
std::optional<long> to_integer(const std::string& text) {
  long i = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), i);
  if (ec == std::errc{} && end == text.data() + text.size()) return i;
  const auto d = to_double(text);
  // 2^63 is exact as a double; anything at or above it does not fit a long.
  if (!d || !std::isfinite(*d) || *d != std::trunc(*d) || std::abs(*d) >= 9.2233720368547758e18)
    return std::nullopt;
  return static_cast<long>(*d);
}

std::vector<std::string> split_commas(const std::string& text) {
  std::vector<std::string> out;
  for (std::size_t start = 0; start <= text.size();) {
    const std::size_t end = std::min(text.find(',', start), text.size());
    out.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

std::string integer_range(long lo, long hi) {
  return "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
}

} // namespace

std::string describe(const Interval& r, const std::string& unit) {
  return (r.lo_open ? "(" : "[") + dem::format_number(r.lo) + ", " + dem::format_number(r.hi) +
         (r.hi_open ? ")" : "]") + (unit.empty() ? "" : " " + unit);
}

CLI::Validator number_in(const Interval& r, const std::string& unit) {
  const std::string range = describe(r, unit);
  return {[r, range](std::string& text) -> std::string {
            const auto v = to_double(text);
            return v && inside(r, *v) ? "" : "expected a number in " + range + ", got '" + text + "'";
          },
          "number in " + range};
}

CLI::Validator integer_in(long lo, long hi) {
  const std::string range = integer_range(lo, hi);
  return {[lo, hi, range](std::string& text) -> std::string {
            const auto v = to_integer(text);
            if (!v || *v < lo || *v > hi) return "expected an integer in " + range + ", got '" + text + "'";
            text = std::to_string(*v);
            return "";
          },
          "integer in " + range};
}

CLI::Validator number_list_in(const Interval& r, const std::string& unit) {
  const std::string range = describe(r, unit);
  return {[r, range](std::string& text) -> std::string {
            const auto v = number_list(text);
            if (v && std::all_of(v->begin(), v->end(), [&](double x) { return inside(r, x); })) return "";
            return "expected comma-separated numbers, each in " + range + ", got '" + text + "'";
          },
          "comma-separated numbers, each in " + range};
}

CLI::Validator integer_list_in(long lo, long hi) {
  const std::string range = integer_range(lo, hi);
  return {[lo, hi, range](std::string& text) -> std::string {
            for (const auto& item : split_commas(text)) {
              const auto v = to_integer(item);
              if (!v || *v < lo || *v > hi)
                return "expected an integer or comma-separated integers, each in " + range + ", got '" +
                       text + "'";
            }
            return "";
          },
          "integer or comma-separated integers, each in " + range};
}

CLI::Validator zero_or_one() {
  return {[](std::string& text) -> std::string {
            return text == "0" || text == "1" ? "" : "expected 0 or 1, got '" + text + "'";
          },
          "0 or 1"};
}

CLI::Validator one_of(const std::vector<std::string>& words) {
  std::string list;
  for (const auto& w : words) list += (list.empty() ? "" : ", ") + w;
  return {[words, list](std::string& text) -> std::string {
            return std::find(words.begin(), words.end(), text) != words.end()
                       ? ""
                       : "expected one of " + list + ", got '" + text + "'";
          },
          "one of " + list};
}

CLI::Validator folder_path() {
  return {[](std::string& text) -> std::string {
            std::error_code ec;
            const auto s = std::filesystem::status(text, ec);
            if (text.empty()) return "expected a folder, got ''";
            if (std::filesystem::exists(s) && !std::filesystem::is_directory(s))
              return "'" + text + "' exists and is not a folder";
            return "";
          },
          "a folder (existing, or created)"};
}

CLI::Validator output_file_path() {
  return {[](std::string& text) -> std::string {
            std::error_code ec;
            if (text.empty()) return "expected a file name, got ''";
            if (std::filesystem::is_directory(text, ec)) return "'" + text + "' is a folder, expected a file";
            return "";
          },
          "a file (written)"};
}

std::optional<std::vector<double>> number_list(const std::string& text) {
  std::vector<double> out;
  for (const auto& item : split_commas(text)) {
    const auto v = to_double(item);
    if (!v) return std::nullopt;
    out.push_back(*v);
  }
  return out;
}

std::string command_line(const std::string& name, const Args& args) {
  std::string command = "calidem " + name;
  for (const auto& s : args) command += " " + s;
  return command;
}

} // namespace calidem::cli

// WebPlotDigitizer CSV import. The layouts are those WPD's own export code writes (see the header);
// everything else is rejected with the line number, since a silently misread column would put
// wrong numbers into a calibration target.
#include "calibration/data/wpd_import.hpp"
#include "dem/io/durable_file.hpp"
#include "dem/io/text_file.hpp"

#include "dem/input_error.hpp"
#include "dem/param_fields.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <system_error>

namespace calidem::data {
namespace {

using Json = nlohmann::ordered_json;
using dem::InputError;

constexpr double pa_per_kpa = 1e3;
constexpr double max_stress_kpa = 1e5; // the lab data files' limit

std::string num(double v) {
  return dem::format_number(v);
}

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t\r") - first + 1);
}

std::vector<std::string> split(std::string_view line, char sep) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const auto end = line.find(sep, start);
    cells.emplace_back(trim(line.substr(start, end == std::string_view::npos ? end : end - start)));
    if (end == std::string_view::npos) return cells;
    start = end + 1;
  }
}

/// A number as WPD writes it; `decimal_comma` where the column separator is not a comma.
std::optional<double> parse_number(std::string text, bool decimal_comma) {
  if (decimal_comma) std::replace(text.begin(), text.end(), ',', '.');
  std::string_view digits = text;
  if (digits.starts_with('+')) digits.remove_prefix(1); // from_chars rejects the '+' some tools write
  if (digits.empty() || digits.starts_with('+') || (text.starts_with('+') && digits.starts_with('-')))
    return std::nullopt;
  double v = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
  if (ec != std::errc{} || end != digits.data() + digits.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

struct Line {
  std::size_t number; // 1-based, counting blank lines
  std::string text;
  std::vector<std::string> cells;
};

std::string lowercase(std::string s) {
  for (auto& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

std::string filename(const std::string& path) {
  return std::filesystem::path(path).filename().string();
}

} // namespace

std::vector<WpdDataset> read_wpd_csv(const std::string& path) {
  std::istringstream in(dem::io::read_text_file(path));
  std::vector<Line> lines;
  std::string text;
  char sep = 0;
  for (std::size_t number = 1; std::getline(in, text); ++number) {
    if (number == 1 && text.starts_with("\xEF\xBB\xBF")) text.erase(0, 3); // UTF-8 byte order mark
    if (trim(text).empty()) continue;
    // WPD picks ';' as column separator where ',' is the decimal mark; tab-separated tables are a
    // spreadsheet's doing. The first line decides for the whole file.
    if (sep == 0)
      sep = text.find(';') != std::string::npos ? ';' : text.find('\t') != std::string::npos ? '\t' : ',';
    lines.push_back({number, std::string(trim(text)), split(text, sep)});
  }
  if (lines.empty()) throw InputError(path, "empty file, expected WebPlotDigitizer x,y rows");
  const bool decimal_comma = sep != ',';
  const std::string file = path;
  const auto where = [&](std::size_t line) { return file + ":" + std::to_string(line); };

  // Header lines: WPD's "export all" writes dataset names, then axis names (X,Y per dataset); the
  // axis line identifies it, since names may be anything, numbers included. Otherwise one line
  // without any number is a line of column labels.
  const auto is_axes = [](const Line& l) {
    std::size_t n = l.cells.size();
    while (n > 0 && l.cells[n - 1].empty()) --n;
    if (n == 0 || n % 2 != 0) return false;
    for (std::size_t c = 0; c < n; ++c)
      if (lowercase(l.cells[c]) != (c % 2 == 0 ? "x" : "y")) return false;
    return true;
  };
  const auto has_number = [&](const Line& l) {
    return std::any_of(l.cells.begin(), l.cells.end(),
                       [&](const std::string& c) { return parse_number(c, decimal_comma).has_value(); });
  };
  const std::size_t headers = lines.size() > 1 && is_axes(lines[1]) ? 2 : has_number(lines[0]) ? 0 : 1;
  if (headers == lines.size()) throw InputError(path, "no numeric rows, expected WebPlotDigitizer x,y rows");
  // Columns as the header lines show them (the first row without header), ignoring trailing empty
  // cells: WPD's names line ends with one, spreadsheets add more.
  for (auto& l : lines)
    while (!l.cells.empty() && l.cells.back().empty()) l.cells.pop_back();
  std::size_t columns = lines[0].cells.size(), widest = 0;
  for (std::size_t i = 1; i < headers; ++i)
    if (lines[i].cells.size() > columns) columns = lines[i].cells.size(), widest = i;
  if (columns % 2 != 0)
    throw InputError(where(lines[widest].number),
                     std::to_string(columns) +
                         " columns: WebPlotDigitizer writes x,y pairs, one per dataset");
  std::vector<WpdDataset> datasets(columns / 2);
  for (std::size_t k = 0; k < datasets.size(); ++k) {
    const std::string name = headers == 2 && 2 * k < lines[0].cells.size() ? lines[0].cells[2 * k] : "";
    datasets[k].name = name.empty() ? "dataset " + std::to_string(k + 1) : name;
  }
  for (std::size_t i = headers; i < lines.size(); ++i) {
    const Line& l = lines[i];
    const std::size_t n = l.cells.size();
    if (n > columns)
      throw InputError(where(l.number), std::to_string(n) + " values, but the file has " +
                                            std::to_string(columns) + " columns" +
                                            (headers ? " (see its header)" : " (see its first row)"));
    for (std::size_t k = 0; k < datasets.size(); ++k) {
      const std::string x = 2 * k < n ? l.cells[2 * k] : "";
      const std::string y = 2 * k + 1 < n ? l.cells[2 * k + 1] : "";
      if (x.empty() && y.empty()) continue; // this dataset has fewer points
      if (x.empty() || y.empty())
        throw InputError(where(l.number), "dataset '" + datasets[k].name + "' has " +
                                              (x.empty() ? "y" : "x") + " but no " + (x.empty() ? "x" : "y"));
      const auto vx = parse_number(x, decimal_comma), vy = parse_number(y, decimal_comma);
      if (!vx || !vy)
        throw InputError(where(l.number), "column " + std::to_string(2 * k + (vx ? 2 : 1)) +
                                              ": expected a number, got '" + (vx ? y : x) + "'");
      datasets[k].points.push_back({*vx, *vy, l.number});
    }
  }
  return datasets;
}

WpdFlowFunction import_wpd_flow_function(const std::string& path, double moisture_percent,
                                         double uncertainty_kPa, const std::string& dataset) {
  if (!(moisture_percent >= 0 && moisture_percent <= 100))
    throw InputError("moisture content", "must be in [0, 100] % (dry basis), got " + num(moisture_percent));
  if (!(uncertainty_kPa > 0 && std::isfinite(uncertainty_kPa)))
    throw InputError("uncertainty", "must be > 0 kPa, got " + num(uncertainty_kPa));
  const auto datasets = read_wpd_csv(path);
  std::string names;
  for (const auto& d : datasets) names += (names.empty() ? "'" : ", '") + d.name + "'";
  const WpdDataset* chosen = nullptr;
  if (dataset.empty()) {
    if (datasets.size() != 1)
      throw InputError(path, "holds " + std::to_string(datasets.size()) + " datasets (" + names +
                                 "); name the one to import");
    chosen = &datasets.front();
  } else {
    for (const auto& d : datasets)
      if (d.name == dataset) {
        if (chosen) throw InputError(path, "holds two datasets named '" + dataset + "'");
        chosen = &d;
      }
    if (!chosen) throw InputError(path, "has no dataset '" + dataset + "' (it has " + names + ")");
  }
  if (chosen->points.empty()) throw InputError(path, "dataset '" + chosen->name + "' holds no points");

  WpdFlowFunction ff;
  ff.file = path;
  ff.dataset = chosen->name;
  ff.mc_percent = moisture_percent;
  ff.uncertainty = uncertainty_kPa * pa_per_kpa;
  ff.figure = chosen->points;
  for (const auto& p : ff.figure) {
    const std::string where = path + ":" + std::to_string(p.line);
    if (!(p.x > 0 && p.x < max_stress_kpa))
      throw InputError(where, "sigma_1 (x) must be in (0, 1e5) kPa, got " + num(p.x));
    if (!(p.y > 0 && p.y < max_stress_kpa))
      throw InputError(where, "sigma_u (y) must be in (0, 1e5) kPa, got " + num(p.y));
    if (!(p.y < p.x))
      throw InputError(where, "sigma_u = " + num(p.y) + " kPa is not below sigma_1 = " + num(p.x) +
                                  " kPa (are x and y swapped?)");
  }
  // WPD lists points in the order they were clicked; a flow function is read along sigma_1.
  std::stable_sort(ff.figure.begin(), ff.figure.end(),
                   [](const WpdPoint& a, const WpdPoint& b) { return a.x < b.x; });
  for (std::size_t i = 1; i < ff.figure.size(); ++i)
    if (ff.figure[i].x == ff.figure[i - 1].x)
      throw InputError(path + ":" + std::to_string(std::max(ff.figure[i].line, ff.figure[i - 1].line)),
                       "sigma_1 = " + num(ff.figure[i].x) + " kPa also on line " +
                           std::to_string(std::min(ff.figure[i].line, ff.figure[i - 1].line)) +
                           " (a flow function has one point per consolidation stress)");
  for (const auto& p : ff.figure)
    ff.points.push_back({p.x * pa_per_kpa, p.y * pa_per_kpa, ff.uncertainty, UncertaintyOrigin::reading});
  return ff;
}

Json merge_flow_function(const Json& dataset, const WpdFlowFunction& ff, const std::string& reference,
                         const std::string& file) {
  if (reference.empty()) throw InputError("reference", "must not be empty");
  Json out = dataset;
  if (!out.is_object() || !out.contains("moisture") || !out["moisture"].is_array())
    throw InputError(file + ": moisture", "missing: not a lab data file");
  Json& moisture = out["moisture"];
  Json curve = Json::object();
  curve["source"] = "digitised";
  curve["reference"] = reference;
  // The figure's own numbers (kPa), not a Pa round trip, so the file shows what WPD wrote.
  curve["reading_uncertainty_kPa"] = ff.uncertainty / pa_per_kpa;
  curve["sigma_1_kPa"] = Json::array();
  curve["sigma_u_kPa"] = Json::array();
  for (const auto& p : ff.figure) {
    curve["sigma_1_kPa"].push_back(p.x);
    curve["sigma_u_kPa"].push_back(p.y);
  }
  curve["sigma_u_uncertainty_kPa"] = ff.uncertainty / pa_per_kpa;
  curve["sigma_u_uncertainty_origin"] = "reading";
  curve["note"] = "Imported from " + filename(ff.file) + " (WebPlotDigitizer dataset '" + ff.dataset +
                  "') by calidem import-wpd.";

  std::size_t insert_at = moisture.size();
  for (std::size_t i = 0; i < moisture.size(); ++i) {
    const Json& entry = moisture[i];
    if (!entry.is_object() || !entry.contains("mc_percent") || !entry["mc_percent"].is_number()) continue;
    const double mc = entry["mc_percent"].get<double>();
    if (mc == ff.mc_percent) {
      Json& e = moisture[i];
      if (!e.contains("flow_function")) e["flow_function"] = Json::array();
      for (const auto& c : e["flow_function"])
        if (c.is_object() && c.contains("reference") && c["reference"] == reference)
          throw InputError(file + ": moisture[" + std::to_string(i) + "].flow_function",
                           "already has a curve with reference '" + reference + "' at MC " + num(mc) +
                               " %; give another reference or remove that curve");
      e["flow_function"].push_back(curve);
      parse_lab_data(out, file);
      return out;
    }
    if (mc > ff.mc_percent && insert_at == moisture.size()) insert_at = i;
  }
  Json entry = Json::object();
  entry["mc_percent"] = ff.mc_percent;
  entry["flow_function"] = Json::array({curve});
  moisture.insert(moisture.begin() + static_cast<std::ptrdiff_t>(insert_at), entry);
  parse_lab_data(out, file);
  return out;
}

WpdImportResult import_wpd(const WpdImportRequest& r) {
  const std::string output = r.output.empty() ? r.lab_data : r.output;
  Json dataset;
  try {
    dataset = Json::parse(dem::io::read_text_file(r.lab_data));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(r.lab_data, std::string("invalid JSON: ") + e.what());
  }
  parse_lab_data(dataset, r.lab_data); // never merge into a file that is already wrong
  const auto ff = import_wpd_flow_function(r.csv, r.mc_percent, r.uncertainty_kPa, r.dataset);
  const std::string reference =
      r.reference.empty() ? "WebPlotDigitizer: " + filename(r.csv) + ", dataset '" + ff.dataset + "'"
                          : r.reference;
  const Json merged = merge_flow_function(dataset, ff, reference, output);
  dem::io::write_file_atomically(output, format_lab_json(merged));
  return {output, reference, ff.points.size()};
}

} // namespace calidem::data

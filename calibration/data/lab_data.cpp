// Loader and validator of the lab data files. Every check names the file and the JSON path of the
// offending value, because the person who reads the message is the one editing the file.
#include "calibration/data/lab_data.hpp"
#include "dem/io/text_file.hpp"

#include "dem/input_error.hpp"
#include "dem/param_fields.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <system_error>

namespace calidem::data {
namespace {

using Json = nlohmann::ordered_json;
using dem::InputError;

constexpr double pa_per_kpa = 1e3;
constexpr std::string_view format_name = "calidem-lab-data";
constexpr int format_version = 1;
// The densest element (osmium) is 22,590 kg/m3: anything above is a unit mistake.
constexpr double max_solid_density = 25000;

std::string num(double v) {
  return dem::format_number(v);
}

/// A JSON path inside one file: prints as "file.json: moisture[2].k0".
class Loc {
public:
  explicit Loc(std::string file) : file_(std::move(file)) {}
  Loc key(std::string_view k) const {
    return {file_, path_.empty() ? std::string(k) : path_ + "." + std::string(k)};
  }
  Loc index(std::size_t i) const { return {file_, path_ + "[" + std::to_string(i) + "]"}; }
  std::string str() const { return path_.empty() ? file_ : file_ + ": " + path_; }
  const std::string& path() const { return path_; }

private:
  Loc(std::string file, std::string path) : file_(std::move(file)), path_(std::move(path)) {}
  std::string file_, path_;
};

/// Allowed interval of a number in the unit of the file.
struct Range {
  double lo;
  double hi;
  bool lo_open;
  bool hi_open;
  std::string_view unit = ""; // for messages; empty for dimensionless
  std::string hi_name = "";   // what the upper bound is, when it is not a plain constant
};

const Range stress_range{0, 1e5, true, true, "kPa"};
const Range uncertainty_kpa{0, dem::unbounded, true, true, "kPa"};
const Range uncertainty_density{0, dem::unbounded, true, true, "kg/m3"};
const Range uncertainty_dimensionless{0, dem::unbounded, true, true};
const Range moisture_range{0, 100, false, false, "%"};
const Range k0_range{0, 2, true, false};
const Range strain_range{0, 1, false, true};

void check_range(double v, const Range& r, const Loc& where) {
  if (!std::isfinite(v)) throw InputError(where.str(), "must be a finite number");
  const std::string unit = r.unit.empty() ? "" : " " + std::string(r.unit);
  const std::string bound = r.hi_name.empty() ? "" : " (" + r.hi_name + ")";
  if (r.lo_open ? !(v > r.lo) : !(v >= r.lo))
    throw InputError(where.str(), std::string("must be ") + (r.lo_open ? "> " : ">= ") + num(r.lo) + unit +
                                      ", got " + num(v));
  if (r.hi_open ? !(v < r.hi) : !(v <= r.hi))
    throw InputError(where.str(), std::string("must be ") + (r.hi_open ? "< " : "<= ") + num(r.hi) + unit +
                                      bound + ", got " + num(v));
}

/// One JSON object being read: rejects unknown keys up front, then hands out typed fields.
class Obj {
public:
  Obj(const Json& j, Loc loc, std::initializer_list<std::string_view> allowed) : j_(j), loc_(std::move(loc)) {
    if (!j.is_object()) throw InputError(loc_.str(), "must be a JSON object");
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (std::find(allowed.begin(), allowed.end(), it.key()) != allowed.end()) continue;
      std::string list;
      for (const auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      throw InputError(loc_.key(it.key()).str(), "unknown key (allowed: " + list + ")");
    }
  }

  const Loc& loc() const { return loc_; }
  Loc at(std::string_view k) const { return loc_.key(k); }
  bool has(std::string_view k) const { return j_.contains(k); }
  const Json& get(std::string_view k) const {
    if (!has(k)) throw InputError(at(k).str(), "missing required field");
    return j_.at(std::string(k));
  }

  std::string text(std::string_view k) const {
    const Json& v = get(k);
    if (!v.is_string() || v.get_ref<const std::string&>().empty())
      throw InputError(at(k).str(), "must be a non-empty string");
    return v.get<std::string>();
  }
  std::string optional_text(std::string_view k) const { return has(k) ? text(k) : std::string(); }

  std::vector<std::string> texts(std::string_view k) const {
    if (!has(k)) return {};
    const Json& v = get(k);
    if (!v.is_array()) throw InputError(at(k).str(), "must be an array of strings");
    std::vector<std::string> out;
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (!v[i].is_string() || v[i].get_ref<const std::string&>().empty())
        throw InputError(at(k).index(i).str(), "must be a non-empty string");
      out.push_back(v[i].get<std::string>());
    }
    return out;
  }

  double number(std::string_view k, const Range& r) const { return number_at(get(k), at(k), r); }
  std::optional<double> optional_number(std::string_view k, const Range& r) const {
    return has(k) ? std::optional<double>(number(k, r)) : std::nullopt;
  }

  /// A non-empty array of numbers, each in r.
  std::vector<double> numbers(std::string_view k, const Range& r) const {
    const Json& v = get(k);
    if (!v.is_array()) throw InputError(at(k).str(), "must be an array of numbers" + unit_suffix(r));
    if (v.empty()) throw InputError(at(k).str(), "must hold at least one value");
    std::vector<double> out;
    for (std::size_t i = 0; i < v.size(); ++i) out.push_back(number_at(v[i], at(k).index(i), r));
    return out;
  }

  /// One value per point: an array as long as the curve's `base` array, or one number for all.
  std::vector<double> per_point(std::string_view k, std::string_view base, std::size_t n,
                                const Range& r) const {
    const Json& v = get(k);
    if (v.is_number()) return std::vector<double>(n, number_at(v, at(k), r));
    if (!v.is_array())
      throw InputError(at(k).str(), "must be a number" + unit_suffix(r) + " or an array of one per point");
    std::vector<double> out = numbers(k, r);
    same_length(base, n, k, out.size());
    return out;
  }

  /// One origin per point, or one string for all.
  std::vector<UncertaintyOrigin> origins(std::string_view k, std::string_view base, std::size_t n) const {
    const Json& v = get(k);
    if (v.is_string()) return std::vector<UncertaintyOrigin>(n, origin_at(v, at(k)));
    if (!v.is_array() || v.empty())
      throw InputError(at(k).str(), "must be an uncertainty origin or an array of one per point");
    same_length(base, n, k, v.size());
    std::vector<UncertaintyOrigin> out;
    for (std::size_t i = 0; i < v.size(); ++i) out.push_back(origin_at(v[i], at(k).index(i)));
    return out;
  }

  UncertaintyOrigin origin(std::string_view k) const { return origin_at(get(k), at(k)); }

  void same_length(std::string_view a, std::size_t na, std::string_view b, std::size_t nb) const {
    if (na != nb)
      throw InputError(loc_.str(), std::string(a) + " and " + std::string(b) + " have different lengths (" +
                                       std::to_string(na) + " vs " + std::to_string(nb) + ")");
  }

  /// sigma_1 must grow along a curve: a repeated or reversed stress is a transcription mistake.
  void strictly_increasing(std::string_view k, const std::vector<double>& v) const {
    for (std::size_t i = 1; i < v.size(); ++i)
      if (!(v[i] > v[i - 1]))
        throw InputError(at(k).index(i).str(), "must be greater than " + std::string(k) + "[" +
                                                   std::to_string(i - 1) + "] = " + num(v[i - 1]) +
                                                   " (strictly increasing within a curve), got " + num(v[i]));
  }

private:
  static std::string unit_suffix(const Range& r) {
    return r.unit.empty() ? "" : " (" + std::string(r.unit) + ")";
  }

  static double number_at(const Json& v, const Loc& where, const Range& r) {
    if (!v.is_number()) throw InputError(where.str(), "must be a number" + unit_suffix(r));
    const double d = v.get<double>();
    check_range(d, r, where);
    return d;
  }

  static UncertaintyOrigin origin_at(const Json& v, const Loc& where) {
    if (v.is_string()) {
      const auto& s = v.get_ref<const std::string&>();
      for (const auto o :
           {UncertaintyOrigin::reading, UncertaintyOrigin::scatter, UncertaintyOrigin::stated_default})
        if (s == to_string(o)) return o;
    }
    throw InputError(where.str(),
                     "must be one of \"reading\", \"scatter\", \"stated_default\", got " + v.dump());
  }

  const Json& j_;
  Loc loc_;
};

DataSource parse_source(const Obj& o) {
  const Json& v = o.get("source");
  if (v.is_string()) {
    const auto& s = v.get_ref<const std::string&>();
    for (const auto d : {DataSource::digitised, DataSource::table, DataSource::exact})
      if (s == to_string(d)) return d;
  }
  throw InputError(o.at("source").str(),
                   "must be one of \"digitised\", \"table\", \"exact\", got " + v.dump());
}

/// The fields every measurement has; `reading_key` carries the unit ("reading_uncertainty_kPa").
MeasurementInfo parse_info(const Obj& o, std::string_view reading_key, const Range& r, double to_si) {
  MeasurementInfo info;
  info.source = parse_source(o);
  info.reference = o.text("reference");
  info.reading_uncertainty = o.number(reading_key, r) * to_si;
  info.note = o.optional_text("note");
  return info;
}

/// Stress in the file (kPa) below another one: unconfined strength below consolidation stress.
void check_below_sigma_1(const Obj& o, std::string_view k, const std::vector<double>& s1,
                         const std::vector<double>& su) {
  for (std::size_t i = 0; i < su.size(); ++i)
    if (!(su[i] < s1[i]))
      throw InputError(o.at(k).index(i).str(),
                       "must be below sigma_1_kPa[" + std::to_string(i) + "] = " + num(s1[i]) +
                           " kPa (a sample cannot be stronger unconfined than the stress that consolidated "
                           "it), got " +
                           num(su[i]));
}

FlowFunctionCurve parse_flow_function(const Json& j, const Loc& loc) {
  const Obj o(j, loc,
              {"source", "reference", "reading_uncertainty_kPa", "sigma_1_kPa", "sigma_u_kPa",
               "sigma_u_uncertainty_kPa", "sigma_u_uncertainty_origin", "note"});
  FlowFunctionCurve c;
  c.info = parse_info(o, "reading_uncertainty_kPa", uncertainty_kpa, pa_per_kpa);
  const auto s1 = o.numbers("sigma_1_kPa", stress_range);
  const auto su = o.numbers("sigma_u_kPa", stress_range);
  o.same_length("sigma_1_kPa", s1.size(), "sigma_u_kPa", su.size());
  o.strictly_increasing("sigma_1_kPa", s1);
  check_below_sigma_1(o, "sigma_u_kPa", s1, su);
  const auto u = o.per_point("sigma_u_uncertainty_kPa", "sigma_1_kPa", s1.size(), uncertainty_kpa);
  const auto origin = o.origins("sigma_u_uncertainty_origin", "sigma_1_kPa", s1.size());
  for (std::size_t i = 0; i < s1.size(); ++i)
    c.points.push_back({s1[i] * pa_per_kpa, su[i] * pa_per_kpa, u[i] * pa_per_kpa, origin[i]});
  return c;
}

BulkDensityCurve parse_bulk_density(const Json& j, const Loc& loc, double density_bound,
                                    const std::string& bound_name) {
  const Obj o(j, loc,
              {"source", "reference", "reading_uncertainty_kg_m3", "sigma_1_kPa", "density_kg_m3",
               "density_uncertainty_kg_m3", "density_uncertainty_origin", "note"});
  BulkDensityCurve c;
  c.info = parse_info(o, "reading_uncertainty_kg_m3", uncertainty_density, 1.0);
  const auto s1 = o.numbers("sigma_1_kPa", stress_range);
  const Range density{0, density_bound, true, false, "kg/m3", bound_name};
  const auto rho = o.numbers("density_kg_m3", density);
  o.same_length("sigma_1_kPa", s1.size(), "density_kg_m3", rho.size());
  o.strictly_increasing("sigma_1_kPa", s1);
  const auto u = o.per_point("density_uncertainty_kg_m3", "sigma_1_kPa", s1.size(), uncertainty_density);
  const auto origin = o.origins("density_uncertainty_origin", "sigma_1_kPa", s1.size());
  for (std::size_t i = 0; i < s1.size(); ++i)
    c.points.push_back({s1[i] * pa_per_kpa, rho[i], u[i], origin[i]});
  return c;
}

K0Measurement parse_k0(const Json& j, const Loc& loc) {
  const Obj o(j, loc,
              {"source", "reference", "reading_uncertainty", "vertical_stress_kPa", "k0", "k0_uncertainty",
               "k0_uncertainty_origin", "peak_strain", "note"});
  K0Measurement k;
  k.info = parse_info(o, "reading_uncertainty", uncertainty_dimensionless, 1.0);
  k.vertical_stress = o.number("vertical_stress_kPa", stress_range) * pa_per_kpa;
  k.k0 = o.number("k0", k0_range);
  k.k0_uncertainty = o.number("k0_uncertainty", uncertainty_dimensionless);
  k.uncertainty_origin = o.origin("k0_uncertainty_origin");
  k.peak_strain = o.optional_number("peak_strain", strain_range);
  return k;
}

ConfinedStrain parse_confined_strain(const Json& j, const Loc& loc) {
  const Obj o(j, loc,
              {"source", "reference", "reading_uncertainty", "vertical_stress_kPa", "strain",
               "strain_uncertainty", "strain_uncertainty_origin", "note"});
  ConfinedStrain c;
  c.info = parse_info(o, "reading_uncertainty", uncertainty_dimensionless, 1.0);
  c.vertical_stress = o.number("vertical_stress_kPa", stress_range) * pa_per_kpa;
  c.strain = o.number("strain", strain_range);
  c.strain_uncertainty = o.number("strain_uncertainty", uncertainty_dimensionless);
  c.uncertainty_origin = o.origin("strain_uncertainty_origin");
  return c;
}

UnconfinedPeakCurve parse_unconfined_peaks(const Json& j, const Loc& loc) {
  const Obj o(j, loc,
              {"source", "reference", "reading_uncertainty_kPa", "sigma_1_kPa", "peak_sigma_u_kPa",
               "peak_sigma_u_uncertainty_kPa", "peak_sigma_u_uncertainty_origin", "strain_at_peak", "note"});
  UnconfinedPeakCurve c;
  c.info = parse_info(o, "reading_uncertainty_kPa", uncertainty_kpa, pa_per_kpa);
  const auto s1 = o.numbers("sigma_1_kPa", stress_range);
  const auto peak = o.numbers("peak_sigma_u_kPa", stress_range);
  const auto strain = o.numbers("strain_at_peak", strain_range);
  o.same_length("sigma_1_kPa", s1.size(), "peak_sigma_u_kPa", peak.size());
  o.same_length("sigma_1_kPa", s1.size(), "strain_at_peak", strain.size());
  o.strictly_increasing("sigma_1_kPa", s1);
  check_below_sigma_1(o, "peak_sigma_u_kPa", s1, peak);
  const auto u = o.per_point("peak_sigma_u_uncertainty_kPa", "sigma_1_kPa", s1.size(), uncertainty_kpa);
  const auto origin = o.origins("peak_sigma_u_uncertainty_origin", "sigma_1_kPa", s1.size());
  for (std::size_t i = 0; i < s1.size(); ++i)
    c.points.push_back({s1[i] * pa_per_kpa, peak[i] * pa_per_kpa, u[i] * pa_per_kpa, origin[i], strain[i]});
  return c;
}

constexpr std::string_view measurement_kinds[] = {"flow_function", "bulk_density", "k0", "confined_strain",
                                                  "unconfined_peaks"};

MoistureData parse_moisture(const Json& j, const Loc& loc, double density_bound,
                            const std::string& bound_name) {
  const Obj o(
      j, loc,
      {"mc_percent", "note", "flow_function", "bulk_density", "k0", "confined_strain", "unconfined_peaks"});
  MoistureData m;
  m.mc_percent = o.number("mc_percent", moisture_range);
  m.note = o.optional_text("note");
  if (o.has("flow_function")) {
    const Json& curves = o.get("flow_function");
    if (!curves.is_array() || curves.empty())
      throw InputError(o.at("flow_function").str(), "must be a non-empty array of curves");
    for (std::size_t i = 0; i < curves.size(); ++i) {
      m.flow_function.push_back(parse_flow_function(curves[i], o.at("flow_function").index(i)));
      // Two curves with one reference at one moisture content are the same data entered twice.
      for (std::size_t k = 0; k < i; ++k)
        if (m.flow_function[k].info.reference == m.flow_function[i].info.reference)
          throw InputError(o.at("flow_function").index(i).key("reference").str(),
                           "same reference as flow_function[" + std::to_string(k) +
                               "]: a flow function is listed twice at this moisture content");
    }
  }
  if (o.has("bulk_density"))
    m.bulk_density =
        parse_bulk_density(o.get("bulk_density"), o.at("bulk_density"), density_bound, bound_name);
  if (o.has("k0")) m.k0 = parse_k0(o.get("k0"), o.at("k0"));
  if (o.has("confined_strain"))
    m.confined_strain = parse_confined_strain(o.get("confined_strain"), o.at("confined_strain"));
  if (o.has("unconfined_peaks"))
    m.unconfined_peaks = parse_unconfined_peaks(o.get("unconfined_peaks"), o.at("unconfined_peaks"));
  if (m.flow_function.empty() && !m.bulk_density && !m.k0 && !m.confined_strain && !m.unconfined_peaks) {
    std::string kinds;
    for (const auto k : measurement_kinds) kinds += (kinds.empty() ? "" : ", ") + std::string(k);
    throw InputError(loc.str(), "holds no measurement (expected at least one of " + kinds + ")");
  }
  return m;
}

/// The units block must promise what the field names say: a file that claims MPa while its fields
/// are named *_kPa is contradictory, and silently trusting either half would scale the data by 1000.
void check_units(const Json& j, const Loc& loc) {
  static constexpr std::pair<std::string_view, std::string_view> units[] = {
      {"stress", "kPa"},
      {"density", "kg/m3"},
      {"moisture_content", "percent, dry basis"},
      {"strain", "dimensionless"}};
  const Obj o(j, loc, {"stress", "density", "moisture_content", "strain"});
  for (const auto& [key, want] : units) {
    const Json& v = o.get(key);
    if (!v.is_string() || v.get_ref<const std::string&>() != want)
      throw InputError(o.at(key).str(), "must be \"" + std::string(want) +
                                            "\" (the unit the field names state; convert the data, not the "
                                            "label), got " +
                                            v.dump());
  }
}

Provenance parse_provenance(const Json& j, const Loc& loc) {
  const Obj o(j, loc, {"source", "source_sha256", "source_about", "seed_paper", "thesis", "converted_by"});
  return {o.text("source"),
          o.optional_text("source_sha256"),
          o.optional_text("source_about"),
          o.optional_text("seed_paper"),
          o.optional_text("thesis"),
          o.optional_text("converted_by")};
}

std::vector<TestMethod> parse_methods(const Json& j, const Loc& loc) {
  const Obj o(j, loc, {"flow_function", "bulk_density", "k0", "confined_strain", "unconfined_peaks"});
  std::vector<TestMethod> out;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const Obj m(it.value(), o.at(it.key()), {"test", "notes"});
    out.push_back({it.key(), m.text("test"), m.texts("notes")});
  }
  return out;
}

std::string join_mc(const std::vector<double>& mc) {
  std::string s;
  for (const double v : mc) s += (s.empty() ? "" : ", ") + num(v);
  return s + " %";
}

void write_json(std::ostream& out, const Json& j, int indent) {
  const std::string pad(static_cast<std::size_t>(2 * (indent + 1)), ' ');
  const std::string close(static_cast<std::size_t>(2 * indent), ' ');
  if (j.is_object()) {
    if (j.empty()) {
      out << "{}";
      return;
    }
    out << "{\n";
    bool first = true;
    for (auto it = j.begin(); it != j.end(); ++it) {
      out << (first ? "" : ",\n") << pad << Json(it.key()).dump() << ": ";
      write_json(out, it.value(), indent + 1);
      first = false;
    }
    out << "\n" << close << "}";
  } else if (j.is_array()) {
    const bool flat = std::none_of(j.begin(), j.end(), [](const Json& e) { return e.is_structured(); });
    if (flat) {
      out << "[";
      for (std::size_t i = 0; i < j.size(); ++i) out << (i ? ", " : "") << j[i].dump();
      out << "]";
      return;
    }
    out << "[\n";
    for (std::size_t i = 0; i < j.size(); ++i) {
      out << (i ? ",\n" : "") << pad;
      write_json(out, j[i], indent + 1);
    }
    out << "\n" << close << "]";
  } else {
    out << j.dump();
  }
}

} // namespace

std::string_view to_string(DataSource s) {
  switch (s) {
  case DataSource::digitised:
    return "digitised";
  case DataSource::table:
    return "table";
  case DataSource::exact:
    return "exact";
  }
  return "?";
}

std::string_view to_string(UncertaintyOrigin o) {
  switch (o) {
  case UncertaintyOrigin::reading:
    return "reading";
  case UncertaintyOrigin::scatter:
    return "scatter";
  case UncertaintyOrigin::stated_default:
    return "stated_default";
  }
  return "?";
}

LabDataset parse_lab_data(const Json& j, const std::string& file) {
  const Loc root(file);
  const Obj o(j, root,
              {"format", "format_version", "name", "description", "provenance", "units",
               "solid_density_kg_m3", "solid_density_reference", "quoted_bulk_density_kg_m3", "particle_size",
               "notes", "methods", "moisture"});
  const Json& format = o.get("format");
  if (!format.is_string() || format.get_ref<const std::string&>() != format_name)
    throw InputError(o.at("format").str(),
                     "must be \"" + std::string(format_name) + "\", got " + format.dump());
  const Json& version = o.get("format_version");
  if (!version.is_number_integer() || version.get<long long>() != format_version)
    throw InputError(o.at("format_version").str(), "unsupported version " + version.dump() +
                                                       " (this program reads " +
                                                       std::to_string(format_version) + ")");
  check_units(o.get("units"), o.at("units"));

  LabDataset d;
  d.file = file;
  d.material.name = o.text("name");
  d.material.description = o.text("description");
  d.material.provenance = parse_provenance(o.get("provenance"), o.at("provenance"));
  if (o.has("particle_size")) {
    const Obj p(o.get("particle_size"), o.at("particle_size"), {"ept", "k0"});
    d.material.particle_size_ept = p.optional_text("ept");
    d.material.particle_size_k0 = p.optional_text("k0");
  }
  d.material.notes = o.texts("notes");
  if (o.has("methods")) d.material.methods = parse_methods(o.get("methods"), o.at("methods"));

  // The solid density is optional (not every source states one), but never without its source:
  // it decides whether model and lab agree as solid fractions (issue 28, finding 3).
  d.densities.solid = o.optional_number("solid_density_kg_m3", {0, max_solid_density, true, false, "kg/m3"});
  if (d.densities.solid) {
    if (!o.has("solid_density_reference"))
      throw InputError(o.at("solid_density_reference").str(),
                       "missing: solid_density_kg_m3 needs the place its source states it (\"seed paper "
                       "section 2.1\")");
    d.densities.solid_reference = o.text("solid_density_reference");
  } else if (o.has("solid_density_reference")) {
    throw InputError(o.at("solid_density_reference").str(), "given without solid_density_kg_m3");
  }
  // Without a solid density, densities are bounded only by the densest element.
  const double density_bound = d.densities.solid.value_or(max_solid_density);
  const std::string bound_name = d.densities.solid ? "the solid density" : "the densest element";
  d.densities.quoted_bulk =
      o.number("quoted_bulk_density_kg_m3", {0, density_bound, true, false, "kg/m3", bound_name});

  const Json& moisture = o.get("moisture");
  if (!moisture.is_array() || moisture.empty())
    throw InputError(o.at("moisture").str(), "must be a non-empty array of moisture contents");
  for (std::size_t i = 0; i < moisture.size(); ++i) {
    const Loc at = o.at("moisture").index(i);
    d.moisture.push_back(parse_moisture(moisture[i], at, density_bound, bound_name));
    // One entry per moisture content: then each kind of measurement has at most one set per MC,
    // and a calibration that looks a moisture content up finds everything measured there.
    for (std::size_t k = 0; k < i; ++k)
      if (d.moisture[k].mc_percent == d.moisture[i].mc_percent)
        throw InputError(at.key("mc_percent").str(),
                         "duplicate moisture content " + num(d.moisture[i].mc_percent) +
                             " % (also moisture[" + std::to_string(k) +
                             "]); put all measurements at one moisture content into one entry");
  }
  return d;
}

LabDataset load_lab_data(const std::string& path) {
  const std::string text = dem::io::read_text_file(path);
  Json j;
  try {
    j = Json::parse(text, dem::io::reject_duplicate_keys<Json>(path));
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path, std::string("invalid JSON: ") + e.what());
  }
  return parse_lab_data(j, path);
}

std::string describe(const LabDataset& d) {
  std::ostringstream s;
  const auto& m = d.material;
  s << m.name << ": " << m.description << "\n";
  s << "  file " << (d.file.empty() ? "(not from a file)" : d.file) << "; source " << m.provenance.source
    << "\n";
  s << "  solid density "
    << (d.densities.solid ? num(*d.densities.solid) + " kg/m3 (" + d.densities.solid_reference + ")"
                          : std::string("not stated (no lab solid fraction)"))
    << ", quoted bulk density " << num(d.densities.quoted_bulk) << " kg/m3\n";
  double lo = 100, hi = 0;
  for (const auto& e : d.moisture) lo = std::min(lo, e.mc_percent), hi = std::max(hi, e.mc_percent);
  s << "  " << d.moisture.size() << " moisture contents, " << num(lo) << " to " << num(hi)
    << " % (dry basis)\n";

  std::vector<double> mc_ff, mc_bd, mc_k0, mc_cs, mc_up;
  std::size_t ff_curves = 0, ff_points = 0, bd_points = 0, up_points = 0;
  double s1_lo = dem::unbounded, s1_hi = 0, k0_lo = dem::unbounded, k0_hi = 0;
  for (const auto& e : d.moisture) {
    if (!e.flow_function.empty()) mc_ff.push_back(e.mc_percent);
    for (const auto& c : e.flow_function) {
      ++ff_curves;
      ff_points += c.points.size();
      for (const auto& p : c.points) s1_lo = std::min(s1_lo, p.sigma_1), s1_hi = std::max(s1_hi, p.sigma_1);
    }
    if (e.bulk_density) mc_bd.push_back(e.mc_percent), bd_points += e.bulk_density->points.size();
    if (e.k0)
      mc_k0.push_back(e.mc_percent), k0_lo = std::min(k0_lo, e.k0->k0), k0_hi = std::max(k0_hi, e.k0->k0);
    if (e.confined_strain) mc_cs.push_back(e.mc_percent);
    if (e.unconfined_peaks) mc_up.push_back(e.mc_percent), up_points += e.unconfined_peaks->points.size();
  }
  if (!mc_ff.empty())
    s << "  flow function: " << ff_curves << " curves, " << ff_points << " points, sigma_1 "
      << num(s1_lo / 1e3) << "-" << num(s1_hi / 1e3) << " kPa, at MC " << join_mc(mc_ff) << "\n";
  if (!mc_bd.empty())
    s << "  bulk density: " << mc_bd.size() << " curves, " << bd_points << " points, at MC " << join_mc(mc_bd)
      << "\n";
  if (!mc_k0.empty())
    s << "  K0: " << mc_k0.size() << " tests, K0 " << num(k0_lo) << "-" << num(k0_hi) << ", at MC "
      << join_mc(mc_k0) << "\n";
  if (!mc_cs.empty())
    s << "  confined strain: " << mc_cs.size() << " tests, at MC " << join_mc(mc_cs) << "\n";
  if (!mc_up.empty()) s << "  unconfined peaks: " << up_points << " points, at MC " << join_mc(mc_up) << "\n";
  return s.str();
}

std::string format_lab_json(const nlohmann::ordered_json& j) {
  std::ostringstream s;
  write_json(s, j, 0);
  s << "\n";
  return s.str();
}

} // namespace calidem::data

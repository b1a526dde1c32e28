// `calidem contact-curve PARAMS.json OVERLAPS.csv`: one sphere-sphere EEPA contact driven through
// a prescribed overlap history, printed as CSV (overlap,force,plastic_overlap,branch); PARAMS may
// hold the EEPA "rules" object (dem/contact/eepa.hpp) beside the numbers. It shows
// the hysteresis loop a parameter set produces before a calibration is spent on it. The column
// names are a public contract.
#include "calibration/cli/commands.hpp"
#include "calibration/cli/options.hpp"
#include "dem/contact/contact_geometry.hpp"
#include "dem/contact/eepa.hpp"
#include "dem/input_error.hpp"
#include "dem/io/text_file.hpp"
#include "dem/param_fields.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include <nlohmann/json.hpp>

namespace calidem::cli {
namespace {

struct SphereRadii {
  double radius_1 = 0; // m
  double radius_2 = 0; // m
};

const std::array<dem::Field<SphereRadii>, 2>& radii_fields() {
  static const std::array<dem::Field<SphereRadii>, 2> f{{
      {"radius_1", "m", &SphereRadii::radius_1, 0, dem::unbounded, true, std::nullopt, "radius of sphere 1"},
      {"radius_2", "m", &SphereRadii::radius_2, 0, dem::unbounded, true, std::nullopt, "radius of sphere 2"},
  }};
  return f;
}

template <class P, std::size_t N>
bool has_field(const std::array<dem::Field<P>, N>& fields, std::string_view key) {
  for (const auto& f : fields)
    if (f.name == key) return true;
  return false;
}

struct CurveInput {
  dem::EepaParams eepa;
  SphereRadii radii;
};

std::istringstream open_input(const std::string& file) {
  return std::istringstream(dem::io::read_text_file(file));
}

CurveInput read_params(const std::string& file) {
  std::istringstream in = open_input(file);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in, dem::io::reject_duplicate_keys(file));
  } catch (const nlohmann::json::parse_error& e) {
    throw dem::InputError(file, std::string("invalid JSON: ") + e.what());
  }
  if (!j.is_object()) throw dem::InputError(file, "must be a JSON object");
  // One object holds the keys of two descriptors. Split it so that each half is parsed and
  // range-checked by its own descriptor, but reject unknown keys against both.
  nlohmann::json eepa = nlohmann::json::object(), radii = nlohmann::json::object();
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (has_field(radii_fields(), it.key())) {
      radii[it.key()] = it.value();
    } else if (has_field(dem::EepaParams::fields(), it.key()) || it.key() == "rules") {
      eepa[it.key()] = it.value();
    } else {
      std::string allowed;
      for (const auto& f : dem::EepaParams::fields()) allowed += std::string(f.name) + ", ";
      for (const auto& f : radii_fields()) allowed += std::string(f.name) + ", ";
      allowed += "rules, ";
      allowed.resize(allowed.size() - 2);
      throw dem::InputError(file + "." + it.key(), "unknown key (allowed: " + allowed + ")");
    }
  }
  return {dem::parse_eepa_params(eepa, file), dem::parse_fields(radii, file, radii_fields())};
}

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t\r") - first + 1);
}

/// The overlaps of OVERLAPS.csv, each finite and in [-reach, reach] m.
std::vector<double> read_overlaps(const std::string& file, double reach) {
  std::istringstream in = open_input(file);
  std::string line;
  std::size_t number = 1;
  if (!std::getline(in, line))
    throw dem::InputError(file + ":1", "empty file, expected the header line 'overlap'");
  if (trim(line) != "overlap")
    throw dem::InputError(file + ":1", "header must be 'overlap', got '" + std::string(trim(line)) + "'");
  std::vector<double> overlaps;
  while (std::getline(in, line)) {
    ++number;
    const std::string where = file + ":" + std::to_string(number);
    const std::string_view text = trim(line);
    // from_chars rejects the leading '+' that other CSV writers may emit
    const bool plus = text.starts_with('+');
    const std::string_view digits = plus ? text.substr(1) : text;
    double d = 0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), d);
    if (ec == std::errc::result_out_of_range)
      throw dem::InputError(where, "overlap '" + std::string(text) + "' is out of the range of a double");
    if (digits.empty() || ec != std::errc{} || end != digits.data() + digits.size() ||
        (plus && digits.starts_with('-')))
      throw dem::InputError(where, "expected one overlap in m, got '" + std::string(text) + "'");
    if (!std::isfinite(d))
      throw dem::InputError(where, "overlap must be finite, got '" + std::string(text) + "'");
    if (std::abs(d) > reach)
      throw dem::InputError(where, "overlap " + std::string(text) + " m is outside the allowed range " +
                                       describe({-reach, reach}, "m") +
                                       " (|overlap| <= radius_1 + radius_2)");
    overlaps.push_back(d);
  }
  if (in.bad()) throw dem::InputError(file, "read error");
  return overlaps;
}

struct CurveFiles {
  std::string params;
  std::string overlaps;
};

int run_contact_curve(const CurveFiles& files) {
  const CurveInput input = read_params(files.params);
  const double r1 = input.radii.radius_1, r2 = input.radii.radius_2;
  // An overlap of r1 + r2 puts the centres together; no contact reaches past that, and a gap
  // as wide is far outside the adhesive range. Beyond, the force is meaningless (1e308: inf).
  const std::vector<double> overlaps =
      read_overlaps(files.overlaps, r1 + r2); // all read first: no partial output
  const dem::EepaNormal model(input.eepa);
  dem::ContactGeometry g{0, r1, r2, dem::effective(r1, r2), 1.0}; // kg: the EEPA force ignores mass
  dem::EepaHistory history;
  std::printf("overlap,force,plastic_overlap,branch\n");
  for (const double d : overlaps) {
    g.overlap = d;
    const auto r = model.evaluate(g, history);
    history = r.history;
    const std::string_view branch = dem::to_string(r.branch);
    std::printf("%.17g,%.17g,%.17g,%.*s\n", d, r.normal.force, model.plastic_overlap(history),
                int(branch.size()), branch.data());
  }
  if (std::fflush(stdout) != 0 || std::ferror(stdout))
    throw std::runtime_error("cannot write to standard output");
  return 0;
}

} // namespace

Command add_contact_curve(CLI::App& app) {
  auto* sub = app.add_subcommand("contact-curve", "EEPA force along an overlap history (CSV)");
  const auto files = std::make_shared<CurveFiles>();
  sub->add_option(
         "PARAMS.json", files->params,
         "k1, k2, f0, n, x, surface_energy, radius_1, radius_2 (SI; f0, n, x, surface_energy optional)")
      ->type_name("FILE")
      ->required();
  sub->add_option("OVERLAPS.csv", files->overlaps,
                  "header 'overlap', then one overlap a line, m, |overlap| <= radius_1 + radius_2")
      ->type_name("FILE")
      ->required();
  return {sub, [files](const Args&) { return run_contact_curve(*files); }};
}

} // namespace calidem::cli

#pragma once
// The laboratory data a calibration is fitted to: one file per material (experiments_data/*.json,
// format documented in README.md "Lab data format"), loaded into the value types below.
//
// Units: the files hold kPa and kg/m3 with the unit in every field name (sigma_1_kPa); the types
// hold SI (Pa, kg/m3). Moisture content is kept in percent on a dry basis (mass of water over mass
// of dry solid, x 100) everywhere, files and types alike: the sources print it so, and keeping
// the printed numbers (5.68, not 0.0568) lets a calibration match moisture contents exactly.
//
// Each measurement keeps its own moisture content: the kinds were measured on different samples
// (bulk density at MC 0.05, 1.33, ...; flow function at 1, 2, 4, 6; K0 at 0.20, 5.68, 8.63) and
// nothing is interpolated. Choosing which moisture contents to use is the calibration's job.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace calidem::data {

/// Where a number comes from.
enum class DataSource {
  digitised, // read off a published figure; its reading uncertainty is stated
  table,     // printed in a table: exact as printed (reading uncertainty = printing resolution)
  exact,     // the laboratory's own records
};

/// Why an uncertainty has the value it has.
enum class UncertaintyOrigin {
  reading,        // the digitisation or printing resolution alone
  scatter,        // the experimental scatter (error bar, standard deviation of repeats)
  stated_default, // a documented default where the source gives no number (see the file's notes)
};

std::string_view to_string(DataSource s);
std::string_view to_string(UncertaintyOrigin o);

/// What every measurement carries besides its numbers.
struct MeasurementInfo {
  DataSource source = DataSource::digitised;
  std::string reference;          // where in the source: "seed paper Figure 6"
  double reading_uncertainty = 0; // in the SI unit of the measured quantity (Pa, kg/m3 or 1)
  std::string note;               // empty if none
};

/// One point of a flow function: unconfined yield strength after consolidation to sigma_1.
struct FlowFunctionPoint {
  double sigma_1 = 0;             // Pa, consolidation stress
  double sigma_u = 0;             // Pa, unconfined yield strength
  double sigma_u_uncertainty = 0; // Pa, one standard uncertainty of sigma_u
  UncertaintyOrigin uncertainty_origin = UncertaintyOrigin::reading;
};

/// A flow-function curve; sigma_1 strictly increasing, sigma_u < sigma_1 at every point.
struct FlowFunctionCurve {
  MeasurementInfo info;
  std::vector<FlowFunctionPoint> points;
};

/// Bulk density of the consolidated sample in confined compression.
struct BulkDensityPoint {
  double sigma_1 = 0;             // Pa, vertical stress
  double density = 0;             // kg/m3, in (0, solid density]
  double density_uncertainty = 0; // kg/m3
  UncertaintyOrigin uncertainty_origin = UncertaintyOrigin::reading;
};

struct BulkDensityCurve {
  MeasurementInfo info;
  std::vector<BulkDensityPoint> points; // sigma_1 strictly increasing
};

/// Lateral pressure ratio K0 = horizontal / vertical stress during loading.
struct K0Measurement {
  MeasurementInfo info;
  double vertical_stress = 0; // Pa, at which K0 was read
  double k0 = 0;              // 1, in (0, 2]
  double k0_uncertainty = 0;  // 1
  UncertaintyOrigin uncertainty_origin = UncertaintyOrigin::stated_default;
  std::optional<double> peak_strain; // 1, the test's peak vertical strain if reported
};

/// Vertical strain reached in confined compression at one vertical stress.
struct ConfinedStrain {
  MeasurementInfo info;
  double vertical_stress = 0;    // Pa
  double strain = 0;             // 1
  double strain_uncertainty = 0; // 1
  UncertaintyOrigin uncertainty_origin = UncertaintyOrigin::reading;
};

/// Peak of one unconfined stress-strain curve per consolidation stress (single tests, not the
/// mean of repeats that makes a flow-function point).
struct UnconfinedPeakPoint {
  double sigma_1 = 0;                  // Pa
  double peak_sigma_u = 0;             // Pa
  double peak_sigma_u_uncertainty = 0; // Pa
  UncertaintyOrigin uncertainty_origin = UncertaintyOrigin::reading;
  double strain_at_peak = 0; // 1, axial strain at the peak
};

struct UnconfinedPeakCurve {
  MeasurementInfo info;
  std::vector<UnconfinedPeakPoint> points; // sigma_1 strictly increasing
};

/// Everything measured at one moisture content. At least one measurement is present; flow
/// functions may come as several curves (different figures or readings, distinct references).
struct MoistureData {
  double mc_percent = 0; // percent, dry basis, in [0, 100]; unique within a dataset
  std::vector<FlowFunctionCurve> flow_function;
  std::optional<BulkDensityCurve> bulk_density;
  std::optional<K0Measurement> k0;
  std::optional<ConfinedStrain> confined_strain;
  std::optional<UnconfinedPeakCurve> unconfined_peaks;
  std::string note;
};

struct Provenance {
  std::string source;        // the data's origin (file, laboratory, publication); required
  std::string source_sha256; // of the source file, when converted from one
  std::string source_about;  // the source's own description
  std::string seed_paper;    // the publication the data were reported in
  std::string thesis;
  std::string converted_by; // the script that produced this file
};

/// How one kind of measurement was made ("methods" block of the file).
struct TestMethod {
  std::string kind; // flow_function, bulk_density, k0, confined_strain or unconfined_peaks
  std::string test; // the procedure in words
  std::vector<std::string> notes;
};

struct Material {
  std::string name; // "KPRS"
  std::string description;
  Provenance provenance;
  std::string particle_size_ept; // size fraction tested in the powder tester; empty if not given
  std::string particle_size_k0;  // size fraction tested in the K0 tester; empty if not given
  std::vector<std::string> notes;
  std::vector<TestMethod> methods; // in file order
};

struct Densities {
  // kg/m3, the solid (particle) density of the lab material; none where the file states none.
  // The lab's solid fraction is a bulk density over it (a study may compare solid fractions).
  std::optional<double> solid;
  std::string solid_reference; // where the source states it ("seed paper section 2.1"); with solid
  double quoted_bulk = 0;      // kg/m3, the bulk density quoted for the material, in (0, solid]
};

struct LabDataset {
  std::string file; // the path it was loaded from (for messages and reports)
  Material material;
  Densities densities;
  std::vector<MoistureData> moisture; // in file order
};

/// Reads and validates a lab data file. Any problem throws dem::InputError naming the file and the
/// field: "kprs.json: moisture[2].flow_function[0].sigma_u_kPa[1]: must be > 0 kPa, got -2".
LabDataset load_lab_data(const std::string& path);

/// The same from parsed JSON; `file` prefixes messages. Used to validate a file before writing it.
LabDataset parse_lab_data(const nlohmann::ordered_json& j, const std::string& file);

/// A few lines for a person: material, densities, which moisture contents each kind covers.
std::string describe(const LabDataset& d);

/// The file layout of experiments_data/*.json: objects indented by two, arrays of numbers or
/// strings on one line, so that a curve reads as one row (the same as convert_shared.py writes).
std::string format_lab_json(const nlohmann::ordered_json& j);

} // namespace calidem::data

#pragma once
// A calibration study (studies/*.json; format in README "Calibration"): which lab data, which
// moisture contents and measurements, which parameters are free (bounds, scaling, shared across
// moisture contents or one per moisture content), which are fixed, the model and its fidelity,
// the misfit's weights and uncertainties, and the two-stage search. Parsed and checked in full
// before anything runs; every problem is a dem::InputError naming the file and the field.
#include "calibration/calib/bayes_settings.hpp"
#include "calibration/calib/parameters.hpp"
#include "calibration/data/lab_data.hpp"
#include "dem/io/text_file.hpp"

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace calidem::calib {

struct FreeParameter {
  const Parameter* parameter = nullptr; // what it sets (parameters())
  std::string name;                     // its short name (a study may write the path instead)
  double lower = 0;                     // SI, lower < upper
  double upper = 0;                     //
  bool log = false;                     // search log(value) (bounds then > 0)
  bool per_moisture = false;
  std::optional<double> start; // SI; the centre of the (scaled) box if absent
};

/// The lab points one fitted moisture content is compared with (SI).
struct MoistureTarget {
  double mc_percent = 0;
  std::vector<data::FlowFunctionPoint> flow_function; // every curve at this MC, by sigma_1
  std::optional<double> bulk_density_mc;              // the MC the bulk density comes from
  std::vector<data::BulkDensityPoint> bulk_density;
  std::optional<double> k0_mc;
  std::optional<data::K0Measurement> k0;
  std::vector<double> sigma_1;         // Pa, where the model is evaluated (the flow function's sigma_1)
  double k0_stress = 50e3;             // Pa
  std::map<std::size_t, double> start; // index in Study::free -> SI start of a per-moisture parameter
};

struct SearchStage {
  std::string algorithm = "none"; // global: DIRECT_L, CRS2, ISRES; local: BOBYQA, COBYLA, SBPLX
  int max_evaluations = 0;
  double xtol_rel = 0, ftol_rel = 0, ftol_abs = 0; // 0: not used
  double initial_step = 0.1;                       // local: in the unit box of the scaled parameters
};

struct Measurements {
  bool flow_function = true, bulk_density = true, k0 = true;
};

struct Weights {
  double flow_function = 1, bulk_density = 1, k0 = 1;
};

/// What a bulk-density term compares: the densities (kg/m3), or the solid fractions (1), each
/// side's density over its own particle density (the lab material's solid density, the model's
/// particle density).
enum class DensityMeasure { bulk_density, solid_fraction };

struct Study {
  std::string name;
  std::string file;              // the study file (for messages and the report)
  nlohmann::json source;         // its parsed contents
  std::string model = "standin"; // "standin" or "lab"
  std::string fidelity = "reduced";
  nlohmann::json test_spec = nlohmann::json::object(); // lab model: overrides of the fidelity preset
  double standin_noise = 0;
  double standin_delay_s = 0; // s, the stand-in's sleep per evaluation ("standin": {"delay_s"})
  std::string lab_data_file;
  data::LabDataset lab_data;
  Measurements measurements;
  Weights weights;
  DensityMeasure density_measure = DensityMeasure::bulk_density; // "density_measure"; omitted at the default
  double model_particle_density = lab::ParticleSpec{}.density;   // kg/m3, the test spec's particles.density
  bool uncertainty_from_data = true;                             // else default_relative for every point
  double default_relative_uncertainty = 0.05;
  std::vector<MoistureTarget> moisture;
  std::vector<FreeParameter> free;
  lab::ContactSpec fixed; // Table 2 defaults, overridden by "fixed"
  std::vector<Setting>
      fixed_derived; // applied again after the free values (a fixed lambda_p follows a free k1)
  std::uint64_t seed = 1;
  int replicates = 1;                  // evaluations of the fitted point with seeds seed, seed+1, ...
  std::string search_method = "nlopt"; // "nlopt": global and local stages; "bayes": bayes below
  SearchStage global, local;
  BayesSettings bayes;
  double failure_penalty = 1e6;
  int threads = 0; // lab model: DEM threads per evaluation (0: all)

  /// Whether any free parameter is shared: then all moisture contents form one problem.
  bool joint() const;
};

Study parse_study(const nlohmann::json& j, const std::string& file);
Study load_study(const std::string& file);

/// The free-parameter list alone (also used by the sensitivity study); `path` names the array.
std::vector<FreeParameter> parse_free_parameters(const nlohmann::json& j, const std::string& path);
/// "fixed": {name or path: value (SI)} over the Table 2 defaults, and the derived ones among them.
struct FixedValues {
  lab::ContactSpec contact;
  std::vector<Setting> derived;
};
FixedValues parse_fixed(const nlohmann::json& j, const std::string& path,
                        const std::vector<FreeParameter>& free);

/// Reads a JSON file; a missing or malformed file is an InputError naming it.
using dem::io::read_json_file;

} // namespace calidem::calib

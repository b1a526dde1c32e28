#include "calibration/calib/evaluation_store.hpp"

#include "calibration/lab/ept.hpp"
#include "calibration/lab/run_folder.hpp"
#include "dem/input_error.hpp"
#include "dem/io/durable_file.hpp"
#include "dem/io/hdf5_file.hpp"
#include "dem/io/sealed_file.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

namespace calidem::calib {

namespace fs = std::filesystem;
using dem::io::Hdf5File;
using dem::io::Hdf5Group;

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr const char* format_name = "calidem-evaluations";
constexpr int format_version = 1;
constexpr std::string_view seal_tag = "calidem-evaluations-sha256";

/// Level results as LabTestModel reads them (the typed level of the run folder, so a stored
/// value is bitwise the value a run folder gives).
void add_level(StoredEvaluation& e, const lab::EptLevel& level) {
  e.outputs.sigma_u.push_back(level.sigma_u);
  e.outputs.bulk_density.push_back(level.bulk_density);
  e.lateral_ratio.push_back(level.K);
  e.aspect_ratio.push_back(level.aspect_ratio);
}

void add_cost(StoredEvaluation& e, const std::vector<lab::StageLog>& stages) {
  for (const auto& s : stages) {
    e.wall_s += s.wall_seconds;
    e.steps += static_cast<double>(s.steps);
  }
}

} // namespace

const StoredEvaluation* EvaluationStore::find(const std::string& name, const nlohmann::json& spec) const {
  const auto it = evaluations_.find(name);
  if (it == evaluations_.end() ||
      lab::output::spec_identity(it->second.spec) != lab::output::spec_identity(spec))
    return nullptr;
  return &it->second;
}

std::optional<StoredEvaluation> read_run_folder(const std::string& dir) {
  const std::string config_path = (fs::path(dir) / "config.json").string();
  if (!fs::exists(config_path)) return std::nullopt;
  StoredEvaluation e;
  e.spec = lab::output::reading(config_path, [&] { return lab::output::read_json(config_path).at("spec"); });
  if (lab::ept_finished(dir)) {
    const lab::EptResult result = lab::ept_result(dir);
    for (const auto& level : result.levels) add_level(e, level);
    if (result.k0_from_loading) e.outputs.k0 = result.k0_from_loading->K;
    e.wall_s = result.cost.wall_s;
    e.steps = result.cost.steps;
    return e;
  }
  const auto failure = lab::ept_failure(dir);
  if (!failure) return std::nullopt;
  const auto levels = lab::output::reading(config_path, [&] { return e.spec.at("sigma_1_kPa").size(); });
  StoredEvaluation f = failed_run(dir, *failure, levels);
  f.spec = std::move(e.spec);
  return f;
}

StoredEvaluation failed_run(const std::string& dir, const lab::EptFailure& failure, std::size_t levels) {
  StoredEvaluation e;
  e.failed = true;
  e.error = failure.error.empty() ? "?" : failure.error;
  const auto finished = std::min(levels, static_cast<std::size_t>(std::max(failure.levels_finished, 0)));
  for (std::size_t k = 0; k < finished; ++k) {
    const lab::EptLevel level = lab::ept_level(dir, static_cast<int>(k));
    add_level(e, level);
    add_cost(e, level.stages);
  }
  for (std::size_t k = finished; k < levels; ++k) {
    e.outputs.sigma_u.push_back(nan);
    e.outputs.bulk_density.push_back(nan);
    e.lateral_ratio.push_back(nan);
    e.aspect_ratio.push_back(nan);
  }
  if (failure.k0_from_loading) e.outputs.k0 = failure.k0_from_loading->K;
  return e;
}

std::shared_ptr<const EvaluationStore> store_in(const std::string& runs_dir) {
  const std::string path = (fs::path(runs_dir) / "evaluations.h5").string();
  if (!fs::exists(path)) return nullptr;
  return std::make_shared<const EvaluationStore>(EvaluationStore::read(path));
}

ArchiveCounts archive_run_folders(const std::string& evaluations_dir, EvaluationStore& store) {
  ArchiveCounts n;
  if (!fs::is_directory(evaluations_dir))
    throw dem::InputError(evaluations_dir, "is not a folder of evaluation run folders (eval_*)");
  std::vector<fs::path> folders;
  for (const auto& d : fs::directory_iterator(evaluations_dir))
    if (d.is_directory() && d.path().filename().string().rfind("eval_", 0) == 0) folders.push_back(d.path());
  std::sort(folders.begin(), folders.end()); // messages in a stable order
  for (const auto& d : folders) {
    if (d.filename().string().find(".damaged-") != std::string::npos) {
      ++n.aside;
      continue;
    }
    auto e = read_run_folder(d.string());
    if (!e) {
      ++n.unfinished;
      continue;
    }
    ++(e->failed ? n.failed : n.finished);
    store.add(d.filename().string(), std::move(*e));
  }
  return n;
}

void EvaluationStore::write(const std::string& path) const {
  Hdf5File f = Hdf5File::create_in_memory(path);
  Hdf5Group root = f.root();
  root.set_attribute("format", format_name);
  root.set_attribute("format_version", static_cast<double>(format_version));
  root.set_attribute("units", "stresses Pa, densities kg/m^3, K and aspect ratio 1, wall time s");
  Hdf5Group all = root.create_group("evaluations");
  for (const auto& [name, e] : evaluations_) {
    Hdf5Group g = all.create_group(name);
    g.write_string("spec", e.spec.dump());
    g.set_attribute("status", e.failed ? "failed" : "finished");
    if (e.failed) g.write_string("error", e.error);
    g.set_attribute("k0", e.outputs.k0.value_or(nan));
    g.set_attribute("wall_s", e.wall_s);
    g.set_attribute("steps", e.steps);
    g.write_dataset<double>("sigma_u_Pa", e.outputs.sigma_u);
    g.write_dataset<double>("bulk_density_kg_m3", e.outputs.bulk_density);
    g.write_dataset<double>("lateral_ratio", e.lateral_ratio);
    g.write_dataset<double>("aspect_ratio", e.aspect_ratio);
  }
  dem::io::write_file_atomically(path, dem::io::seal(f.image(), seal_tag));
}

EvaluationStore EvaluationStore::read(const std::string& path) {
  const std::string bytes = dem::io::read_file(path);
  if (dem::io::check_seal(bytes, seal_tag) != dem::io::Seal::good)
    throw dem::InputError(path, "not a calidem evaluation store, or damaged: its last line is not the "
                                "SHA-256 of its contents (remake it with calidem archive)");
  EvaluationStore store;
  try {
    const Hdf5File f = Hdf5File::open_image(path, bytes);
    const Hdf5Group root = f.root();
    if (!root.has_attribute("format") || root.string_attribute("format") != format_name)
      throw dem::InputError(path, std::string("not an evaluation store (attribute format is not ") +
                                      format_name + ")");
    const double version = root.double_attribute("format_version");
    if (!(version >= 1 && version <= format_version))
      throw dem::InputError(path, "evaluation store format version " + dem::format_number(version) +
                                      " is newer than this calidem reads (1 to " +
                                      std::to_string(format_version) + ")");
    const Hdf5Group all = root.open_group("evaluations");
    for (const auto& name : all.children()) {
      const Hdf5Group g = all.open_group(name);
      StoredEvaluation e;
      e.spec = nlohmann::json::parse(g.open_dataset("spec").read_string());
      e.failed = g.string_attribute("status") == "failed";
      if (e.failed) e.error = g.open_dataset("error").read_string();
      const double k0 = g.double_attribute("k0");
      if (!std::isnan(k0)) e.outputs.k0 = k0;
      e.wall_s = g.double_attribute("wall_s");
      e.steps = g.double_attribute("steps");
      e.outputs.sigma_u = g.open_dataset("sigma_u_Pa").read<double>();
      e.outputs.bulk_density = g.open_dataset("bulk_density_kg_m3").read<double>();
      e.lateral_ratio = g.open_dataset("lateral_ratio").read<double>();
      e.aspect_ratio = g.open_dataset("aspect_ratio").read<double>();
      store.evaluations_[name] = std::move(e);
    }
  } catch (const dem::io::Hdf5Error& e) {
    throw dem::InputError(path, std::string("not a readable evaluation store: ") + e.what());
  } catch (const nlohmann::json::exception& e) {
    throw dem::InputError(path, std::string("an evaluation's spec is not JSON: ") + e.what());
  }
  return store;
}

} // namespace calidem::calib

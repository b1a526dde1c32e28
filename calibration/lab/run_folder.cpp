#include "calibration/lab/run_folder.hpp"

#include "calibration/lab/provenance.hpp"
#include "calibration/lab/result_json.hpp"
#include "dem/io/durable_file.hpp"
#include "dem/io/hdf5_file.hpp"
#include "dem/io/run_record.hpp"

#include <filesystem>

namespace calidem::lab {

namespace fs = std::filesystem;

namespace output {

void write_json(const std::string& path, const nlohmann::json& j) {
  dem::io::write_file_atomically(path, j.dump(1) + '\n');
}

nlohmann::json read_json(const std::string& path) {
  try {
    return nlohmann::json::parse(dem::io::read_file(path));
  } catch (const dem::io::IoError& e) {
    if (dem::io::is_missing_or_not_a_file(e)) throw DamagedRunFile(path, e.what());
    throw;
  } catch (const nlohmann::json::parse_error& e) {
    throw DamagedRunFile(path, std::string("not valid JSON: ") + e.what());
  }
}

dem::io::Restored load_checkpoint(const std::string& path, const dem::ContactModel& model,
                                  nlohmann::json& config) {
  try {
    auto r = dem::io::load_checkpoint(path, model);
    config = nlohmann::json::parse(r.run_config_json);
    return r;
  } catch (const dem::io::IoError& e) {
    if (dem::io::is_missing_or_not_a_file(e)) throw DamagedRunFile(path, e.what());
    throw;
  } catch (const dem::io::Hdf5Error& e) {
    throw DamagedRunFile(path, e.what());
  } catch (const dem::InputError& e) {
    throw DamagedRunFile(path, e.what());
  } catch (const nlohmann::json::exception& e) {
    throw DamagedRunFile(path, e.what());
  }
}

std::unique_ptr<dem::io::RunRecord> open_record(const RunOptions& o, const std::string& name,
                                                const TestSpec& spec) {
  if (!o.records) return nullptr;
  dem::io::RunRecordOptions ro;
  ro.sample_interval = spec.protocol.sample_interval;
  return std::make_unique<dem::io::RunRecord>((fs::path(o.output_dir) / name).string(), spec.to_json().dump(),
                                              ro);
}

std::string config_path(const std::string& dir) {
  return (fs::path(dir) / "config.json").string();
}

std::string summary_path(const std::string& dir) {
  return (fs::path(dir) / "summary.json").string();
}

std::string failure_path(const std::string& dir) {
  return (fs::path(dir) / "failed.json").string();
}

std::string level_path(const std::string& dir, int k) {
  return (fs::path(dir) / ("level_" + std::to_string(k) + ".json")).string();
}

std::string checkpoint_path(const std::string& dir, int consolidated) {
  const std::string name =
      consolidated == 0 ? "rested.h5" : "sigma_1_" + std::to_string(consolidated - 1) + ".h5";
  return (fs::path(dir) / "checkpoints" / name).string();
}

std::optional<int> latest_checkpoint(const std::string& dir, int levels) {
  for (int n = levels; n >= 0; --n)
    if (fs::exists(checkpoint_path(dir, n))) return n;
  return std::nullopt;
}

nlohmann::json spec_identity(nlohmann::json spec) {
  if (!spec.is_object()) return spec;
  spec.erase("name");
  spec.erase("threads");
  if (spec.contains("protocol") && !spec["protocol"].contains("plateau_strain"))
    spec["protocol"]["plateau_strain"] = 0.0;
  return spec;
}

void prepare(const std::string& dir, const TestSpec& spec, const std::string& test) {
  fs::create_directories(fs::path(dir) / "checkpoints");
  // Files a run killed between a write and its rename left (write_file_atomically): this run is
  // the folder's one writer.
  for (const fs::path& d : {fs::path(dir), fs::path(dir) / "checkpoints"})
    for (const auto& e : fs::directory_iterator(d))
      if (e.path().extension() == ".tmp") fs::remove(e.path());
  const std::string path = config_path(dir);
  const nlohmann::json mine = {{"test", test}, {"spec", spec.to_json()}};
  // Provenance of the start is kept (not compared): a resumed run may be built from another
  // commit, and each level file names its own.
  if (fs::exists(path)) {
    const auto theirs = read_json(path);
    if (!theirs.is_object()) throw DamagedRunFile(path, "not a JSON object");
    if (theirs.value("test", "") != test ||
        spec_identity(theirs.value("spec", nlohmann::json())) != spec_identity(mine["spec"]))
      throw dem::InputError(dir, "holds a run of another configuration (see its config.json); choose another "
                                 "output folder or delete this one to start afresh");
    return;
  }
  nlohmann::json first = mine;
  first["started"] = provenance();
  write_json(path, first);
}

} // namespace output

bool ept_finished(const std::string& dir) {
  return fs::exists(output::summary_path(dir));
}

int ept_levels_written(const std::string& dir) {
  int k = 0;
  while (fs::exists(output::level_path(dir, k))) ++k;
  return k;
}

std::optional<EptFailure> ept_failure(const std::string& dir) {
  const std::string path = output::failure_path(dir);
  if (!fs::exists(path)) return std::nullopt;
  return output::reading(path, [&] { return ept_failure_from_json(output::read_json(path)); });
}

RecordedFailure recorded_failure(const std::string& dir, const EptFailure& failure) {
  return RecordedFailure(dir + ": an earlier run of this configuration failed (" + output::failure_path(dir) +
                         "; delete it to run again): " + (failure.error.empty() ? "?" : failure.error));
}

EptLevel ept_level(const std::string& dir, int k) {
  const std::string path = output::level_path(dir, k);
  return output::reading(path, [&] { return ept_level_from_json(output::read_json(path)); });
}

EptResult ept_result(const std::string& dir) {
  const std::string path = output::summary_path(dir);
  return output::reading(path, [&] { return ept_result_from_json(output::read_json(path)); });
}

} // namespace calidem::lab

#include "calibration/lab/k0.hpp"

#include "calibration/lab/cell.hpp"
#include "calibration/lab/procedures.hpp"
#include "calibration/lab/provenance.hpp"
#include "dem/io/checkpoint.hpp"
#include "dem/io/run_record.hpp"

#include <filesystem>
#include <optional>

namespace calidem::lab {

namespace fs = std::filesystem;

nlohmann::json run_k0(const TestSpec& spec, const RunOptions& options) {
  const TestSpec run = spec.scaled();
  const std::string& dir = options.output_dir;
  output::prepare(dir, spec, "k0");
  const dem::ContactModel model = contact_model(run.contact);
  StageRunner runner("k0[" + spec.name + "]", run.protocol, options.quiet, options.progress_every_s);
  runner.set_rebalance(options.rebalance);
  const std::string rested = (fs::path(dir) / "checkpoints" / "rested.h5").string();
  nlohmann::json stages = nlohmann::json::array();
  std::optional<Cell> cell;
  if (fs::exists(rested)) {
    nlohmann::json config;
    auto r = output::load_checkpoint(rested, model, config);
    stages = output::reading(rested, [&] { return config.at("stages"); });
    cell.emplace(run, std::move(r.world));
    runner.report(*cell, "resume", "from " + rested);
  } else {
    cell.emplace(run);
    auto record = output::open_record(options, "fill.h5", run);
    runner.set_record(record.get());
    for (const auto& s : fill_and_rest(*cell, run, runner)) stages.push_back(s.to_json());
    if (record) record->close();
    runner.set_record(nullptr);
    dem::io::save_checkpoint(cell->world(), rested, nlohmann::json{{"stages", stages}}.dump());
  }
  auto record = output::open_record(options, "compression.h5", run);
  runner.set_record(record.get());
  const double h0 = cell->height();
  Curve loading, unloading;
  ConfinedState at_target{};
  stages.push_back(confined_load(*cell, run, runner, run.k0_stress, loading, at_target, "loading").to_json());
  stages.push_back(confined_unload(*cell, run, runner, unloading).to_json());
  runner.set_record(nullptr);
  if (record) record->close();

  StageCost cost;
  cost.add(stages);
  nlohmann::json summary = {
      {"test", "k0"},
      {"provenance", provenance()},
      {"name", spec.name},
      {"fidelity", spec.fidelity},
      {"spec", spec.to_json()},
      {"simulated", run.to_json()},
      {"units", "stresses kPa, lengths m, densities kg/m^3, times s; strain and K dimensionless"},
      {"k0", at_target.lateral_ratio()},
      {"at_target", at_target.to_json()},
      {"initial_height_m", h0},
      {"loading", curve_to_json(loading, h0)},
      {"unloading", curve_to_json(unloading, h0)},
      {"stages", stages},
      {"cost", {{"wall_s", cost.wall_s}, {"steps", cost.steps}}},
  };
  output::write_json(output::summary_path(dir), summary);
  return summary;
}

} // namespace calidem::lab

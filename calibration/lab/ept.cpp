#include "calibration/lab/ept.hpp"

#include "calibration/lab/cell.hpp"
#include "calibration/lab/procedures.hpp"
#include "calibration/lab/result_json.hpp"
#include "calibration/lab/stage.hpp"
#include "dem/io/checkpoint.hpp"
#include "dem/io/run_record.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <optional>
#include <system_error>

namespace calidem::lab {

namespace fs = std::filesystem;
using nlohmann::json;

LinearFit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  LinearFit f;
  const auto n = static_cast<Eigen::Index>(x.size());
  if (n < 2) return f;
  Eigen::MatrixXd a(n, 2);
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    a(i, 0) = x[static_cast<std::size_t>(i)];
    a(i, 1) = 1;
    b(i) = y[static_cast<std::size_t>(i)];
  }
  const Eigen::Vector2d c = a.colPivHouseholderQr().solve(b);
  f.slope = c(0);
  f.intercept = c(1);
  const double ss_res = (a * c - b).squaredNorm();
  const double ss_tot = (b.array() - b.mean()).square().sum();
  f.r2 = ss_tot > 0 ? 1 - ss_res / ss_tot : 1;
  return f;
}

namespace {

/// One EPT into its folder: each step of the protocol, writing what it measured as it goes.
class Ept {
public:
  Ept(const TestSpec& spec, const TestSpec& run, const RunOptions& options)
      : spec_(spec), run_(run), options_(options), dir_(options.output_dir),
        model_(contact_model(run.contact)),
        runner_(label(), run.protocol, options.quiet, options.progress_every_s) {
    runner_.set_rebalance(options.rebalance);
  }

  int levels() const { return static_cast<int>(run_.sigma_1.size()); }

  /// A new cell filled by rainfall and rested, checkpointed as the loading path's start.
  Cell fill_and_rest(LoadingPath& path) {
    Cell cell(run_);
    const double dt = cell.world().time_step();
    if (dt < run_.protocol.time_step)
      runner_.report(cell, "time step",
                     dem::format_number(dt) + " s instead of the protocol's " +
                         dem::format_number(run_.protocol.time_step) +
                         " s: the unloading stiffness at an overlap of one radius needs it");
    auto record = output::open_record(options_, "fill.h5", run_);
    runner_.set_record(record.get());
    path.stages = lab::fill_and_rest(cell, run_, runner_);
    path.initial_height = cell.height();
    if (record) record->close();
    runner_.set_record(nullptr);
    checkpoint(cell, path);
    return cell;
  }

  /// The cell and loading path of the checkpoint after `consolidated` levels.
  Cell resume(int consolidated, LoadingPath& path) {
    auto restored = read_checkpoint(consolidated, path);
    Cell cell(run_, std::move(restored.world));
    runner_.report(cell, "resume", "from " + output::checkpoint_path(dir_, consolidated));
    return cell;
  }

  /// The loading path of the checkpoint after `consolidated` levels, and its time step (s),
  /// without rebuilding the cell.
  double read_path(int consolidated, LoadingPath& path) const {
    return read_checkpoint(consolidated, path).world.time_step();
  }

  /// Loads the cell to level k's sigma_1 and checkpoints it in place of the previous checkpoint
  /// (earlier levels are finished: all a resumed run needs, and small enough to carry an
  /// unfinished run elsewhere).
  void consolidate(Cell& cell, LoadingPath& path, int k) {
    auto record = output::open_record(options_, "loading_" + std::to_string(k) + ".h5", run_);
    runner_.set_record(record.get());
    const ConfinedLoad load = [&] {
      try {
        return confined_load(cell, run_, runner_, sigma_1(k), "consolidation " + std::to_string(k));
      } catch (const ConfinedLoadFailed& e) {
        path.loading.insert(path.loading.end(), e.curve.begin(), e.curve.end()); // for the failure record
        throw;
      }
    }();
    if (record) record->close();
    runner_.set_record(nullptr);
    path.loading.insert(path.loading.end(), load.curve.begin(), load.curve.end());
    path.stages.push_back(load.log);
    path.consolidations.push_back(
        consolidation_json(load.reached, path.initial_height, run_.cell.diameter, cell.world().time()));
    checkpoint(cell, path);
    fs::remove(output::checkpoint_path(dir_, k));
  }

  /// Level k's branch on a copy of the consolidated cell: unload, remove the mould and relax,
  /// crush. Writes level_k.json.
  void branch(int k, Cell cell, const LoadingPath& path) const {
    StageRunner runner(label() + "[" + dem::format_number(sigma_1(k) / 1e3) + " kPa]", run_.protocol,
                       options_.quiet, options_.progress_every_s);
    runner.set_rebalance(options_.rebalance);
    auto record = output::open_record(options_, "level_" + std::to_string(k) + ".h5", run_);
    runner.set_record(record.get());
    EptBranch b;
    b.unloading = confined_unload(cell, run_, runner);
    b.unloaded_height = cell.height();
    b.relaxation = remove_mould_and_relax(cell, run_, runner);
    b.crushing = crush(cell, run_, runner);
    if (record) record->close();
    const json level = ept_level_json(path.consolidations.at(static_cast<std::size_t>(k)), sigma_1(k), b,
                                      run_.particles.density);
    output::write_json(output::level_path(dir_, k), level);
    if (options_.level_done) options_.level_done(k, levels(), ept_level_from_json(level));
  }

  /// failed.json for a simulation failure: what was finished before it (levels, and K if the
  /// path passed the K0 stress), so that a study can use those and does not rerun it.
  void record_failure(const std::exception& e, const LoadingPath& path) const {
    output::write_json(
        output::failure_path(dir_),
        ept_failure_json({e.what(), ept_levels_written(dir_), k0_on_loading(path.loading, run_.k0_stress)}));
  }

  /// summary.json from the level files and the loading path; then the level files go.
  EptResult summarise(const LoadingPath& path, double time_step) const {
    json levels = json::array();
    for (int k = 0; k < this->levels(); ++k) {
      const std::string file = output::level_path(dir_, k);
      levels.push_back(output::read_json(file));
      (void)output::reading(file, [&] { return ept_level_from_json(levels.back()); });
    }
    // Every commit that built a part of this result (more than one if it was resumed).
    json commits = json::array();
    const auto note_commit = [&](const json& p) {
      const auto c = p.value("git_commit", std::string("unknown"));
      if (std::find(commits.begin(), commits.end(), c) == commits.end()) commits.push_back(c);
    };
    note_commit(output::read_json(output::config_path(dir_)).value("started", json::object()));
    for (const auto& l : levels) note_commit(l.value("provenance", json::object()));
    const json summary = ept_summary_json(spec_, run_, levels, path, commits, time_step);
    output::write_json(output::summary_path(dir_), summary);
    // The summary holds every level file as written: they were the resume record of the
    // unfinished run, and kept they would only duplicate it. One left behind (a kill here, or a
    // failed remove) is harmless: a finished run is read from its summary alone.
    for (int k = 0; k < this->levels(); ++k) {
      std::error_code left_behind;
      fs::remove(output::level_path(dir_, k), left_behind);
    }
    return ept_result_from_json(summary);
  }

private:
  std::string label() const { return "ept[" + spec_.name + "]"; }
  double sigma_1(int k) const { return run_.sigma_1[static_cast<std::size_t>(k)]; }

  void checkpoint(const Cell& cell, const LoadingPath& path) const {
    dem::io::save_checkpoint(cell.world(), output::checkpoint_path(dir_, path.levels_reached()),
                             json{{"path", path.checkpoint_json()}}.dump());
  }

  dem::io::Restored read_checkpoint(int consolidated, LoadingPath& path) const {
    const std::string file = output::checkpoint_path(dir_, consolidated);
    json config;
    auto restored = output::load_checkpoint(file, model_, config);
    path = output::reading(file, [&] { return LoadingPath::from_json(config.at("path")); });
    return restored;
  }

  const TestSpec& spec_;
  const TestSpec& run_;
  const RunOptions& options_;
  const std::string& dir_;
  dem::ContactModel model_;
  StageRunner runner_;
};

} // namespace

EptResult run_ept(const TestSpec& spec, const RunOptions& options) {
  if (spec.sigma_1.empty())
    throw dem::InputError("sigma_1_kPa", "the EPT needs at least one consolidation stress");
  const TestSpec run = spec.scaled();
  const std::string& dir = options.output_dir;
  output::prepare(dir, spec, "ept");
  // A finished run (of this configuration: prepare checked) is read back. Its summary holds
  // every result, and a folder carried to another checkout keeps no checkpoint to rebuild it.
  if (ept_finished(dir)) return ept_result(dir);
  if (const auto failed = ept_failure(dir)) throw recorded_failure(dir, *failed);
  Ept ept(spec, run, options);
  const int n = ept.levels();
  LoadingPath path;
  double time_step = 0; // s, the one the cell steps with (Cell's constructor)
  try {
    // From the furthest checkpoint of the loading path there is; each level is branched as
    // soon as it is reached.
    const std::optional<int> latest = output::latest_checkpoint(dir, n);
    if (latest == n && fs::exists(output::level_path(dir, n - 1))) {
      time_step = ept.read_path(n, path); // every level finished: only the summary is missing
    } else {
      Cell cell = latest ? ept.resume(*latest, path) : ept.fill_and_rest(path);
      time_step = cell.world().time_step();
      if (latest > 0 && !fs::exists(output::level_path(dir, *latest - 1)))
        ept.branch(*latest - 1, cell, path);
      for (int k = path.levels_reached(); k < n; ++k) {
        ept.consolidate(cell, path, k);
        ept.branch(k, cell, path);
      }
    }
  } catch (const dem::SimulationError& e) {
    ept.record_failure(e, path);
    throw;
  }
  return ept.summarise(path, time_step);
}

} // namespace calidem::lab

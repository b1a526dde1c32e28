#include "calibration/lab/ept.hpp"

#include "calibration/lab/cell.hpp"
#include "calibration/lab/procedures.hpp"
#include "calibration/lab/provenance.hpp"
#include "calibration/lab/stage.hpp"
#include "dem/io/checkpoint.hpp"
#include "dem/io/durable_file.hpp"
#include "dem/io/hdf5_file.hpp"
#include "dem/io/run_record.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>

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

std::string summary_path(const std::string& dir) {
  return (fs::path(dir) / "summary.json").string();
}

void prepare(const std::string& dir, const TestSpec& spec, const std::string& test) {
  fs::create_directories(fs::path(dir) / "checkpoints");
  // Files a run killed between a write and its rename left (write_file_atomically): this run is
  // the folder's one writer.
  for (const fs::path& d : {fs::path(dir), fs::path(dir) / "checkpoints"})
    for (const auto& e : fs::directory_iterator(d))
      if (e.path().extension() == ".tmp") fs::remove(e.path());
  const std::string path = (fs::path(dir) / "config.json").string();
  const nlohmann::json mine = {{"test", test}, {"spec", spec.to_json()}};
  // Provenance of the start is kept (not compared): a resumed run may be built from another
  // commit, and each level file names its own.
  if (fs::exists(path)) {
    const auto theirs = read_json(path);
    // The name is a label and the thread count does not change results: neither makes it
    // another configuration.
    const auto identity = [](nlohmann::json s) {
      if (s.is_object()) {
        s.erase("name");
        s.erase("threads");
      }
      return s;
    };
    // A field added after a run was started is absent from its config.json; that run ran with
    // the value that reproduces the behaviour from before the field existed.
    const auto with_added_fields = [](nlohmann::json s) {
      if (s.is_object() && s.contains("protocol") && !s["protocol"].contains("plateau_strain"))
        s["protocol"]["plateau_strain"] = 0.0;
      return s;
    };
    if (!theirs.is_object()) throw DamagedRunFile(path, "not a JSON object");
    if (theirs.value("test", "") != test ||
        identity(with_added_fields(theirs.value("spec", nlohmann::json()))) != identity(mine["spec"]))
      throw dem::InputError(dir, "holds a run of another configuration (see its config.json); choose another "
                                 "output folder or delete this one to start afresh");
    return;
  }
  nlohmann::json first = mine;
  first["started"] = provenance();
  write_json(path, first);
}

} // namespace output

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

/// A curve as it is held in memory (SI, every double exactly: JSON numbers round-trip), for a
/// checkpoint's state.
nlohmann::json curve_state(const Curve& c) {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& p : c) rows.push_back({p.time, p.platen_z, p.top, p.bottom, p.lateral});
  return {{"columns", "time s, height m, top Pa, bottom Pa, lateral Pa"}, {"rows", rows}};
}
Curve curve_from_state(const nlohmann::json& j) {
  Curve c;
  for (const auto& r : j.at("rows")) c.push_back({r.at(0), r.at(1), r.at(2), r.at(3), r.at(4)});
  return c;
}

/// The loading path's state that travels in each checkpoint (the World is the checkpoint).
struct PathState {
  nlohmann::json stages = nlohmann::json::array(); // fill, rest, consolidation stages
  Curve loading;
  double initial_height = 0;                       // m, platen height at the start of loading
  nlohmann::json levels = nlohmann::json::array(); // per reached sigma_1: ConfinedState json
  int reached = -1;                                // index of the last sigma_1 reached

  nlohmann::json to_json() const {
    return {{"stages", stages},
            {"loading", curve_to_json(loading, initial_height)},
            {"initial_height_m", initial_height},
            {"levels", levels},
            {"reached", reached}};
  }
  /// to_json() and the loading curve's exact values, for a checkpoint.
  nlohmann::json checkpoint_json() const {
    nlohmann::json j = to_json();
    j["loading_si"] = curve_state(loading);
    return j;
  }
  static PathState from_json(const nlohmann::json& j) {
    PathState p;
    p.stages = j.at("stages");
    // The exact values where the checkpoint has them: kPa back to Pa is not bitwise exact, and
    // a resumed run must give the uninterrupted run's numbers. (Older checkpoints: kPa.)
    p.loading =
        j.contains("loading_si") ? curve_from_state(j.at("loading_si")) : curve_from_json(j.at("loading"));
    p.initial_height = j.at("initial_height_m");
    p.levels = j.at("levels");
    p.reached = j.at("reached");
    return p;
  }
};

std::string checkpoint_path(const std::string& dir, int level) {
  const std::string name = level < 0 ? "rested.h5" : "sigma_1_" + std::to_string(level) + ".h5";
  return (fs::path(dir) / "checkpoints" / name).string();
}

std::string level_path(const std::string& dir, int level) {
  return (fs::path(dir) / ("level_" + std::to_string(level) + ".json")).string();
}

std::string label_of(const TestSpec& spec, const std::string& test) {
  return test + "[" + spec.name + "]";
}

std::string failure_path(const std::string& dir) {
  return (fs::path(dir) / "failed.json").string();
}

/// K on the loading path at the K0 test's vertical stress (the same confined compression),
/// interpolated; null if the path has not reached it.
nlohmann::json k0_on_loading(const Curve& loading, double k0_stress) {
  for (std::size_t i = 1; i < loading.size(); ++i) {
    const auto& a = loading[i - 1];
    const auto& b = loading[i];
    const double va = 0.5 * (a.top + a.bottom), vb = 0.5 * (b.top + b.bottom);
    if (va < k0_stress && vb >= k0_stress) {
      const double w = (k0_stress - va) / (vb - va);
      return {
          {"vertical_stress_kPa", k0_stress / 1e3},
          {"K", (1 - w) * a.lateral / va + w * b.lateral / vb},
          {"note", "K = lateral / mean vertical stress on the loading path, interpolated at the K0 stress"}};
    }
  }
  return nullptr;
}

} // namespace

bool ept_finished(const std::string& dir) {
  return fs::exists(output::summary_path(dir));
}

int ept_levels_written(const std::string& dir) {
  int k = 0;
  while (fs::exists(level_path(dir, k))) ++k;
  return k;
}

std::optional<nlohmann::json> ept_failure(const std::string& dir) {
  if (!fs::exists(failure_path(dir))) return std::nullopt;
  return output::read_json(failure_path(dir));
}

RecordedFailure recorded_failure(const std::string& dir, const nlohmann::json& failure) {
  return RecordedFailure(dir + ": an earlier run of this configuration failed (" + failure_path(dir) +
                         "; delete it to run again): " + failure.value("error", std::string("?")));
}

nlohmann::json ept_level(const std::string& dir, int k) {
  return output::read_json(level_path(dir, k));
}

nlohmann::json run_ept(const TestSpec& spec, const RunOptions& options) {
  if (spec.sigma_1.empty())
    throw dem::InputError("sigma_1_kPa", "the EPT needs at least one consolidation stress");
  const TestSpec run = spec.scaled();
  const std::string& dir = options.output_dir;
  output::prepare(dir, spec, "ept");
  // A finished run (of this configuration: prepare checked) is read back. Its summary holds
  // every result, and a folder carried to another checkout keeps no checkpoint to rebuild it.
  if (ept_finished(dir)) return output::read_json(output::summary_path(dir));
  if (const auto failed = ept_failure(dir)) throw recorded_failure(dir, *failed);
  const auto n = static_cast<int>(run.sigma_1.size());
  const dem::ContactModel model = contact_model(run.contact);
  StageRunner runner(label_of(spec, "ept"), run.protocol, options.quiet, options.progress_every_s);
  runner.set_rebalance(options.rebalance);

  // One branch: unload, remove the mould, relax, crush (from a copy of the loading path).
  const auto run_branch = [&](int k, Cell cell, const PathState& state) {
    const double sigma = run.sigma_1[static_cast<std::size_t>(k)];
    StageRunner branch(label_of(spec, "ept") + "[" + dem::format_number(sigma / 1e3) + " kPa]", run.protocol,
                       options.quiet, options.progress_every_s);
    branch.set_rebalance(options.rebalance);
    auto record = output::open_record(options, "level_" + std::to_string(k) + ".h5", run);
    branch.set_record(record.get());
    Curve unloading, crushing;
    CrushResult result;
    nlohmann::json stages = nlohmann::json::array();
    stages.push_back(confined_unload(cell, run, branch, unloading).to_json());
    const double unloaded_height = cell.height();
    stages.push_back(remove_mould_and_relax(cell, run, branch).to_json());
    stages.push_back(crush(cell, run, branch, crushing, result).to_json());
    if (record) record->close();
    nlohmann::json level = state.levels.at(static_cast<std::size_t>(k));
    level["sigma_1_kPa"] = sigma / 1e3;
    level["sigma_u_kPa"] = result.peak_stress / 1e3;
    level["peak_strain"] = result.peak_strain;
    level["crush_ended"] = result.ended;
    level["unloaded_height_m"] = unloaded_height;
    level["crush_start_height_m"] = result.start_height;
    level["stages"] = stages;
    level["provenance"] = provenance();
    level["unloading"] = curve_to_json(unloading, unloaded_height);
    level["crushing"] = curve_to_json(crushing, result.start_height);
    output::write_json(level_path(dir, k), level);
    if (options.level_done) options.level_done(k, n, level);
  };

  // The loading path from the furthest checkpoint there is. Each level is branched as soon as
  // it is reached, and only the latest checkpoint is kept: all a resumed run needs (earlier
  // levels are finished), and small enough to carry an unfinished run elsewhere.
  PathState path;
  double time_step = run.protocol.time_step; // s, the one the cell steps with (Cell's constructor)
  // A failure while stepping is recorded with what was finished before it (levels, and K if
  // the path passed the K0 stress), so that a study can use those and does not rerun it.
  const auto record_failure = [&](const std::exception& e) {
    output::write_json(failure_path(dir), {{"format", "calidem-ept-failure"},
                                           {"format_version", 1},
                                           {"error", e.what()},
                                           {"levels_finished", ept_levels_written(dir)},
                                           {"k0_from_loading", k0_on_loading(path.loading, run.k0_stress)},
                                           {"provenance", provenance()}});
  };
  try {
    int have = -2;
    for (int k = n - 1; k >= -1 && have == -2; --k)
      if (fs::exists(checkpoint_path(dir, k))) have = k;
    const bool finished = have == n - 1 && fs::exists(level_path(dir, n - 1));
    if (!finished) {
      std::optional<Cell> cell;
      if (have > -2) {
        nlohmann::json config;
        auto r = output::load_checkpoint(checkpoint_path(dir, have), model, config);
        path = output::reading(checkpoint_path(dir, have),
                               [&] { return PathState::from_json(config.at("path")); });
        cell.emplace(run, std::move(r.world));
        time_step = cell->world().time_step();
        runner.report(*cell, "resume", "from " + checkpoint_path(dir, have));
        if (have >= 0 && !fs::exists(level_path(dir, have))) run_branch(have, *cell, path);
      } else {
        cell.emplace(run);
        time_step = cell->world().time_step();
        if (time_step < run.protocol.time_step)
          runner.report(*cell, "time step",
                        dem::format_number(time_step) + " s instead of the protocol's " +
                            dem::format_number(run.protocol.time_step) +
                            " s: the unloading stiffness at an overlap of one radius needs it");
        auto record = output::open_record(options, "fill.h5", run);
        runner.set_record(record.get());
        for (const auto& s : fill_and_rest(*cell, run, runner)) path.stages.push_back(s.to_json());
        path.initial_height = cell->height();
        if (record) record->close();
        runner.set_record(nullptr);
        dem::io::save_checkpoint(cell->world(), checkpoint_path(dir, -1),
                                 nlohmann::json{{"path", path.checkpoint_json()}}.dump());
      }
      for (int k = path.reached + 1; k < n; ++k) {
        auto record = output::open_record(options, "loading_" + std::to_string(k) + ".h5", run);
        runner.set_record(record.get());
        ConfinedState reached{};
        const auto log = confined_load(*cell, run, runner, run.sigma_1[static_cast<std::size_t>(k)],
                                       path.loading, reached, "consolidation " + std::to_string(k));
        if (record) record->close();
        runner.set_record(nullptr);
        path.stages.push_back(log.to_json());
        auto level = reached.to_json();
        level["confined_strain"] = (path.initial_height - reached.height) / path.initial_height;
        level["aspect_ratio"] = reached.height / run.cell.diameter;
        level["time_s"] = cell->world().time();
        path.levels.push_back(level);
        path.reached = k;
        dem::io::save_checkpoint(cell->world(), checkpoint_path(dir, k),
                                 nlohmann::json{{"path", path.checkpoint_json()}}.dump());
        fs::remove(checkpoint_path(dir, k - 1));
        run_branch(k, *cell, path);
      }
    } else {
      nlohmann::json config;
      auto r = output::load_checkpoint(checkpoint_path(dir, n - 1), model, config);
      path = output::reading(checkpoint_path(dir, n - 1),
                             [&] { return PathState::from_json(config.at("path")); });
      time_step = r.world.time_step();
    }
  } catch (const dem::SimulationError& e) {
    record_failure(e);
    throw;
  }
  nlohmann::json levels = nlohmann::json::array();
  for (int k = 0; k < n; ++k) levels.push_back(ept_level(dir, k));

  // Summary: the flow function and its linear fit, densities, costs.
  std::vector<double> s1, su;
  StageCost cost;
  for (int k = 0; k < n; ++k)
    output::reading(level_path(dir, k), [&] {
      const auto& l = levels[static_cast<std::size_t>(k)];
      s1.push_back(l.at("sigma_1_kPa"));
      su.push_back(l.at("sigma_u_kPa"));
      cost.add(l.at("stages"));
      return 0;
    });
  cost.add(path.stages);
  const LinearFit fit = fit_line(s1, su);
  // Every commit that built a part of this result (more than one if it was resumed).
  nlohmann::json commits = nlohmann::json::array();
  const auto note_commit = [&](const nlohmann::json& p) {
    const auto c = p.value("git_commit", std::string("unknown"));
    if (std::find(commits.begin(), commits.end(), c) == commits.end()) commits.push_back(c);
  };
  note_commit(
      output::read_json((fs::path(dir) / "config.json").string()).value("started", nlohmann::json::object()));
  for (const auto& l : levels) note_commit(l.value("provenance", nlohmann::json::object()));
  const nlohmann::json k0 = k0_on_loading(path.loading, run.k0_stress);
  nlohmann::json summary = {
      {"test", "ept"},
      {"provenance", provenance()},
      {"built_by_commits", commits},
      {"name", spec.name},
      {"fidelity", spec.fidelity},
      {"spec", spec.to_json()},
      {"simulated", run.to_json()},
      {"units", "stresses kPa, lengths m, densities kg/m^3, times s; strain and K dimensionless"},
      {"particles", static_cast<long>(run.particles.count)},
      {"time_step_s", time_step},
      {"flow_function",
       {{"sigma_1_kPa", s1},
        {"sigma_u_kPa", su},
        {"slope", fit.slope},
        {"intercept_kPa", fit.intercept},
        {"r2", fit.r2}}},
      {"k0_from_loading", k0},
      {"levels", levels},
      {"fill_and_loading", path.to_json()},
      {"cost",
       {{"wall_s", cost.wall_s},
        {"steps", cost.steps},
        {"note", "sum over stages; a resumed run adds its parts"}}},
  };
  output::write_json(output::summary_path(dir), summary);
  return summary;
}

} // namespace calidem::lab

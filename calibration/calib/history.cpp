#include "calibration/calib/history.hpp"

#include "dem/input_error.hpp"
#include "dem/io/hdf5_file.hpp"

#include <cmath>
#include <filesystem>
#include <limits>

namespace calidem::calib {

using dem::io::ElementType;
using dem::io::Hdf5File;
using dem::io::Hdf5Group;

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr const char* format_name = "calidem-calibration-history";

std::vector<double> terms_row(const MisfitTerms& t) {
  return {t.flow_function, t.bulk_density, t.k0};
}
MisfitTerms terms_of(const double* row) {
  return {row[0], row[1], row[2]};
}

std::vector<double> parameter_row(const ContactParameters& p) {
  return {p.surface_energy, p.k1, p.k2, p.sliding_friction, p.rolling_friction, p.f0};
}
ContactParameters parameters_of(const double* r) {
  return {r[0], r[1], r[2], r[3], r[4], r[5]};
}

void create_problem(Hdf5Group& root, const std::string& problem, const ProblemShape& shape) {
  Hdf5Group g = root.create_group("problems/" + problem);
  g.set_attribute("committed", 0.0);
  g.create_appendable("x", ElementType::float64, shape.dimension, 64);
  g.create_appendable("stage", ElementType::int32, 0, 64);
  g.create_appendable("seed", ElementType::int64, 0, 64);
  g.create_appendable("status", ElementType::int32, 0, 64);
  g.create_appendable("misfit", ElementType::float64, 0, 64);
  g.create_appendable("terms", ElementType::float64, 3, 64);
  g.create_appendable("wall_s", ElementType::float64, 0, 64);
  g.create_group("errors");
  g.set_attribute("stage_codes", "0 global, 1 local, 2 replicate");
  g.set_attribute("status_codes", "0 ok, 1 failed (misfit = penalty; message in errors/e<index>)");
  g.set_attribute("terms_columns", "flow_function, bulk_density, k0 (weighted)");
  for (std::size_t m = 0; m < shape.levels.size(); ++m) {
    Hdf5Group mg = g.create_group("mc_" + std::to_string(m));
    mg.create_appendable("parameters", ElementType::float64, 6, 64);
    mg.set_attribute(
        "parameters_columns",
        "surface_energy J/m^2, k1 N/m^1.5, k2 N/m^1.5, sliding_friction, rolling_friction, f0 N");
    mg.create_appendable("sigma_u_Pa", ElementType::float64, std::max<std::size_t>(shape.levels[m], 1), 64);
    mg.create_appendable("bulk_density_kg_m3", ElementType::float64,
                         std::max<std::size_t>(shape.levels[m], 1), 64);
    mg.create_appendable("k0", ElementType::float64, 0, 64);
    mg.create_appendable("terms", ElementType::float64, 3, 64);
  }
}

void append_record(Hdf5Group& root, const std::string& problem, const ProblemShape& shape,
                   const EvaluationRecord& r) {
  if (!root.contains("problems/" + problem)) create_problem(root, problem, shape);
  Hdf5Group g = root.open_group("problems/" + problem);
  const auto committed = static_cast<std::size_t>(g.double_attribute("committed"));
  if (r.x.size() != shape.dimension || r.moisture.size() != shape.levels.size())
    throw std::logic_error("history: record does not match the problem's shape");
  g.open_dataset("x").append<double>(r.x);
  g.open_dataset("stage").append<std::int32_t>(std::vector<std::int32_t>{static_cast<std::int32_t>(r.stage)});
  g.open_dataset("seed").append<std::int64_t>(std::vector<std::int64_t>{static_cast<std::int64_t>(r.seed)});
  g.open_dataset("status").append<std::int32_t>(std::vector<std::int32_t>{r.ok ? 0 : 1});
  g.open_dataset("misfit").append<double>(std::vector<double>{r.misfit});
  g.open_dataset("terms").append<double>(terms_row(r.terms));
  g.open_dataset("wall_s").append<double>(std::vector<double>{r.wall_s});
  for (std::size_t m = 0; m < shape.levels.size(); ++m) {
    Hdf5Group mg = g.open_group("mc_" + std::to_string(m));
    const auto& mr = r.moisture[m];
    const std::size_t n = std::max<std::size_t>(shape.levels[m], 1);
    auto su = mr.outputs.sigma_u, rho = mr.outputs.bulk_density;
    if (su.size() != n) su.assign(n, nan);
    if (rho.size() != n) rho.assign(n, nan);
    mg.open_dataset("parameters").append<double>(parameter_row(mr.parameters));
    mg.open_dataset("sigma_u_Pa").append<double>(su);
    mg.open_dataset("bulk_density_kg_m3").append<double>(rho);
    mg.open_dataset("k0").append<double>(std::vector<double>{mr.outputs.k0.value_or(nan)});
    mg.open_dataset("terms").append<double>(terms_row(mr.terms));
  }
  if (!r.ok) g.open_group("errors").write_string("e" + std::to_string(committed), r.error);
  // Last: the evaluation counts only once all its rows are written.
  g.set_attribute("committed", static_cast<double>(committed + 1));
}

std::vector<EvaluationRecord> read_problem(const Hdf5Group& g) {
  const auto n = static_cast<std::size_t>(g.double_attribute("committed"));
  const auto x = g.open_dataset("x");
  const std::size_t dim = x.columns();
  const auto xs = x.read<double>();
  const auto stage = g.open_dataset("stage").read<std::int32_t>();
  const auto seed = g.open_dataset("seed").read<std::int64_t>();
  const auto status = g.open_dataset("status").read<std::int32_t>();
  const auto misfit = g.open_dataset("misfit").read<double>();
  const auto terms = g.open_dataset("terms").read<double>();
  const auto wall = g.open_dataset("wall_s").read<double>();
  if (stage.size() < n || seed.size() < n || status.size() < n || misfit.size() < n || wall.size() < n ||
      xs.size() < n * dim || terms.size() < 3 * n)
    throw std::runtime_error("history " + g.file_name() + " " + g.path() +
                             ": fewer rows than committed evaluations (damaged file)");
  std::vector<EvaluationRecord> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    auto& r = out[i];
    r.stage = static_cast<Stage>(stage[i]);
    r.x.assign(xs.begin() + static_cast<std::ptrdiff_t>(i * dim),
               xs.begin() + static_cast<std::ptrdiff_t>((i + 1) * dim));
    r.seed = static_cast<std::uint64_t>(seed[i]);
    r.ok = status[i] == 0;
    r.misfit = misfit[i];
    r.terms = terms_of(&terms[3 * i]);
    r.wall_s = wall[i];
    if (!r.ok) {
      const std::string e = "errors/e" + std::to_string(i);
      r.error = g.contains(e) ? g.open_dataset(e).read_string() : "(no message)";
    }
  }
  for (std::size_t m = 0; g.contains("mc_" + std::to_string(m)); ++m) {
    const Hdf5Group mg = g.open_group("mc_" + std::to_string(m));
    const auto p = mg.open_dataset("parameters").read<double>();
    const auto sud = mg.open_dataset("sigma_u_Pa");
    const std::size_t levels = sud.columns();
    const auto su = sud.read<double>();
    const auto rho = mg.open_dataset("bulk_density_kg_m3").read<double>();
    const auto k0 = mg.open_dataset("k0").read<double>();
    const auto t = mg.open_dataset("terms").read<double>();
    if (p.size() < 6 * n || su.size() < levels * n || rho.size() < levels * n || k0.size() < n ||
        t.size() < 3 * n)
      throw std::runtime_error("history " + g.file_name() + " " + mg.path() + ": damaged (short datasets)");
    for (std::size_t i = 0; i < n; ++i) {
      MoistureRecord mr;
      mr.parameters = parameters_of(&p[6 * i]);
      mr.terms = terms_of(&t[3 * i]);
      if (out[i].ok) {
        mr.outputs.sigma_u.assign(su.begin() + static_cast<std::ptrdiff_t>(i * levels),
                                  su.begin() + static_cast<std::ptrdiff_t>((i + 1) * levels));
        mr.outputs.bulk_density.assign(rho.begin() + static_cast<std::ptrdiff_t>(i * levels),
                                       rho.begin() + static_cast<std::ptrdiff_t>((i + 1) * levels));
        if (!std::isnan(k0[i])) mr.outputs.k0 = k0[i];
      }
      out[i].moisture.push_back(std::move(mr));
    }
  }
  return out;
}

/// Writes a history holding `study_json` and what `fill` adds to the root (the problems) to a
/// temporary file, then renames it over `path`: a kill never leaves half a history there.
template <class Fill> void write_history(const std::string& path, const std::string& study_json, Fill fill) {
  const std::string tmp = path + ".tmp";
  {
    Hdf5File f = Hdf5File::create(tmp, true);
    Hdf5Group root = f.root();
    root.set_attribute("format", format_name);
    root.set_attribute("format_version", 1.0);
    root.write_string("study", study_json);
    root.create_group("problems");
    fill(root);
    f.close();
  }
  std::filesystem::rename(tmp, path);
}

} // namespace

std::string to_string(Stage s) {
  switch (s) {
  case Stage::global:
    return "global";
  case Stage::local:
    return "local";
  case Stage::replicate:
    return "replicate";
  }
  return "unknown";
}

namespace {

struct Contents {
  std::string study_json;
  std::map<std::string, std::vector<EvaluationRecord>> records;
  std::map<std::string, ProblemShape> shapes;
};

Contents read_contents(const std::string& path) {
  Contents c;
  try {
    // No lock: a reader must never stop the calibration's next append (see History::append).
    const Hdf5File f = Hdf5File::open(path, false, Hdf5File::Locking::off);
    const Hdf5Group root = f.root();
    if (!root.has_attribute("format") || root.string_attribute("format") != format_name)
      throw dem::InputError(path, "not a calibration history (attribute format is not " +
                                      std::string(format_name) + ")");
    c.study_json = root.open_dataset("study").read_string();
    const Hdf5Group problems = root.open_group("problems");
    for (const auto& name : problems.children()) {
      c.records[name] = read_problem(problems.open_group(name));
      // The shape is the datasets' own, even when no evaluation was committed.
      const Hdf5Group g = problems.open_group(name);
      ProblemShape s{g.open_dataset("x").columns(), {}};
      for (std::size_t m = 0; g.contains("mc_" + std::to_string(m)); ++m)
        s.levels.push_back(g.open_group("mc_" + std::to_string(m)).open_dataset("sigma_u_Pa").columns());
      c.shapes[name] = s;
    }
  } catch (const dem::io::Hdf5Error& e) {
    throw dem::InputError(path, std::string("cannot read the calibration history (damaged by a kill during a "
                                            "write?); move it away to start afresh: ") +
                                    e.what());
  }
  return c;
}

} // namespace

std::map<std::string, std::vector<EvaluationRecord>> read_history(const std::string& path) {
  if (!std::filesystem::exists(path)) throw dem::InputError(path, "no calibration history there");
  return read_contents(path).records;
}

History::History(const std::string& path, const std::string& study_json) : path_(path) {
  namespace fs = std::filesystem;
  if (!fs::exists(path)) {
    if (fs::path(path).has_parent_path()) fs::create_directories(fs::path(path).parent_path());
    write_history(path, study_json, [](Hdf5Group&) {});
    return;
  }
  Contents c = read_contents(path);
  loaded_ = std::move(c.records);
  // Rewrite only the committed evaluations, so that appends continue from a clean state.
  write_history(path, c.study_json, [&](Hdf5Group& root) {
    for (const auto& [name, recs] : loaded_) {
      const ProblemShape& s = c.shapes[name];
      create_problem(root, name, s);
      for (const auto& r : recs) append_record(root, name, s, r);
    }
  });
}

std::vector<EvaluationRecord> History::records(const std::string& problem) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = loaded_.find(problem);
  return it == loaded_.end() ? std::vector<EvaluationRecord>{} : it->second;
}

void History::append(const std::string& problem, const ProblemShape& shape, const EvaluationRecord& r) {
  const std::lock_guard<std::mutex> lock(mutex_);
  // Opened per evaluation: between evaluations the file is closed and complete on disk. Without
  // HDF5's file lock: with it, anyone reading the history in another process at that moment
  // (`calidem status`, h5dump, h5py keeping it open) would make the open fail and stop the
  // calibration. The appends themselves are serialised by mutex_; a reader that meets one
  // half-written sees rows past "committed" or an error, and reads again.
  Hdf5File f = Hdf5File::open(path_, true, Hdf5File::Locking::off);
  Hdf5Group root = f.root();
  append_record(root, problem, shape, r);
  f.flush();
  f.close();
}

} // namespace calidem::calib

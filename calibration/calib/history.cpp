#include "calibration/calib/history.hpp"

#include "dem/input_error.hpp"
#include "dem/io/durable_file.hpp"
#include "dem/io/hdf5_file.hpp"
#include "dem/io/sealed_file.hpp"
#include "dem/io/sha256.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <optional>

namespace calidem::calib {

using dem::io::ElementType;
using dem::io::Hdf5File;
using dem::io::Hdf5Group;

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr const char* format_name = "calidem-calibration-history";

/// The parameters' columns: the contact fields of parameters(), in order (the derived ones
/// follow from them). Formats 1 and 2 hold the six of today; a field added to parameters()
/// needs a new format version.
const std::vector<const Parameter*>& recorded_parameters() {
  static const std::vector<const Parameter*> r = [] {
    std::vector<const Parameter*> out;
    for (const auto& p : parameters())
      if (!p.derived()) out.push_back(&p);
    return out;
  }();
  return r;
}

/// "surface_energy J/m^2, k1 N/m^1.5, ...": the name and, when it has one, the unit.
std::string parameters_columns() {
  std::string s;
  for (const Parameter* p : recorded_parameters())
    s += (s.empty() ? "" : ", ") + std::string(p->name()) + (p->unit == "1" ? "" : " " + p->unit);
  return s;
}
// 1: no checksums (read as they are); 2: a SHA-256 per record and of the study text.
constexpr int format_version = 2;

// One evaluation as its rows are stored: what is written, what is read and what is checksummed
// are the same values, so a record's checksum does not depend on how it is turned back into
// an EvaluationRecord.
struct MoistureRow {
  std::vector<double> parameters; // recorded_parameters(), in order
  std::vector<double> sigma_u;    // Pa, levels (NaN when failed)
  std::vector<double> bulk_density;
  double k0 = nan;
  std::vector<double> terms; // 3
};

struct Row {
  std::int32_t stage = 0;
  std::vector<double> x;
  std::int64_t seed = 0;
  std::int32_t status = 0; // 0 ok, 1 failed
  double misfit = 0;
  std::vector<double> terms; // 3
  double wall_s = 0;
  std::string error;
  std::vector<MoistureRow> moisture;
};

std::vector<double> terms_row(const MisfitTerms& t) {
  return {t.flow_function, t.bulk_density, t.k0};
}
MisfitTerms terms_of(const std::vector<double>& row) {
  return {row[0], row[1], row[2]};
}

Row to_row(const EvaluationRecord& r, const ProblemShape& shape) {
  if (r.x.size() != shape.dimension || r.moisture.size() != shape.levels.size())
    throw std::logic_error("history: record does not match the problem's shape");
  Row w{static_cast<std::int32_t>(r.stage),
        r.x,
        static_cast<std::int64_t>(r.seed),
        r.ok ? 0 : 1,
        r.misfit,
        terms_row(r.terms),
        r.wall_s,
        r.ok ? "" : r.error,
        {}};
  for (std::size_t m = 0; m < shape.levels.size(); ++m) {
    const auto& mr = r.moisture[m];
    const std::size_t n = std::max<std::size_t>(shape.levels[m], 1);
    MoistureRow row;
    for (const Parameter* p : recorded_parameters()) row.parameters.push_back(p->get(mr.parameters));
    row.sigma_u = mr.outputs.sigma_u;
    row.bulk_density = mr.outputs.bulk_density;
    if (row.sigma_u.size() != n) row.sigma_u.assign(n, nan);
    if (row.bulk_density.size() != n) row.bulk_density.assign(n, nan);
    row.k0 = mr.outputs.k0.value_or(nan);
    row.terms = terms_row(mr.terms);
    w.moisture.push_back(std::move(row));
  }
  return w;
}

EvaluationRecord from_row(const Row& w) {
  EvaluationRecord r;
  r.stage = static_cast<Stage>(w.stage);
  r.x = w.x;
  r.seed = static_cast<std::uint64_t>(w.seed);
  r.ok = w.status == 0;
  r.error = w.error;
  r.misfit = w.misfit;
  r.terms = terms_of(w.terms);
  r.wall_s = w.wall_s;
  for (const auto& m : w.moisture) {
    MoistureRecord mr;
    const auto& recorded = recorded_parameters();
    for (std::size_t i = 0; i < recorded.size(); ++i) recorded[i]->set(mr.parameters, m.parameters.at(i));
    mr.terms = terms_of(m.terms);
    if (r.ok) {
      mr.outputs.sigma_u = m.sigma_u;
      mr.outputs.bulk_density = m.bulk_density;
      if (!std::isnan(m.k0)) mr.outputs.k0 = m.k0;
    }
    r.moisture.push_back(std::move(mr));
  }
  return r;
}

/// The bytes a record's checksum covers: its problem and index (so that records cannot be
/// swapped unnoticed) and every stored value, exactly as stored.
std::string canonical_bytes(const std::string& problem, std::size_t index, const Row& w) {
  std::string b;
  const auto put = [&](const auto& v) { b.append(reinterpret_cast<const char*>(&v), sizeof v); };
  const auto put_all = [&](const std::vector<double>& v) {
    put(static_cast<std::uint64_t>(v.size()));
    for (const double d : v) put(d);
  };
  const auto put_text = [&](const std::string& s) {
    put(static_cast<std::uint64_t>(s.size()));
    b += s;
  };
  put_text(problem);
  put(static_cast<std::uint64_t>(index));
  put(w.stage);
  put_all(w.x);
  put(w.seed);
  put(w.status);
  put(w.misfit);
  put_all(w.terms);
  put(w.wall_s);
  put_text(w.error);
  put(static_cast<std::uint64_t>(w.moisture.size()));
  for (const auto& m : w.moisture) {
    put_all(m.parameters);
    put_all(m.sigma_u);
    put_all(m.bulk_density);
    put(m.k0);
    put_all(m.terms);
  }
  return b;
}

/// SHA-256 of a record as four int64 (HDF5's appendable datasets are numeric).
std::vector<std::int64_t> checksum(const std::string& problem, std::size_t index, const Row& w) {
  const auto digest = dem::io::sha256(canonical_bytes(problem, index, w));
  std::vector<std::int64_t> out(4);
  std::memcpy(out.data(), digest.data(), digest.size());
  return out;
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
  g.create_appendable("checksum", ElementType::int64, 4, 64);
  g.create_group("errors");
  g.set_attribute("stage_codes", "0 global, 1 local, 2 replicate, 3 initial, 4 bayes");
  g.set_attribute("status_codes", "0 ok, 1 failed (misfit = penalty; message in errors/e<index>)");
  g.set_attribute("terms_columns", "flow_function, bulk_density, k0 (weighted)");
  g.set_attribute("checksum_columns",
                  "SHA-256 of the record's values (docs/file-formats.md), as 4 x 64 bits");
  for (std::size_t m = 0; m < shape.levels.size(); ++m) {
    Hdf5Group mg = g.create_group("mc_" + std::to_string(m));
    mg.create_appendable("parameters", ElementType::float64, recorded_parameters().size(), 64);
    mg.set_attribute("parameters_columns", parameters_columns());
    mg.create_appendable("sigma_u_Pa", ElementType::float64, std::max<std::size_t>(shape.levels[m], 1), 64);
    mg.create_appendable("bulk_density_kg_m3", ElementType::float64,
                         std::max<std::size_t>(shape.levels[m], 1), 64);
    mg.create_appendable("k0", ElementType::float64, 0, 64);
    mg.create_appendable("terms", ElementType::float64, 3, 64);
  }
}

/// Writes all rows of a problem, each dataset in one call (a history is rewritten whole at
/// every append, so per-row calls would make a long calibration quadratic in HDF5 calls).
void write_rows(Hdf5Group& g, const std::string& problem, const std::vector<Row>& rows) {
  std::vector<double> x, misfit, terms, wall;
  std::vector<std::int32_t> stage, status;
  std::vector<std::int64_t> seed, sums;
  const std::size_t n_mc = rows.empty() ? 0 : rows.front().moisture.size();
  std::vector<std::vector<double>> p(n_mc), su(n_mc), rho(n_mc), k0(n_mc), mterms(n_mc);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& w = rows[i];
    x.insert(x.end(), w.x.begin(), w.x.end());
    stage.push_back(w.stage);
    seed.push_back(w.seed);
    status.push_back(w.status);
    misfit.push_back(w.misfit);
    terms.insert(terms.end(), w.terms.begin(), w.terms.end());
    wall.push_back(w.wall_s);
    const auto sum = checksum(problem, i, w);
    sums.insert(sums.end(), sum.begin(), sum.end());
    for (std::size_t m = 0; m < n_mc; ++m) {
      const auto& row = w.moisture[m];
      p[m].insert(p[m].end(), row.parameters.begin(), row.parameters.end());
      su[m].insert(su[m].end(), row.sigma_u.begin(), row.sigma_u.end());
      rho[m].insert(rho[m].end(), row.bulk_density.begin(), row.bulk_density.end());
      k0[m].push_back(row.k0);
      mterms[m].insert(mterms[m].end(), row.terms.begin(), row.terms.end());
    }
    if (w.status != 0) g.open_group("errors").write_string("e" + std::to_string(i), w.error);
  }
  g.open_dataset("x").append<double>(x);
  g.open_dataset("stage").append<std::int32_t>(stage);
  g.open_dataset("seed").append<std::int64_t>(seed);
  g.open_dataset("status").append<std::int32_t>(status);
  g.open_dataset("misfit").append<double>(misfit);
  g.open_dataset("terms").append<double>(terms);
  g.open_dataset("wall_s").append<double>(wall);
  g.open_dataset("checksum").append<std::int64_t>(sums);
  for (std::size_t m = 0; m < n_mc; ++m) {
    Hdf5Group mg = g.open_group("mc_" + std::to_string(m));
    mg.open_dataset("parameters").append<double>(p[m]);
    mg.open_dataset("sigma_u_Pa").append<double>(su[m]);
    mg.open_dataset("bulk_density_kg_m3").append<double>(rho[m]);
    mg.open_dataset("k0").append<double>(k0[m]);
    mg.open_dataset("terms").append<double>(mterms[m]);
  }
  // Kept for readers of format 1, where it marked the rows of evaluations that had finished.
  g.set_attribute("committed", static_cast<double>(rows.size()));
}

// The file's seal line (dem/io/sealed_file.hpp): the whole file is checked before HDF5 reads any of it.
constexpr std::string_view seal_tag = "calidem-history-sha256";

/// The whole file, built in memory.
std::string file_image(const std::string& path, const std::string& study_json,
                       const std::map<std::string, std::vector<EvaluationRecord>>& records,
                       const std::map<std::string, ProblemShape>& shapes) {
  Hdf5File f = Hdf5File::create_in_memory(path);
  Hdf5Group root = f.root();
  root.set_attribute("format", format_name);
  root.set_attribute("format_version", static_cast<double>(format_version));
  root.write_string("study", study_json);
  root.set_attribute("study_sha256", dem::io::sha256_hex(study_json));
  root.create_group("problems");
  for (const auto& [name, shape] : shapes) {
    create_problem(root, name, shape);
    Hdf5Group g = root.open_group("problems/" + name);
    const auto it = records.find(name);
    if (it == records.end()) continue;
    std::vector<Row> rows;
    for (const auto& r : it->second) rows.push_back(to_row(r, shape));
    write_rows(g, name, rows);
  }
  return dem::io::seal(f.image(), seal_tag);
}

// ---- reading ----

/// What a file holds: its study text, and per problem its shape and the records that check.
/// `damage` says what is wrong where it stops being trustworthy (nothing: all is well).
struct Contents {
  std::string study_json;
  std::map<std::string, std::vector<EvaluationRecord>> records;
  std::map<std::string, ProblemShape> shapes;
  std::optional<HistoryDamaged> damage;
};

/// Reads one problem's committed records up to the first that fails its checksum; throws
/// HistoryDamaged when its datasets cannot be read at all.
std::vector<EvaluationRecord> read_problem(const std::string& path, const std::string& name,
                                           const Hdf5Group& g, int version,
                                           std::optional<HistoryDamaged>& damage) {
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
  const auto sums =
      version >= 2 ? g.open_dataset("checksum").read<std::int64_t>() : std::vector<std::int64_t>{};
  if (stage.size() < n || seed.size() < n || status.size() < n || misfit.size() < n || wall.size() < n ||
      xs.size() < n * dim || terms.size() < 3 * n || (version >= 2 && sums.size() < 4 * n))
    throw HistoryDamaged(path, name, -1, "fewer rows than committed evaluations");
  struct Mc {
    std::vector<double> p, su, rho, k0, t;
    std::size_t levels;
  };
  std::vector<Mc> mcs;
  for (std::size_t m = 0; g.contains("mc_" + std::to_string(m)); ++m) {
    const Hdf5Group mg = g.open_group("mc_" + std::to_string(m));
    const auto sud = mg.open_dataset("sigma_u_Pa");
    Mc c{mg.open_dataset("parameters").read<double>(),
         sud.read<double>(),
         mg.open_dataset("bulk_density_kg_m3").read<double>(),
         mg.open_dataset("k0").read<double>(),
         mg.open_dataset("terms").read<double>(),
         sud.columns()};
    if (c.p.size() < recorded_parameters().size() * n || c.su.size() < c.levels * n ||
        c.rho.size() < c.levels * n || c.k0.size() < n || c.t.size() < 3 * n)
      throw HistoryDamaged(path, name, -1,
                           "mc_" + std::to_string(m) + ": fewer rows than committed evaluations");
    mcs.push_back(std::move(c));
  }
  const auto slice = [](const std::vector<double>& v, std::size_t i, std::size_t width) {
    return std::vector<double>(v.begin() + static_cast<std::ptrdiff_t>(i * width),
                               v.begin() + static_cast<std::ptrdiff_t>((i + 1) * width));
  };
  std::vector<EvaluationRecord> out;
  for (std::size_t i = 0; i < n; ++i) {
    Row w{stage[i], slice(xs, i, dim), seed[i], status[i], misfit[i], slice(terms, i, 3), wall[i], "", {}};
    if (w.status != 0) {
      const std::string e = "errors/e" + std::to_string(i);
      w.error = g.contains(e) ? g.open_dataset(e).read_string() : "(no message)";
    }
    for (const auto& c : mcs)
      w.moisture.push_back({slice(c.p, i, recorded_parameters().size()), slice(c.su, i, c.levels),
                            slice(c.rho, i, c.levels), c.k0[i], slice(c.t, i, 3)});
    if (version >= 2) {
      const std::vector<std::int64_t> stored(sums.begin() + static_cast<std::ptrdiff_t>(4 * i),
                                             sums.begin() + static_cast<std::ptrdiff_t>(4 * i + 4));
      if (stored != checksum(name, i, w)) {
        damage.emplace(path, name, static_cast<long>(i), "the record's checksum does not match its values");
        break;
      }
    }
    out.push_back(from_row(w));
  }
  return out;
}

Contents read_contents(const std::string& path, const std::string& bytes) {
  Contents c;
  const auto damaged = [&](const std::string& why) { c.damage.emplace(path, "", -1, why); };
  try {
    // A changed byte anywhere is damage, found before HDF5 sees any of it: HDF5 is not hardened
    // against damaged metadata (a failed open can leave library state that hangs at exit).
    const dem::io::Seal sum = dem::io::check_seal(bytes, seal_tag);
    const std::string sum_mismatch = "the file's SHA-256 (its last line) does not match its contents";
    if (sum == dem::io::Seal::bad) {
      damaged(sum_mismatch + "; none of it is used");
      return c;
    }
    const Hdf5File f = Hdf5File::open_image(path, bytes);
    const Hdf5Group root = f.root();
    // Another kind of file, or a newer format, is not damage: it is the user's to sort out, and
    // is never moved aside.
    if (!root.has_attribute("format") || root.string_attribute("format") != format_name)
      throw dem::InputError(path, "not a calibration history (attribute format is not " +
                                      std::string(format_name) + ")");
    const double version = root.double_attribute("format_version");
    if (!(version >= 1 && version <= format_version))
      throw dem::InputError(path, "history format version " + dem::format_number(version) +
                                      " is newer than this calidem reads (1 to " +
                                      std::to_string(format_version) + ")");
    // Format 2 without its checksum line (a flip in the line's tag): the HDF5 part is intact,
    // and the per-record checksums still hold each record to account.
    if (version >= 2 && sum != dem::io::Seal::good) damaged(sum_mismatch);
    const std::string study = root.open_dataset("study").read_string();
    if (version >= 2 && root.string_attribute("study_sha256") != dem::io::sha256_hex(study)) {
      damaged("the stored study text does not match its checksum");
      return c; // the caller's study text replaces it
    }
    c.study_json = study;
    const Hdf5Group problems = root.open_group("problems");
    for (const auto& name : problems.children()) {
      const Hdf5Group g = problems.open_group(name);
      ProblemShape s{g.open_dataset("x").columns(), {}};
      for (std::size_t m = 0; g.contains("mc_" + std::to_string(m)); ++m)
        s.levels.push_back(g.open_group("mc_" + std::to_string(m)).open_dataset("sigma_u_Pa").columns());
      c.shapes[name] = s;
      c.records[name] = read_problem(path, name, g, static_cast<int>(version), c.damage);
    }
  } catch (const dem::io::Hdf5Error& e) {
    damaged(std::string("not a readable HDF5 history: ") + e.what());
  } catch (const HistoryDamaged& e) {
    c.damage = e;
  }
  return c;
}

} // namespace

HistoryDamaged::HistoryDamaged(const std::string& path, const std::string& problem, long evaluation,
                               const std::string& why)
    : std::runtime_error(path + ": damaged calibration history" +
                         (problem.empty() ? "" : ", problem " + problem) +
                         (evaluation < 0 ? "" : ", evaluation " + std::to_string(evaluation)) + ": " + why),
      problem_(problem), evaluation_(evaluation) {}

std::string to_string(Stage s) {
  switch (s) {
  case Stage::global:
    return "global";
  case Stage::local:
    return "local";
  case Stage::replicate:
    return "replicate";
  case Stage::initial:
    return "initial";
  case Stage::bayes:
    return "bayes";
  }
  return "unknown";
}

std::map<std::string, std::vector<EvaluationRecord>> read_history(const std::string& path) {
  return read_history_file(path).records;
}

HistoryFile read_history_file(const std::string& path) {
  std::string bytes;
  try {
    bytes = dem::io::read_file(path);
  } catch (const dem::io::IoError& e) {
    if (e.error() == ENOENT) throw dem::InputError(path, "no calibration history there");
    if (e.error() == EISDIR) throw dem::InputError(path, "is a folder, not a calibration history");
    throw;
  }
  Contents c = read_contents(path, bytes);
  if (c.damage) throw *c.damage;
  return {std::move(c.study_json), std::move(c.records)};
}

History::History(const std::string& path, const std::string& study_json)
    : path_(path), study_json_(study_json) {
  // What a writer killed between its write and its rename left (the one writer is this one: the
  // runs folder's lock is held).
  std::error_code ignored;
  std::filesystem::remove(path + ".tmp", ignored);
  std::string bytes;
  try {
    bytes = dem::io::read_file(path);
  } catch (const dem::io::IoError& e) {
    if (e.error() == ENOENT) return; // a new history: written at the first append
    if (e.error() == EISDIR)
      throw dem::InputError(path,
                            "is a folder; the calibration history belongs there (move the folder away)");
    throw;
  }
  Contents c = read_contents(path, bytes);
  if (!c.study_json.empty()) study_json_ = c.study_json;
  records_ = std::move(c.records);
  shapes_ = std::move(c.shapes);
  if (!c.damage) return;
  // Kept aside for inspection; what checked is written back at once, so the file under its
  // name is always trustworthy.
  const std::string aside = dem::io::move_aside(path);
  long kept = 0;
  for (const auto& [name, recs] : records_) kept += static_cast<long>(recs.size());
  std::fprintf(stderr,
               "calidem: %s\n  moved it to %s; kept the %ld evaluations before the damage, the rest are "
               "computed again (run folders that are complete are read back, not simulated)\n",
               c.damage->what(), aside.c_str(), kept);
  dem::io::write_file_atomically(path, file_image(path, study_json_, records_, shapes_));
}

std::vector<EvaluationRecord> History::records(const std::string& problem) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto it = records_.find(problem);
  return it == records_.end() ? std::vector<EvaluationRecord>{} : it->second;
}

void History::append(const std::string& problem, const ProblemShape& shape, const EvaluationRecord& r) {
  const std::lock_guard<std::mutex> lock(mutex_);
  auto records = records_;
  auto shapes = shapes_;
  shapes.emplace(problem, shape);
  records[problem].push_back(r);
  if (std::filesystem::path(path_).has_parent_path())
    std::filesystem::create_directories(std::filesystem::path(path_).parent_path());
  // The new state is adopted only once it is on disk: a failed write changes nothing (unless the
  // file was replaced and only its durability is in doubt: then it holds the record).
  try {
    dem::io::write_file_atomically(path_, file_image(path_, study_json_, records, shapes));
  } catch (const dem::io::IoError& e) {
    if (e.replaced()) {
      records_ = std::move(records);
      shapes_ = std::move(shapes);
    }
    throw;
  }
  records_ = std::move(records);
  shapes_ = std::move(shapes);
}

} // namespace calidem::calib

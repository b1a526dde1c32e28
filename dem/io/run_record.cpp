#include "dem/io/run_record.hpp"

#include "dem/input_error.hpp"
#include "dem/io/hdf5_file.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <limits>
#include <numeric>
#include <optional>
#include <set>
#include <stdexcept>
#include <vector>

// The project version; a build may define it (e.g. from CMake's PROJECT_VERSION).
#ifndef CALIDEM_VERSION
#define CALIDEM_VERSION "0.1.0"
#endif

namespace dem::io {

namespace {

using Clock = std::chrono::steady_clock;

std::string iso_time_now() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

/// The next multiple of `interval` strictly after `t`; with no interval, every call is due.
double next_multiple(double t, double interval) {
  return interval > 0 ? (std::floor(t / interval) + 1) * interval : -std::numeric_limits<double>::infinity();
}

void check_option(double v, const char* name) {
  if (!std::isfinite(v) || v < 0)
    throw InputError(std::string("RunRecordOptions.") + name,
                     "must be a finite number >= 0, not " + std::to_string(v));
}

/// One appendable dataset and the rows not yet written to it.
template <class T> struct Column {
  Hdf5Dataset data;
  std::vector<T> pending;

  void write() {
    if (pending.empty()) return;
    data.append(std::span<const T>(pending));
    pending.clear();
  }
  void push(const Vec3& v) { pending.insert(pending.end(), {v.x(), v.y(), v.z()}); }
};

template <class T>
Column<T> appendable(Hdf5Group& g, const std::string& name, std::size_t columns, const char* unit,
                     std::size_t chunk_rows) {
  constexpr ElementType type = std::is_same_v<T, double> ? ElementType::float64 : ElementType::int64;
  Column<T> c{g.create_appendable(name, type, columns, chunk_rows), {}};
  c.data.set_attribute("unit", unit);
  return c;
}

struct WallColumns {
  Column<double> position, force;
  Column<std::int64_t> contacts;
  std::optional<Column<double>> band_pressure; // cylinders only
};

/// The group name of wall i: Wall::name made a valid, unique HDF5 link name.
std::string wall_group_name(const std::string& name, std::size_t i, std::set<std::string>& taken) {
  std::string s = name;
  for (char& c : s)
    if (c == '/') c = '_';
  if (s.empty() || s == "." || s == "..") s = "wall_" + std::to_string(i);
  if (taken.contains(s)) s += "_" + std::to_string(i);
  while (taken.contains(s)) s += "_";
  taken.insert(s);
  return s;
}

Vec3 wall_position(const Wall& w) {
  if (const auto* p = std::get_if<PlaneWall>(&w.shape)) return p->point;
  const auto& c = std::get<CylinderWall>(w.shape);
  return {c.centre_x, c.centre_y, c.z_min};
}

/// Memory positions of the bodies in the order of their ids (insertion order): a direct inverse
/// when the ids are 0..n-1, as World makes them, else a sort.
std::vector<std::size_t> insertion_order(const Bodies& b) {
  const std::size_t n = b.size();
  std::vector<std::size_t> order(n, n);
  bool permutation = b.id.size() == n;
  for (std::size_t i = 0; i < n && permutation; ++i) {
    const Index id = b.id[i];
    permutation = id < n && order[id] == n;
    if (permutation) order[id] = i;
  }
  if (permutation) return order;
  std::iota(order.begin(), order.end(), std::size_t{0});
  if (b.id.size() == n)
    std::stable_sort(order.begin(), order.end(), [&](auto x, auto y) { return b.id[x] < b.id[y]; });
  return order;
}

std::int32_t as_int32(Index v, const std::string& file, const char* what) {
  if (v > static_cast<Index>(std::numeric_limits<std::int32_t>::max()))
    throw Hdf5Error(file, what, "index " + std::to_string(v) + " does not fit an int32");
  return static_cast<std::int32_t>(v);
}

} // namespace

struct RunRecord::Impl {
  // Everything that holds an HDF5 identifier besides the file: released before the file closes,
  // so that closing really closes and reports its errors.
  struct Open {
    Hdf5Group timeseries, snapshots, walls;
    Column<double> time, kinetic_energy, coordination_number;
    Column<std::int64_t> step, sphere_contacts, wall_contacts;
    std::vector<WallColumns> wall_columns;
  };

  std::string path;
  RunRecordOptions options;
  Hdf5File file;
  std::optional<Open> open;

  std::vector<std::string> wall_names; // as in the World at the first sample
  bool walls_ready = false;
  std::size_t rows = 0, pending_rows = 0, snapshots = 0;
  double next_sample = -std::numeric_limits<double>::infinity();
  double next_snapshot = -std::numeric_limits<double>::infinity();
  std::optional<std::uint64_t> last_row_step, last_snapshot_step;
  Clock::time_point last_flush = Clock::now();

  Impl(const std::string& p, std::string_view config_json, RunRecordOptions o)
      : path(p), options(std::move(o)), file(Hdf5File::create(p, options.overwrite)) {
    Hdf5Group root = file.root();
    Hdf5Group config = root.create_group("config");
    config.set_attribute("calidem_version", options.calidem_version.empty() ? std::string(CALIDEM_VERSION)
                                                                            : options.calidem_version);
    config.set_attribute("created", iso_time_now());
    config.set_attribute("sample_interval", options.sample_interval);
    config.set_attribute("snapshot_interval", options.snapshot_interval);
    config.write_string("json", config_json);

    Hdf5Group ts = root.create_group("timeseries");
    const std::size_t ch = options.chunk_rows;
    // Made one by one, in this order (readers list creation order), then moved into place.
    auto time = appendable<double>(ts, "time", 0, "s", ch);
    auto step = appendable<std::int64_t>(ts, "step", 0, "1", ch);
    auto ke = appendable<double>(ts, "kinetic_energy", 0, "J", ch);
    auto coordination = appendable<double>(ts, "coordination_number", 0, "1", ch);
    auto sphere_contacts = appendable<std::int64_t>(ts, "sphere_contacts", 0, "1", ch);
    auto wall_contacts = appendable<std::int64_t>(ts, "wall_contacts", 0, "1", ch);
    Hdf5Group walls = ts.create_group("walls");
    Hdf5Group snaps = root.create_group("snapshots");
    open.emplace(Open{std::move(ts),
                      std::move(snaps),
                      std::move(walls),
                      std::move(time),
                      std::move(ke),
                      std::move(coordination),
                      std::move(step),
                      std::move(sphere_contacts),
                      std::move(wall_contacts),
                      {}});
    file.flush(); // a run killed before its first sample still leaves a valid file
  }

  Open& live() {
    if (!open) throw std::logic_error(path + ": the run record is closed");
    return *open;
  }

  void set_up_walls(const World& world) {
    Open& o = live();
    std::set<std::string> taken;
    const std::size_t ch = options.chunk_rows;
    for (std::size_t i = 0; i < world.walls().size(); ++i) {
      const Wall& w = world.walls()[i];
      Hdf5Group g = o.walls.create_group(wall_group_name(w.name, i, taken));
      g.set_attribute("name", w.name);
      g.set_attribute("index", static_cast<double>(i));
      WallColumns c{appendable<double>(g, "position", 3, "m", ch), appendable<double>(g, "force", 3, "N", ch),
                    appendable<std::int64_t>(g, "contacts", 0, "1", ch), std::nullopt};
      if (const auto* p = std::get_if<PlaneWall>(&w.shape)) {
        g.set_attribute("kind", "plane");
        const double n[3] = {p->normal.x(), p->normal.y(), p->normal.z()};
        g.set_attribute("normal", std::span<const double>(n));
      } else {
        const auto& cyl = std::get<CylinderWall>(w.shape);
        g.set_attribute("kind", "cylinder");
        g.set_attribute("radius", cyl.radius);
        g.set_attribute("height", cyl.z_max - cyl.z_min);
        g.set_attribute("band_z_min", w.sensor.z_min);
        g.set_attribute("band_z_max", w.sensor.z_max);
        c.band_pressure = appendable<double>(g, "band_pressure", 0, "Pa", ch);
      }
      o.wall_columns.push_back(std::move(c));
      wall_names.push_back(w.name);
    }
    walls_ready = true;
  }

  void check_walls(const World& world) const {
    const auto& walls = world.walls();
    if (walls.size() != wall_names.size())
      throw std::runtime_error(path + ": /timeseries/walls: the World has " + std::to_string(walls.size()) +
                               " walls but had " + std::to_string(wall_names.size()) +
                               " at the first sample; a record follows a fixed set of walls, so start a "
                               "new record after adding or removing one");
    for (std::size_t i = 0; i < walls.size(); ++i)
      if (walls[i].name != wall_names[i])
        throw std::runtime_error(path + ": /timeseries/walls: wall " + std::to_string(i) + " is now '" +
                                 walls[i].name + "', not '" + wall_names[i] +
                                 "': walls may not be replaced or reordered during a record");
  }

  bool add_row(const World& world) {
    if (last_row_step == world.step_count()) return false;
    if (!walls_ready)
      set_up_walls(world);
    else
      check_walls(world);
    Open& o = live();
    o.time.pending.push_back(world.time());
    o.step.pending.push_back(static_cast<std::int64_t>(world.step_count()));
    o.kinetic_energy.pending.push_back(world.kinetic_energy());
    o.coordination_number.pending.push_back(world.coordination_number());
    o.sphere_contacts.pending.push_back(static_cast<std::int64_t>(world.contact_stats().sphere_contacts));
    o.wall_contacts.pending.push_back(static_cast<std::int64_t>(world.contact_stats().wall_contacts));
    for (std::size_t i = 0; i < o.wall_columns.size(); ++i) {
      const Wall& w = world.walls()[i];
      WallColumns& c = o.wall_columns[i];
      c.position.push(wall_position(w));
      c.force.push(w.load.force);
      c.contacts.pending.push_back(w.load.contacts);
      if (c.band_pressure) c.band_pressure->pending.push_back(w.sensed_pressure());
    }
    last_row_step = world.step_count();
    ++rows;
    // Rows go to HDF5 only inside flush(), so the file on disk changes only in short bursts that
    // end flushed; pending rows are bounded to one chunk per dataset.
    if (++pending_rows >= options.chunk_rows ||
        Clock::now() - last_flush >= std::chrono::duration<double>(options.flush_interval))
      flush();
    return true;
  }

  void write_rows() {
    Open& o = live();
    o.time.write();
    o.step.write();
    o.kinetic_energy.write();
    o.coordination_number.write();
    o.sphere_contacts.write();
    o.wall_contacts.write();
    for (WallColumns& c : o.wall_columns) {
      c.position.write();
      c.force.write();
      c.contacts.write();
      if (c.band_pressure) c.band_pressure->write();
    }
    pending_rows = 0;
  }

  void flush() {
    write_rows();
    file.flush();
    last_flush = Clock::now();
  }

  std::size_t snapshot(const World& world) {
    Open& o = live();
    // Two snapshots of one state would waste space and give a viewer two frames at one time.
    if (last_snapshot_step == world.step_count()) return snapshots - 1;
    char name[32];
    std::snprintf(name, sizeof name, "%06zu", snapshots);
    Hdf5Group g = o.snapshots.create_group(name);
    g.set_attribute("time", world.time());
    g.set_attribute("step", static_cast<double>(world.step_count()));

    const Bodies& b = world.bodies();
    const Spheres& s = world.spheres();
    const std::size_t n = b.size(), m = s.size();
    // Rows in insertion order, not the kernel's memory order (which it re-sorts by position
    // during a run): row i is the same body in every snapshot, and a sphere's rows follow.
    const std::vector<std::size_t> order = insertion_order(b);
    std::vector<std::size_t> sphere_order;
    sphere_order.reserve(m);
    for (std::size_t bi : order)
      for (Index si = b.first_sphere[bi]; si < b.first_sphere[bi + 1]; ++si) sphere_order.push_back(si);

    // Flattened copies: microseconds for 20,000 spheres, and no reliance on Eigen's layout.
    std::vector<double> v(4 * std::max(n, m));
    auto put = [&](const char* dataset, const std::vector<std::size_t>& which, auto&& row, int columns,
                   const char* unit) {
      for (std::size_t i = 0; i < which.size(); ++i) row(which[i], &v[columns * i]);
      g.write_dataset(dataset, std::span<const double>(v.data(), columns * which.size()),
                      static_cast<std::size_t>(columns))
          .set_attribute("unit", unit);
    };
    auto vec3 = [](const std::vector<Vec3>& src) {
      return [&src](std::size_t i, double* out) {
        for (int k = 0; k < 3; ++k) out[k] = src[i][k];
      };
    };
    put("body_position", order, vec3(b.position), 3, "m");
    put(
        "body_orientation", order,
        [&](std::size_t i, double* out) {
          const Quat& r = b.orientation[i];
          out[0] = r.w();
          out[1] = r.x();
          out[2] = r.y();
          out[3] = r.z();
        },
        4, "1");
    put("body_velocity", order, vec3(b.velocity), 3, "m/s");
    put("body_angular_velocity", order, vec3(b.angular_velocity), 3, "rad/s");
    std::vector<std::int32_t> ints(std::max(n, m));
    auto put_ints = [&](const char* dataset, std::size_t count, const char* unit) {
      g.write_dataset(dataset, std::span<const std::int32_t>(ints.data(), count)).set_attribute("unit", unit);
    };
    for (std::size_t k = 0; k < n; ++k) ints[k] = as_int32(b.template_id[order[k]], path, "body_template");
    put_ints("body_template", n, "1");
    for (std::size_t k = 0; k < n; ++k) ints[k] = as_int32(b.id[order[k]], path, "body_id");
    put_ints("body_id", n, "1");

    put("sphere_position", sphere_order, vec3(s.position), 3, "m");
    put(
        "sphere_radius", sphere_order, [&](std::size_t i, double* out) { *out = s.radius[i]; }, 1, "m");
    put(
        "sphere_speed", sphere_order, [&](std::size_t i, double* out) { *out = s.velocity[i].norm(); }, 1,
        "m/s");
    {
      std::size_t row = 0;
      for (std::size_t k = 0; k < n; ++k)
        for (Index si = b.first_sphere[order[k]]; si < b.first_sphere[order[k] + 1]; ++si)
          ints[row++] = static_cast<std::int32_t>(k); // < n, which as_int32 checked above
      put_ints("sphere_body", m, "1");
    }

    last_snapshot_step = world.step_count();
    flush();
    return snapshots++;
  }

  void close() {
    if (!open) return;
    flush();
    open.reset();
    file.close();
  }
};

RunRecord::RunRecord(const std::string& path, std::string_view config_json, RunRecordOptions options) {
  check_option(options.sample_interval, "sample_interval");
  check_option(options.snapshot_interval, "snapshot_interval");
  check_option(options.flush_interval, "flush_interval");
  if (options.chunk_rows == 0) throw InputError("RunRecordOptions.chunk_rows", "must be positive");
  impl_ = std::make_unique<Impl>(path, config_json, std::move(options));
}

RunRecord::RunRecord(RunRecord&&) noexcept = default;
RunRecord& RunRecord::operator=(RunRecord&&) noexcept = default;

RunRecord::~RunRecord() {
  if (!impl_) return;
  try {
    impl_->close();
  } catch (const std::exception& e) {
    // A destructor must not throw; losing the record's tail silently would be worse.
    std::cerr << "calidem: closing the run record failed: " << e.what() << '\n';
  }
}

RunRecord::Impl& RunRecord::impl() const {
  if (!impl_) throw std::logic_error("RunRecord: use of a moved-from record");
  impl_->live();
  return *impl_;
}

bool RunRecord::sample(const World& world) {
  Impl& r = impl();
  // Half a step of slack: the accumulated time may fall a hair short of a multiple.
  const double t = world.time() + 0.5 * world.time_step();
  bool recorded = false;
  if (t >= r.next_sample) {
    recorded = r.add_row(world);
    r.next_sample = next_multiple(t, r.options.sample_interval);
  }
  if (r.options.snapshot_interval > 0 && t >= r.next_snapshot) {
    r.snapshot(world);
    r.next_snapshot = next_multiple(t, r.options.snapshot_interval);
  }
  return recorded;
}

void RunRecord::record_row(const World& world) {
  impl().add_row(world);
}
std::size_t RunRecord::snapshot(const World& world) {
  return impl().snapshot(world);
}
void RunRecord::flush() {
  impl().flush();
}
void RunRecord::close() {
  if (impl_) impl_->close();
}
const std::string& RunRecord::path() const {
  return impl_->path;
}
std::size_t RunRecord::rows() const {
  return impl_->rows;
}
std::size_t RunRecord::snapshots() const {
  return impl_->snapshots;
}

} // namespace dem::io

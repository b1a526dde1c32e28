#include "dem/io/checkpoint.hpp"

#include "dem/io/durable_file.hpp"
#include "dem/io/sealed_file.hpp"

#include "dem/input_error.hpp"
#include "dem/io/hdf5_file.hpp"

#include <cstdio>
#include <filesystem>
#include <limits>
#include <span>
#include <sstream>

// The project version; a build may define it (e.g. from CMake's PROJECT_VERSION).
#ifndef CALIDEM_VERSION
#define CALIDEM_VERSION "0.1.0"
#endif

namespace dem::io {

namespace {
constexpr std::string_view seal_tag = "calidem-checkpoint-sha256";
}

namespace {

std::string group_name(std::size_t k) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%06zu", k);
  return buf;
}

std::vector<double> flat(const std::vector<Vec3>& v) {
  std::vector<double> out;
  out.reserve(3 * v.size());
  for (const Vec3& x : v) out.insert(out.end(), {x.x(), x.y(), x.z()});
  return out;
}

std::span<const double> span3(const Vec3& v) {
  return {v.data(), 3};
}

void write_vec3(Hdf5Group& g, const std::string& name, const std::vector<Vec3>& v) {
  const auto f = flat(v);
  g.write_dataset<double>(name, f, 3);
}

void write_int(Hdf5Group& g, const std::string& name, std::int64_t value) {
  g.write_dataset<std::int64_t>(name, std::span<const std::int64_t>(&value, 1));
}

template <class T>
void write_indices(Hdf5Group& g, const std::string& name, const std::vector<T>& v, std::size_t columns) {
  std::vector<std::int64_t> out;
  if constexpr (std::is_same_v<T, Index>)
    out.assign(v.begin(), v.end());
  else
    for (const auto& a : v) out.insert(out.end(), a.begin(), a.end());
  g.write_dataset<std::int64_t>(name, out, columns);
}

// One array of body_state_columns or sphere_state_columns as its dataset.
void write_column(Hdf5Group& g, std::string_view name, const std::vector<Index>& v) {
  write_indices(g, std::string(name), v, 0);
}
void write_column(Hdf5Group& g, std::string_view name, const std::vector<Vec3>& v) {
  write_vec3(g, std::string(name), v);
}
void write_column(Hdf5Group& g, std::string_view name, const std::vector<Quat>& v) {
  std::vector<double> q;
  q.reserve(4 * v.size());
  for (const Quat& o : v) q.insert(q.end(), {o.w(), o.x(), o.y(), o.z()});
  g.write_dataset<double>(std::string(name), q, 4);
}

std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ",") + n;
  return s;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  if (s.empty()) return out;
  std::size_t start = 0;
  for (std::size_t k; (k = s.find(',', start)) != std::string::npos; start = k + 1)
    out.push_back(s.substr(start, k - start));
  out.push_back(s.substr(start));
  return out;
}

// Reading: every shape is checked, so a damaged file is an error, never out-of-range access.
class Reader {
public:
  explicit Reader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& object, const std::string& what) const {
    throw InputError(path_ + ": " + object, what);
  }

  std::vector<double> doubles(const Hdf5Group& g, const std::string& name, std::size_t rows,
                              std::size_t columns) const {
    const Hdf5Dataset d = g.open_dataset(name);
    const auto v = d.read<double>();
    if (v.size() != rows * columns)
      fail(d.path(), "holds " + std::to_string(v.size()) + " values, expected " + std::to_string(rows) +
                         " x " + std::to_string(columns));
    return v;
  }

  std::vector<Vec3> vec3s(const Hdf5Group& g, const std::string& name, std::size_t rows) const {
    const auto v = doubles(g, name, rows, 3);
    std::vector<Vec3> out(rows);
    for (std::size_t k = 0; k < rows; ++k) out[k] = Vec3(v[3 * k], v[3 * k + 1], v[3 * k + 2]);
    return out;
  }

  std::vector<std::int64_t> ints(const Hdf5Group& g, const std::string& name) const {
    return g.open_dataset(name).read<std::int64_t>();
  }

  std::int64_t one_int(const Hdf5Group& g, const std::string& name) const {
    const auto v = ints(g, name);
    if (v.size() != 1) fail(g.path() + "/" + name, "is not a single value");
    return v[0];
  }

  std::uint64_t count(const Hdf5Group& g, const std::string& name) const {
    const std::int64_t v = one_int(g, name);
    if (v < 0) fail(g.path() + "/" + name, "is negative");
    return static_cast<std::uint64_t>(v);
  }

  /// Rows of `columns` indices, each below `limit`.
  std::vector<Index> indices(const Hdf5Group& g, const std::string& name, std::size_t columns,
                             std::size_t limit) const {
    const auto v = ints(g, name);
    if (v.size() % columns != 0) fail(g.path() + "/" + name, "does not hold whole rows");
    std::vector<Index> out;
    out.reserve(v.size());
    for (const std::int64_t x : v) {
      if (x < 0 || static_cast<std::uint64_t>(x) >= limit) fail(g.path() + "/" + name, "index out of range");
      out.push_back(static_cast<Index>(x));
    }
    return out;
  }

  // One array of body_state_columns or sphere_state_columns, of `rows` entries.
  void column(const Hdf5Group& g, std::string_view name, std::size_t rows, std::vector<Index>& out) const {
    out = indices(g, std::string(name), 1, std::numeric_limits<Index>::max());
    if (out.size() != rows)
      fail(g.path() + "/" + std::string(name),
           "holds " + std::to_string(out.size()) + " values, expected " + std::to_string(rows));
  }
  void column(const Hdf5Group& g, std::string_view name, std::size_t rows, std::vector<Vec3>& out) const {
    out = vec3s(g, std::string(name), rows);
  }
  void column(const Hdf5Group& g, std::string_view name, std::size_t rows, std::vector<Quat>& out) const {
    const auto q = doubles(g, std::string(name), rows, 4);
    out.clear();
    out.reserve(rows);
    for (std::size_t k = 0; k < rows; ++k)
      out.emplace_back(q[4 * k], q[4 * k + 1], q[4 * k + 2], q[4 * k + 3]);
  }

  Vec3 vec3_attribute(const Hdf5Object& o, const std::string& name) const {
    const auto v = o.double_array_attribute(name);
    if (v.size() != 3) fail(o.path() + "@" + name, "is not a 3-vector");
    return {v[0], v[1], v[2]};
  }

  std::size_t size_attribute(const Hdf5Object& o, const std::string& name, std::size_t limit) const {
    const double v = o.double_attribute(name);
    if (!(v >= 0 && v <= static_cast<double>(limit)) || v != static_cast<double>(static_cast<std::size_t>(v)))
      fail(o.path() + "@" + name, "is not a count");
    return static_cast<std::size_t>(v);
  }

private:
  std::string path_;
};

void write_settings(Hdf5Group g, const WorldSettings& s) {
  g.set_attribute("time_step", s.time_step);
  g.set_attribute("gravity", span3(s.gravity));
  g.set_attribute("skin", s.skin);
  g.set_attribute("safe_fraction", s.safe_fraction);
  g.set_attribute("reference_overlap", s.reference_overlap);
  g.set_attribute("max_overlap", s.max_overlap);
  g.set_attribute("domain_min", span3(s.domain_min));
  g.set_attribute("domain_max", span3(s.domain_max));
  write_int(g, "parallel_threshold", s.parallel_threshold);
  write_int(g, "reorder_interval", static_cast<std::int64_t>(s.reorder_interval));
}

WorldSettings read_settings(const Reader& r, const Hdf5Group& g) {
  WorldSettings s;
  s.time_step = g.double_attribute("time_step");
  s.gravity = r.vec3_attribute(g, "gravity");
  s.skin = g.double_attribute("skin");
  s.safe_fraction = g.double_attribute("safe_fraction");
  s.reference_overlap = g.double_attribute("reference_overlap");
  s.max_overlap = g.double_attribute("max_overlap");
  s.domain_min = r.vec3_attribute(g, "domain_min");
  s.domain_max = r.vec3_attribute(g, "domain_max");
  s.parallel_threshold = r.one_int(g, "parallel_threshold");
  s.reorder_interval = r.count(g, "reorder_interval");
  return s;
}

void write_wall(Hdf5Group g, const Wall& w) {
  g.set_attribute("name", w.name);
  if (const auto* c = std::get_if<CylinderWall>(&w.shape)) {
    g.set_attribute("kind", "cylinder");
    g.set_attribute("centre_x", c->centre_x);
    g.set_attribute("centre_y", c->centre_y);
    g.set_attribute("radius", c->radius);
    g.set_attribute("z_min", c->z_min);
    g.set_attribute("z_max", c->z_max);
  } else {
    const auto& p = std::get<PlaneWall>(w.shape);
    g.set_attribute("kind", "plane");
    g.set_attribute("point", span3(p.point));
    g.set_attribute("normal", span3(p.normal));
  }
  g.set_attribute("velocity", span3(w.velocity));
  g.set_attribute("friction_sliding", w.friction.sliding);
  g.set_attribute("friction_rolling", w.friction.rolling);
  g.set_attribute("active", w.active ? 1.0 : 0.0);
  // The sensor's and its force's names from before they were generic: existing files load.
  g.set_attribute("band_z_min", w.sensor.z_min);
  g.set_attribute("band_z_max", w.sensor.z_max);
  g.set_attribute("load_force", span3(w.load.force));
  g.set_attribute("load_contacts", static_cast<double>(w.load.contacts));
  g.set_attribute("load_band_radial_force", w.load.sensed_normal_force);
}

Wall read_wall(const Reader& r, const Hdf5Group& g) {
  Wall w;
  w.name = g.string_attribute("name");
  const std::string kind = g.string_attribute("kind");
  if (kind == "cylinder") {
    w.shape =
        CylinderWall{g.double_attribute("centre_x"), g.double_attribute("centre_y"),
                     g.double_attribute("radius"), g.double_attribute("z_min"), g.double_attribute("z_max")};
  } else if (kind == "plane") {
    w.shape = PlaneWall{r.vec3_attribute(g, "point"), r.vec3_attribute(g, "normal")};
  } else {
    r.fail(g.path() + "@kind", "unknown wall kind \"" + kind + "\"");
  }
  w.velocity = r.vec3_attribute(g, "velocity");
  w.friction = {g.double_attribute("friction_sliding"), g.double_attribute("friction_rolling")};
  w.active = g.double_attribute("active") != 0;
  w.sensor.z_min = g.double_attribute("band_z_min");
  w.sensor.z_max = g.double_attribute("band_z_max");
  w.load.force = r.vec3_attribute(g, "load_force");
  w.load.contacts = static_cast<int>(r.size_attribute(g, "load_contacts", std::numeric_limits<int>::max()));
  w.load.sensed_normal_force = g.double_attribute("load_band_radial_force");
  return w;
}

std::string file_image(const WorldState& s, const std::string& path, std::string_view run_config_json,
                       std::string_view rng_state) {
  Hdf5File file = Hdf5File::create_in_memory(path);
  Hdf5Group root = file.root();
  root.set_attribute("format", checkpoint_format);
  root.set_attribute("format_version", static_cast<double>(checkpoint_format_version));
  root.set_attribute("calidem_version", CALIDEM_VERSION);
  root.set_attribute("time", s.time);
  root.set_attribute("ready", s.ready ? 1.0 : 0.0);
  root.write_string("run_config", run_config_json);
  root.write_string("rng_state", rng_state);
  Hdf5Group clock = root.create_group("clock");
  write_int(clock, "step", static_cast<std::int64_t>(s.steps));
  write_int(clock, "list_builds", static_cast<std::int64_t>(s.list_builds));
  write_settings(root.create_group("settings"), s.settings);

  Hdf5Group templates = root.create_group("templates");
  templates.set_attribute("count", static_cast<double>(s.templates.size()));
  for (std::size_t k = 0; k < s.templates.size(); ++k) {
    const BodyTemplate& t = s.templates[k];
    Hdf5Group g = templates.create_group(group_name(k));
    std::vector<Vec3> offsets;
    std::vector<double> radii;
    for (const auto& cs : t.spheres) {
      offsets.push_back(cs.offset);
      radii.push_back(cs.radius);
    }
    write_vec3(g, "sphere_offset", offsets);
    g.write_dataset<double>("sphere_radius", radii);
    g.set_attribute("mass", t.mass);
    g.set_attribute("principal_inertia", span3(t.principal_inertia));
    g.set_attribute("bounding_radius", t.bounding_radius);
  }

  Hdf5Group bodies = root.create_group("bodies");
  for_each_column([&](const auto& c) { write_column(bodies, c.name, s.bodies.*c.array); },
                  body_state_columns);
  Hdf5Group spheres = root.create_group("spheres");
  for_each_column([&](const auto& c) { write_column(spheres, c.name, s.spheres.*c.array); },
                  sphere_state_columns);

  Hdf5Group walls = root.create_group("walls");
  walls.set_attribute("count", static_cast<double>(s.walls.size()));
  for (std::size_t k = 0; k < s.walls.size(); ++k) write_wall(walls.create_group(group_name(k)), s.walls[k]);

  const ContactHistoryState& h = s.contacts;
  const std::size_t nv = h.value_names.size();
  Hdf5Group contacts = root.create_group("contacts");
  contacts.set_attribute("value_names", join(h.value_names));
  contacts.set_attribute("sphere_contacts", static_cast<double>(s.stats.sphere_contacts));
  contacts.set_attribute("wall_contacts", static_cast<double>(s.stats.wall_contacts));
  contacts.set_attribute("max_relative_overlap", s.stats.max_relative_overlap);
  write_indices(contacts, "pairs", h.pairs, 2);
  contacts.write_dataset<double>("pair_values", h.pair_values, nv);
  write_indices(contacts, "wall_contacts", h.wall_contacts, 2);
  contacts.write_dataset<double>("wall_values", h.wall_values, nv);

  return file.image();
}

WorldState read_state(const Reader& r, const Hdf5Group& root) {
  WorldState s;
  s.time = root.double_attribute("time");
  s.ready = root.double_attribute("ready") != 0;
  const Hdf5Group clock = root.open_group("clock");
  s.steps = r.count(clock, "step");
  s.list_builds = r.count(clock, "list_builds");
  s.settings = read_settings(r, root.open_group("settings"));

  const Hdf5Group templates = root.open_group("templates");
  const std::size_t nt = r.size_attribute(templates, "count", std::numeric_limits<Index>::max());
  for (std::size_t k = 0; k < nt; ++k) {
    const Hdf5Group g = templates.open_group(group_name(k));
    BodyTemplate t;
    const auto radii = g.open_dataset("sphere_radius").read<double>();
    const auto offsets = r.vec3s(g, "sphere_offset", radii.size());
    for (std::size_t i = 0; i < radii.size(); ++i) t.spheres.push_back({offsets[i], radii[i]});
    t.mass = g.double_attribute("mass");
    t.principal_inertia = r.vec3_attribute(g, "principal_inertia");
    t.bounding_radius = g.double_attribute("bounding_radius");
    s.templates.push_back(std::move(t));
  }

  const Hdf5Group bodies = root.open_group("bodies");
  Bodies& b = s.bodies;
  const std::size_t nb = bodies.open_dataset("id").rows();
  for_each_column([&](const auto& c) { r.column(bodies, c.name, nb, b.*c.array); }, body_state_columns);
  for (const Index t : b.template_id)
    if (t >= nt) r.fail(bodies.path() + "/template_id", "index out of range");

  std::size_t ns = 0;
  for (const Index t : b.template_id) ns += s.templates[t].spheres.size();
  const Hdf5Group spheres = root.open_group("spheres");
  for_each_column([&](const auto& c) { r.column(spheres, c.name, ns, s.spheres.*c.array); },
                  sphere_state_columns);

  const Hdf5Group walls = root.open_group("walls");
  const std::size_t nw = r.size_attribute(walls, "count", 32);
  for (std::size_t k = 0; k < nw; ++k) s.walls.push_back(read_wall(r, walls.open_group(group_name(k))));

  const Hdf5Group contacts = root.open_group("contacts");
  ContactHistoryState& h = s.contacts;
  h.value_names = split(contacts.string_attribute("value_names"));
  const std::size_t nv = h.value_names.size();
  s.stats.sphere_contacts = r.size_attribute(contacts, "sphere_contacts", std::numeric_limits<Index>::max());
  s.stats.wall_contacts = r.size_attribute(contacts, "wall_contacts", std::numeric_limits<Index>::max());
  s.stats.max_relative_overlap = contacts.double_attribute("max_relative_overlap");
  const auto pairs = r.indices(contacts, "pairs", 2, ns);
  for (std::size_t k = 0; k + 1 < pairs.size(); k += 2) h.pairs.push_back({pairs[k], pairs[k + 1]});
  h.pair_values = r.doubles(contacts, "pair_values", h.pairs.size(), nv);
  const auto wall_contacts = r.indices(contacts, "wall_contacts", 2, std::max(ns, nw));
  for (std::size_t k = 0; k + 1 < wall_contacts.size(); k += 2)
    h.wall_contacts.push_back({wall_contacts[k], wall_contacts[k + 1]});
  h.wall_values = r.doubles(contacts, "wall_values", h.wall_contacts.size(), nv);
  return s;
}

} // namespace

void save_checkpoint(const World& w, const std::string& path, std::string_view run_config_json,
                     std::string_view rng_state) {
  // Built in memory, then written whole: a full disk or a kill leaves the previous checkpoint.
  write_file_atomically(path, seal(file_image(w.state(), path, run_config_json, rng_state), seal_tag));
}

Restored load_checkpoint(const std::string& path, ContactModel model) {
  const Reader r(path);
  const std::string bytes = read_file(path);
  // Checked before HDF5 sees a byte of it (sealed_file.hpp); older checkpoints have no seal.
  if (check_seal(bytes, seal_tag) == Seal::bad)
    throw Hdf5Error(path, "", "damaged: its SHA-256 (last line) does not match its contents");
  const Hdf5File file = Hdf5File::open_image(path, bytes);
  const Hdf5Group root = file.root();
  if (!root.has_attribute("format") || root.string_attribute("format") != checkpoint_format)
    r.fail("/",
           "is not a calidem checkpoint (no format attribute \"" + std::string(checkpoint_format) + "\")");
  const double version = root.double_attribute("format_version");
  if (version != checkpoint_format_version) {
    std::ostringstream s;
    s << "checkpoint format version " << version << " is not supported (this build reads version "
      << checkpoint_format_version << ")";
    r.fail("/", s.str());
  }
  WorldState state = read_state(r, root);
  std::string config = root.open_dataset("run_config").read_string();
  std::string rng = root.open_dataset("rng_state").read_string();
  try {
    return {World::restore(std::move(model), std::move(state)), std::move(config), std::move(rng)};
  } catch (const InputError& e) {
    throw InputError(path, e.what());
  } catch (const std::runtime_error& e) {
    throw InputError(path, e.what());
  }
}

} // namespace dem::io

// Simulation records: a small bed falls onto a base plane in a cylinder while a RunRecord samples
// it. The record must hold exactly the samples due, the World's values bit for bit, snapshots
// that round-trip every field, a file readable after any flush, and an XDMF view of it all.
#include "tests/system/world_fixtures.hpp"
#include "tests/temp_dir.hpp"

#include "dem/insertion.hpp"
#include "dem/io/hdf5_file.hpp"
#include "dem/io/run_record.hpp"
#include "dem/io/xdmf.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

using namespace dem;
using namespace dem::io;
using namespace testing_worlds;
namespace fs = std::filesystem;

using calidem::test::TempDir;

namespace {

/// 50 Hertz-Mindlin spheres above a frictional base inside a frictionless 5 mm cylinder.
World falling_bed() {
  WorldSettings ws = settings(2.5e-6, Vec3(0, 0, -9.81));
  ws.reorder_interval = 1000; // bodies are re-sorted in memory during the run: records must not care
  World w(ContactModel{hertz_mindlin(0.5), {0.5, 0.0}}, ws);
  const Index t = w.add_template(make_sphere(0.85e-3, 4150));
  w.add_wall(plane_wall("base", Vec3::Zero(), Vec3::UnitZ(), {0.5, 0.0}));
  Wall mould = cylinder_wall("mould", {0, 0, 5e-3, -1e-3, 2e-2}, {0.0, 0.0});
  mould.sensor.z_min = 0;
  mould.sensor.z_max = 3e-3;
  w.add_wall(mould);
  Rng rng(3);
  for (const auto& p : random_placements({0, 0, 5e-3, 0.9e-3, 1.0e-2}, w.templates()[t], 50, 1e-5, rng))
    w.add_body(t, p.position, p.orientation, Vec3(0, 0, -0.3));
  REQUIRE(w.bodies().size() == 50);
  return w;
}

template <class T> bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

/// Every numeric dataset under g carries a unit; returns how many were checked.
int check_units(const Hdf5Group& g) {
  int n = 0;
  for (const std::string& name : g.children()) {
    try { // a group, or else a dataset
      const Hdf5Group sub = g.open_group(name);
      n += check_units(sub);
    } catch (const Hdf5Error&) {
      const Hdf5Dataset d = g.open_dataset(name);
      if (d.is_string()) continue;
      CHECK_MESSAGE(d.has_attribute("unit"), d.path());
      ++n;
    }
  }
  return n;
}

/// A minimal well-formedness check: tags nest and close, attribute quotes pair up.
bool well_formed_xml(const std::string& s) {
  std::vector<std::string> open;
  for (std::size_t i = s.find('<'); i != std::string::npos; i = s.find('<', i + 1)) {
    const std::size_t end = s.find('>', i);
    if (end == std::string::npos) return false;
    const std::string tag = s.substr(i + 1, end - i - 1);
    if (std::count(tag.begin(), tag.end(), '"') % 2 != 0) return false;
    if (tag.starts_with('?') || tag.starts_with('!')) continue;
    if (tag.starts_with('/')) {
      if (open.empty() || open.back() != tag.substr(1)) return false;
      open.pop_back();
    } else if (!tag.ends_with('/')) {
      open.push_back(tag.substr(0, tag.find_first_of(" \t\n")));
    }
  }
  return open.empty();
}

std::size_t occurrences(const std::string& s, const std::string& part) {
  std::size_t n = 0;
  for (std::size_t i = s.find(part); i != std::string::npos; i = s.find(part, i + 1)) ++n;
  return n;
}

} // namespace

TEST_CASE("run record: samples at the interval, the World's values exactly, snapshots and XDMF") {
  TempDir dir;
  const std::string path = dir.file("run.h5");
  World w = falling_bed();
  RunRecordOptions opt;
  opt.sample_interval = 1e-4;   // every 40 steps of 2.5e-6 s
  opt.snapshot_interval = 5e-3; // every 2000 steps, through sample()
  const std::string config = R"({"study": "record test", "bodies": 50})";
  RunRecord record(path, config, opt);

  struct Expected {
    double time;
    std::int64_t step;
    double kinetic_energy, coordination;
    Vec3 base_force, mould_position;
    double band_pressure;
    int base_contacts;
  };
  std::vector<Expected> expected;
  std::vector<double> snapshot_times;
  const int steps = 8000; // 20 ms
  bool twice = false;
  for (int i = 0; i <= steps; ++i) {
    if (i > 0) w.step();
    const std::size_t snaps = record.snapshots();
    if (record.sample(w))
      expected.push_back({w.time(), static_cast<std::int64_t>(w.step_count()), w.kinetic_energy(),
                          w.coordination_number(), w.wall(0).load.force,
                          Vec3(0, 0, std::get<CylinderWall>(w.wall(1).shape).z_min),
                          w.wall(1).sensed_pressure(), w.wall(0).load.contacts});
    if (record.snapshots() > snaps) snapshot_times.push_back(w.time());
    if (record.sample(w)) twice = true; // the same step is never recorded twice
    if (i == steps / 2) {
      // A run killed now leaves what was flushed: copy the file as it is on disk and read it.
      record.flush();
      fs::copy_file(path, dir.file("killed.h5"));
    }
  }
  CHECK_FALSE(twice);
  CHECK(w.contact_stats().wall_contacts > 0); // the bed has landed: the base carries a load
  REQUIRE(expected.size() == steps / 40 + 1);
  CHECK(record.rows() == expected.size());
  REQUIRE(snapshot_times.size() == 5); // t = 0, 5, 10, 15, 20 ms
  const std::size_t last_snapshot = record.snapshots() - 1;
  // The state of the final snapshot, taken by the last sample() call above.
  const Bodies b = w.bodies();
  const Spheres s = w.spheres();
  CHECK(record.snapshot(w) == last_snapshot); // this step has one already: not written twice
  w.step();
  CHECK(record.snapshot(w) == last_snapshot + 1); // an explicit one
  const double explicit_time = w.time();
  record.close();

  {
    const Hdf5File killed = Hdf5File::open(dir.file("killed.h5"));
    CHECK(killed.dataset("timeseries/time").rows() == steps / 2 / 40 + 1);
    CHECK(killed.group("snapshots").children().size() == 3);
  }

  const Hdf5File f = Hdf5File::open(path);
  CHECK(f.dataset("config/json").read_string() == config);
  const Hdf5Group cfg = f.group("config");
  CHECK_FALSE(cfg.string_attribute("calidem_version").empty());
  const std::string created = cfg.string_attribute("created");
  CHECK(created.size() == 20);
  CHECK(created[10] == 'T');
  CHECK(cfg.double_attribute("sample_interval") == 1e-4);

  const auto n = expected.size();
  const auto time = f.dataset("timeseries/time").read<double>();
  const auto step = f.dataset("timeseries/step").read<std::int64_t>();
  const auto ke = f.dataset("timeseries/kinetic_energy").read<double>();
  const auto z = f.dataset("timeseries/coordination_number").read<double>();
  const auto base_force = f.dataset("timeseries/walls/base/force").read<double>();
  const auto base_contacts = f.dataset("timeseries/walls/base/contacts").read<std::int64_t>();
  const auto mould_position = f.dataset("timeseries/walls/mould/position").read<double>();
  const auto band = f.dataset("timeseries/walls/mould/band_pressure").read<double>();
  REQUIRE(time.size() == n);
  REQUIRE(base_force.size() == 3 * n);
  REQUIRE(band.size() == n);
  CHECK(f.dataset("timeseries/sphere_contacts").rows() == n);
  CHECK(f.dataset("timeseries/wall_contacts").rows() == n);
  bool all_equal = true, base_loaded = false;
  for (std::size_t i = 0; i < n; ++i) {
    const Expected& e = expected[i];
    all_equal = all_equal && time[i] == e.time && step[i] == static_cast<std::int64_t>(40 * i) &&
                step[i] == e.step && ke[i] == e.kinetic_energy && z[i] == e.coordination &&
                base_contacts[i] == e.base_contacts && band[i] == e.band_pressure;
    for (int k = 0; k < 3; ++k)
      all_equal = all_equal && std::memcmp(&base_force[3 * i + k], &e.base_force[k], sizeof(double)) == 0 &&
                  mould_position[3 * i + k] == e.mould_position[k];
    base_loaded = base_loaded || e.base_force.z() != 0;
  }
  CHECK(all_equal);
  CHECK(base_loaded);
  CHECK(f.group("timeseries/walls").children() == std::vector<std::string>{"base", "mould"}); // World order
  const Hdf5Group mould = f.group("timeseries/walls/mould");
  CHECK(mould.string_attribute("kind") == "cylinder");
  CHECK(mould.double_attribute("radius") == 5e-3);
  CHECK(mould.double_attribute("index") == 1);
  CHECK(f.group("timeseries/walls/base").double_array_attribute("normal") == std::vector<double>{0, 0, 1});
  CHECK(f.dataset("timeseries/walls/base/force").string_attribute("unit") == "N");
  CHECK(check_units(f.root()) > 20);

  // Snapshots: times as taken, and the last one holds the World's state bit for bit.
  const Hdf5Group snaps = f.group("snapshots");
  const auto names = snaps.children();
  REQUIRE(names.size() == 6);
  CHECK(names.front() == "000000");
  for (std::size_t i = 0; i < snapshot_times.size(); ++i)
    CHECK(snaps.open_group(names[i]).double_attribute("time") == snapshot_times[i]);
  CHECK(snaps.open_group(names.back()).double_attribute("time") == explicit_time);
  CHECK(snaps.open_group(names.back()).double_attribute("step") == steps + 1);
  {
    const Hdf5Group g = snaps.open_group(names[last_snapshot]);
    CHECK(g.double_attribute("time") == snapshot_times.back());
    CHECK(g.double_attribute("step") == steps);
    // The record lists bodies in insertion order; the kernel has re-sorted them in memory.
    std::vector<std::size_t> order(b.size());
    for (std::size_t i = 0; i < b.size(); ++i) order[b.id[i]] = i;
    std::vector<double> x, q, v, omega, sx, radius, speed;
    std::vector<std::int32_t> tmpl, id, owner;
    for (std::size_t k = 0; k < order.size(); ++k) {
      const std::size_t i = order[k];
      const Quat& r = b.orientation[i];
      x.insert(x.end(), {b.position[i].x(), b.position[i].y(), b.position[i].z()});
      q.insert(q.end(), {r.w(), r.x(), r.y(), r.z()});
      v.insert(v.end(), {b.velocity[i].x(), b.velocity[i].y(), b.velocity[i].z()});
      const Vec3& w_i = b.angular_velocity[i];
      omega.insert(omega.end(), {w_i.x(), w_i.y(), w_i.z()});
      tmpl.push_back(static_cast<std::int32_t>(b.template_id[i]));
      id.push_back(static_cast<std::int32_t>(b.id[i]));
      for (Index j = b.first_sphere[i]; j < b.first_sphere[i + 1]; ++j) {
        sx.insert(sx.end(), {s.position[j].x(), s.position[j].y(), s.position[j].z()});
        radius.push_back(s.radius[j]);
        speed.push_back(s.velocity[j].norm());
        owner.push_back(static_cast<std::int32_t>(k));
      }
    }
    bool reordered = false;
    for (std::size_t i = 0; i < b.size(); ++i) reordered = reordered || b.id[i] != i;
    CHECK(reordered); // the kernel did re-sort the bodies, so the permutation was exercised
    CHECK(same_bits(g.open_dataset("body_position").read<double>(), x));
    CHECK(same_bits(g.open_dataset("body_orientation").read<double>(), q));
    CHECK(same_bits(g.open_dataset("body_velocity").read<double>(), v));
    CHECK(same_bits(g.open_dataset("body_angular_velocity").read<double>(), omega));
    CHECK(same_bits(g.open_dataset("body_template").read<std::int32_t>(), tmpl));
    CHECK(same_bits(g.open_dataset("body_id").read<std::int32_t>(), id));
    CHECK(same_bits(g.open_dataset("sphere_position").read<double>(), sx));
    CHECK(same_bits(g.open_dataset("sphere_radius").read<double>(), radius));
    CHECK(same_bits(g.open_dataset("sphere_body").read<std::int32_t>(), owner));
    CHECK(same_bits(g.open_dataset("sphere_speed").read<double>(), speed));
    CHECK(g.open_dataset("body_position").shape() == std::vector<std::size_t>{50, 3});
    CHECK(g.open_dataset("sphere_speed").string_attribute("unit") == "m/s");
  }

  // The XDMF view references every snapshot and is well-formed XML.
  const std::string xdmf = dir.file("run.xdmf");
  write_xdmf(path, xdmf);
  std::ostringstream text;
  text << std::ifstream(xdmf).rdbuf();
  const std::string x = text.str();
  CHECK(well_formed_xml(x));
  CHECK(occurrences(x, "CollectionType=\"Temporal\"") == 1);
  CHECK(occurrences(x, "<Time ") == names.size());
  for (const std::string& name : names) {
    CHECK(occurrences(x, "run.h5:/snapshots/" + name + "/sphere_position<") == 1);
    CHECK(occurrences(x, "run.h5:/snapshots/" + name + "/sphere_radius<") == 1);
    CHECK(occurrences(x, "run.h5:/snapshots/" + name + "/sphere_speed<") == 1);
    CHECK(occurrences(x, "run.h5:/snapshots/" + name + "/sphere_body<") == 1);
  }
  CHECK(occurrences(x, "NumberOfElements=\"50\"") == names.size());
}

TEST_CASE("run record: every call with interval 0, and a World whose walls change is refused") {
  TempDir dir;
  World w = falling_bed();
  RunRecordOptions opt;
  opt.sample_interval = 0;
  RunRecord record(dir.file("every.h5"), "{}", opt);
  for (int i = 0; i < 10; ++i) {
    CHECK(record.sample(w));
    CHECK_FALSE(record.sample(w));
    w.step();
  }
  CHECK(record.rows() == 10);
  w.add_wall(plane_wall("lid", Vec3(0, 0, 0.05), -Vec3::UnitZ(), {0.5, 0.0}));
  w.step();
  try {
    record.sample(w);
    FAIL("a changed wall set was accepted");
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    CHECK(m.find("every.h5") != std::string::npos);
    CHECK(m.find("3 walls but had 2") != std::string::npos);
  }
  record.close();
  CHECK_THROWS_AS(record.sample(w), std::logic_error); // closed
  CHECK(Hdf5File::open(dir.file("every.h5")).dataset("timeseries/time").rows() == 10);

  RunRecordOptions bad;
  bad.sample_interval = -1;
  CHECK_THROWS_AS(RunRecord(dir.file("bad.h5"), "{}", bad), InputError);
  CHECK_THROWS_AS(RunRecord(dir.file("no/such/dir.h5"), "{}"), Hdf5Error);
}

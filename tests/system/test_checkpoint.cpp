// Checkpoints: a run stopped, saved, loaded and continued gives the same bytes as one that never
// stopped; a checkpoint survives a writer killed mid-write; damaged or foreign files are refused.
#include "tests/system/world_fixtures.hpp"
#include "tests/temp_dir.hpp"

#include "dem/input_error.hpp"
#include "dem/insertion.hpp"
#include "dem/io/checkpoint.hpp"
#include "dem/io/hdf5_file.hpp"

#include <doctest/doctest.h>

#include <bit>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <omp.h>
#include <random>
#include <sstream>
#include <unistd.h>
#include <vector>

using namespace dem;
using namespace dem::io;
using namespace testing_worlds;
namespace fs = std::filesystem;

using calidem::test::TempDir;

namespace {

template <class T> bool same_array(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

/// Everything an HDF5 file holds, as text: each group, dataset and attribute with its values
/// (doubles as bit patterns), in creation order. Two saves of one state differ in their bytes
/// (HDF5 stamps objects with the time), never in this.
void put_content(std::ostringstream& o, const Hdf5Object& x) {
  for (const auto& a : x.attribute_names()) {
    o << x.path() << '@' << a << ':';
    try {
      o << '"' << x.string_attribute(a) << '"';
    } catch (const Hdf5Error&) {
      for (const double v : x.double_array_attribute(a)) o << ' ' << std::bit_cast<std::uint64_t>(v);
    }
    o << '\n';
  }
}

void put_content(std::ostringstream& o, const Hdf5Group& g) {
  put_content(o, static_cast<const Hdf5Object&>(g));
  for (const auto& c : g.children()) {
    try {
      put_content(o, g.open_group(c));
      continue;
    } catch (const Hdf5Error&) { // a dataset
    }
    const Hdf5Dataset d = g.open_dataset(c);
    put_content(o, static_cast<const Hdf5Object&>(d));
    o << d.path() << ':';
    if (d.is_string()) {
      o << '"' << d.read_string() << "\"\n";
      continue;
    }
    for (const auto e : d.shape()) o << ' ' << e;
    o << " |";
    if (d.element_type() == ElementType::float64)
      for (const double v : d.read<double>()) o << ' ' << std::bit_cast<std::uint64_t>(v);
    else if (d.element_type() == ElementType::int64)
      for (const auto v : d.read<std::int64_t>()) o << ' ' << v;
    else
      for (const auto v : d.read<std::int32_t>()) o << ' ' << v;
    o << '\n';
  }
}

std::string file_content(const std::string& path) {
  const Hdf5File f = Hdf5File::open(path);
  std::ostringstream o;
  put_content(o, f.root());
  return o.str();
}

ContactModel eepa_model() {
  return {eepa(1e5, 4e6, 8.0), {0.5, 0.005}};
}
ContactModel hertz_model() {
  return {hertz_mindlin(0.5), {0.5, 0.01}};
}

// Small beds that reach many contacts quickly: a thin skin forces frequent list rebuilds, and
// re-sorts every 500 steps, so both happen after a restart.
WorldSettings bed_settings() {
  WorldSettings s = settings(2.5e-6, Vec3(0, 0, -9.81));
  s.skin = 0.05e-3;
  s.reorder_interval = 500;
  s.parallel_threshold = 0; // small as they are, these beds must run on every thread
  return s;
}

/// 100 adhesive paired particles dropped into a 2.5 mm cylinder onto a frictional base.
World eepa_bed() {
  World w(eepa_model(), bed_settings());
  const Index t = w.add_template(make_paired_sphere(0.85e-3, 1.5, 4150));
  w.add_wall(plane_wall("base", Vec3::Zero(), Vec3::UnitZ(), {0.5, 0.0}));
  w.add_wall(cylinder_wall("mould", {0, 0, 4e-3, -1, 1}, {0.2, 0.0}));
  Rng rng(11);
  for (const auto& p : random_placements({0, 0, 4e-3, 1.3e-3, 1.2e-2}, w.templates()[t], 150, 1e-5, rng))
    w.add_body(t, p.position, p.orientation, Vec3(0, 0, -0.3));
  return w;
}

/// 100 Hertz-Mindlin spheres of two sizes in the same mould.
World hertz_bed() {
  World w(hertz_model(), bed_settings());
  const Index small = w.add_template(make_sphere(0.7e-3, 2500));
  const Index large = w.add_template(make_sphere(1.0e-3, 2500));
  w.add_wall(plane_wall("base", Vec3::Zero(), Vec3::UnitZ(), {0.5, 0.01}));
  w.add_wall(cylinder_wall("mould", {0, 0, 4e-3, -1, 1}, {0.3, 0.0}));
  Rng rng(5);
  for (const auto& p : random_placements({0, 0, 4e-3, 1.1e-3, 1.2e-2}, w.templates()[large], 150, 1e-5, rng))
    w.add_body(p.position.z() > 6e-3 ? small : large, p.position, p.orientation, Vec3(0, 0, -0.3));
  return w;
}

constexpr std::uint64_t settle_steps = 7000; // 17.5 ms: the bed is landing, many contacts
constexpr std::uint64_t half = 1000;         // after the checkpoint: 2 re-sorts, many rebuilds

void check_restart(World w, const ContactModel& model, const TempDir& dir) {
  w.run(settle_steps);
  World straight = w;
  straight.run(2 * half);

  w.run(half);
  REQUIRE(w.contact_stats().sphere_contacts > 10);
  const std::string path = dir.file("bed.h5");
  save_checkpoint(w, path);
  Restored r = load_checkpoint(path, model);
  CHECK(same_bytes(state_bytes(r.world), state_bytes(w)));
  const auto builds = r.world.neighbor_list_builds();
  r.world.run(half);
  CHECK(r.world.neighbor_list_builds() > builds + 3);
  bool resorted = false;
  for (std::size_t b = 0; b < w.bodies().size(); ++b)
    resorted = resorted || w.bodies().id[b] != r.world.bodies().id[b];
  CHECK(resorted); // bodies moved in memory after the restart
  CHECK(same_bytes(state_bytes(r.world), state_bytes(straight)));
}

} // namespace

TEST_CASE("checkpoint restart: EEPA paired particles continue with identical bytes") {
  TempDir dir;
  check_restart(eepa_bed(), eepa_model(), dir);
}

TEST_CASE("checkpoint restart: Hertz-Mindlin spheres continue with identical bytes") {
  TempDir dir;
  check_restart(hertz_bed(), hertz_model(), dir);
}

TEST_CASE("checkpoint branches: every load of one checkpoint continues identically, on any thread count") {
  TempDir dir;
  World w = eepa_bed();
  w.run(settle_steps + half);
  const std::string path = dir.file("branch.h5");
  save_checkpoint(w, path);
  w.run(half);
  const auto straight = state_bytes(w);
  for (const int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    Restored r = load_checkpoint(path, eepa_model());
    r.world.run(half);
    CHECK(same_bytes(state_bytes(r.world), straight));
  }
  omp_set_num_threads(omp_get_num_procs());
}

TEST_CASE("checkpoint round trip: every field comes back bitwise") {
  TempDir dir;
  World w = eepa_bed();
  w.run(8000);
  w.wall(1).velocity = Vec3(0, 0, 1e-3);
  w.wall(1).sensor.z_min = 1e-3;
  w.wall(1).sensor.z_max = 3e-3;
  w.run(100);
  w.wall(0).active = false; // pending: the next step prepares again
  std::mt19937_64 rng(99);
  rng.discard(17);
  std::ostringstream rng_text;
  rng_text << rng;
  const std::string config = R"({"run": "round trip", "steps": 8100})";
  const std::string path = dir.file("round.h5");
  save_checkpoint(w, path, config, rng_text.str());
  CHECK_FALSE(fs::exists(path + ".tmp"));
  Restored r = load_checkpoint(path, eepa_model());
  const World& v = r.world;

  CHECK(r.run_config_json == config);
  std::mt19937_64 back;
  std::istringstream(r.rng_state) >> back;
  CHECK(back == rng);
  CHECK(v.time() == w.time());
  CHECK(v.step_count() == w.step_count());
  CHECK(v.neighbor_list_builds() == w.neighbor_list_builds());

  const WorldSettings &a = w.settings(), &b = v.settings();
  CHECK(a.time_step == b.time_step);
  CHECK(a.gravity == b.gravity);
  CHECK(a.skin == b.skin);
  CHECK(a.safe_fraction == b.safe_fraction);
  CHECK(a.reference_overlap == b.reference_overlap);
  CHECK(a.max_overlap == b.max_overlap);
  CHECK(a.parallel_threshold == b.parallel_threshold);
  CHECK(a.reorder_interval == b.reorder_interval);
  CHECK(a.domain_min == b.domain_min);
  CHECK(a.domain_max == b.domain_max);

  REQUIRE(v.templates().size() == w.templates().size());
  for (std::size_t k = 0; k < w.templates().size(); ++k) {
    const BodyTemplate &x = w.templates()[k], &y = v.templates()[k];
    CHECK(x.mass == y.mass);
    CHECK(x.principal_inertia == y.principal_inertia);
    CHECK(x.bounding_radius == y.bounding_radius);
    REQUIRE(x.spheres.size() == y.spheres.size());
    for (std::size_t i = 0; i < x.spheres.size(); ++i) {
      CHECK(x.spheres[i].offset == y.spheres[i].offset);
      CHECK(x.spheres[i].radius == y.spheres[i].radius);
    }
  }

  const Bodies &p = w.bodies(), &q = v.bodies();
  CHECK(same_array(p.position, q.position));
  CHECK(same_array(p.orientation, q.orientation));
  CHECK(same_array(p.velocity, q.velocity));
  CHECK(same_array(p.angular_momentum, q.angular_momentum));
  CHECK(same_array(p.mass, q.mass));
  CHECK(same_array(p.principal_inertia, q.principal_inertia));
  CHECK(same_array(p.id, q.id));
  CHECK(same_array(p.template_id, q.template_id));
  CHECK(same_array(p.first_sphere, q.first_sphere));
  CHECK(same_array(p.rotation_kind, q.rotation_kind));
  CHECK(same_array(p.angular_velocity, q.angular_velocity));
  CHECK(same_array(p.force, q.force));
  CHECK(same_array(p.torque, q.torque));

  const Spheres &s = w.spheres(), &t = v.spheres();
  CHECK(same_array(s.body, t.body));
  CHECK(same_array(s.offset, t.offset));
  CHECK(same_array(s.radius, t.radius));
  CHECK(same_array(s.body_mass, t.body_mass));
  CHECK(same_array(s.position, t.position));
  CHECK(same_array(s.velocity, t.velocity));
  CHECK(same_array(s.omega, t.omega));
  CHECK(same_array(s.force, t.force));
  CHECK(same_array(s.torque, t.torque));

  REQUIRE(v.walls().size() == w.walls().size());
  for (std::size_t k = 0; k < w.walls().size(); ++k) {
    const Wall &x = w.walls()[k], &y = v.walls()[k];
    CHECK(x.name == y.name);
    CHECK(x.shape.index() == y.shape.index());
    if (const auto* c = std::get_if<CylinderWall>(&x.shape)) {
      const auto& d = std::get<CylinderWall>(y.shape);
      CHECK((c->centre_x == d.centre_x && c->centre_y == d.centre_y && c->radius == d.radius &&
             c->z_min == d.z_min && c->z_max == d.z_max));
    } else {
      const auto &c1 = std::get<PlaneWall>(x.shape), &d = std::get<PlaneWall>(y.shape);
      CHECK((c1.point == d.point && c1.normal == d.normal));
    }
    CHECK(x.velocity == y.velocity);
    CHECK(x.friction.sliding == y.friction.sliding);
    CHECK(x.friction.rolling == y.friction.rolling);
    CHECK(x.active == y.active);
    CHECK(x.sensor.z_min == y.sensor.z_min);
    CHECK(x.sensor.z_max == y.sensor.z_max);
    CHECK(x.load.force == y.load.force);
    CHECK(x.load.contacts == y.load.contacts);
    CHECK(x.load.sensed_normal_force == y.load.sensed_normal_force);
  }

  CHECK(v.contact_stats().sphere_contacts == w.contact_stats().sphere_contacts);
  CHECK(v.contact_stats().wall_contacts == w.contact_stats().wall_contacts);
  CHECK(v.contact_stats().max_relative_overlap == w.contact_stats().max_relative_overlap);
  const ContactHistoryState h = w.state().contacts, g = v.state().contacts;
  CHECK(h.value_names == g.value_names);
  CHECK(h.value_names.size() == 6); // EEPA: 3 normal values, 3 tangential
  CHECK(h.pairs.size() > 10);
  CHECK(h.wall_contacts.size() > 3);
  CHECK(h.pairs == g.pairs);
  CHECK(same_array(h.pair_values, g.pair_values));
  CHECK(h.wall_contacts == g.wall_contacts);
  CHECK(same_array(h.wall_values, g.wall_values));

  // The pending change (a wall switched off) is carried: both prepare at their next step.
  World ww = w;
  Restored r2 = load_checkpoint(path, eepa_model());
  ww.run(200);
  r2.world.run(200);
  CHECK(same_bytes(state_bytes(ww), state_bytes(r2.world)));
}

TEST_CASE("checkpoint safe writing: a writer killed before the rename leaves the previous checkpoint") {
  TempDir dir;
  const std::string path = dir.file("safe.h5");
  World w = eepa_bed();
  w.run(200);
  save_checkpoint(w, path);
  const auto first = state_bytes(w);
  { // what a write killed mid-way leaves behind
    std::ofstream tmp(path + ".tmp", std::ios::binary);
    tmp << "\x89HDF\r\n\x1a\n half-written garbage";
  }
  CHECK(same_bytes(state_bytes(load_checkpoint(path, eepa_model()).world), first));
  w.run(200);
  save_checkpoint(w, path); // replaces both the stale .tmp and the old checkpoint
  CHECK_FALSE(fs::exists(path + ".tmp"));
  CHECK(same_bytes(state_bytes(load_checkpoint(path, eepa_model()).world), state_bytes(w)));
}

TEST_CASE("checkpoint refuses damaged and foreign files, naming them") {
  TempDir dir;
  auto rejects = [](const std::string& path, const ContactModel& model, const std::string& why) {
    std::string message;
    try {
      (void)load_checkpoint(path, model);
    } catch (const std::exception& e) {
      message = e.what();
    }
    INFO(message);
    CHECK(message.find(path) != std::string::npos);
    CHECK(message.find(why) != std::string::npos);
  };

  const std::string text = dir.file("notes.txt");
  std::ofstream(text) << "not a checkpoint\n";
  rejects(text, eepa_model(), "not an HDF5 file");

  World w = eepa_bed();
  w.run(400);
  const std::string good = dir.file("good.h5");
  save_checkpoint(w, good);
  const std::string truncated = dir.file("truncated.h5");
  {
    std::ifstream in(good, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(truncated, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  rejects(truncated, eepa_model(), "");

  const std::string foreign = dir.file("foreign.h5");
  {
    Hdf5File f = Hdf5File::create(foreign);
    f.root().set_attribute("calidem_version", "0.1.0");
    f.close();
  }
  rejects(foreign, eepa_model(), "not a calidem checkpoint");

  const std::string future = dir.file("future.h5");
  fs::copy_file(good, future);
  {
    Hdf5File f = Hdf5File::open(future, true);
    f.root().set_attribute("format_version", 2.0);
    f.close();
  }
  rejects(future, eepa_model(), "format version 2");

  rejects(good, hertz_model(), "another contact law");
  CHECK(same_bytes(state_bytes(load_checkpoint(good, eepa_model()).world), state_bytes(w)));
}

TEST_CASE("checkpoint format: a file of format 1 written before the column lists loads and saves as it was") {
  // 8 EEPA paired particles landed in a mould with a sensor band, 12,000 steps, written by the
  // code of commit 94bc629, before the body and sphere arrays were declared once (issue 27).
  const std::string old = std::string(CALIDEM_SOURCE_DIR) + "/tests/system/data/checkpoint_v1.h5";
  Restored r = load_checkpoint(old, eepa_model());
  REQUIRE(r.world.bodies().size() == 8);
  CHECK(r.world.contact_stats().sphere_contacts > 10);
  CHECK(r.world.wall(1).load.sensed_normal_force > 0);
  TempDir dir;
  const std::string again = dir.file("again.h5");
  save_checkpoint(r.world, again, r.run_config_json, r.rng_state);
  const std::string before = file_content(old), after = file_content(again);
  CHECK(before.find("/bodies/orientation") != std::string::npos);
  CHECK(after == before);
}

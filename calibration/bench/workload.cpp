#include "calibration/bench/workload.hpp"

#include "calibration/lab/spec.hpp"
#include "dem/contact/material.hpp"
#include "dem/input_error.hpp"
#include "dem/insertion.hpp"
#include "dem/io/checkpoint.hpp"
#include "dem/io/durable_file.hpp"
#include "dem/io/sha256.hpp"
#include "dem/settle.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <omp.h>
#include <sstream>
#include <stdexcept>
#include <sys/resource.h>
#include <unistd.h>
#include <vector>

#include <nlohmann/json.hpp>

namespace calidem::bench {

using namespace dem;

namespace {

// Seed paper, Table 2: the full-fidelity lab preset.
const lab::TestSpec& table2() {
  static const lab::TestSpec t = lab::full_fidelity();
  return t;
}

/// Resident memory now (MB), from /proc/self/statm; 0 where that is not available.
double resident_memory_mb() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return 0;
  unsigned long size = 0, resident = 0;
  const int got = std::fscanf(f, "%lu %lu", &size, &resident);
  std::fclose(f);
  return got == 2
             ? static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0)
             : 0;
}

ContactModel model_for(const Workload& w) {
  lab::ContactSpec c = table2().contact;
  if (w.name == 'A') {
    const ElasticMaterial mat{c.youngs_modulus, c.poisson_ratio};
    MindlinTangential tangential{effective_shear_modulus(mat), c.tangential_stiffness_multiplier, {}};
    const double beta = damping_ratio(0.5);
    tangential.damping = {beta};
    return {HertzMindlinLaw{HertzNormal{effective_youngs_modulus(mat), {beta}}, tangential},
            {c.sliding_friction, 0.0}};
  }
  c.surface_energy = w.surface_energy;
  return lab::contact_model(c);
}

/// The 40 mm mould at 20,000 spheres; other sizes scale the diameter with N^(1/3) so the bed
/// keeps its shape.
double mould_radius_for(const Workload& w) {
  return 0.020 * std::cbrt(static_cast<double>(w.spheres) / 20000.0);
}

/// The centres of a positions file: `count` lines of "x y z" (m). InputError naming the file and
/// line otherwise.
std::vector<Vec3> read_positions(const std::string& file, std::size_t count) {
  std::istringstream in(io::read_file(file));
  std::vector<Vec3> out;
  std::string line;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream l(line);
    double x, y, z;
    std::string rest;
    if (!(l >> x >> y >> z) || (l >> rest) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
      throw InputError(file + ":" + std::to_string(n), "not a line of three finite numbers \"x y z\" (m)");
    out.emplace_back(x, y, z);
  }
  if (out.size() != count)
    throw InputError(file, "holds " + std::to_string(out.size()) + " positions, not the " +
                               std::to_string(count) + " spheres asked for (--spheres)");
  return out;
}

/// Pours the bodies into the cylinder (or places them at a positions file's centres) and lets
/// them settle (untimed).
Bed make_bed(const Workload& w) {
  const bool pairs = w.name == 'B';
  const std::size_t bodies = pairs ? w.spheres / 2 : w.spheres;
  const double mould_radius = mould_radius_for(w);
  WorldSettings settings;
  settings.time_step =
      pairs ? table2().protocol.time_step : 1e-5; // Hertz settles with a larger, still safe, step
  settings.domain_min = Vec3(-2 * mould_radius, -2 * mould_radius, -0.05);
  settings.domain_max = Vec3(2 * mould_radius, 2 * mould_radius, 2.0);
  Bed bed{World(model_for(w), settings), mould_radius};
  World& world = bed.world;
  const BodyTemplate t = pairs
                             ? make_paired_sphere(table2().particles.radius, table2().particles.aspect_ratio,
                                                  table2().particles.density)
                             : make_sphere(table2().particles.radius, table2().particles.density);
  const Index tid = world.add_template(t);

  world.add_wall(plane_wall("base", Vec3::Zero(), Vec3::UnitZ(), {table2().contact.platen_friction, 0.0}));
  world.add_wall(cylinder_wall("mould", {0, 0, mould_radius, -1.0, 10.0}, {0.0, 0.0}));

  if (!w.positions.empty()) {
    // At rest where another code starts, so that both settle the same bed.
    const auto centres = read_positions(w.positions, bodies);
    for (const Vec3& c : centres) world.add_body(tid, c, Quat::Identity(), Vec3::Zero());
  } else {
    // Loose random placement (bounding-sphere packing fraction about 0.2), falling at 0.5 m/s.
    const double column = loose_column_height(t, bodies, mould_radius, 0.2);
    Rng rng(20261214);
    const auto placed = random_placements({0, 0, mould_radius, t.bounding_radius, t.bounding_radius + column},
                                          t, bodies, 0.05 * table2().particles.radius, rng);
    if (placed.size() < bodies) throw std::runtime_error("bench: could not place all bodies");
    for (const auto& p : placed) world.add_body(tid, p.position, p.orientation, Vec3(0, 0, -0.5));
  }

  std::printf("settling %zu bodies (%zu spheres) in a %.1f mm cylinder on %d threads ...\n", bodies,
              world.spheres().size(), 2e3 * mould_radius, omp_get_max_threads());
  std::fflush(stdout);
  const auto t0 = std::chrono::steady_clock::now();
  const double ke_threshold = 1e-5 * static_cast<double>(bodies) / 10000.0; // the paper's 1e-5 J at 10,000
  run_until(
      world, [&](const World& wd) { return wd.time() > 0.15 && wd.kinetic_energy() < ke_threshold; },
      {3.0, "bench settle", 2000},
      [&](const World& wd) {
        std::printf("  t = %.3f s  kinetic energy %.3e J  contacts/sphere %.2f\n", wd.time(),
                    wd.kinetic_energy(),
                    2.0 * static_cast<double>(wd.contact_stats().sphere_contacts) /
                        static_cast<double>(wd.spheres().size()));
        std::fflush(stdout);
      });
  std::printf("settled at t = %.3f s in %.1f s wall\n", world.time(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return bed;
}

/// What identifies a settled bed: a saved bed is reused only for the same workload.
std::string bed_identity(const Workload& w) {
  nlohmann::json j = {
      {"workload", std::string(1, w.name)}, {"spheres", w.spheres}, {"surface_energy", w.surface_energy}};
  if (!w.positions.empty()) j["positions_sha256"] = io::sha256_hex(io::read_file(w.positions));
  return j.dump();
}

} // namespace

/// The settled bed: read from `path` when it holds this workload's bed, else poured, settled and
/// (with a path) saved there, so that repeated benchmarks and profiles skip the pour.
Bed settled_bed(const Workload& w, const std::string& path) {
  if (!path.empty() && std::filesystem::exists(path)) {
    auto r = io::load_checkpoint(path, model_for(w));
    if (r.run_config_json != bed_identity(w))
      throw InputError("--bed", "'" + path + "' holds the bed of " + r.run_config_json + ", not of " +
                                    bed_identity(w) + ": remove it or name another file");
    std::printf("settled bed read from %s (%zu spheres)\n", path.c_str(), r.world.spheres().size());
    return {std::move(r.world), mould_radius_for(w)};
  }
  Bed bed = make_bed(w);
  if (!path.empty()) {
    io::save_checkpoint(bed.world, path, bed_identity(w));
    std::printf("settled bed saved to %s\n", path.c_str());
  }
  return bed;
}

/// Compresses the settled bed for `steps` steps and times it: a copy of it, or (the last run)
/// the bed itself, so that the peak memory of a single run is that of one bed.
TimedRun timed_compression(Bed settled, std::uint64_t steps) {
  World& world = settled.world;
  const std::uint64_t builds_before = world.neighbor_list_builds();
  const auto t0 = std::chrono::steady_clock::now();
  double contacts_sum = 0;
  int samples = 0;
  const std::uint64_t chunk = std::max<std::uint64_t>(1, steps / 20);
  for (std::uint64_t done = 0; done < steps;) {
    const std::uint64_t n = std::min(chunk, steps - done);
    world.run(n);
    done += n;
    const auto& st = world.contact_stats();
    contacts_sum += (2.0 * static_cast<double>(st.sphere_contacts) + static_cast<double>(st.wall_contacts)) /
                    static_cast<double>(world.spheres().size());
    ++samples;
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double area = pi * settled.mould_radius * settled.mould_radius;
  return {wall_s, contacts_sum / samples, world.wall(settled.platen).load.force.z() / area,
          resident_memory_mb(), world.neighbor_list_builds() - builds_before};
}

double peak_memory_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0; // ru_maxrss is in KiB on Linux
}

double compression_time_step() {
  return table2().protocol.time_step;
}

BedShape bed_shape(const World& world) {
  BedShape s{world.spheres().size(), 0, 0, 0};
  for (std::size_t i = 0; i < world.spheres().size(); ++i) {
    s.top = std::max(s.top, world.spheres().position[i].z() + world.spheres().radius[i]);
    s.highest_centre = std::max(s.highest_centre, world.spheres().position[i].z());
  }
  s.contacts_per_sphere =
      2.0 * static_cast<double>(world.contact_stats().sphere_contacts) / static_cast<double>(s.spheres);
  return s;
}

void prepare_compression(Bed& bed, std::optional<double> skin_fraction) {
  World& world = bed.world;
  world.set_time_step(table2().protocol.time_step);
  if (skin_fraction) {
    const auto& radius = world.spheres().radius;
    world.set_skin(*skin_fraction * *std::min_element(radius.begin(), radius.end()));
  }
  bed.platen = world.add_wall(plane_wall("top platen", Vec3(0, 0, bed_shape(world).top), -Vec3::UnitZ(),
                                         {table2().contact.platen_friction, 0.0}, Vec3(0, 0, -0.025)));
}

} // namespace calidem::bench

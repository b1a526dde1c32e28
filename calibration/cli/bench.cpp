// calidem bench: the kernel benchmark. A dense bed in a 40 mm cylinder is compressed by a top
// platen at 25 mm/s so that contacts dominate the cost.
//   Workload A: 20,000 spheres, Hertz-Mindlin (the LIGGGHTS comparison case).
//   Workload B: 10,000 paired particles (20,000 spheres), EEPA with the seed paper's Table 2.
// The pour and settle are untimed; only the compression steps are timed.
#include "calibration/cli/commands.hpp"
#include "calibration/cli/options.hpp"
#include "calibration/lab/spec.hpp"
#include "dem/contact/material.hpp"
#include "dem/insertion.hpp"
#include "dem/io/checkpoint.hpp"
#include "dem/settle.hpp"
#include "dem/world.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <omp.h>
#include <optional>
#include <string>
#include <sys/resource.h>
#include <unistd.h>
#include <vector>

#include <nlohmann/json.hpp>

namespace calidem::cli {

namespace {

using namespace dem;

// Seed paper, Table 2: the full-fidelity lab preset.
const lab::TestSpec& table2() {
  static const lab::TestSpec t = lab::full_fidelity();
  return t;
}

struct Workload {
  char name;
  std::size_t spheres;   // target number of spheres
  double surface_energy; // J/m^2 (B only)
};

double peak_memory_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0; // ru_maxrss is in KiB on Linux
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

struct Bed {
  World world;
  double mould_radius;
  std::size_t platen = 0;
};

/// Pours the bodies into the cylinder and lets them settle (untimed).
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

  // Loose random placement (bounding-sphere packing fraction about 0.2), falling at 0.5 m/s.
  const double column = loose_column_height(t, bodies, mould_radius, 0.2);
  Rng rng(20261214);
  const auto placed = random_placements({0, 0, mould_radius, t.bounding_radius, t.bounding_radius + column},
                                        t, bodies, 0.05 * table2().particles.radius, rng);
  if (placed.size() < bodies) throw std::runtime_error("bench: could not place all bodies");
  for (const auto& p : placed) world.add_body(tid, p.position, p.orientation, Vec3(0, 0, -0.5));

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

struct TimedRun {
  double wall_s;
  double contacts_per_sphere;
  double platen_stress;      // Pa
  double resident_mb;        // resident memory at the end of the run
  std::uint64_t list_builds; // neighbour-list builds during the run
};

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

} // namespace

/// "1,2" -> {1, 2}: the list was checked when parsed.
std::vector<int> thread_counts(const std::string& text) {
  const auto v = number_list(text);
  std::vector<int> out;
  for (const double x : *v) out.push_back(static_cast<int>(x));
  return out;
}

/// What identifies a settled bed: a saved bed is reused only for the same workload.
std::string bed_identity(const Workload& w) {
  return nlohmann::json{
      {"workload", std::string(1, w.name)}, {"spheres", w.spheres}, {"surface_energy", w.surface_energy}}
      .dump();
}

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

namespace {

struct BenchOptions {
  std::string workload = "A";
  long steps = 40000;
  std::string threads; // empty: OpenMP's default
  long spheres = 20000;
  double surface_energy = 8.0; // J/m^2
  long repeat = 1;
  std::string bed;            // empty: pour and settle, not saved
  std::optional<double> skin; // fraction of the smallest radius; not given: the kernel's default
};

int run_bench(const BenchOptions& a) {
  const auto steps = static_cast<std::uint64_t>(a.steps);
  const std::vector<int> threads =
      thread_counts(a.threads.empty() ? std::to_string(omp_get_max_threads()) : a.threads);
  const long repeat = a.repeat;
  const Workload w{a.workload[0], static_cast<std::size_t>(a.spheres), a.surface_energy};
  // The untimed pour on every core: the settled bed does not depend on the thread count (the
  // kernel is bitwise thread-count independent), and a 320,000-sphere pour takes hours on one.
  omp_set_num_threads(std::max(omp_get_max_threads(), *std::max_element(threads.begin(), threads.end())));

  Bed bed = settled_bed(w, a.bed);
  World& world = bed.world;
  world.set_time_step(table2().protocol.time_step);
  if (a.skin) {
    const auto& radius = world.spheres().radius;
    world.set_skin(*a.skin * *std::min_element(radius.begin(), radius.end()));
  }
  const double skin = world.skin(); // m; read now, the last run takes the bed away
  double top = 0, highest_centre = 0;
  for (std::size_t s = 0; s < world.spheres().size(); ++s) {
    top = std::max(top, world.spheres().position[s].z() + world.spheres().radius[s]);
    highest_centre = std::max(highest_centre, world.spheres().position[s].z());
  }
  // What scripts/peer_bench.sh compares with the other code's bed before timing either.
  std::printf("settled bed: %zu spheres, contacts/sphere %.3f, highest centre %.6g m\n",
              world.spheres().size(),
              2.0 * static_cast<double>(world.contact_stats().sphere_contacts) /
                  static_cast<double>(world.spheres().size()),
              highest_centre);
  bed.platen = world.add_wall(plane_wall("top platen", Vec3(0, 0, top), -Vec3::UnitZ(),
                                         {table2().contact.platen_friction, 0.0}, Vec3(0, 0, -0.025)));

  const double n_spheres = static_cast<double>(world.spheres().size());
  for (std::size_t ti = 0; ti < threads.size(); ++ti) {
    const int t = threads[ti];
    // The last run of the last entry times the bed itself; by position, since a list such as
    // 1,2,1,2 repeats its last thread count.
    const bool last_entry = ti + 1 == threads.size();
    omp_set_num_threads(t);
    std::printf("workload %c: %zu bodies, %zu spheres, %s, %llu steps of %.3g s, %d threads, %ld runs\n",
                w.name, world.bodies().size(), world.spheres().size(),
                w.name == 'A' ? "Hertz-Mindlin" : "EEPA (Table 2)", static_cast<unsigned long long>(steps),
                table2().protocol.time_step, t, repeat);
    std::vector<TimedRun> runs;
    for (long r = 0; r < repeat; ++r) {
      const bool last = last_entry && r + 1 == repeat;
      runs.push_back(last ? timed_compression(std::move(bed), steps) : timed_compression(bed, steps));
      std::printf("  run %ld: %.3f s, %.3f million sphere-steps/s\n", r + 1, runs.back().wall_s,
                  n_spheres * static_cast<double>(steps) / runs.back().wall_s / 1e6);
      std::fflush(stdout);
    }
    const double last_resident_mb = runs.back().resident_mb;
    std::sort(runs.begin(), runs.end(),
              [](const TimedRun& x, const TimedRun& y) { return x.wall_s < y.wall_s; });
    const TimedRun& median = runs[runs.size() / 2];
    std::printf("median of %ld, %d threads:\n", repeat, t);
    std::printf("  sphere-steps per second  %.3f million\n",
                n_spheres * static_cast<double>(steps) / median.wall_s / 1e6);
    std::printf("  wall time                %.3f s\n", median.wall_s);
    std::printf("  mean contacts per sphere %.2f\n", median.contacts_per_sphere);
    std::printf("  neighbour-list builds    %llu (skin %.3g mm)\n",
                static_cast<unsigned long long>(median.list_builds), 1e3 * skin);
    std::printf("  top platen stress        %.3f kPa (at the end)\n", median.platen_stress / 1e3);
    std::printf("  peak memory              %.1f MB (whole process so far)\n", peak_memory_mb());
    std::printf("  resident memory          %.1f MB (end of the last run%s)\n", last_resident_mb,
                last_entry ? ", which timed the bed itself: one bed" : ", a copy beside the bed");
    std::printf("  threads                  %d\n", t);
    std::fflush(stdout);
  }
  return 0;
}

} // namespace

Command add_bench(CLI::App& app) {
  auto* sub = app.add_subcommand("bench", "kernel benchmark: a dense bed compressed by a platen (untimed "
                                          "pour and settle, timed compression)");
  const auto o = std::make_shared<BenchOptions>();
  sub->add_option("--workload", o->workload, "A: spheres, Hertz-Mindlin; B: paired particles, EEPA (Table 2)")
      ->type_name("A|B")
      ->check(one_of({"A", "B"}))
      ->capture_default_str();
  sub->add_option("--steps", o->steps, "timed compression steps per run")
      ->type_name("N")
      ->transform(integer_in(1, 100000000))
      ->capture_default_str();
  sub->add_option("--threads", o->threads, "OpenMP threads; a list times each entry in turn")
      ->type_name("T[,T...]")
      ->check(integer_list_in(1, 1024))
      ->default_str("OpenMP's default ($OMP_NUM_THREADS, else all cores)");
  sub->add_option("--spheres", o->spheres, "spheres in the bed (the mould scales with N^(1/3))")
      ->type_name("N")
      ->transform(integer_in(2, 100000000))
      ->capture_default_str();
  sub->add_option("--repeat", o->repeat, "timed runs per thread count (the median is reported)")
      ->type_name("R")
      ->transform(integer_in(1, 100))
      ->capture_default_str();
  sub->add_option("--surface-energy", o->surface_energy, "EEPA surface energy of workload B")
      ->type_name("G")
      ->check(number_in({0, 1000}, "J/m^2"))
      ->capture_default_str();
  sub->add_option("--bed", o->bed, "settled bed: read when it holds this workload's, else saved there")
      ->type_name("FILE")
      ->check(output_file_path())
      ->default_str("none (pour and settle every time)");
  sub->add_option_function<double>(
         "--skin", [o](const double& f) { o->skin = f; },
         "neighbour-list skin, a fraction of the smallest radius")
      ->type_name("F")
      ->check(number_in({0, 2, true}, ""))
      ->default_str("the kernel's");
  return {sub, [o](const Args&) { return run_bench(*o); }};
}

} // namespace calidem::cli

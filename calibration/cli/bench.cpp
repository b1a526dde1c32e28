// calidem bench: the kernel benchmark (the harness: calibration/bench/workload.hpp). Parses the
// options, times the runs and prints every figure; tests never assert timings.
#include "calibration/bench/workload.hpp"
#include "calibration/cli/commands.hpp"
#include "calibration/cli/options.hpp"
#include "dem/input_error.hpp"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <omp.h>
#include <optional>
#include <string>
#include <vector>

namespace calidem::cli {

/// "1,2" -> {1, 2}: the list was checked when parsed.
std::vector<int> thread_counts(const std::string& text) {
  const auto v = number_list(text);
  std::vector<int> out;
  for (const double x : *v) out.push_back(static_cast<int>(x));
  return out;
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
  std::string positions;      // empty: the random pour
  std::optional<double> skin; // fraction of the smallest radius; not given: the kernel's default
};

int run_bench(const BenchOptions& a) {
  const auto steps = static_cast<std::uint64_t>(a.steps);
  const std::vector<int> threads =
      thread_counts(a.threads.empty() ? std::to_string(omp_get_max_threads()) : a.threads);
  const long repeat = a.repeat;
  if (!a.positions.empty() && a.workload != "A")
    throw dem::InputError("--positions", "places spheres: only for workload A (spheres, Hertz-Mindlin)");
  const bench::Workload w{a.workload[0], static_cast<std::size_t>(a.spheres), a.surface_energy, a.positions};
  // The untimed pour on every core: the settled bed does not depend on the thread count (the
  // kernel is bitwise thread-count independent), and a 320,000-sphere pour takes hours on one.
  omp_set_num_threads(std::max(omp_get_max_threads(), *std::max_element(threads.begin(), threads.end())));

  bench::Bed bed = bench::settled_bed(w, a.bed);
  bench::prepare_compression(bed, a.skin);
  const dem::World& world = bed.world;
  const double skin = world.skin(); // m; read now, the last run takes the bed away
  const bench::BedShape shape = bench::bed_shape(world);
  // What scripts/peer_bench.sh compares with the other code's bed before timing either.
  std::printf("settled bed: %zu spheres, contacts/sphere %.3f, highest centre %.6g m\n", shape.spheres,
              shape.contacts_per_sphere, shape.highest_centre);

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
                bench::compression_time_step(), t, repeat);
    std::vector<bench::TimedRun> runs;
    for (long r = 0; r < repeat; ++r) {
      const bool last = last_entry && r + 1 == repeat;
      runs.push_back(last ? bench::timed_compression(std::move(bed), steps)
                          : bench::timed_compression(bed, steps));
      std::printf("  run %ld: %.3f s, %.3f million sphere-steps/s\n", r + 1, runs.back().wall_s,
                  n_spheres * static_cast<double>(steps) / runs.back().wall_s / 1e6);
      std::fflush(stdout);
    }
    const double last_resident_mb = runs.back().resident_mb;
    std::sort(runs.begin(), runs.end(),
              [](const bench::TimedRun& x, const bench::TimedRun& y) { return x.wall_s < y.wall_s; });
    const bench::TimedRun& median = runs[runs.size() / 2];
    std::printf("median of %ld, %d threads:\n", repeat, t);
    std::printf("  sphere-steps per second  %.3f million\n",
                n_spheres * static_cast<double>(steps) / median.wall_s / 1e6);
    std::printf("  wall time                %.3f s\n", median.wall_s);
    std::printf("  mean contacts per sphere %.2f\n", median.contacts_per_sphere);
    std::printf("  neighbour-list builds    %llu (skin %.3g mm)\n",
                static_cast<unsigned long long>(median.list_builds), 1e3 * skin);
    std::printf("  top platen stress        %.3f kPa (at the end)\n", median.platen_stress / 1e3);
    std::printf("  peak memory              %.1f MB (whole process so far)\n", bench::peak_memory_mb());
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
  sub->add_option("--positions", o->positions,
                  "workload A: start the spheres at rest at these centres (a file of \"x y z\" lines, m), as "
                  "another code does, instead of the random pour")
      ->type_name("FILE")
      ->check(CLI::ExistingFile)
      ->default_str("the random pour");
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

// calidem demo: a short demonstration of the kernel until the virtual lab tests exist:
// paired particles with EEPA (seed paper Table 2, surface energy 8 J/m^2) rain into a
// cylinder and settle; progress and the final state are printed.
#include "calibration/cli/commands.hpp"
#include "calibration/cli/options.hpp"
#include "calibration/lab/spec.hpp"
#include "dem/insertion.hpp"
#include "dem/settle.hpp"
#include "dem/world.hpp"

#include <chrono>
#include <cstdio>
#include <memory>
#include <omp.h>

namespace calidem::cli {

namespace {

struct DemoOptions {
  long bodies = 1000;
  double time = 0.5; // s, simulated
  int threads = 0;   // 0: not given, OpenMP's default
  long seed = 1;
};

int run_demo(const DemoOptions& o) {
  using namespace dem;
  const auto bodies = static_cast<std::size_t>(o.bodies);
  const double sim_time = o.time;
  if (o.threads > 0) omp_set_num_threads(o.threads);

  // Seed paper Table 2: the full-fidelity lab preset.
  const calidem::lab::TestSpec table2 = calidem::lab::full_fidelity();
  const double radius = table2.particles.radius, density = table2.particles.density;
  const ContactModel model = calidem::lab::contact_model(table2.contact);
  WorldSettings settings;
  settings.time_step = table2.protocol.time_step;
  const double mould_radius = 0.010;
  World world(model, settings);
  const Index tid = world.add_template(make_paired_sphere(radius, table2.particles.aspect_ratio, density));
  world.add_wall(plane_wall("base", Vec3::Zero(), Vec3::UnitZ(), {table2.contact.platen_friction, 0.0}));
  world.add_wall(cylinder_wall("mould", {0, 0, mould_radius, -1, 1}, {0.0, 0.0}));
  Rng rng(static_cast<std::uint64_t>(o.seed));
  const auto& t = world.templates()[tid];
  const double column = loose_column_height(t, bodies, mould_radius, 0.2);
  for (const auto& pl : random_placements({0, 0, mould_radius, t.bounding_radius, t.bounding_radius + column},
                                          t, bodies, 0.05 * radius, rng))
    world.add_body(tid, pl.position, pl.orientation, Vec3(0, 0, -0.5));

  // Settled: the paper's kinetic-energy criterion (1e-5 J for 10,000 particles), scaled by count.
  const double settled_energy = 1e-5 * static_cast<double>(world.bodies().size()) / 10000.0;
  std::printf("demo: %zu paired particles (EEPA, surface energy %.1f J/m^2) rain into a %.0f mm cylinder "
              "until their kinetic energy is below %.2g J (at most %.2f s of simulated time, dt = %.2g s)\n",
              world.bodies().size(), table2.contact.surface_energy, 2e3 * mould_radius, settled_energy,
              sim_time, settings.time_step);
  const auto t0 = std::chrono::steady_clock::now();
  const auto max_steps = static_cast<std::uint64_t>(sim_time / settings.time_step);
  const std::uint64_t chunk = 8000; // 0.02 s
  std::uint64_t done = 0;
  bool settled = false;
  while (done < max_steps && !settled) {
    const auto n = std::min(chunk, max_steps - done);
    world.run(n);
    done += n;
    settled = world.time() > 0.1 && world.kinetic_energy() < settled_energy;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("  t = %.3f s  kinetic energy %.3e J  coordination number %.2f  base load %.4f N  "
                "(%.0f steps/s, at most %.0f s left)\n",
                world.time(), world.kinetic_energy(), world.coordination_number(),
                -world.wall(0).load.force.z(), static_cast<double>(done) / el,
                el / static_cast<double>(done) * static_cast<double>(max_steps - done));
    std::fflush(stdout);
  }
  double weight = 0;
  for (double m : world.bodies().mass) weight += m * 9.81;
  std::printf(
      "%s at t = %.3f s: the base carries %.4f N of the %.4f N weight (the mould wall is frictionless, so "
      "at rest the two agree)\n",
      settled ? "settled" : "stopped before settling", world.time(), -world.wall(0).load.force.z(), weight);
  return 0;
}

} // namespace

Command add_demo(CLI::App& app) {
  auto* sub = app.add_subcommand("demo", "short settling simulation of paired particles");
  const auto o = std::make_shared<DemoOptions>();
  sub->add_option("--bodies", o->bodies, "paired particles rained into the 20 mm cylinder")
      ->type_name("N")
      ->transform(integer_in(1, 10000000))
      ->capture_default_str();
  // A 1000 s demo is 4e8 steps: far beyond a demonstration, so the bound catches typos.
  sub->add_option("--time", o->time, "simulated time at most (it stops earlier once settled)")
      ->type_name("S")
      ->check(number_in({0, 1000, true}, "s"))
      ->capture_default_str();
  sub->add_option("--threads", o->threads, "OpenMP threads")
      ->type_name("T")
      ->transform(integer_in(1, 1024))
      ->default_str("OpenMP's default ($OMP_NUM_THREADS, else all cores)");
  sub->add_option("--seed", o->seed, "random seed of the particle placement")
      ->type_name("K")
      ->transform(integer_in(0, 1L << 62))
      ->capture_default_str();
  return {sub, [o](const Args&) { return run_demo(*o); }};
}

} // namespace calidem::cli

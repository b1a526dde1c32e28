// calidem demo: a short demonstration of the kernel until the virtual lab tests exist:
// paired particles with EEPA (seed paper Table 2, surface energy 8 J/m^2) rain into a
// cylinder and settle; progress and the final state are printed.
#include "calibration/cli/args.hpp"
#include "calibration/cli/commands.hpp"
#include "dem/contact/material.hpp"
#include "dem/insertion.hpp"
#include "dem/settle.hpp"
#include "dem/world.hpp"

#include <chrono>
#include <cstdio>
#include <omp.h>

namespace calidem::cli {

int demo(const Args& args) {
  using namespace dem;
  const auto a = parse_args(args, {"bodies", "time", "threads", "seed"});
  const auto bodies = static_cast<std::size_t>(a.integer("bodies", 1000, 1, 10000000));
  const double sim_time = a.number("time", 0.05);
  omp_set_num_threads(static_cast<int>(a.integer("threads", omp_get_max_threads(), 1, 1024)));

  const double radius = 0.85e-3, density = 4150;
  const ElasticMaterial mat{6.13e6, 0.225};
  EepaParams p;
  p.k1 = 1e5;
  p.k2 = 4e6;
  p.surface_energy = 8;
  ContactModel model{
      EepaLaw{EepaDampedNormal{EepaNormal(p), {}}, MindlinTangential{effective_shear_modulus(mat), 1, {}}},
      {0.5, 0.005}};
  WorldSettings settings;
  settings.time_step = 2.5e-6;
  const double mould_radius = 0.010;
  World world(model, settings);
  const Index tid = world.add_template(make_paired_sphere(radius, 1.5, density));
  world.add_wall(plane_wall("base", Vec3::Zero(), Vec3::UnitZ(), {0.5, 0.0}));
  world.add_wall(cylinder_wall("mould", {0, 0, mould_radius, -1, 1}, {0.0, 0.0}));
  Rng rng(static_cast<std::uint64_t>(a.integer("seed", 1, 0, 1L << 62)));
  const auto& t = world.templates()[tid];
  const double column =
      static_cast<double>(bodies) * (t.mass / density) / 0.2 / (pi * mould_radius * mould_radius);
  for (const auto& pl : random_placements({0, 0, mould_radius, t.bounding_radius, t.bounding_radius + column},
                                          t, bodies, 0.05 * radius, rng))
    world.add_body(tid, pl.position, pl.orientation, Vec3(0, 0, -0.5));

  std::printf("demo: %zu paired particles (EEPA, surface energy %.1f J/m^2) raining into a %.0f mm cylinder, "
              "%.3f s of simulated time at dt = %.2g s\n",
              world.bodies().size(), p.surface_energy, 2e3 * mould_radius, sim_time, settings.time_step);
  const auto t0 = std::chrono::steady_clock::now();
  const auto total_steps = static_cast<std::uint64_t>(sim_time / settings.time_step);
  const std::uint64_t chunk = std::max<std::uint64_t>(1, total_steps / 10);
  for (std::uint64_t done = 0; done < total_steps;) {
    const auto n = std::min(chunk, total_steps - done);
    world.run(n);
    done += n;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("  t = %.4f s  kinetic energy %.3e J  coordination number %.2f  base force %.4f N  "
                "(%.0f steps/s, %.0f s left)\n",
                world.time(), world.kinetic_energy(), world.coordination_number(),
                world.wall(0).load.force.z(), static_cast<double>(done) / el,
                el / static_cast<double>(done) * static_cast<double>(total_steps - done));
    std::fflush(stdout);
  }
  double weight = 0;
  for (double m : world.bodies().mass) weight += m * 9.81;
  std::printf("done: base carries %.4f N of the %.4f N weight (the mould wall is frictionless)\n",
              world.wall(0).load.force.z(), weight);
  return 0;
}

} // namespace calidem::cli

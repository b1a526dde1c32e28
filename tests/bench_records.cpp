// Cost of the simulation records: the wall time of one snapshot of 20,000 spheres, of one
// checkpoint of 20,000 spheres in contact, and of one time-series sample. Prints the figures and asserts
// nothing (timings depend on the machine).
//
//   calidem_bench_records [DIR]   DIR: keep the files written there (with an XDMF view of them)
#include "dem/contact/material.hpp"
#include "dem/io/checkpoint.hpp"
#include "dem/io/run_record.hpp"
#include "dem/io/xdmf.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <unistd.h>
#include <vector>

using namespace dem;
using namespace dem::io;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

HertzMindlinLaw hertz_mindlin() {
  const ElasticMaterial m{6.13e6, 0.225}; // the seed paper's Table 2
  return {HertzNormal{effective_youngs_modulus(m), {}}, MindlinTangential{effective_shear_modulus(m), 1, {}}};
}

World make_world() {
  WorldSettings s;
  s.time_step = 2.5e-6;
  World w(ContactModel{hertz_mindlin(), {0.5, 0.0}}, s);
  w.add_wall(plane_wall("base", Vec3::Zero(), Vec3::UnitZ(), {0.5, 0.0}));
  w.add_wall(cylinder_wall("mould", {0, 0, 0.04, 0, 0.1}, {0.0, 0.0}));
  w.add_wall(plane_wall("lid", Vec3(0, 0, 0.1), -Vec3::UnitZ(), {0.5, 0.0}));
  return w;
}

} // namespace

int main(int argc, char** argv) {
  const bool keep = argc > 1;
  const fs::path dir =
      keep ? fs::path(argv[1])
           : fs::temp_directory_path() / ("calidem_bench_records_" + std::to_string(::getpid()));
  fs::create_directories(dir);

  // 20,000 spheres of R = 0.85 mm on a cubic lattice (no need to run them), random velocities so
  // that every field holds non-trivial numbers.
  World big = make_world();
  const double r = 0.85e-3, pitch = 2.1 * r;
  const Index t = big.add_template(make_sphere(r, 4150));
  std::mt19937_64 rng(1);
  std::normal_distribution<double> v(0, 0.1);
  const int side = 28; // 28 x 28 x 26 > 20,000
  for (int i = 0; big.bodies().size() < 20000; ++i) {
    const Vec3 x((i % side - side / 2) * pitch, (i / side % side - side / 2) * pitch,
                 (i / (side * side) + 1) * pitch);
    big.add_body(t, x, Quat::Identity(), Vec3(v(rng), v(rng), v(rng)), Vec3(v(rng), v(rng), v(rng)) * 100);
  }

  const std::string snapshot_file = (dir / "snapshots.h5").string();
  std::vector<double> times; // s, per snapshot
  const int repeats = 20;
  {
    RunRecord record(snapshot_file, "{}");
    for (int k = 0; k < repeats; ++k) {
      big.step(); // untimed: a snapshot per step (a second one of the same step is not written)
      const auto t0 = Clock::now();
      record.snapshot(big); // includes the flush to the operating system
      times.push_back(seconds_since(t0));
    }
  }
  std::sort(times.begin(), times.end());
  const double mb = static_cast<double>(fs::file_size(snapshot_file)) / repeats / 1e6;
  std::printf(
      "snapshot of %zu spheres (%zu bodies), %d repeats: median %.2f ms, best %.2f ms, worst %.2f ms; "
      "%.2f MB each\n",
      big.spheres().size(), big.bodies().size(), repeats, 1e3 * times[times.size() / 2], 1e3 * times.front(),
      1e3 * times.back(), mb);
  auto t0 = Clock::now();
  write_xdmf(snapshot_file, (dir / "snapshots.xdmf").string());
  std::printf("write_xdmf for %d snapshots: %.2f ms\n", repeats, 1e3 * seconds_since(t0));

  // A time-series row: a one-sphere World with three walls, stepped so that every call is a new
  // step; only the sample() calls are timed. The part that grows with the World's size (its
  // kinetic energy, a sum over bodies) is timed separately on the 20,000-sphere World.
  World small = make_world();
  small.add_body(small.add_template(make_sphere(r, 4150)), Vec3(0, 0, 0.05));
  const int rows = 200000;
  double sampled = 0;
  {
    RunRecordOptions opt;
    opt.sample_interval = 0; // every call records
    RunRecord record((dir / "timeseries.h5").string(), "{}", opt);
    for (int i = 0; i < rows; ++i) {
      small.step();
      t0 = Clock::now();
      record.sample(small);
      sampled += seconds_since(t0);
    }
    t0 = Clock::now();
    record.close();
    sampled += seconds_since(t0); // the last rows are written on close
  }
  std::printf("time-series row (3 walls), amortised over %d rows incl. writes and flushes: %.2f us\n", rows,
              1e6 * sampled / rows);

  t0 = Clock::now();
  double e = 0;
  const int sums = 200;
  for (int i = 0; i < sums; ++i) e += big.kinetic_energy() + big.coordination_number();
  std::printf("  plus the World's kinetic energy for %zu bodies: %.2f us per row (checksum %.3g)\n",
              big.bodies().size(), 1e6 * seconds_since(t0) / sums, e);

  // Between samples: the cost of a sample() call that is not due.
  {
    RunRecordOptions opt;
    opt.sample_interval = 1.0;
    RunRecord record((dir / "idle.h5").string(), "{}", opt);
    record.sample(small);
    const int calls = 10000000;
    int taken = 0;
    t0 = Clock::now();
    for (int i = 0; i < calls; ++i) taken += record.sample(small);
    std::printf("sample() call between samples: %.2f ns (%d taken)\n", 1e9 * seconds_since(t0) / calls,
                taken);
  }

  {
    // A checkpoint of 20,000 spheres in contact: a lattice at a pitch of 1.98 r, so that every
    // sphere touches its 6 neighbours and the contact history (about 60,000 pairs) is stored too.
    World packed = make_world();
    const Index ts = packed.add_template(make_sphere(r, 4150));
    const double tight = 1.98 * r;
    for (int i = 0; packed.bodies().size() < 20000; ++i)
      packed.add_body(ts, Vec3((i % side - side / 2) * tight, (i / side % side - side / 2) * tight,
                               (i / (side * side) + 1) * tight));
    packed.step();
    const std::string file = (dir / "checkpoint.h5").string();
    std::vector<double> save, load;
    for (int k = 0; k < 5; ++k) {
      auto t1 = Clock::now();
      save_checkpoint(packed, file, "{}");
      save.push_back(seconds_since(t1));
      t1 = Clock::now();
      const Restored back = load_checkpoint(file, ContactModel{hertz_mindlin(), {0.5, 0.0}});
      load.push_back(seconds_since(t1));
    }
    std::sort(save.begin(), save.end());
    std::sort(load.begin(), load.end());
    std::printf(
        "checkpoint of %zu spheres with %zu contacts (%.1f MB): save median %.1f ms (incl. temp file and "
        "rename), load median %.1f ms\n",
        packed.spheres().size(), packed.contact_stats().sphere_contacts,
        static_cast<double>(fs::file_size(file)) / 1e6, 1e3 * save[2], 1e3 * load[2]);
  }

  if (!keep)
    fs::remove_all(dir);
  else
    std::printf("files kept in %s\n", dir.string().c_str());
  return 0;
}

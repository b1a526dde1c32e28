// Same input, same bytes: whatever the number of threads and however often the neighbour list
// is rebuilt (contact history must survive every rebuild).
#include "tests/system/world_fixtures.hpp"

#include "dem/insertion.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cstring>
#include <omp.h>
#include <vector>

using namespace dem;
using namespace testing_worlds;

namespace {

/// 150 adhesive paired particles raining into an 8 mm cylinder onto a frictional base, on
/// `threads` threads, or on changing thread counts (1, 2, 3 in turn every 1,000 steps: what a
/// calibration does when an evaluation borrows idle cores) for threads = 0.
/// With `later_skin` >= 0 the skin is changed to it (World::set_skin) half-way.
std::vector<double> settle_small_bed(int threads, double skin, int* builds = nullptr,
                                     double later_skin = -1) {
  omp_set_num_threads(std::max(threads, 1));
  WorldSettings s = settings(2.5e-6, Vec3(0, 0, -9.81));
  s.skin = skin;
  s.parallel_threshold = 0; // small as it is, this bed must run on every thread
  World w(ContactModel{eepa(1e5, 4e6, 8.0), {0.5, 0.005}}, s);
  const Index t = w.add_template(make_paired_sphere(0.85e-3, 1.5, 4150));
  w.add_wall(plane_wall("base", Vec3::Zero(), Vec3::UnitZ(), {0.5, 0.0}));
  w.add_wall(cylinder_wall("mould", {0, 0, 4e-3, -1, 1}, {0.0, 0.0}));
  Rng rng(42);
  for (const auto& p : random_placements({0, 0, 4e-3, 1.3e-3, 2.0e-2}, w.templates()[t], 150, 1e-5, rng))
    w.add_body(t, p.position, p.orientation, Vec3(0, 0, -0.3));
  for (int k = 0; k < 12; ++k) { // 30 ms: the particles land and collide
    if (threads == 0) omp_set_num_threads(1 + k % 3);
    if (k == 6 && later_skin >= 0) w.set_skin(later_skin);
    w.run(1000);
  }
  CHECK(w.contact_stats().sphere_contacts > 50);
  if (builds) *builds = static_cast<int>(w.neighbor_list_builds());
  const int max_threads = omp_get_num_procs();
  omp_set_num_threads(max_threads);
  return state_bytes(w);
}

} // namespace

TEST_CASE("1, 2 and 3 threads give identical bytes") {
  const auto one = settle_small_bed(1, 0.0);
  const auto two = settle_small_bed(2, 0.0);
  const auto three = settle_small_bed(3, 0.0);
  CHECK(same_bytes(one, two));
  CHECK(same_bytes(one, three));
  CHECK(same_bytes(one, settle_small_bed(0, 0.0))); // the thread count changed during the run
}

TEST_CASE("contact history survives neighbour-list rebuilds: the skin does not change the result") {
  int rebuilds_small = 0, rebuilds_large = 0;
  const auto small_skin = settle_small_bed(2, 0.02e-3, &rebuilds_small);
  const auto large_skin = settle_small_bed(2, 1.0e-3, &rebuilds_large);
  CHECK(rebuilds_small > 5 * rebuilds_large); // the lists really were rebuilt more often
  CHECK(same_bytes(small_skin, large_skin));
  int rebuilds_changed = 0;
  const auto changed = settle_small_bed(2, 1.0e-3, &rebuilds_changed, 0.02e-3); // set_skin half-way
  CHECK(rebuilds_changed > 2 * rebuilds_large);
  CHECK(same_bytes(changed, large_skin));
}

TEST_CASE("a copied World is an independent branch that continues exactly like the original") {
  WorldSettings s = settings(2.5e-6, Vec3(0, 0, -9.81));
  World w(ContactModel{eepa(1e5, 4e6, 8.0), {0.5, 0.005}}, s);
  const Index t = w.add_template(make_paired_sphere(0.85e-3, 1.5, 4150));
  w.add_wall(plane_wall("base", Vec3::Zero(), Vec3::UnitZ(), {0.5, 0.0}));
  w.add_wall(cylinder_wall("mould", {0, 0, 4e-3, -1, 1}, {0.0, 0.0}));
  Rng rng(7);
  for (const auto& p : random_placements({0, 0, 4e-3, 1.3e-3, 1.0e-2}, w.templates()[t], 60, 1e-5, rng))
    w.add_body(t, p.position, p.orientation, Vec3(0, 0, -0.3));
  w.run(4000);
  World branch = w;
  w.run(2000);
  CHECK_FALSE(same_bytes(state_bytes(w), state_bytes(branch)));
  branch.run(2000);
  CHECK(same_bytes(state_bytes(w), state_bytes(branch)));
  // Diverging branches do not disturb each other: move one platen only.
  World other = w;
  other.wall(0).velocity = Vec3(0, 0, 0.01);
  other.run(100);
  w.run(100);
  CHECK_FALSE(same_bytes(state_bytes(w), state_bytes(other)));
}

TEST_CASE("re-sorting bodies in memory keeps every body's identity and motion") {
  // Free bodies (no contacts, no gravity) whose motion is known exactly: after several
  // reorders, body id k must still be where its own velocity took it.
  WorldSettings s = settings(1e-5);
  s.reorder_interval = 7;
  World w(ContactModel{hertz_mindlin(0.5), {0.5, 0.0}}, s);
  const Index sphere = w.add_template(make_sphere(1e-3, 2500));
  const Index pair = w.add_template(make_paired_sphere(1e-3, 1.5, 2500));
  std::vector<Vec3> start, velocity;
  Rng rng(3);
  for (int k = 0; k < 40; ++k) {
    start.emplace_back(0.01 * k, 0.01 * (k % 3), 0);
    velocity.emplace_back(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
    w.add_body(k % 2 ? pair : sphere, start.back(), Quat::Identity(), velocity.back());
  }
  w.run(500);
  bool reordered = false;
  for (std::size_t b = 0; b < w.bodies().size(); ++b) {
    const Index id = w.bodies().id[b];
    reordered = reordered || id != b;
    CHECK((w.bodies().position[b] - (start[id] + w.time() * velocity[id])).norm() < 1e-12);
    CHECK(w.bodies().template_id[b] == (id % 2 ? pair : sphere));
    for (Index sp = w.bodies().first_sphere[b]; sp < w.bodies().first_sphere[b + 1]; ++sp)
      CHECK(w.spheres().body[sp] == b);
  }
  CHECK(reordered); // the test would be empty if the order never changed
}

TEST_CASE("re-sorting bodies in memory carries contact history: same physics to roundoff") {
  // One reorder at step 8000 of a settling bed; 10 steps later the state must agree with a run
  // that never reorders to roundoff. (Over long runs the granular dynamics amplify the roundoff
  // of differently ordered sums, so the comparison is made right after the reorder.) A reorder
  // that lost tangential springs or plastic overlaps would differ by ~1e-8 m within 10 steps.
  auto positions_after = [](std::uint64_t interval) {
    WorldSettings s = settings(2.5e-6, Vec3(0, 0, -9.81));
    s.reorder_interval = interval;
    World w(ContactModel{eepa(1e5, 4e6, 8.0), {0.5, 0.005}}, s);
    const Index t = w.add_template(make_paired_sphere(0.85e-3, 1.5, 4150));
    w.add_wall(plane_wall("base", Vec3::Zero(), Vec3::UnitZ(), {0.5, 0.0}));
    w.add_wall(cylinder_wall("mould", {0, 0, 4e-3, -1, 1}, {0.0, 0.0}));
    Rng rng(11);
    for (const auto& p : random_placements({0, 0, 4e-3, 1.3e-3, 6.0e-3}, w.templates()[t], 60, 1e-5, rng))
      w.add_body(t, p.position, p.orientation, Vec3(0, 0, -0.3));
    w.run(8010);
    CHECK(w.contact_stats().sphere_contacts > 10);
    std::vector<Vec3> by_id(w.bodies().size());
    bool moved = false;
    for (std::size_t b = 0; b < w.bodies().size(); ++b) {
      by_id[w.bodies().id[b]] = w.bodies().position[b];
      moved = moved || w.bodies().id[b] != b;
    }
    CHECK(moved == (interval != 0));
    return by_id;
  };
  const auto never = positions_after(0), once = positions_after(8000);
  double worst = 0;
  for (std::size_t k = 0; k < never.size(); ++k) worst = std::max(worst, (never[k] - once[k]).norm());
  CHECK(worst < 1e-13);
}

// Same input, same bytes: whatever the number of threads and however often the neighbour list
// is rebuilt (contact history must survive every rebuild).
#include "tests/system/world_fixtures.hpp"

#include "dem/insertion.hpp"

#include <doctest/doctest.h>

#include <cstring>
#include <omp.h>
#include <vector>

using namespace dem;
using namespace testing_worlds;

namespace {

std::vector<double> state_bytes(const World& w) {
  std::vector<double> out;
  const Bodies& b = w.bodies();
  for (std::size_t i = 0; i < b.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      out.push_back(b.position[i][k]);
      out.push_back(b.velocity[i][k]);
      out.push_back(b.angular_momentum[i][k]);
      out.push_back(b.force[i][k]);
    }
    out.insert(out.end(), b.orientation[i].coeffs().data(), b.orientation[i].coeffs().data() + 4);
  }
  for (const auto& wall : w.walls())
    for (int k = 0; k < 3; ++k) out.push_back(wall.load.force[k]);
  return out;
}

/// 150 adhesive paired particles raining into an 8 mm cylinder onto a frictional base.
std::vector<double> settle_small_bed(int threads, double skin, int* builds = nullptr) {
  omp_set_num_threads(threads);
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
  w.run(12000); // 30 ms: the particles land and collide
  CHECK(w.contact_stats().sphere_contacts > 50);
  if (builds) *builds = static_cast<int>(w.neighbor_list_builds());
  const int max_threads = omp_get_num_procs();
  omp_set_num_threads(max_threads);
  return state_bytes(w);
}

bool same_bytes(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

} // namespace

TEST_CASE("1, 2 and 3 threads give identical bytes") {
  const auto one = settle_small_bed(1, 0.0);
  const auto two = settle_small_bed(2, 0.0);
  const auto three = settle_small_bed(3, 0.0);
  CHECK(same_bytes(one, two));
  CHECK(same_bytes(one, three));
}

TEST_CASE("contact history survives neighbour-list rebuilds: the skin does not change the result") {
  int rebuilds_small = 0, rebuilds_large = 0;
  const auto small_skin = settle_small_bed(2, 0.02e-3, &rebuilds_small);
  const auto large_skin = settle_small_bed(2, 1.0e-3, &rebuilds_large);
  CHECK(rebuilds_small > 5 * rebuilds_large); // the lists really were rebuilt more often
  CHECK(same_bytes(small_skin, large_skin));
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

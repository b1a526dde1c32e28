// The report's EPT run counts (calib/ept_runs.hpp) on tiny synthetic histories whose distinct run
// specs are known by construction: shared moisture-content runs of a joint problem count once, a
// seed or a stress list makes another run, a warm start's runs count as reused only where this
// study did not run them itself.
#include "calibration/calib/ept_runs.hpp"

#include <doctest/doctest.h>

using namespace calidem;

namespace {

/// A lab-model study of four moisture contents (only what the count reads: their stresses).
calib::Study four_moisture_contents() {
  calib::Study s;
  s.model = "lab";
  for (const double mc : {1.0, 2.0, 3.0, 4.0}) {
    calib::MoistureTarget t;
    t.mc_percent = mc;
    t.sigma_1 = {20e3, 40e3, 60e3};
    t.k0_stress = 50e3;
    s.moisture.push_back(t);
  }
  return s;
}

/// A joint evaluation at seed `seed` with surface energies `gamma` (J/m^2) per moisture content.
calib::EvaluationRecord joint_at(const std::vector<double>& gamma, std::uint64_t seed) {
  calib::EvaluationRecord r;
  r.seed = seed;
  for (const double g : gamma) {
    calib::MoistureRecord m;
    m.parameters.surface_energy = g;
    r.moisture.push_back(m);
  }
  return r;
}

} // namespace

TEST_CASE("EPT runs: two joint evaluations that share three of four moisture contents' runs are 5, not 8") {
  const calib::Study s = four_moisture_contents();
  const calib::Problem p{"joint", {0, 1, 2, 3}, {}};
  const std::vector<calib::EvaluationRecord> own{joint_at({7, 14, 21, 26}, 1), joint_at({7, 14, 22, 26}, 1)};
  const auto c = calib::count_ept_runs(s, {{&p, &own, nullptr}});
  CHECK(c.computed == 5);
  CHECK(c.reused == 0);

  // The same point again (a local stage's start read back) adds nothing; another seed (a
  // replicate) is four new runs; a failed evaluation still started its runs.
  auto more = own;
  more.push_back(joint_at({7, 14, 22, 26}, 1));
  more.push_back(joint_at({7, 14, 22, 26}, 2));
  more.push_back(joint_at({8, 14, 22, 26}, 1));
  more.back().ok = false;
  CHECK(calib::count_ept_runs(s, {{&p, &more, nullptr}}).computed == 5 + 4 + 1);

  // Another k1 at one moisture content is another run there.
  auto k1 = own;
  k1.push_back(joint_at({7, 14, 21, 26}, 1));
  k1.back().moisture[0].parameters.k1 *= 2;
  CHECK(calib::count_ept_runs(s, {{&p, &k1, nullptr}}).computed == 6);
}

TEST_CASE("EPT runs: a warm start's runs are reused unless this study ran them itself") {
  const calib::Study s = four_moisture_contents();
  const calib::Problem p{"joint", {0, 1, 2, 3}, {}};
  const std::vector<calib::EvaluationRecord> own{joint_at({7, 14, 21, 26}, 1)};
  // The first warm evaluation is the own one (none reused), the second differs at two moisture
  // contents (two reused), the third repeats the second (nothing more).
  const std::vector<calib::EvaluationRecord> warm{joint_at({7, 14, 21, 26}, 1), joint_at({7, 15, 21, 27}, 1),
                                                  joint_at({7, 15, 21, 27}, 1)};
  const auto c = calib::count_ept_runs(s, {{&p, &own, &warm}});
  CHECK(c.computed == 4);
  CHECK(c.reused == 2);
  // Without own evaluations every distinct warm run is reused: 4 + 2.
  const std::vector<calib::EvaluationRecord> none;
  CHECK(calib::count_ept_runs(s, {{&p, &none, &warm}}).reused == 6);
}

TEST_CASE("EPT runs: independent problems at the same stresses share a run, other stresses do not") {
  calib::Study s = four_moisture_contents();
  const calib::Problem a{"mc_1", {0}, {}}, b{"mc_2", {1}, {}}, c{"mc_3", {2}, {}};
  const std::vector<calib::EvaluationRecord> at_centre{joint_at({21}, 1)};
  // DIRECT's first point is the box centre for every moisture content: one run folder.
  CHECK(calib::count_ept_runs(s, {{&a, &at_centre, nullptr}, {&b, &at_centre, nullptr}}).computed == 1);
  s.moisture[2].sigma_1 = {20e3, 40e3};
  CHECK(calib::count_ept_runs(s, {{&a, &at_centre, nullptr}, {&c, &at_centre, nullptr}}).computed == 2);
  s.moisture[1].k0_stress = 60e3;
  CHECK(calib::count_ept_runs(s, {{&a, &at_centre, nullptr}, {&b, &at_centre, nullptr}}).computed == 2);
}

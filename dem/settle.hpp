#pragma once
// Running a World until a condition holds, with a time limit that turns a stage that never
// finishes into an error rather than an endless loop.
#include "dem/world.hpp"

#include <functional>
#include <string>

namespace dem {

struct RunLimit {
  double max_time;       // s of simulated time for this stage
  std::string stage;     // named in the error message
  int check_every = 100; // steps between evaluations of the condition
};

/// Steps `world` until `done(world)` is true (checked every `check_every` steps). Throws
/// std::runtime_error naming the stage if `max_time` of simulated time passes first.
/// `progress` (optional) is called at each check.
void run_until(World& world, const std::function<bool(const World&)>& done, const RunLimit& limit,
               const std::function<void(const World&)>& progress = {});

/// True once the kinetic energy is below `threshold` (J).
inline std::function<bool(const World&)> kinetic_energy_below(double threshold) {
  return [threshold](const World& w) { return w.kinetic_energy() < threshold; };
}

} // namespace dem

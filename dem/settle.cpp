#include "dem/settle.hpp"

#include "dem/simulation_error.hpp"

#include <sstream>
#include <stdexcept>

namespace dem {

void run_until(World& world, const std::function<bool(const World&)>& done, const RunLimit& limit,
               const std::function<void(const World&)>& progress) {
  const double end = world.time() + limit.max_time;
  while (!done(world)) {
    if (world.time() >= end) {
      std::ostringstream s;
      s << "stage '" << limit.stage << "' did not reach its target within " << limit.max_time
        << " s of simulated time (t = " << world.time() << " s, kinetic energy " << world.kinetic_energy()
        << " J): the target may be unreachable with these parameters, or the time limit is too short";
      throw SimulationError(s.str());
    }
    world.run(static_cast<std::uint64_t>(limit.check_every));
    if (progress) progress(world);
  }
}

} // namespace dem

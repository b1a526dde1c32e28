#include "calibration/lab/stage.hpp"

#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace calidem::lab {

nlohmann::json StageLog::to_json() const {
  return {{"name", name},   {"start_time_s", start_time}, {"end_time_s", end_time},
          {"steps", steps}, {"wall_s", wall_seconds},     {"ended", ended}};
}

StageLog StageLog::from_json(const nlohmann::json& j) {
  return {j.at("name"),  j.at("start_time_s"), j.at("end_time_s"),
          j.at("steps"), j.at("wall_s"),       j.at("ended")};
}

StageRunner::StageRunner(std::string label, const ProtocolSpec& protocol, bool quiet, double every)
    : label_(std::move(label)), protocol_(protocol), quiet_(quiet), every_(every) {}

void StageRunner::report(const Cell& cell, const std::string& stage, const std::string& status) {
  if (quiet_) return;
  std::printf("%s %-14s t = %.4f s  %s\n", label_.c_str(), stage.c_str(), cell.world().time(),
              status.c_str());
  std::fflush(stdout);
}

StageLog StageRunner::run(Cell& cell, const Stage& st) {
  using clock = std::chrono::steady_clock;
  const std::string& stage = st.name;
  const StageOptions& options = st.limit;
  const auto& status = st.status;
  const auto& fraction = st.fraction;
  if (st.platen_velocity) cell.set_platen_velocity(*st.platen_velocity);
  dem::World& w = cell.world();
  StageLog log{stage, w.time(), w.time(), 0, 0, ""};
  const auto t0 = clock::now();
  auto last_print = t0;
  const double mass = cell.mass();
  const std::uint64_t energy_check = 1000;
  const auto fail = [&](const std::string& what) {
    std::ostringstream s;
    s << "stage '" << stage << "' failed at t = " << w.time() << " s (" << log.steps
      << " steps into the stage): " << what;
    return StageFailed(s.str());
  };
  try {
    while (true) {
      if (w.time() - log.start_time > options.max_time) {
        if (options.time_limit_is_end) {
          log.ended = "time limit " + dem::format_number(options.max_time) + " s";
          break;
        }
        throw fail("did not reach its end within " + dem::format_number(options.max_time) +
                   " s of simulated time" + (options.cause.empty() ? "" : ": " + std::string(options.cause)));
      }
      w.step();
      ++log.steps;
      if (cell.platen_placed()) cell.update_band(); // else it would scan every sphere every step
      if (record_) record_->sample(w);
      if (auto reason = st.until(cell)) {
        log.ended = std::move(*reason);
        break;
      }
      if (log.steps % energy_check == 0) {
        rebalance();
        const double e = w.kinetic_energy() / mass;
        if (!(e < protocol_.max_specific_energy)) {
          std::ostringstream s;
          s << "the kinetic energy (" << e << " J/kg) exploded past " << protocol_.max_specific_energy
            << " J/kg: the time step is too large for the contact stiffness, or bodies started inside each "
               "other";
          throw fail(s.str());
        }
        const auto now = clock::now();
        if (!quiet_ && std::chrono::duration<double>(now - last_print).count() >= every_) {
          last_print = now;
          const double el = std::chrono::duration<double>(now - t0).count();
          std::ostringstream s;
          s << "(" << static_cast<long>(static_cast<double>(log.steps) / el) << " steps/s";
          const double f = fraction ? fraction(cell) : -1;
          if (f > 0.01 && f < 1)
            s << ", about " << static_cast<long>(el * (1 - f) / f) << " s left in the stage";
          s << ")";
          if (status) s << "  " << status(cell);
          report(cell, stage, s.str());
        }
      }
    }
  } catch (const StageFailed&) {
    throw;
  } catch (const dem::SimulationError& e) {
    throw fail(e.what()); // the kernel's failure, named with the stage
  }
  log.end_time = w.time();
  if (record_) record_->snapshot(w);
  log.wall_seconds = std::chrono::duration<double>(clock::now() - t0).count();
  if (!quiet_) {
    std::ostringstream s;
    s << "done: " << log.ended << " after " << log.end_time - log.start_time << " s, " << log.steps
      << " steps, " << log.wall_seconds << " s wall";
    if (status) s << "  " << status(cell);
    report(cell, stage, s.str());
  }
  // After the snapshot, which records the platen as the stage left it.
  if (st.platen_velocity) cell.set_platen_velocity(0);
  return log;
}

} // namespace calidem::lab

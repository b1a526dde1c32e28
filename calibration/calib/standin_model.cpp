#include "calibration/calib/standin_model.hpp"

#include "dem/simulation_error.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

namespace calidem::calib {

namespace {
// splitmix64: a deterministic, well-mixed hash of (seed, index) without any generator state.
double unit_noise(std::uint64_t seed, std::uint64_t index) {
  std::uint64_t z = seed * 0x9e3779b97f4a7c15ULL + index + 0x632be59bd9b4e019ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  return 2.0 * (static_cast<double>(z >> 11) / 9007199254740992.0) - 1.0;
}
} // namespace

ModelOutputs StandinModel::evaluate(const ModelInput& in, std::uint64_t seed) const {
  if (delay_s_ > 0) std::this_thread::sleep_for(std::chrono::duration<double>(delay_s_));
  const lab::ContactSpec& p = in.contact;
  if (!(p.k1 > 0) || !(p.k2 >= p.k1))
    throw dem::SimulationError("stand-in model: needs 0 < k1 <= k2, got k1 " + std::to_string(p.k1) +
                               ", k2 " + std::to_string(p.k2));
  const double lambda = p.lambda_p();
  ModelOutputs out;
  std::uint64_t index = 0;
  const auto noisy = [&](double v) { return v * (1 + noise_ * unit_noise(seed, index++)); };
  for (const double s1 : in.sigma_1) {
    const double su = s1 * (0.03 + 0.003 * p.surface_energy) * (0.6 + 0.8 * p.sliding_friction) *
                          std::sqrt(lambda / 0.975) +
                      120 * p.surface_energy - 2e4 * p.f0;
    out.sigma_u.push_back(noisy(su));
  }
  for (const double s1 : in.sigma_1) {
    const double rho = 2300 - 10 * p.surface_energy + 60 * std::pow(1e5 / p.k1, 0.25) * std::log(s1 / 1e4) -
                       2000 * p.rolling_friction;
    out.bulk_density.push_back(noisy(rho));
  }
  out.k0 = noisy(1 - std::sin(std::atan(p.sliding_friction + 4 * p.rolling_friction)));
  return out;
}

} // namespace calidem::calib

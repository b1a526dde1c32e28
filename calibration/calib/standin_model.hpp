#pragma once
// The analytic stand-in: NOT a DEM model. A cheap closed form with the qualitative trends of the
// virtual EPT (sigma_u grows with sigma_1, surface energy, friction and plasticity; bulk density
// falls with surface energy and rises with log sigma_1, faster for soft particles; K0 falls with
// friction), so that the calibration machinery can be tested and tried in milliseconds:
//
//   lambda_p = 1 - k1/k2
//   sigma_u = sigma_1 (0.03 + 0.003 gamma) (0.6 + 0.8 mu_s) sqrt(lambda_p / 0.975) + 120 gamma - 2e4 f0 [Pa]
//   rho     = 2300 - 10 gamma + 60 (1e5 / k1)^0.25 ln(sigma_1 / 10 kPa) - 2000 mu_r            [kg/m3]
//   K0      = 1 - sin(atan(mu_s + 4 mu_r))
//
// with gamma in J/m^2, k1 in N/m^1.5, f0 in N. Optional noise multiplies every output by
// (1 + noise_relative u), u in [-1, 1] a hash of (seed, output index): it depends on the seed and
// not on the parameters, as packing noise with common random numbers does. An optional delay
// (seconds of sleep per evaluation, no CPU) gives it the cost of a simulation, so that the MPI
// evaluation pool's scaling can be measured on it (scripts/pool_bench.sh).
#include "calibration/calib/model.hpp"

namespace calidem::calib {

class StandinModel : public Model {
public:
  /// `delay_s`: seconds each evaluation sleeps before it answers, in [0, 3600].
  explicit StandinModel(double noise_relative = 0, double delay_s = 0)
      : noise_(noise_relative), delay_s_(delay_s) {}
  ModelOutputs evaluate(const ModelInput& input, std::uint64_t seed) const override;
  std::string name() const override { return "standin"; }

private:
  double noise_;
  double delay_s_;
};

} // namespace calidem::calib

#pragma once
// The one exception type for a simulation that cannot go on: a contact deeper than the kernel
// allows, a blow-up, a body leaving the domain, a stage that never reaches its target, a time
// step that stops being safe mid-run. It follows from the configuration and the parameters, so
// a rerun fails the same way: a calibration records it as a failed evaluation of that point.
// Everything else (bad input, I/O errors, damaged files, logic errors) is not a simulation
// failure and must never be scored as one.
#include <stdexcept>
#include <string>

namespace dem {

class SimulationError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

} // namespace dem

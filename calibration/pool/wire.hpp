#pragma once
// The messages of the MPI evaluation pool (pool.hpp), as bytes: a request (one model evaluation:
// the contact parameters, the stresses, the label and the packing seed) and its reply (the
// outputs, or how it failed). A small typed binary encoding, not JSON: the doubles travel bit
// for bit, so a worker's outputs are the ones a serial run computes. Native byte order and
// widths: every rank runs the same program on the same architecture.
#include "calibration/calib/model.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace calidem::pool {

using Bytes = std::vector<unsigned char>;

/// One evaluation to compute: Model::evaluate's arguments, without the core (a worker has its own).
struct Request {
  calib::ModelInput input; // input.core is not sent
  std::uint64_t seed = 1;
};

struct Reply {
  enum class Status : std::uint8_t {
    ok = 0,
    simulation_error = 1,  // a dem::SimulationError: a result of the point
    evaluation_failed = 2, // an EvaluationFailed, with the outputs it measured (partial)
    fatal = 3,             // any other exception: not a result, stops the job
  };
  Status status = Status::ok;
  std::string message;         // the exception's what() unless ok
  calib::ModelOutputs outputs; // ok: the outputs; evaluation_failed: the partial ones
};

Bytes encode(const Request& r);
/// Throws std::runtime_error on a malformed message (a bug: both ends are this program).
Request decode_request(const Bytes& b);
/// The request without its label: two requests with the same key get the same outputs from
/// a deterministic model, and the lab model's run folder name depends on nothing else.
Bytes request_key(const Request& r);

Bytes encode(const Reply& r);
Reply decode_reply(const Bytes& b);

} // namespace calidem::pool

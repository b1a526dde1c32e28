#pragma once
// The MPI evaluation pool (issue 30): under `mpirun -np N`, rank 0 runs the search, owns the
// history and writes the reports, and ranks 1 .. N-1 compute its evaluations, each with its own
// OpenMP threads. On rank 0 a PoolModel stands in for the study's model, so the search code is
// the same as in a serial run: its evaluate() hands the request to a dispatcher thread (the one
// thread that calls MPI), which sends it to a free worker and passes the reply back. Workers run
// serve() with the study's own model on the shared runs folder.
//
// A worker that dies (kill -9, a lost node) ends the job: OpenMPI aborts every rank. Every
// evaluation finished before is in the history and its run folder, so the same command replays
// them and computes the rest (calib/calibrate.hpp); a lab run cut off resumes from its checkpoint.
#include "calibration/calib/model.hpp"
#include "calibration/pool/wire.hpp"

#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace calidem::pool {

/// Whether an MPI launcher (mpirun, srun) started this process, from the environment it sets;
/// checked before MPI_Init, so that a plain `calidem calibrate` never initialises MPI.
bool launched_by_mpi();

/// MPI from MPI_Init_thread to MPI_Finalize, one per process. Asks for MPI_THREAD_SERIALIZED
/// (rank 0's dispatcher thread makes the MPI calls between the main thread's init and finalize)
/// and throws if the library gives less.
class Session {
public:
  Session();
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }

private:
  int rank_ = 0;
  int size_ = 1;
};

/// A worker's non-simulation error (I/O, a damaged file, a bug): not a result; it stops the job.
struct WorkerError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Rank 0's side: a queue of requests that the worker ranks compute one at a time each, in the
/// order asked. Identical requests in flight at once (the same request_key: the same outputs,
/// the same lab run folder) are computed once and every caller gets the answer, so two workers
/// never run in one folder. Destruction waits for the evaluations in flight, then stops the
/// workers.
class Dispatcher {
public:
  explicit Dispatcher(const Session& session);
  ~Dispatcher();
  Dispatcher(const Dispatcher&) = delete;
  Dispatcher& operator=(const Dispatcher&) = delete;

  int workers() const { return workers_; }
  /// From any thread: blocks until a worker has answered `request`.
  Reply evaluate(const Request& request);

private:
  struct Job {
    std::string key; // request_key's bytes
    Bytes payload;
    std::promise<Reply> promise;
    std::shared_future<Reply> answer;
  };
  void run(); // the dispatcher thread
  void loop();

  const int workers_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::shared_ptr<Job>> queue_;             // waiting for a worker
  std::map<std::string, std::shared_ptr<Job>> by_key_; // queued or computing
  std::vector<std::shared_ptr<Job>> computing_;        // by worker (rank - 1)
  bool stopping_ = false;
  std::thread thread_;
};

/// The model calibrate(), run_sensitivity() and the prediction evaluate on rank 0: `local`'s
/// evaluations, computed by the dispatcher's workers. Failures come back as the worker had
/// them: dem::SimulationError, EvaluationFailed with its partial outputs, or a WorkerError.
class PoolModel : public calib::Model {
public:
  /// `local`: the model the workers run, constructed here too for its name (the report says
  /// the same model as a serial run) and to check the study before any worker computes.
  PoolModel(Dispatcher& dispatcher, std::unique_ptr<calib::Model> local)
      : dispatcher_(dispatcher), local_(std::move(local)) {}
  calib::ModelOutputs evaluate(const calib::ModelInput& input, std::uint64_t seed) const override;
  std::string name() const override { return local_->name(); }
  /// Holds no core: the dispatcher's queue shares the workers among the callers.
  bool takes_core_itself() const override { return true; }

private:
  Dispatcher& dispatcher_;
  std::unique_ptr<calib::Model> local_;
};

/// What a worker rank computes with: the study's model and each evaluation's OpenMP threads.
struct WorkerModel {
  std::unique_ptr<calib::Model> model;
  int threads = 1;
};

/// A worker rank: evaluates what rank 0 sends until it says stop. `make` runs first; if it
/// throws, every request is answered with its message as a WorkerError, so that rank 0 stops the
/// job with it instead of waiting.
void serve(const Session& session, const std::function<WorkerModel()>& make);

} // namespace calidem::pool

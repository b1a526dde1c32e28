#pragma once
// The MPI evaluation pool from the command line (calibration/pool/pool.hpp): under an MPI
// launcher with two or more ranks (`mpirun -np N calidem calibrate STUDY.json`), rank 0 runs the
// command with a model whose evaluations ranks 1 .. N-1 compute; alone (or with one rank) the
// command runs as always. A build without MPI refuses only what needs it: several ranks, or
// --threads-per-worker.
#include "calibration/calib/concurrent.hpp"
#include "calibration/calib/model.hpp"

#include <functional>
#include <memory>
#include <optional>

namespace CLI {
class App;
}

namespace calidem::cli {

/// Adds --threads-per-worker T to a subcommand that can use the pool.
void add_pool_options(CLI::App& sub, std::optional<int>& threads_per_worker);

/// The OpenMP threads of each worker's evaluations: --threads-per-worker if given, else the
/// study's threads per evaluation, else 1 (one rank per core is the safe default).
int threads_per_worker(const std::optional<int>& requested, int study_threads);

/// What a worker rank computes with: the study's model (its own, on the shared runs folder).
struct WorkerSetup {
  std::unique_ptr<calib::Model> model;
  int threads = 1;
};

/// What rank 0 (or a run without a pool) evaluates with.
class ModelSource {
public:
  /// No pool: models are evaluated here.
  ModelSource() = default;
  ModelSource(int workers, std::function<std::unique_ptr<calib::Model>(std::unique_ptr<calib::Model>)> wrap)
      : workers_(workers), wrap_(std::move(wrap)) {}
  /// `local` itself without a pool; with one, the pool's model that ships local's evaluations
  /// to the workers.
  std::unique_ptr<calib::Model> model(std::unique_ptr<calib::Model> local) const {
    return wrap_ ? wrap_(std::move(local)) : std::move(local);
  }
  /// The pool as the plans and the report see it (workers 0: none).
  calib::PoolShape shape(int threads_each) const { return {workers_, workers_ > 0 ? threads_each : 0}; }
  int workers() const { return workers_; }

private:
  int workers_ = 0;
  std::function<std::unique_ptr<calib::Model>(std::unique_ptr<calib::Model>)> wrap_;
};

/// Runs a command that evaluates a model. Launched by MPI with two or more ranks, the worker
/// ranks serve the model `worker()` makes (called once on each, where its errors are answered to
/// rank 0 instead of thrown) and return 0 when rank 0 is done; rank 0 (or a plain run) returns
/// `lead(source)`. The pool stops its workers however `lead` ends.
int run_with_pool(const std::optional<int>& threads_per_worker, const std::function<WorkerSetup()>& worker,
                  const std::function<int(const ModelSource&)>& lead);

} // namespace calidem::cli

#include "calibration/cli/evaluation_pool.hpp"

#include "calibration/cli/options.hpp"
#include "dem/input_error.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <cstdlib>
#include <string>

#ifdef CALIDEM_HAVE_MPI
#include "calibration/pool/pool.hpp"
#endif

namespace calidem::cli {

void add_pool_options(CLI::App& sub, std::optional<int>& threads_per_worker) {
  sub.add_option_function<int>(
         "--threads-per-worker", [&threads_per_worker](const int& t) { threads_per_worker = t; },
         "under mpirun: OpenMP threads of each worker rank's evaluations")
      ->type_name("T")
      ->transform(integer_in(1, 4096))
      ->default_str("the study's threads, else 1");
}

int threads_per_worker(const std::optional<int>& requested, int study_threads) {
  if (requested) return *requested;
  return study_threads > 0 ? study_threads : 1;
}

#ifdef CALIDEM_HAVE_MPI

int run_with_pool(const std::optional<int>& threads, const std::function<WorkerSetup()>& worker,
                  const std::function<int(const ModelSource&)>& lead) {
  if (pool::launched_by_mpi()) {
    const pool::Session mpi;
    if (mpi.size() > 1) {
      if (mpi.rank() > 0) {
        pool::serve(mpi, [&] {
          WorkerSetup w = worker();
          return pool::WorkerModel{std::move(w.model), w.threads};
        });
        return 0;
      }
      pool::Dispatcher dispatcher(mpi);
      const ModelSource source(dispatcher.workers(), [&dispatcher](std::unique_ptr<calib::Model> local) {
        return std::make_unique<pool::PoolModel>(dispatcher, std::move(local));
      });
      return lead(source);
    }
  }
  if (threads)
    std::fprintf(stderr,
                 "calidem: --threads-per-worker: no evaluation pool (not under mpirun with two or more "
                 "ranks); ignored\n");
  return lead(ModelSource{});
}

#else

namespace {
/// Ranks in the job, as the launcher's environment says (1 without one).
long launched_ranks() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (const char* s = std::getenv(v)) return std::atol(s);
  return 1;
}
} // namespace

int run_with_pool(const std::optional<int>& threads, const std::function<WorkerSetup()>&,
                  const std::function<int(const ModelSource&)>& lead) {
  if (threads)
    throw dem::InputError("--threads-per-worker",
                          "this calidem was built without MPI (no evaluation pool); "
                          "rebuild with libopenmpi-dev installed (scripts/install-deps.sh)");
  if (launched_ranks() > 1)
    throw dem::InputError("",
                          "started as one of " + std::to_string(launched_ranks()) +
                              " MPI ranks, but this calidem was built without MPI: every rank would run "
                              "the whole command; run it alone, or rebuild with libopenmpi-dev installed");
  return lead(ModelSource{});
}

#endif

} // namespace calidem::cli

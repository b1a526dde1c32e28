#pragma once
// Independent tasks (the problems of a calibration, the design points of a sensitivity study)
// on a few worker threads, each running its DEM with its own OpenMP team: on 2 cores two
// single-threaded evaluations do more than one evaluation on two threads (parallel efficiency
// of the kernel below 1). Tasks must not share mutable state; results are written by index, so
// they do not depend on the order in which workers pick tasks.
#include "dem/io/hdf5_file.hpp"

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace calidem::calib {

struct Concurrency {
  int workers = 1;
  int dem_threads = 1;
};

/// `cores`, or the machine's when it is 0 or less.
inline int available_cores(int cores) {
  return cores > 0 ? cores : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

/// DEM evaluations write HDF5 checkpoints: they may overlap only with a thread-safe HDF5.
inline bool evaluations_may_overlap() {
  return dem::io::hdf5_is_thread_safe();
}

/// The worker processes of an MPI evaluation pool (calibration/pool/) as the plans see them;
/// workers 0: no pool, the evaluations compute in this process.
struct PoolShape {
  int workers = 0;
  int threads_per_worker = 0; // each worker's OpenMP threads (reported only)
};

/// What the plans below share out among the evaluations.
struct EvaluationSlots {
  int cores = 1;
  int threads_per_evaluation = 0; // 0: choose
  bool may_overlap = true;
};

/// This machine's cores (`cores`, 0 all) with the study's threads per evaluation, or with a
/// pool its workers, one evaluation each: the process that plans computes none itself, so its
/// threads only wait, and the workers' DEM (and HDF5) is in their own processes.
inline EvaluationSlots evaluation_slots(int cores, int study_threads, const PoolShape& pool) {
  if (pool.workers > 0) return {pool.workers, 1, true};
  return {available_cores(cores), study_threads, evaluations_may_overlap()};
}

/// How many workers and DEM threads each, for `tasks` independent tasks on `cores` cores, given
/// the study's threads per evaluation (0: choose). Tasks that may not overlap run one at a
/// time, each with the study's threads or all the cores.
inline Concurrency plan_concurrency(std::size_t tasks, int cores, int threads_per_evaluation,
                                    bool may_overlap = true) {
  cores = std::max(cores, 1);
  if (!may_overlap) return {1, threads_per_evaluation > 0 ? threads_per_evaluation : cores};
  const int n = static_cast<int>(std::max<std::size_t>(tasks, 1));
  if (threads_per_evaluation > 0)
    return {std::clamp(cores / threads_per_evaluation, 1, n), threads_per_evaluation};
  const int workers = std::min(n, cores);
  return {workers, std::max(1, cores / workers)};
}

/// Runs task(i) for i in [0, n) on c.workers threads. Every task runs even when another fails;
/// then the exception of the lowest failed index is rethrown.
template <class Task> void run_concurrently(std::size_t n, const Concurrency& c, Task&& task) {
  if (n == 0) return;
  std::vector<std::exception_ptr> errors(n);
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
#ifdef _OPENMP
    omp_set_num_threads(c.dem_threads);
#endif
    for (std::size_t i = next++; i < n; i = next++) {
      try {
        task(i);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  const std::size_t extra = std::min<std::size_t>(n, static_cast<std::size_t>(std::max(c.workers, 1))) - 1;
  std::vector<std::thread> pool;
  pool.reserve(extra);
  for (std::size_t w = 0; w < extra; ++w) pool.emplace_back(work);
#ifdef _OPENMP
  const int caller_threads = omp_get_max_threads(); // the calling thread works too
#endif
  work();
#ifdef _OPENMP
  omp_set_num_threads(caller_threads);
#endif
  for (auto& t : pool) t.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

} // namespace calidem::calib

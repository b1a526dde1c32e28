#include "calibration/pool/pool.hpp"

#include "dem/simulation_error.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include <mpi.h>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace calidem::pool {

namespace {

constexpr int tag_request = 1, tag_reply = 2, tag_stop = 3;

// Waiting for a message polls (MPI_Iprobe) with a sleep that doubles up to the longest:
// OpenMPI's blocking receive would spin a core per idle rank, and ranks share nodes' cores.
constexpr auto shortest_wait = std::chrono::microseconds(50);
constexpr auto longest_wait = std::chrono::microseconds(2000);

void send(const Bytes& b, int rank, int tag) {
  MPI_Send(b.data(), static_cast<int>(b.size()), MPI_BYTE, rank, tag, MPI_COMM_WORLD);
}

/// The message that MPI_Iprobe found.
Bytes receive(const MPI_Status& found) {
  int n = 0;
  MPI_Get_count(&found, MPI_BYTE, &n);
  Bytes b(static_cast<std::size_t>(std::max(n, 0)));
  MPI_Recv(b.data(), n, MPI_BYTE, found.MPI_SOURCE, found.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return b;
}

} // namespace

bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(v)) return true;
  return false;
}

Session::Session() {
  int provided = MPI_THREAD_SINGLE;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided);
  if (provided < MPI_THREAD_SERIALIZED) {
    MPI_Finalize();
    throw std::runtime_error("evaluation pool: the MPI library gives thread level " +
                             std::to_string(provided) + ", below MPI_THREAD_SERIALIZED (" +
                             std::to_string(MPI_THREAD_SERIALIZED) +
                             ") that rank 0's dispatcher thread needs");
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

Session::~Session() {
  MPI_Finalize();
}

Dispatcher::Dispatcher(const Session& session)
    : workers_(session.size() - 1), computing_(static_cast<std::size_t>(std::max(workers_, 0))) {
  if (session.rank() != 0 || workers_ < 1)
    throw std::logic_error("evaluation pool: the dispatcher runs on rank 0 of two or more");
  thread_ = std::thread([this] { run(); });
}

Dispatcher::~Dispatcher() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

Reply Dispatcher::evaluate(const Request& request) {
  const Bytes bytes = request_key(request);
  std::string key(bytes.begin(), bytes.end());
  std::shared_future<Reply> answer;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (const auto it = by_key_.find(key); it != by_key_.end()) {
      answer = it->second->answer; // computing or queued already: its answer is this one's
    } else {
      auto job = std::make_shared<Job>();
      job->payload = encode(request);
      job->answer = job->promise.get_future().share();
      job->key = key;
      answer = job->answer;
      by_key_.emplace(std::move(key), job);
      queue_.push_back(std::move(job));
    }
  }
  wake_.notify_all();
  return answer.get();
}

void Dispatcher::run() {
  try {
    loop();
  } catch (const std::exception& e) {
    // A broken message between two copies of this program: a bug, and the callers wait on it.
    std::fprintf(stderr, "calidem: evaluation pool: %s\n", e.what());
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
}

void Dispatcher::loop() {
  auto wait = shortest_wait;
  for (;;) {
    std::vector<std::pair<int, std::shared_ptr<Job>>> to_send;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      for (std::size_t w = 0; w < computing_.size() && !queue_.empty(); ++w)
        if (!computing_[w]) {
          computing_[w] = queue_.front();
          queue_.pop_front();
          to_send.emplace_back(static_cast<int>(w) + 1, computing_[w]);
        }
      const bool busy =
          std::any_of(computing_.begin(), computing_.end(), [](const auto& j) { return j != nullptr; });
      if (!busy) {
        if (stopping_) break; // nothing in flight: callers have all had their answers
        wake_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
        continue;
      }
    }
    for (const auto& [rank, job] : to_send) send(job->payload, rank, tag_request);
    int found = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, tag_reply, MPI_COMM_WORLD, &found, &status);
    if (!found) {
      std::unique_lock<std::mutex> lock(mutex_);
      // A new request for an idle worker wakes it at once; a reply is polled for.
      wake_.wait_for(lock, wait, [&] {
        return !queue_.empty() &&
               std::any_of(computing_.begin(), computing_.end(), [](const auto& j) { return j == nullptr; });
      });
      wait = std::min(wait * 2, longest_wait);
      continue;
    }
    wait = shortest_wait;
    const int rank = status.MPI_SOURCE;
    Reply reply = decode_reply(receive(status));
    if (reply.status == Reply::Status::fatal)
      reply.message = "worker rank " + std::to_string(rank) + ": " + reply.message;
    std::shared_ptr<Job> job;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (rank < 1 || rank > workers_ || !computing_[rank - 1])
        throw std::runtime_error("a reply from rank " + std::to_string(rank) + ", which computes nothing");
      job = std::move(computing_[rank - 1]);
      by_key_.erase(job->key);
    }
    job->promise.set_value(std::move(reply));
  }
  for (int rank = 1; rank <= workers_; ++rank) send(Bytes{}, rank, tag_stop);
}

calib::ModelOutputs PoolModel::evaluate(const calib::ModelInput& input, std::uint64_t seed) const {
  Request request{input, seed};
  request.input.core = nullptr;
  Reply reply = dispatcher_.evaluate(request);
  switch (reply.status) {
  case Reply::Status::ok:
    return std::move(reply.outputs);
  case Reply::Status::simulation_error:
    throw dem::SimulationError(reply.message);
  case Reply::Status::evaluation_failed:
    throw calib::EvaluationFailed(reply.message, std::move(reply.outputs));
  case Reply::Status::fatal:
    break;
  }
  throw WorkerError(reply.message);
}

void serve(const Session& session, const std::function<WorkerModel()>& make) {
  if (session.rank() == 0) throw std::logic_error("evaluation pool: rank 0 does not serve");
  WorkerModel worker;
  std::string setup_error;
  try {
    worker = make();
  } catch (const std::exception& e) {
    setup_error = e.what();
  }
#ifdef _OPENMP
  omp_set_num_threads(std::max(worker.threads, 1));
#endif
  auto wait = shortest_wait;
  for (;;) {
    int found = 0;
    MPI_Status status;
    MPI_Iprobe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &found, &status);
    if (!found) {
      std::this_thread::sleep_for(wait);
      wait = std::min(wait * 2, longest_wait);
      continue;
    }
    wait = shortest_wait;
    const Bytes message = receive(status);
    if (status.MPI_TAG == tag_stop) return;
    Reply reply;
    // The same split as a serial run's caller makes (model.hpp): a simulation failure is a
    // result of the point; anything else is not, and rank 0 stops the job with it.
    try {
      if (!worker.model) throw std::runtime_error(setup_error);
      const Request request = decode_request(message);
      reply.outputs = worker.model->evaluate(request.input, request.seed);
    } catch (const calib::EvaluationFailed& e) {
      reply.status = Reply::Status::evaluation_failed;
      reply.message = e.what();
      reply.outputs = e.partial;
    } catch (const dem::SimulationError& e) {
      reply.status = Reply::Status::simulation_error;
      reply.message = e.what();
    } catch (const std::exception& e) {
      reply.status = Reply::Status::fatal;
      reply.message = e.what();
    } catch (...) {
      reply.status = Reply::Status::fatal;
      reply.message = "an unknown exception";
    }
    send(encode(reply), 0, tag_reply);
  }
}

} // namespace calidem::pool

// The dispatcher and PoolModel under `mpirun -np 3` (rank 0 and two workers), with a model whose
// worker side logs what it computes: answers equal the model's own, failures come back as the
// kind the worker had (dem::SimulationError with its message; another exception as a
// WorkerError naming the rank), and identical requests in flight at once (the same contact,
// stresses and seed; other labels) are computed once.
//
//   mpirun --oversubscribe -np 3 calidem_pool_dispatch WORK_DIR
// Exit status 0 passed, 1 failed (each failure on stderr, "FAIL: ...").
#include "calibration/calib/standin_model.hpp"
#include "calibration/pool/pool.hpp"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

using namespace calidem;

namespace {

/// The stand-in, slowed so that requests sent together are in flight together, logging each
/// evaluation to WORK/rank_R.txt; the label "fatal" throws a non-simulation error.
class LoggingModel : public calib::Model {
public:
  explicit LoggingModel(std::string log) : log_(std::move(log)) {}
  calib::ModelOutputs evaluate(const calib::ModelInput& in, std::uint64_t seed) const override {
    std::ofstream(log_, std::ios::app) << in.label << " " << seed << "\n";
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    if (in.label == "fatal") throw std::runtime_error("disk on fire");
    return standin_.evaluate(in, seed);
  }
  std::string name() const override { return "logging stand-in"; }

private:
  std::string log_;
  calib::StandinModel standin_;
};

int failures = 0;
void check(bool ok, const std::string& what) {
  if (!ok) {
    std::fprintf(stderr, "FAIL: %s\n", what.c_str());
    ++failures;
  }
}

calib::ModelInput input(const std::string& label, double surface_energy) {
  calib::ModelInput in;
  in.contact.surface_energy = surface_energy;
  in.sigma_1 = {20e3, 60e3};
  in.label = label;
  return in;
}

} // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: mpirun -np 3 %s WORK_DIR\n", argv[0]);
    return 2;
  }
  const std::string work = argv[1];
  const pool::Session mpi;
  if (mpi.size() != 3) {
    std::fprintf(stderr, "FAIL: run with mpirun -np 3 (got %d ranks)\n", mpi.size());
    return 1;
  }
  if (mpi.rank() > 0) {
    pool::serve(mpi, [&] {
      return pool::WorkerModel{
          std::make_unique<LoggingModel>(work + "/rank_" + std::to_string(mpi.rank()) + ".txt"), 1};
    });
    return 0;
  }
  const calib::StandinModel reference;
  struct Ask {
    calib::ModelInput in;
    std::uint64_t seed;
    enum { outputs, simulation_error, worker_error } expect;
  };
  std::vector<Ask> asks;
  for (const char* label : {"same_a", "same_b", "same_c", "same_d"})
    asks.push_back({input(label, 9), 1, Ask::outputs});
  asks.push_back({input("other_seed", 9), 2, Ask::outputs});
  asks.push_back({input("other_point", 10), 1, Ask::outputs});
  calib::ModelInput bad = input("k2_below_k1", 9);
  bad.contact.k2 = bad.contact.k1 / 2;
  asks.push_back({bad, 1, Ask::simulation_error});
  asks.push_back({input("fatal", 11), 1, Ask::worker_error});
  {
    pool::Dispatcher dispatcher(mpi);
    const pool::PoolModel model(dispatcher, std::make_unique<calib::StandinModel>());
    check(model.name() == "standin", "the pool's model is named as the model it wraps");
    std::vector<std::string> got(asks.size());
    std::vector<std::thread> threads;
    for (std::size_t i = 0; i < asks.size(); ++i)
      threads.emplace_back([&, i] {
        const Ask& a = asks[i];
        try {
          const calib::ModelOutputs out = model.evaluate(a.in, a.seed);
          const calib::ModelOutputs want = reference.evaluate(a.in, a.seed);
          got[i] = a.expect == Ask::outputs && out.sigma_u == want.sigma_u &&
                           out.bulk_density == want.bulk_density && out.k0 == want.k0
                       ? ""
                       : "outputs differ from the model's own";
        } catch (const pool::WorkerError& e) {
          const std::string m = e.what();
          got[i] =
              a.expect == Ask::worker_error && m.find("worker rank ") == 0 && m.find("disk on fire") != m.npos
                  ? ""
                  : "WorkerError: " + m;
        } catch (const dem::SimulationError& e) {
          try {
            (void)reference.evaluate(a.in, a.seed);
            got[i] = "SimulationError where the model gives outputs";
          } catch (const dem::SimulationError& r) {
            got[i] = a.expect == Ask::simulation_error && std::string(e.what()) == r.what()
                         ? ""
                         : std::string("SimulationError: ") + e.what();
          }
        }
      });
    for (auto& t : threads) t.join();
    for (std::size_t i = 0; i < asks.size(); ++i) check(got[i].empty(), asks[i].in.label + ": " + got[i]);
  } // the workers stop here, with their logs closed
  std::vector<std::string> computed;
  for (const int r : {1, 2}) {
    std::ifstream log(work + "/rank_" + std::to_string(r) + ".txt");
    for (std::string line; std::getline(log, line);) computed.push_back(line);
  }
  int same = 0;
  for (const auto& c : computed) same += c.rfind("same_", 0) == 0;
  check(same == 1, "the four identical requests were computed " + std::to_string(same) + " times, not once");
  check(computed.size() == 5, std::to_string(computed.size()) + " evaluations computed, expected 5 distinct");
  std::printf("%zu evaluations computed for %zu requests (4 identical): %s\n", computed.size(), asks.size(),
              failures ? "FAILED" : "ok");
  return failures ? 1 : 0;
}

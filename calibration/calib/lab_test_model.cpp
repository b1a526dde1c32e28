#include "calibration/calib/lab_test_model.hpp"

#include "calibration/lab/ept.hpp"
#include "calibration/lab/spec.hpp"
#include "dem/io/durable_file.hpp"
#include "dem/io/sha256.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <omp.h>

namespace calidem::calib {

namespace fs = std::filesystem;

namespace {

/// A failed point's outputs: nothing measured at any level.
ModelOutputs nothing_measured(std::size_t levels) {
  ModelOutputs out;
  out.sigma_u.assign(levels, std::nan(""));
  out.bulk_density.assign(levels, std::nan(""));
  return out;
}

} // namespace

std::string run_folder_name(const nlohmann::json& spec) {
  // Named by the spec's content, not the label (which is only for people).
  nlohmann::json keyed = spec;
  keyed.erase("name");
  keyed.erase("threads"); // results are bitwise identical for any thread count
  return "eval_" + dem::io::sha256_hex(keyed.dump()).substr(0, 16);
}

LabTestModel::LabTestModel(std::string fidelity, nlohmann::json test_spec, int threads, std::string folder,
                           const std::string& where, RunProgress progress,
                           std::shared_ptr<const EvaluationStore> store)
    : fidelity_(std::move(fidelity)), test_spec_(std::move(test_spec)), threads_(threads),
      folder_(std::move(folder)), progress_(progress), store_(std::move(store)) {
  ModelInput probe;
  probe.sigma_1 = {20e3, 40e3};
  base_ = lab::parse_test_spec(spec_json(probe, 1), where);
}

nlohmann::json LabTestModel::spec_json(const ModelInput& in, std::uint64_t seed) const {
  nlohmann::json j = test_spec_;
  j["fidelity"] = fidelity_;
  j["name"] = in.label.empty() ? "calibration" : in.label;
  j["seed"] = seed;
  j["threads"] = threads_;
  // The calibrated fields, always, over the test_spec's (a sensitivity study's may set the
  // others). A field added to parameters() joins every key, so it names new folders.
  nlohmann::json contact = j.value("contact", nlohmann::json::object());
  for (const auto& p : parameters())
    if (!p.derived()) contact[std::string(p.name())] = p.get(in.contact);
  j["contact"] = contact;
  nlohmann::json s1 = nlohmann::json::array();
  for (const double s : in.sigma_1) s1.push_back(s / 1e3);
  j["sigma_1_kPa"] = s1;
  j["k0_stress_kPa"] = in.k0_stress / 1e3;
  return j;
}

lab::TestSpec LabTestModel::spec(const ModelInput& in, std::uint64_t seed) const {
  // SI throughout: the stresses are not taken through the JSON's kPa.
  lab::TestSpec s = base_;
  s.name = in.label.empty() ? "calibration" : in.label;
  s.seed = seed;
  for (const auto& p : parameters()) // the calibrated fields; the others are the test_spec's
    if (!p.derived()) p.set(s.contact, p.get(in.contact));
  s.sigma_1 = in.sigma_1;
  s.k0_stress = in.k0_stress;
  s.source = spec_json(in, seed);
  lab::check_contact(s.contact, "lab model spec.contact");
  (void)lab::contact_model(s.scaled().contact);
  return s;
}

ModelOutputs LabTestModel::evaluate(const ModelInput& in, std::uint64_t seed) const {
  const std::string dir = (fs::path(folder_) / run_folder_name(spec_json(in, seed))).string();
  // The study's test spec was checked with a probe point (constructor): what fails here is the
  // point itself (k2 < k1, a value outside a law's range), which cannot be simulated.
  const lab::TestSpec spec = [&] {
    try {
      return this->spec(in, seed);
    } catch (const dem::InputError& e) {
      throw EvaluationFailed(std::string("the point is outside the model's domain: ") + e.what(),
                             nothing_measured(in.sigma_1.size()));
    }
  }();
  // A run made elsewhere whose results came with the store: answered as its folder would be.
  if (store_)
    if (const auto* e = store_->find(fs::path(dir).filename().string(), spec.to_json())) {
      if (e->failed)
        throw EvaluationFailed(lab::recorded_failure(dir, lab::EptFailure{e->error, 0, std::nullopt}).what(),
                               e->outputs);
      return e->outputs;
    }
  std::shared_ptr<std::mutex> folder_lock;
  {
    const std::lock_guard<std::mutex> lock(locks_mutex_);
    auto& l = folder_locks_[dir];
    if (!l) l = std::make_shared<std::mutex>();
    folder_lock = l;
  }
  // Waiting here for another search that computes this spec holds no core; neither does reading
  // back a finished run.
  const std::lock_guard<std::mutex> in_folder(*folder_lock);
  try {
    return evaluate_in(dir, spec, in);
  } catch (const lab::DamagedRunFile& e) {
    // Damage is not a result: the folder is kept aside and the run made again, which gives the
    // same result. Damage again (a bug, not the disk) stops the calibration.
    const std::string aside = dem::io::move_aside(dir);
    std::fprintf(stderr, "calidem: %s\n  moved the run folder to %s; running it again\n", e.what(),
                 aside.c_str());
    return evaluate_in(dir, spec, in);
  }
}

ModelOutputs LabTestModel::evaluate_in(const std::string& dir, const lab::TestSpec& spec,
                                       const ModelInput& in) const {
  // A file where the run folder belongs is damage too.
  if (fs::exists(dir) && !fs::is_directory(dir))
    throw lab::DamagedRunFile(dir, "a file where the run folder belongs");
  const bool finished = lab::ept_finished(dir);
  // A run that failed before fails the same way: answered from its record, holding no core.
  if (!finished)
    if (const auto failure = lab::ept_failure(dir))
      throw EvaluationFailed(lab::recorded_failure(dir, *failure).what(),
                             failed_run(dir, *failure, in.sigma_1.size()).outputs);
  // A run cut off earlier left a checkpoint in checkpoints/: it takes a core before new runs.
  const fs::path checkpoints = fs::path(dir) / "checkpoints";
  const bool resumed = !finished && fs::is_directory(checkpoints) && !fs::is_empty(checkpoints);
  if (in.core && !finished)
    in.core->acquire(resumed ? CoreSlots::Turn::resumed_run : CoreSlots::Turn::new_run);
  lab::RunOptions options;
  options.output_dir = dir;
  options.quiet = progress_ != RunProgress::stages;
  options.records = false;
  const auto t0 = std::chrono::steady_clock::now();
  const std::string who = (in.label.empty() ? std::string("evaluation") : in.label) + " (" +
                          fs::path(dir).filename().string() + ")";
  if (progress_ == RunProgress::levels && !finished) {
    const int levels_done = lab::ept_levels_written(dir);
    const std::string levels = std::to_string(in.sigma_1.size());
    const std::string how = resumed
                                ? "resumed after " + std::to_string(levels_done) + " of " + levels + " levels"
                                : "new run of " + levels + " levels";
    std::printf("    %s: computing, %s\n", who.c_str(), how.c_str());
    options.level_done = [&](int k, int n, const lab::EptLevel& level) {
      std::printf("    %s: level %d of %d, sigma_1 %.4g kPa: sigma_u %.4g kPa, bulk density %.5g kg/m^3 "
                  "(solid fraction %.4f)  [%.1f s]\n",
                  who.c_str(), k + 1, n, level.sigma_1 / 1e3, level.sigma_u / 1e3, level.bulk_density,
                  level.bulk_density / spec.particles.density,
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    };
  }
  // With the study's threads left to calidem (0), the run also computes on the cores no other
  // evaluation holds (core_slots.hpp), on as many more threads, until one is wanted.
  const int own_threads = omp_get_max_threads();
  if (in.core && threads_ == 0)
    options.rebalance = [&] { omp_set_num_threads(own_threads * in.core->rebalance()); };
  struct ThreadsBack { // the borrowed cores and this thread's count back, however the run ends
    CoreSlots::Held* core;
    int threads;
    ~ThreadsBack() {
      if (core) core->give_back_borrowed();
      omp_set_num_threads(threads);
    }
  } const back{in.core, own_threads};
  const lab::EptResult result = [&] {
    try {
      return lab::run_ept(spec, options);
    } catch (const dem::SimulationError& e) {
      if (const auto failure = lab::ept_failure(dir))
        throw EvaluationFailed(e.what(), failed_run(dir, *failure, in.sigma_1.size()).outputs);
      throw;
    }
  }();
  ModelOutputs out;
  for (const auto& level : result.levels) {
    out.sigma_u.push_back(level.sigma_u);
    out.bulk_density.push_back(level.bulk_density);
  }
  if (out.sigma_u.size() != in.sigma_1.size())
    throw lab::DamagedRunFile(lab::output::summary_path(dir),
                              "holds another number of levels than asked for");
  if (result.k0_from_loading) out.k0 = result.k0_from_loading->K;
  return out;
}

} // namespace calidem::calib

// calidem archive RUNS: the compact results of a study's finished evaluation folders
// (RUNS/evaluations/eval_*) in one small file (calib/evaluation_store.hpp), the file committed
// beside a report so that the report can be remade without the run folders.
#include "calibration/calib/evaluation_store.hpp"
#include "calibration/cli/commands.hpp"
#include "calibration/cli/options.hpp"

#include <cstdio>
#include <filesystem>
#include <memory>

namespace calidem::cli {

namespace {

namespace fs = std::filesystem;

struct ArchiveOptions {
  std::string runs;
  std::string output; // empty: RUNS/evaluations.h5
};

int run_archive(const ArchiveOptions& a) {
  const std::string out = a.output.empty() ? (fs::path(a.runs) / "evaluations.h5").string() : a.output;
  // What the file holds already stays: folders that have gone since are still answered.
  calib::EvaluationStore store =
      fs::exists(out) ? calib::EvaluationStore::read(out) : calib::EvaluationStore{};
  const std::size_t before = store.evaluations().size();
  const auto n = calib::archive_run_folders((fs::path(a.runs) / "evaluations").string(), store);
  store.write(out);
  std::printf("calidem archive: %zu finished and %zu failed evaluations from %s/evaluations (%zu not final "
              "and %zu moved aside skipped); %zu were in %s before, %zu are now\n",
              n.finished, n.failed, a.runs.c_str(), n.unfinished, n.aside, before, out.c_str(),
              store.evaluations().size());
  return 0;
}

} // namespace

Command add_archive(CLI::App& app) {
  auto* sub = app.add_subcommand("archive", "the compact results of a study's finished evaluations in one "
                                            "file, read back by a study run in a folder that holds it");
  const auto o = std::make_shared<ArchiveOptions>();
  sub->add_option("RUNS", o->runs, "the study's run folder (its evaluations/eval_* folders are read)")
      ->type_name("DIR")
      ->required();
  sub->add_option("--output", o->output, "the file written (entries already there are kept)")
      ->type_name("FILE")
      ->default_str("RUNS/evaluations.h5");
  return {sub, [o](const Args&) { return run_archive(*o); }};
}

} // namespace calidem::cli

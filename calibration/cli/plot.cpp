// calidem plot REPORT.json: the figures (PNG and SVG) and the one-page summary.md of a report
// (lab-test study, calibration, moisture map or sensitivity), written next to the report by
// scripts/plot_report.py (matplotlib, h5py for calibration histories). `calidem report`
// calls the same function at its end when matplotlib is installed.
#include "calibration/cli/commands.hpp"
#include "calibration/cli/options.hpp"

#include <cstdio>
#include <cstdlib>
#include <fcntl.h>
#include <filesystem>
#include <memory>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

extern char** environ;

namespace calidem::cli {

namespace {

namespace fs = std::filesystem;

/// Runs argv[0] (looked up on PATH) with the arguments; with `silent`, its output goes to
/// /dev/null. Returns its exit status, 128 + signal if it was killed, or -1 if it could not start.
int run_program(const std::vector<std::string>& argv, bool silent) {
  std::vector<char*> cargs;
  for (const auto& a : argv) cargs.push_back(const_cast<char*>(a.c_str()));
  cargs.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (silent) {
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  }
  std::fflush(nullptr); // keep our own output ahead of the child's
  pid_t pid = 0;
  const int err = posix_spawnp(&pid, cargs[0], &actions, nullptr, cargs.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (err != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return -1;
  if (WIFEXITED(status)) {
    // posix_spawnp reports a missing program as exit status 127 of the child.
    return WEXITSTATUS(status);
  }
  return WIFSIGNALED(status) ? 128 + WTERMSIG(status) : -1;
}

fs::path executable_dir() {
  std::error_code ec;
  const auto exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

} // namespace

std::string plot_python() {
  if (const char* p = std::getenv("CALIDEM_PYTHON"); p && *p) return p;
  if (::access("/usr/bin/python3", X_OK) == 0) return "/usr/bin/python3";
  return "python3";
}

std::string plot_script() {
  std::vector<fs::path> candidates;
#ifdef CALIDEM_SOURCE_DIR
  candidates.push_back(fs::path(CALIDEM_SOURCE_DIR) / "scripts" / "plot_report.py");
#endif
  const fs::path exe = executable_dir();
  if (!exe.empty()) {
    candidates.push_back(exe / "plot_report.py");
    candidates.push_back(exe / ".." / "share" / "calidem" / "plot_report.py");
    candidates.push_back(exe / ".." / ".." / "scripts" / "plot_report.py"); // build/calibration/calidem
  }
  for (const auto& c : candidates)
    if (fs::exists(c)) return fs::weakly_canonical(c).string();
  std::string tried;
  for (const auto& c : candidates) tried += (tried.empty() ? "" : ", ") + c.string();
  throw std::runtime_error("cannot find scripts/plot_report.py (looked in: " + tried + ")");
}

bool plotting_available() {
  return run_program({plot_python(), "-c", "import matplotlib, numpy"}, true) == 0;
}

int plot_report(const std::string& report_json) {
  const std::string python = plot_python();
  const std::string script = plot_script();
  const int rc = run_program({python, script, report_json}, false);
  if (rc == -1 || rc == 127)
    throw std::runtime_error("could not run the Python interpreter '" + python +
                             "' (set CALIDEM_PYTHON to choose another)");
  return rc;
}

Command add_plot(CLI::App& app) {
  auto* sub = app.add_subcommand("plot", "figures (PNG, SVG) and summary.md of a report, next to it (needs "
                                         "matplotlib)");
  const auto report = std::make_shared<std::string>();
  sub->add_option("REPORT.json", *report, "a study, calibration, map or sensitivity report")
      ->type_name("FILE")
      ->required();
  return {sub, [report](const Args&) { return plot_report(*report); }};
}

int plot_if_available(const std::string& report_json, const std::string& command) {
  if (!plotting_available()) {
    std::printf("figures skipped: %s cannot import matplotlib (install python3-matplotlib python3-numpy, "
                "e.g. bash scripts/install-deps.sh, then run calidem plot %s)\n",
                plot_python().c_str(), report_json.c_str());
    return 0;
  }
  const int rc = plot_report(report_json);
  if (rc != 0)
    std::fprintf(stderr, "calidem %s: the figures failed (status %d); %s is written\n", command.c_str(), rc,
                 report_json.c_str());
  return rc;
}

} // namespace calidem::cli

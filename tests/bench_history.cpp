// Cost of the calibration history's crash safety: every append rewrites the whole file (an
// in-memory HDF5 image, fsync, rename, fsync of the folder). Prints the wall time of one append
// and the file size after N evaluations of kprs_joint's shape (7 coordinates, 4 moisture contents
// of 5 levels), and of one full read. Asserts nothing (timings depend on the machine and disk).
//
//   calidem_bench_history [DIR]   DIR: where to write (default: a folder under /tmp)
#include "calibration/calib/history.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <unistd.h>

using namespace calidem;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  const fs::path dir =
      argc > 1 ? fs::path(argv[1])
               : fs::temp_directory_path() / ("calidem-bench-history-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "history.h5").string();
  fs::remove(path);
  const calib::ProblemShape shape{7, {5, 5, 5, 5}};
  calib::History h(path, std::string(4000, ' ')); // a study text of a few kB
  calib::EvaluationRecord r;
  r.x.assign(7, 0.5);
  r.misfit = 3000;
  for (int m = 0; m < 4; ++m) {
    calib::MoistureRecord mr;
    mr.outputs.sigma_u.assign(5, 1e4);
    mr.outputs.bulk_density.assign(5, 2400);
    mr.outputs.k0 = 0.4;
    r.moisture.push_back(mr);
  }
  std::printf("%10s %16s %14s %14s\n", "records", "append (ms)", "read (ms)", "file (kB)");
  int done = 0;
  for (const int n : {10, 30, 100, 300, 1000}) {
    Clock::time_point t0;
    double append_s = 0;
    for (; done < n; ++done) {
      r.x[0] = done * 1e-3;
      t0 = Clock::now();
      h.append("joint", shape, r);
      append_s = std::chrono::duration<double>(Clock::now() - t0).count(); // the last (largest) one
    }
    t0 = Clock::now();
    const auto back = calib::read_history(path);
    const double read_s = std::chrono::duration<double>(Clock::now() - t0).count();
    std::printf("%10d %16.2f %14.2f %14.1f\n", static_cast<int>(back.at("joint").size()), 1e3 * append_s,
                1e3 * read_s, static_cast<double>(fs::file_size(path)) / 1e3);
  }
  if (argc <= 1) fs::remove_all(dir);
  return 0;
}

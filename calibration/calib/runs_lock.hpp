#pragma once
// One writer per runs folder. A calibration (or a sensitivity study) holds an exclusive
// advisory lock (flock) on RUNS/calidem.lock while it runs; a second one on the same folder is
// refused with the holder's host, PID, command and start time. The kernel drops the lock when
// the holder exits however it ends (kill -9 included), so there is never a stale lock to
// remove by hand. Readers (`calidem status`, a report replay) take no lock.
//
// A folder that cannot be written (read-only mount or permissions) gets no lock: replaying a
// finished calibration from it still works, and anything that must write fails with the
// I/O error that names the file.
#include <stdexcept>
#include <string>

namespace calidem::calib {

/// What the second writer gets.
class RunsFolderBusy : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

class RunsLock {
public:
  /// Takes the lock of `dir` (created if missing) for `command` (recorded for the message a
  /// second writer gets). Throws RunsFolderBusy when another process holds it.
  RunsLock(const std::string& dir, const std::string& command);
  ~RunsLock();
  RunsLock(const RunsLock&) = delete;
  RunsLock& operator=(const RunsLock&) = delete;

  /// False when the folder could not be written, so no lock was needed or taken.
  bool held() const { return fd_ >= 0; }

private:
  int fd_ = -1;
};

} // namespace calidem::calib

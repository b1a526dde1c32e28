#include "calibration/calib/runs_lock.hpp"

#include "dem/io/durable_file.hpp"

#include <cerrno>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <string_view>
#include <system_error>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

namespace calidem::calib {

namespace {

bool cannot_write(int error) {
  return error == EROFS || error == EACCES || error == EPERM;
}

std::string host_name() {
  char buf[256] = {};
  return ::gethostname(buf, sizeof buf - 1) == 0 ? std::string(buf) : std::string("unknown host");
}

std::string utc_now() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

} // namespace

RunsLock::RunsLock(const std::string& dir, const std::string& command) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec && cannot_write(ec.value())) return;
  if (ec) throw dem::io::IoError(dir, "cannot create the runs folder", ec.value());
  const std::string path = (fs::path(dir) / "calidem.lock").string();
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    if (cannot_write(errno)) return;
    throw dem::io::IoError(path, "cannot open the lock file", errno);
  }
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    std::string holder;
    if (error == EWOULDBLOCK) {
      try {
        holder = dem::io::read_file(path);
      } catch (const dem::io::IoError&) {
      }
    }
    ::close(fd);
    if (error != EWOULDBLOCK) throw dem::io::IoError(path, "cannot lock", error);
    while (!holder.empty() && holder.back() == '\n') holder.pop_back();
    throw RunsFolderBusy(dir + " is in use by another calidem (" +
                         (holder.empty() ? std::string("holder unknown") : holder) +
                         "); wait for it to finish, or give this run another --runs folder");
  }
  fd_ = fd;
  const std::string me = "PID " + std::to_string(::getpid()) + " on " + host_name() + ", since " + utc_now() +
                         ": " + command + "\n";
  // Who holds it, for the message above; the lock itself is the flock, not this text.
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, me.data(), me.size(), 0) != static_cast<ssize_t>(me.size())) {
    const int error = errno;
    ::close(fd_);
    fd_ = -1;
    throw dem::io::IoError(path, "cannot write the lock file", error);
  }
}

RunsLock::~RunsLock() {
  if (fd_ >= 0) ::close(fd_);
}

} // namespace calidem::calib

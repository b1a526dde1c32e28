#include "calibration/calib/runs_lock.hpp"

#include "calibration/lab/provenance.hpp"
#include "dem/io/durable_file.hpp"

#include <cerrno>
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
  const nlohmann::json who = lab::provenance();
  const std::string me = "PID " + std::to_string(::getpid()) + " on " +
                         who.at("hostname").get<std::string>() + ", since " +
                         who.at("time_utc").get<std::string>() + ": " + command + "\n";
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

#include "dem/io/durable_file.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace dem::io {

IoError::IoError(const std::string& path, const std::string& what, int error, bool replaced)
    : std::runtime_error(path + ": " + what + ": " + std::strerror(error)), path_(path), error_(error),
      replaced_(replaced) {}

namespace {

/// Closes a file descriptor however the scope ends.
class Fd {
public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  /// Closes now, reporting the error (close can report a deferred write error).
  int close() {
    const int rc = ::close(fd_);
    fd_ = -1;
    return rc;
  }

private:
  int fd_;
};

std::string parent_of(const std::string& path) {
  const auto p = std::filesystem::path(path).parent_path();
  return p.empty() ? std::string(".") : p.string();
}

void sync_folder(const std::string& folder) {
  const Fd d(::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (d.get() < 0) throw IoError(folder, "cannot open the folder to sync it", errno);
  if (::fsync(d.get()) != 0) throw IoError(folder, "cannot sync the folder", errno);
}

} // namespace

std::string read_file(const std::string& path) {
  Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) throw IoError(path, "cannot open", errno);
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) throw IoError(path, "cannot stat", errno);
  if (S_ISDIR(st.st_mode)) throw IoError(path, "expected a file, found a folder", EISDIR);
  std::string out;
  out.reserve(static_cast<std::size_t>(st.st_size));
  char buf[1 << 16];
  while (true) {
    const ssize_t n = ::read(fd.get(), buf, sizeof buf);
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      throw IoError(path, "cannot read", errno);
    }
    out.append(buf, static_cast<std::size_t>(n));
  }
  return out;
}

void rename_durably(const std::string& from, const std::string& to) {
  if (::rename(from.c_str(), to.c_str()) != 0) throw IoError(to, "cannot rename " + from + " to it", errno);
  sync_folder(parent_of(to));
}

void write_file_atomically(const std::string& path, std::string_view bytes) {
  const std::string tmp = path + ".tmp";
  // Whatever fails, the temporary file goes; the target is only ever replaced whole.
  struct RemoveTmp {
    const std::string& tmp;
    bool armed = true;
    ~RemoveTmp() {
      if (armed) ::unlink(tmp.c_str());
    }
  } remove{tmp};
  Fd fd(::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
  if (fd.get() < 0) throw IoError(tmp, "cannot create", errno);
  const char* p = bytes.data();
  std::size_t left = bytes.size();
  while (left > 0) {
    const ssize_t n = ::write(fd.get(), p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw IoError(tmp, "cannot write", errno);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::fsync(fd.get()) != 0) throw IoError(tmp, "cannot sync", errno);
  if (fd.close() != 0) throw IoError(tmp, "cannot close", errno);
  if (::rename(tmp.c_str(), path.c_str()) != 0) throw IoError(path, "cannot rename " + tmp + " to it", errno);
  remove.armed = false;
  try {
    sync_folder(parent_of(path));
  } catch (const IoError& e) {
    throw IoError(path, "written, but the folder cannot be synced (" + std::string(e.what()) + ")", e.error(),
                  true);
  }
}

std::string move_aside(const std::string& path) {
  for (int k = 1;; ++k) {
    const std::string to = path + ".damaged-" + std::to_string(k);
    std::error_code ec;
    if (std::filesystem::exists(to, ec)) continue;
    rename_durably(path, to);
    return to;
  }
}

bool is_missing_or_not_a_file(const IoError& e) {
  return e.error() == ENOENT || e.error() == EISDIR || e.error() == ENOTDIR;
}

} // namespace dem::io

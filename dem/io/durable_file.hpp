#pragma once
// Whole-file reads and crash-safe whole-file writes, with the operating system's own error
// (ENOSPC, EIO, EACCES, ...) named with the path. Every file a run folder keeps (checkpoints,
// JSON results, the calibration history) is written through here, so that
// - a kill at any write leaves either the old file or the new one under its name, never a mix:
//   the bytes go to "path.tmp", are fsync'ed, renamed over the path, and the folder is fsync'ed;
// - a failed write (full disk, I/O error) throws IoError and leaves no temporary file behind;
// - a reader can tell an I/O error (IoError, stop) from a file that is there but damaged (the
//   caller's parse fails).
#include <stdexcept>
#include <string>
#include <string_view>

namespace dem::io {

class IoError : public std::runtime_error {
public:
  /// `what` is the operation ("cannot write"); `error` the errno value it failed with.
  /// `replaced`: the new contents are in place already (only making the rename durable failed).
  IoError(const std::string& path, const std::string& what, int error, bool replaced = false);
  const std::string& path() const { return path_; }
  int error() const { return error_; }
  bool replaced() const { return replaced_; }

private:
  std::string path_;
  int error_;
  bool replaced_;
};

/// The whole contents of a regular file. IoError with ENOENT for a missing file, EISDIR for a
/// directory, and the read's errno otherwise.
std::string read_file(const std::string& path);

/// Replaces `path` by `bytes` so that a kill at any moment leaves the old or the new contents,
/// and the new contents are on disk when this returns. IoError on any failure: the old file
/// stays as it was and no temporary file is left, except when only the last step (syncing the
/// folder after the rename) failed, where the new contents are in place (IoError::replaced).
void write_file_atomically(const std::string& path, std::string_view bytes);

/// Renames `from` to `to` and makes the rename durable (fsync of the folder); IoError on failure.
void rename_durably(const std::string& from, const std::string& to);

/// Renames a damaged file or folder to path.damaged-1, -2, ... (the first free name), durably,
/// and returns the new name: kept for inspection, out of the way of a fresh one.
std::string move_aside(const std::string& path);

/// Whether an IoError from read_file means "there is no readable file here" (missing, or a
/// directory where a file belongs) rather than a failing device or permission.
bool is_missing_or_not_a_file(const IoError& e);

} // namespace dem::io

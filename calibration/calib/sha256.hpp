#pragma once
// SHA-256 (FIPS 180-4) of bytes and of files, for the provenance of reports: a report names the
// study and data files it was computed from with their hashes, so a changed file is detectable.
// Written here because no linked Debian library offers it (HDF5, NLopt and Eigen do not).
#include <string>
#include <string_view>

namespace calidem::calib {

/// Lower-case hexadecimal digest of `bytes`.
std::string sha256_hex(std::string_view bytes);

/// Digest of a file's contents; throws dem::InputError if it cannot be read.
std::string sha256_file(const std::string& path);

} // namespace calidem::calib

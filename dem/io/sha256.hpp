#pragma once
// SHA-256 of bytes and of files (OpenSSL's libcrypto): for the provenance of reports (a report
// names the study and data files it was computed from with their hashes, so a changed file is
// detectable), for the names of evaluation folders, and for the seals of checkpoints and of the
// calibration history (sealed_file.hpp).
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace dem::io {

/// The 32-byte digest of `bytes`.
std::array<std::uint8_t, 32> sha256(std::string_view bytes);

/// Lower-case hexadecimal digest of `bytes`.
std::string sha256_hex(std::string_view bytes);

/// Digest of a file's contents; throws InputError if it cannot be read.
std::string sha256_file(const std::string& path);

} // namespace dem::io

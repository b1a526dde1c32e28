#include "dem/io/sha256.hpp"

#include "dem/input_error.hpp"
#include "dem/io/durable_file.hpp"

#include <array>
#include <stdexcept>

#include <openssl/evp.h>

namespace dem::io {

std::array<std::uint8_t, 32> sha256(std::string_view bytes) {
  std::array<std::uint8_t, 32> digest{};
  unsigned int size = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), digest.data(), &size, EVP_sha256(), nullptr) != 1 ||
      size != digest.size())
    throw std::runtime_error("SHA-256: libcrypto's EVP_Digest failed");
  return digest;
}

std::string sha256_hex(std::string_view bytes) {
  static constexpr char hex[] = "0123456789abcdef";
  std::string out;
  for (const std::uint8_t b : sha256(bytes)) {
    out += hex[b >> 4];
    out += hex[b & 0xf];
  }
  return out;
}

std::string sha256_file(const std::string& path) {
  try {
    return sha256_hex(read_file(path));
  } catch (const IoError& e) {
    throw InputError(path, std::string("cannot read the file to hash it: ") + e.what());
  }
}

} // namespace dem::io

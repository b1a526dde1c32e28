#include "dem/io/sealed_file.hpp"

#include "dem/io/sha256.hpp"

namespace dem::io {

namespace {
constexpr std::size_t hex_size = 64;
std::size_t seal_size(std::string_view tag) {
  return 1 + tag.size() + 1 + hex_size + 1; // "\n" tag " " hex "\n"
}
} // namespace

std::string seal(std::string bytes, std::string_view tag) {
  const std::string sum = sha256_hex(bytes);
  bytes += '\n';
  bytes += tag;
  bytes += ' ';
  bytes += sum;
  bytes += '\n';
  return bytes;
}

Seal check_seal(std::string_view bytes, std::string_view tag) {
  const std::size_t n = seal_size(tag);
  if (bytes.size() < n) return Seal::absent;
  const std::string_view line = bytes.substr(bytes.size() - n);
  if (line[0] != '\n' || line.substr(1, tag.size()) != tag || line[1 + tag.size()] != ' ')
    return Seal::absent;
  const bool holds = line.back() == '\n' &&
                     line.substr(2 + tag.size(), hex_size) == sha256_hex(bytes.substr(0, bytes.size() - n));
  return holds ? Seal::good : Seal::bad;
}

} // namespace dem::io

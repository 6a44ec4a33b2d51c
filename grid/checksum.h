#pragma once
// FNV-1a 64: a fast checksum for telling whether content changed (task maps, input files of a
// resumed job), not a cryptographic hash. Written by hand because the standard library's
// std::hash may differ between builds, and a checksum stored in a file must not.
#include <cstddef>
#include <cstdint>
#include <string>

namespace hcpp::grid {

class Fnv1a64 {
 public:
  void add(const void* data, std::size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) {
      hash_ ^= bytes[i];
      hash_ *= 1099511628211ull;
    }
  }
  std::uint64_t value() const { return hash_; }
  std::string hex() const;  // 16 hex digits

 private:
  std::uint64_t hash_ = 1469598103934665603ull;
};

// What a file holds, as "SIZE:CHECKSUM": its whole content up to 64 MiB; above that its size and
// its first and last 8 MiB (a raster replaced by another of the same size differs there too).
// Empty when the file cannot be read.
std::string fileFingerprint(const std::string& path);

}  // namespace hcpp::grid

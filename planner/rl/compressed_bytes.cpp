#include "planner/rl/compressed_bytes.h"

#include <zlib.h>

#include <limits>
#include <stdexcept>
#include <string>

#include "grid/errors.h"

namespace hcpp::planner::rl {

namespace {
// The original size, little-endian, before the zlib stream: inflating then needs one buffer.
constexpr std::size_t kSizeBytes = 8;
}  // namespace

std::vector<std::uint8_t> compressBytes(const std::vector<std::uint8_t>& bytes) {
  uLongf bound = compressBound(static_cast<uLong>(bytes.size()));
  std::vector<std::uint8_t> out(kSizeBytes + bound);
  const std::uint64_t size = bytes.size();
  for (std::size_t i = 0; i < kSizeBytes; ++i) out[i] = static_cast<std::uint8_t>(size >> (8 * i));
  const int rc = compress2(out.data() + kSizeBytes, &bound, bytes.data(),
                           static_cast<uLong>(bytes.size()), Z_BEST_SPEED);
  if (rc != Z_OK) throw std::runtime_error("zlib compress2 failed: " + std::to_string(rc));
  out.resize(kSizeBytes + bound);
  return out;
}

std::vector<std::uint8_t> decompressBytes(const std::vector<std::uint8_t>& compressed,
                                          const std::string& what) {
  if (compressed.size() < kSizeBytes) throw InputError(what + ": damaged (too short)");
  std::uint64_t size = 0;
  for (std::size_t i = 0; i < kSizeBytes; ++i) size |= std::uint64_t{compressed[i]} << (8 * i);
  if (size > std::numeric_limits<uLong>::max() / 2) throw InputError(what + ": damaged (size)");
  std::vector<std::uint8_t> out(size);
  uLongf written = static_cast<uLongf>(size);
  const int rc = uncompress(out.data(), &written, compressed.data() + kSizeBytes,
                            static_cast<uLong>(compressed.size() - kSizeBytes));
  if (rc != Z_OK || written != size) {
    throw InputError(what + ": damaged (zlib " + std::to_string(rc) + ")");
  }
  return out;
}

}  // namespace hcpp::planner::rl

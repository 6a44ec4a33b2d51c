#include "grid/checksum.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

namespace hcpp::grid {

std::string Fnv1a64::hex() const {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash_));
  return text;
}

std::string fileFingerprint(const std::string& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return "";
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  constexpr std::uintmax_t kWhole = 64u << 20, kEnd = 8u << 20;
  Fnv1a64 hash;
  std::vector<char> buffer(1u << 20);
  const auto addRange = [&](std::uintmax_t from, std::uintmax_t count) {
    in.clear();
    in.seekg(static_cast<std::streamoff>(from));
    while (count > 0 && in) {
      const auto chunk = static_cast<std::streamsize>(std::min<std::uintmax_t>(count, buffer.size()));
      in.read(buffer.data(), chunk);
      hash.add(buffer.data(), static_cast<std::size_t>(in.gcount()));
      count -= static_cast<std::uintmax_t>(in.gcount());
      if (in.gcount() == 0) break;
    }
  };
  if (size <= kWhole) {
    addRange(0, size);
  } else {
    addRange(0, kEnd);
    addRange(size - kEnd, kEnd);
  }
  return std::to_string(size) + ":" + hash.hex();
}

}  // namespace hcpp::grid

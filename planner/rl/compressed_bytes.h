#pragma once
// zlib for the bytes a training checkpoint carries besides the networks: the replay's quantised
// frames are mostly zeros (a 375 MB replay of a 16 x 16 map deflates to about 9 MB), and torch's
// archive stores its entries uncompressed. No torch here.
#include <cstdint>
#include <string>
#include <vector>

namespace hcpp::planner::rl {

// Deflates `bytes` (zlib's fastest level: the checkpoint is written every few minutes).
std::vector<std::uint8_t> compressBytes(const std::vector<std::uint8_t>& bytes);
// Inflates what compressBytes made; throws InputError naming `what` when the data is damaged.
std::vector<std::uint8_t> decompressBytes(const std::vector<std::uint8_t>& compressed,
                                          const std::string& what);

}  // namespace hcpp::planner::rl

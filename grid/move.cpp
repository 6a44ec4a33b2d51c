#include "grid/move.h"

namespace hcpp::grid {

namespace {
constexpr std::array<std::string_view, kMoveCount> kMoveNames = {"N",  "NE", "E", "SE",
                                                                 "S",  "SW", "W", "NW"};
}

std::string_view moveName(Move m) { return kMoveNames[moveIndex(m)]; }

std::optional<Move> parseMove(std::string_view name) {
  for (Move m : kAllMoves) {
    if (kMoveNames[moveIndex(m)] == name) return m;
  }
  return std::nullopt;
}

std::optional<Move> moveBetween(Cell from, Cell to) {
  for (Move m : kAllMoves) {
    if (step(from, m) == to) return m;
  }
  return std::nullopt;
}

}  // namespace hcpp::grid

#pragma once
// The eight moves of the paper's action space (Table 2) and the grid cell they act on.
#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

namespace hcpp::grid {

// Row 0 is the top (north) row, so N decreases the row index.
struct Cell {
  int row = 0;
  int col = 0;
  friend bool operator==(Cell a, Cell b) { return a.row == b.row && a.col == b.col; }
  friend bool operator!=(Cell a, Cell b) { return !(a == b); }
  friend bool operator<(Cell a, Cell b) { return a.row != b.row ? a.row < b.row : a.col < b.col; }
};

enum class Move : std::uint8_t { N = 0, NE, E, SE, S, SW, W, NW };

inline constexpr int kMoveCount = 8;
inline constexpr std::array<Move, kMoveCount> kAllMoves = {Move::N,  Move::NE, Move::E, Move::SE,
                                                           Move::S,  Move::SW, Move::W, Move::NW};

inline constexpr std::array<int, kMoveCount> kMoveRowDelta = {-1, -1, 0, 1, 1, 1, 0, -1};
inline constexpr std::array<int, kMoveCount> kMoveColDelta = {0, 1, 1, 1, 0, -1, -1, -1};
inline constexpr double kSqrt2 = 1.41421356237309504880;

constexpr int moveIndex(Move m) { return static_cast<int>(m); }
constexpr int rowDelta(Move m) { return kMoveRowDelta[moveIndex(m)]; }
constexpr int colDelta(Move m) { return kMoveColDelta[moveIndex(m)]; }
constexpr bool isDiagonal(Move m) { return rowDelta(m) != 0 && colDelta(m) != 0; }
// Length of a move in cells: diagonal moves are sqrt(2) long for distance and energy.
constexpr double moveLength(Move m) { return isDiagonal(m) ? kSqrt2 : 1.0; }
constexpr Cell step(Cell c, Move m) { return {c.row + rowDelta(m), c.col + colDelta(m)}; }

std::string_view moveName(Move m);
std::optional<Move> parseMove(std::string_view name);
// The move that takes `from` to the 8-neighbour `to`; nullopt when they are not neighbours.
std::optional<Move> moveBetween(Cell from, Cell to);

}  // namespace hcpp::grid

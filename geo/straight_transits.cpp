#include "geo/straight_transits.h"

#include <algorithm>
#include <cmath>

namespace hcpp::geo {

namespace {

// Slack that makes the cell test err towards "touched": leg vertices sit on multiples of half a
// cell, where rounding could otherwise drop a cell the segment runs along.
constexpr double kSlack = 1e-9;

// How far (in cells) a point may lie off the line through its neighbours and still count as on
// it, for flownTurns. An angle test is not enough: a spray switch where a diagonal move crosses
// the field boundary is an intersection with rounding error of about 1e-10 cells, a hundredth
// of a cell from the corner before it, so the angle of that tiny segment was off by 1e-8 and
// counted as a turn of its own (and split the headland U-turn it sat in).
constexpr double kOnLineCells = 1e-6;

}  // namespace

// Written by hand: GDAL's rasterizer and OpenCV's line iterator both pick one cell per step
// (Bresenham), and a line that crosses a cell's corner or clips its side would miss the cell,
// which is exactly the case that matters next to an obstacle.
bool segmentIsClear(const grid::TaskMap& map, GridPoint a, GridPoint b) {
  // Cell (r, c) is the square [r - 0.5, r + 0.5] x [c - 0.5, c + 0.5]. Row by row, the segment's
  // part inside the row's band spans a column interval; every cell meeting it is touched.
  const double row_lo = std::min(a.row, b.row), row_hi = std::max(a.row, b.row);
  const int first_row = static_cast<int>(std::ceil(row_lo - 0.5 - kSlack));
  const int last_row = static_cast<int>(std::floor(row_hi + 0.5 + kSlack));
  const double d_row = b.row - a.row, d_col = b.col - a.col;
  for (int r = first_row; r <= last_row; ++r) {
    double col_lo, col_hi;
    if (std::abs(d_row) < kSlack) {
      col_lo = std::min(a.col, b.col);
      col_hi = std::max(a.col, b.col);
    } else {
      // The parameters where the segment enters and leaves the band, clamped to the segment.
      const double t0 = std::clamp((r - 0.5 - a.row) / d_row, 0.0, 1.0);
      const double t1 = std::clamp((r + 0.5 - a.row) / d_row, 0.0, 1.0);
      const double c0 = a.col + t0 * d_col, c1 = a.col + t1 * d_col;
      col_lo = std::min(c0, c1);
      col_hi = std::max(c0, c1);
    }
    const int first_col = static_cast<int>(std::ceil(col_lo - 0.5 - kSlack));
    const int last_col = static_cast<int>(std::floor(col_hi + 0.5 + kSlack));
    for (int c = first_col; c <= last_col; ++c) {
      if (!map.isFlyable({r, c})) return false;
    }
  }
  return true;
}

std::vector<GridPoint> straightenTransit(const grid::TaskMap& map,
                                         const std::vector<GridPoint>& path) {
  if (path.size() <= 2) return path;
  std::vector<GridPoint> kept = {path.front()};
  std::size_t anchor = 0;
  for (std::size_t next = 2; next < path.size(); ++next) {
    if (!segmentIsClear(map, path[anchor], path[next])) {
      anchor = next - 1;
      kept.push_back(path[anchor]);
    }
  }
  kept.push_back(path.back());
  return kept;
}

namespace {

// The ways flyableTransit weighs to fly `path`: its own corners, straightened, and straightened
// with its first and last straight runs kept.
std::vector<std::vector<GridPoint>> transitShapes(const grid::TaskMap& map,
                                                  const std::vector<GridPoint>& path) {
  std::vector<std::vector<GridPoint>> shapes = {path, straightenTransit(map, path)};
  if (path.size() >= 4) {
    std::vector<GridPoint> middle(path.begin() + 1, path.end() - 1);
    std::vector<GridPoint> kept = {path.front()};
    for (GridPoint p : straightenTransit(map, middle)) kept.push_back(p);
    kept.push_back(path.back());
    shapes.push_back(std::move(kept));
  }
  return shapes;
}

double distance(GridPoint a, GridPoint b) {
  return std::hypot(a.row - b.row, a.col - b.col);
}

double polylineLength(const std::vector<GridPoint>& path) {
  double length = 0;
  for (std::size_t i = 1; i < path.size(); ++i) length += distance(path[i - 1], path[i]);
  return length;
}

// True when `p` lies on the segment a-b (within kOnLineCells).
bool onSegment(GridPoint p, GridPoint a, GridPoint b) {
  const double ab = distance(a, b);
  if (ab <= kOnLineCells) return distance(p, a) <= kOnLineCells;
  const double cross = (b.row - a.row) * (p.col - a.col) - (b.col - a.col) * (p.row - a.row);
  const double dot = (p.row - a.row) * (b.row - a.row) + (p.col - a.col) * (b.col - a.col);
  return std::abs(cross) <= kOnLineCells * ab && dot >= -kOnLineCells * ab &&
         dot <= ab * ab + kOnLineCells * ab;
}

// One way to leave (or, walked backwards, join) the spraying flight on one side of a stretch:
// what replaces the flight's last point, the route's switch (the cell's centre where the
// flight now turns there, then the new switch), and how far that is from the centre.
struct JoinEnd {
  std::vector<GridPoint> added;  // ends with the switch point
  double length = 0;             // from the cell's centre (0 for a fixed switch) to the switch
  bool moved = false;
};

GridPoint switchOf(const JoinEnd& end) {
  return end.added.back();
}

// The ways to leave `flight` (switch last) from its cell's edge, the route's own switch first.
std::vector<JoinEnd> joinEnds(const std::vector<GridPoint>& flight, std::optional<grid::Cell> cell,
                              GridPoint route_switch,
                              const std::function<bool(GridPoint, grid::Cell)>& may_switch_at) {
  if (!cell || flight.size() < 2) return {{{route_switch}, 0, false}};
  const GridPoint centre = centreOf(*cell);
  const GridPoint previous = flight[flight.size() - 2];
  const double route_length = distance(centre, route_switch);
  std::vector<JoinEnd> ends = {{{route_switch}, route_length, false}};
  for (int dr = -1; dr <= 1; ++dr) {
    for (int dc = -1; dc <= 1; ++dc) {
      const GridPoint at{centre.row + dr * 0.5, centre.col + dc * 0.5};
      if ((dr == 0 && dc == 0) || at == route_switch || !may_switch_at(at, *cell)) continue;
      // Not farther from the centre than the route's switch: the sprayer runs from the centre
      // to the switch, and the route counts the litres of its own half move (a corner would be
      // half a diagonal, sqrt(2) times more, and a sortie could need more than its tank).
      if (distance(centre, at) > route_length + kOnLineCells) continue;
      JoinEnd end{{}, distance(centre, at), true};
      // The flight turns at the centre unless it lies on the way from the point before.
      if (distance(previous, centre) > kOnLineCells && !onSegment(centre, previous, at)) {
        end.added.push_back(centre);
      }
      end.added.push_back(at);
      ends.push_back(std::move(end));
    }
  }
  return ends;
}

std::vector<GridPoint> reversed(std::vector<GridPoint> path) {
  std::reverse(path.begin(), path.end());
  return path;
}

}  // namespace

JoinedTransit flyableJoin(const grid::TaskMap& map, const std::vector<GridPoint>& path,
                          const SprayJoin& before, const SprayJoin& after,
                          const std::function<bool(GridPoint, grid::Cell)>& may_switch_at) {
  const std::vector<std::vector<GridPoint>> shapes = transitShapes(map, path);
  const std::vector<JoinEnd> offs =
      joinEnds(before.flight, before.cell, path.front(), may_switch_at);
  // The flight after the stretch, walked backwards, is left the same way.
  const std::vector<GridPoint> after_backwards = reversed(after.flight);
  const std::vector<JoinEnd> ons =
      joinEnds(after_backwards, after.cell, path.back(), may_switch_at);

  // The flight either side without the switch, which every choice keeps; its three points
  // nearest the stretch give the turns there their context.
  const std::vector<GridPoint> kept_before(
      before.flight.begin(), before.flight.end() - std::min<std::size_t>(1, before.flight.size()));
  const std::vector<GridPoint> kept_after(
      after.flight.begin() + std::min<std::size_t>(1, after.flight.size()), after.flight.end());
  constexpr std::size_t kContext = 3;
  const std::vector<GridPoint> context_before(
      kept_before.end() - std::min(kContext, kept_before.size()), kept_before.end());
  const std::vector<GridPoint> context_after(
      kept_after.begin(), kept_after.begin() + std::min(kContext, kept_after.size()));
  const double route_length = offs.front().length + polylineLength(path) + ons.front().length;

  struct Choice {
    int turns = 0;
    std::size_t points = 0;
    double length = 0;
  };
  std::optional<Choice> best;
  JoinedTransit chosen;
  for (const JoinEnd& off : offs) {
    for (const JoinEnd& on : ons) {
      if ((off.moved || on.moved) && distance(switchOf(off), switchOf(on)) <= kOnLineCells) {
        continue;
      }
      const std::vector<GridPoint> on_added = reversed(on.added);  // switch first
      for (const std::vector<GridPoint>& shape : shapes) {
        std::vector<GridPoint> stretch = shape;
        stretch.front() = switchOf(off);
        stretch.back() = switchOf(on);
        if (off.moved && !segmentIsClear(map, stretch[0], stretch[1])) continue;
        if (on.moved && !segmentIsClear(map, stretch[stretch.size() - 2], stretch.back())) {
          continue;
        }
        const double length = off.length + polylineLength(stretch) + on.length;
        if (length > route_length + kOnLineCells) continue;
        std::vector<GridPoint> flight = context_before;
        flight.insert(flight.end(), off.added.begin(), off.added.end());
        flight.insert(flight.end(), stretch.begin() + 1, stretch.end() - 1);
        flight.insert(flight.end(), on_added.begin(), on_added.end());
        flight.insert(flight.end(), context_after.begin(), context_after.end());
        const Choice choice{flownTurns(flight).manoeuvres,
                            off.added.size() + stretch.size() + on_added.size(), length};
        const bool better =
            !best || choice.turns < best->turns ||
            (choice.turns == best->turns &&
             (choice.points < best->points ||
              (choice.points == best->points && choice.length < best->length - kOnLineCells)));
        if (better) {
          best = choice;
          chosen.before = kept_before;
          chosen.before.insert(chosen.before.end(), off.added.begin(), off.added.end());
          chosen.stretch = std::move(stretch);
          chosen.after = on_added;
          chosen.after.insert(chosen.after.end(), kept_after.begin(), kept_after.end());
        }
      }
    }
  }
  // The route's own switches and corners are always a choice, so `best` is set.
  if (before.flight.empty()) chosen.before.clear();
  if (after.flight.empty()) chosen.after.clear();
  return chosen;
}

std::vector<GridPoint> flyableTransit(const grid::TaskMap& map, const std::vector<GridPoint>& path,
                                      const std::vector<GridPoint>& before,
                                      const std::vector<GridPoint>& after) {
  // flyableJoin with both switches held where the route has them.
  std::vector<GridPoint> flight_before = before;
  flight_before.push_back(path.front());
  std::vector<GridPoint> flight_after = {path.back()};
  flight_after.insert(flight_after.end(), after.begin(), after.end());
  return flyableJoin(map, path, {flight_before, std::nullopt}, {flight_after, std::nullopt},
                     [](GridPoint, grid::Cell) { return false; })
      .stretch;
}

FlownTurns flownTurns(const std::vector<GridPoint>& path) {
  // The corners: the points where the heading changes (repeated and straight-through points
  // dropped).
  std::vector<GridPoint> corners;
  for (GridPoint p : path) {
    if (!corners.empty() &&
        std::hypot(corners.back().row - p.row, corners.back().col - p.col) <= kOnLineCells) {
      continue;
    }
    if (corners.size() >= 2) {
      const GridPoint a = corners[corners.size() - 2], b = corners.back();
      const double u_row = b.row - a.row, u_col = b.col - a.col;
      const double v_row = p.row - b.row, v_col = p.col - b.col;
      const double cross = u_row * v_col - u_col * v_row;
      const double dot = u_row * v_row + u_col * v_col;
      // b's distance from the line a-p is |cross| / |p - a|.
      if (std::abs(cross) <= kOnLineCells * std::hypot(p.row - a.row, p.col - a.col) && dot > 0) {
        corners.back() = p;  // straight on
      } else {
        corners.push_back(p);
      }
      continue;
    }
    corners.push_back(p);
  }
  constexpr double kPi = 3.14159265358979323846;
  constexpr double kOneMove = 1.41421356237309515 + 1e-6;  // a diagonal move, in cells
  FlownTurns turns;
  bool open = false;  // the last turn may still be completed into a U-turn
  int open_side = 0;
  double open_deg = 0;
  for (std::size_t k = 1; k + 1 < corners.size(); ++k) {
    const GridPoint a = corners[k - 1], b = corners[k], c = corners[k + 1];
    const double u_row = b.row - a.row, u_col = b.col - a.col;
    const double v_row = c.row - b.row, v_col = c.col - b.col;
    const double cross = u_row * v_col - u_col * v_row;
    const double dot = u_row * v_row + u_col * v_col;
    const double deg = std::atan2(std::abs(cross), dot) * 180 / kPi;
    const double scale = std::hypot(u_row, u_col) * std::hypot(v_row, v_col);
    const int side = std::abs(cross) <= kSlack * scale ? 0 : (cross > 0 ? 1 : -1);
    // Only the turn at the previous corner, one move back, can be the first half.
    const bool one_move_on = std::hypot(u_row, u_col) <= kOneMove;
    turns.degrees += deg;
    if (open && one_move_on && side != 0 && side == open_side && open_deg + deg <= 180 + 1e-6) {
      open = false;
    } else {
      ++turns.manoeuvres;
      open = side != 0;
      open_side = side;
      open_deg = deg;
    }
  }
  return turns;
}

}  // namespace hcpp::geo

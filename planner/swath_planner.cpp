// The swath planner: field-scale priority coverage in straight passes (docs/algorithms.md,
// "swath"). Per level in priority order: boustrophedon fields, a tour over the fields' entry and
// exit corners, then each field flown pass by pass in serpentine order through the environment,
// which stays the judge of moves, energy and recharges. Sortie breaks are decided here, before a
// pass: a pass that would not leave enough to get home is flown on the next sortie.
#include "planner/swath_planner.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <optional>
#include <queue>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <tuple>

#include "grid/errors.h"
#include "planner/environment.h"
#include "planner/progress_note.h"
#include "planner/route_executor.h"
#include "planner/station_hops.h"

namespace hcpp::planner {

using grid::Cell;
using grid::Move;

namespace {

constexpr double kEps = 1e-9;
constexpr double kUncoveredTieBreak = 0.01;  // see TransitFinder::path

bool stopped(const std::function<bool()>& stop) {
  return stop && stop();
}

// Runs of set cells along each line: the passes a heading would fly.
struct Run {
  int begin, end;
};

// Cells of `level` under `mask`, viewed along a heading: line-major access.
class LineView {
 public:
  LineView(const grid::TaskMap& map, SwathHeading heading) : map_(map), heading_(heading) {}
  int lines() const { return heading_ == SwathHeading::Rows ? map_.rows() : map_.cols(); }
  int length() const { return heading_ == SwathHeading::Rows ? map_.cols() : map_.rows(); }
  int index(int line, int pos) const {
    return heading_ == SwathHeading::Rows ? line * map_.cols() + pos : pos * map_.cols() + line;
  }

 private:
  const grid::TaskMap& map_;
  SwathHeading heading_;
};

void runsOfLine(const LineView& view, int line, const std::vector<std::uint8_t>& in,
                std::vector<Run>& runs) {
  runs.clear();
  const int n = view.length();
  for (int pos = 0; pos < n;) {
    if (!in[view.index(line, pos)]) {
      ++pos;
      continue;
    }
    const int begin = pos;
    while (pos < n && in[view.index(line, pos)]) ++pos;
    runs.push_back({begin, pos - 1});
  }
}

// The boustrophedon cells of the set cells `in` along one heading. A run continues the field of
// the run on the line before when each overlaps only the other; a split (one run above, two
// below), a merge or a start begins a new field, so no field is concave across its passes.
void decomposeAlong(const grid::TaskMap& map, int level, SwathHeading heading,
                    const std::vector<std::uint8_t>& in, std::vector<SwathField>& fields,
                    const std::function<bool()>& stop) {
  const LineView view(map, heading);
  std::vector<Run> previous, current;
  std::vector<int> previous_field, current_field;
  std::vector<int> previous_overlaps, current_overlaps, current_partner;
  for (int line = 0; line < view.lines(); ++line) {
    if ((line & 63) == 0 && stopped(stop)) return;
    runsOfLine(view, line, in, current);
    current_field.assign(current.size(), -1);
    current_overlaps.assign(current.size(), 0);
    current_partner.assign(current.size(), -1);
    previous_overlaps.assign(previous.size(), 0);
    // Both lists are sorted and disjoint: a two-pointer sweep finds every overlapping pair.
    for (std::size_t i = 0, j = 0; i < current.size() && j < previous.size();) {
      if (current[i].begin <= previous[j].end && previous[j].begin <= current[i].end) {
        ++current_overlaps[i];
        ++previous_overlaps[j];
        current_partner[i] = static_cast<int>(j);
      }
      if (current[i].end < previous[j].end) {
        ++i;
      } else {
        ++j;
      }
    }
    for (std::size_t i = 0; i < current.size(); ++i) {
      const int j = current_partner[i];
      if (current_overlaps[i] == 1 && previous_overlaps[j] == 1) {
        current_field[i] = previous_field[j];
      } else {
        SwathField field;
        field.level = level;
        field.heading = heading;
        field.first_line = line;
        current_field[i] = static_cast<int>(fields.size());
        fields.push_back(std::move(field));
      }
      fields[current_field[i]].runs.emplace_back(current[i].begin, current[i].end);
    }
    std::swap(previous, current);
    std::swap(previous_field, current_field);
  }
}

}  // namespace

std::vector<SwathField> decomposeLevel(const grid::TaskMap& map, int level,
                                       const std::vector<std::uint8_t>& mask, HeadingChoice choice,
                                       const std::function<bool()>& stop) {
  const int n = map.cellCount();
  const std::vector<std::uint8_t>& codes = map.codes();
  std::vector<std::uint8_t> in_rows(n, 0), in_cols(n, 0);
  if (choice != HeadingChoice::Auto) {
    std::vector<std::uint8_t>& in = choice == HeadingChoice::Rows ? in_rows : in_cols;
    for (int i = 0; i < n; ++i) in[i] = codes[i] == level && mask[i];
  } else {
    // Per 8-connected region, the heading with fewer runs: fewer passes, so fewer turns.
    std::vector<int> region(n, -1);
    std::vector<int> row_runs, col_runs;
    std::vector<int> stack;
    for (int i = 0; i < n; ++i) {
      if ((i & 0xffff) == 0 && stopped(stop)) return {};
      if (codes[i] != level || !mask[i] || region[i] >= 0) continue;
      const int id = static_cast<int>(row_runs.size());
      row_runs.push_back(0);
      col_runs.push_back(0);
      region[i] = id;
      stack.push_back(i);
      while (!stack.empty()) {
        const Cell c = map.cellOf(stack.back());
        stack.pop_back();
        for (Move m : grid::kAllMoves) {
          const Cell nb = grid::step(c, m);
          if (!map.inBounds(nb)) continue;
          const int ni = map.index(nb);
          if (codes[ni] != level || !mask[ni] || region[ni] >= 0) continue;
          region[ni] = id;
          stack.push_back(ni);
        }
      }
    }
    const auto inLevel = [&](int row, int col) {
      if (row < 0 || col < 0 || row >= map.rows() || col >= map.cols()) return false;
      const int i = row * map.cols() + col;
      return codes[i] == level && mask[i] != 0;
    };
    for (int i = 0; i < n; ++i) {
      if (region[i] < 0) continue;
      const Cell c = map.cellOf(i);
      if (!inLevel(c.row, c.col - 1)) ++row_runs[region[i]];
      if (!inLevel(c.row - 1, c.col)) ++col_runs[region[i]];
    }
    for (int i = 0; i < n; ++i) {
      if (region[i] < 0) continue;
      (col_runs[region[i]] < row_runs[region[i]] ? in_cols : in_rows)[i] = 1;
    }
  }
  std::vector<SwathField> fields;
  decomposeAlong(map, level, SwathHeading::Rows, in_rows, fields, stop);
  decomposeAlong(map, level, SwathHeading::Columns, in_cols, fields, stop);
  return fields;
}

namespace {

// How a field is flown: from its first or last pass (reverse), the first pass forwards along
// its line or backwards; serpentine after that.
struct FieldVisit {
  int field = 0;
  int option = 0;  // bit 0: start at the last pass; bit 1: first pass flown backwards
};

struct FieldEnds {
  Cell entry, exit;
};

FieldEnds fieldEnds(const SwathField& f, int option) {
  const int p = f.passes();
  const bool reverse = option & 1;
  const bool backwards = option & 2;
  const int first = reverse ? p - 1 : 0;
  const int last = reverse ? 0 : p - 1;
  const bool last_backwards = backwards != ((p - 1) % 2 == 1);
  const auto& fr = f.runs[first];
  const auto& lr = f.runs[last];
  FieldEnds ends;
  ends.entry = f.cell(f.first_line + first, backwards ? fr.second : fr.first);
  ends.exit = f.cell(f.first_line + last, last_backwards ? lr.first : lr.second);
  return ends;
}

// The same field flown the other way round: its exit becomes the entry.
int reversedOption(const SwathField& f, int option) {
  const bool backwards = option & 2;
  const bool last_backwards = backwards != ((f.passes() - 1) % 2 == 1);
  return (option & 1 ? 0 : 1) | (last_backwards ? 0 : 2);
}

double octile(Cell a, Cell b) {
  const int dr = std::abs(a.row - b.row), dc = std::abs(a.col - b.col);
  return std::max(dr, dc) + (grid::kSqrt2 - 1.0) * std::min(dr, dc);
}

// For fields flown in a fixed order from `from`, the orientation of each (entry corner and first
// direction) that minimises the summed links: an exact 4-state dynamic programme. Returns
// whether it changed `options` for the better.
bool orientSequence(const std::vector<const SwathField*>& sequence, std::vector<int>& options,
                    Cell from) {
  const int n = static_cast<int>(sequence.size());
  if (n == 0) return false;
  std::vector<std::array<double, 4>> cost(n);
  std::vector<std::array<int, 4>> previous(n);
  for (int o = 0; o < 4; ++o) cost[0][o] = octile(from, fieldEnds(*sequence[0], o).entry);
  for (int i = 1; i < n; ++i) {
    std::array<Cell, 4> exits;
    for (int p = 0; p < 4; ++p) exits[p] = fieldEnds(*sequence[i - 1], p).exit;
    for (int o = 0; o < 4; ++o) {
      const Cell entry = fieldEnds(*sequence[i], o).entry;
      cost[i][o] = std::numeric_limits<double>::infinity();
      for (int p = 0; p < 4; ++p) {
        const double c = cost[i - 1][p] + octile(exits[p], entry);
        if (c < cost[i][o] - 1e-12) {
          cost[i][o] = c;
          previous[i][o] = p;
        }
      }
    }
  }
  double old_cost = octile(from, fieldEnds(*sequence[0], options[0]).entry);
  for (int i = 1; i < n; ++i) {
    old_cost += octile(fieldEnds(*sequence[i - 1], options[i - 1]).exit,
                       fieldEnds(*sequence[i], options[i]).entry);
  }
  int o = static_cast<int>(std::min_element(cost[n - 1].begin(), cost[n - 1].end()) -
                           cost[n - 1].begin());
  if (cost[n - 1][o] >= old_cost - 1e-7) return false;
  for (int i = n - 1; i >= 0; --i) {
    options[i] = o;
    if (i > 0) o = previous[i][o];
  }
  return true;
}

// How a level's tour of fields starts (swath.tour_order). Which flies the fewest repeats, and
// often the shortest flight, depends on the field and where its base is (docs/benchmarks.md,
// "Tour orders"), so small maps are flown all three ways.
enum class TourOrder : std::uint8_t {
  NearFirst,  // nearest neighbour from where the UAV is (the last level's exit)
  Reversed,   // nearest neighbour from the UAV's start, flown backwards: ends near the base
  FarFirst,   // rings of distance round where the UAV is, outermost first: the sorties work back
              // towards the base, so their ways out cross ground the level has not sprayed yet
};
constexpr TourOrder kTourOrders[] = {TourOrder::NearFirst, TourOrder::Reversed,
                                     TourOrder::FarFirst};

// The names of swath.tour_order and swath.heading.
const char* tourOrderName(TourOrder order) {
  switch (order) {
    case TourOrder::NearFirst:
      return "near_first";
    case TourOrder::Reversed:
      return "reversed";
    case TourOrder::FarFirst:
      return "far_first";
  }
  return "";
}
const char* headingName(HeadingChoice heading) {
  switch (heading) {
    case HeadingChoice::Rows:
      return "rows";
    case HeadingChoice::Columns:
      return "columns";
    case HeadingChoice::Auto:
      return "auto";
  }
  return "";
}

// Order and orientation of one level's fields: nearest neighbour over entry corners (a bucket
// grid keeps it near-linear), then windowed 2-opt and Or-opt on the open tour, then the best
// orientation of every field for that order (exact: a 4-state dynamic programme).
class FieldTour {
 public:
  // `from`: where the tour starts from (NearFirst, Reversed) or the centre of its rings (FarFirst).
  FieldTour(const grid::TaskMap& map, const std::vector<SwathField>& fields, Cell from,
            const std::function<bool()>& stop)
      : map_(map), fields_(fields), from_(from), stop_(stop) {}

  std::vector<FieldVisit> plan(int rounds, TourOrder order) {
    std::vector<FieldVisit> tour =
        order == TourOrder::FarFirst ? outermostRingFirst() : nearestNeighbour();
    for (int round = 0; round < rounds && !stopped(stop_); ++round) {
      bool better = twoOpt(tour);
      better = orOpt(tour) || better;
      better = orient(tour) || better;
      if (!better) break;
    }
    if (order == TourOrder::Reversed) {
      std::reverse(tour.begin(), tour.end());
      for (FieldVisit& v : tour) v.option = reversedOption(fields_[v.field], v.option);
    }
    return tour;
  }

 private:
  static constexpr int kBucket = 16;
  static constexpr int kWindow = 40;
  // Width of FarFirst's rings in cells: on the patches of docs/benchmarks.md 8 gave the fewest
  // repeats and the shortest flights of 4, 6, 8, 12 and 24 (about a sortie's spraying depth).
  static constexpr double kRingWidth = 8.0;

  // Fields by rings of distance from from_, outermost first, round each ring by angle (the
  // direction alternating from ring to ring, as a boustrophedon over rings). The tour is then
  // anchored at its first field's entry, so reaching it costs nothing and 2-opt keeps it far
  // out.
  std::vector<FieldVisit> outermostRingFirst() {
    std::vector<std::tuple<int, double, int>> keys;  // -ring, angle, field
    for (int f = 0; f < static_cast<int>(fields_.size()); ++f) {
      const Cell e = fieldEnds(fields_[f], 0).entry;
      const double dr = e.row - from_.row, dc = e.col - from_.col;
      const int ring = static_cast<int>(std::hypot(dr, dc) / kRingWidth);
      const double angle = std::atan2(dr, dc);
      keys.emplace_back(-ring, ring % 2 ? -angle : angle, f);
    }
    std::sort(keys.begin(), keys.end());
    std::vector<FieldVisit> tour;
    tour.reserve(keys.size());
    for (const auto& key : keys) tour.push_back({std::get<2>(key), 0});
    if (!tour.empty()) from_ = ends(tour.front()).entry;
    orient(tour);
    return tour;
  }

  FieldEnds ends(const FieldVisit& v) const { return fieldEnds(fields_[v.field], v.option); }
  Cell exitOf(const std::vector<FieldVisit>& tour, int i) const {
    return i < 0 ? from_ : ends(tour[i]).exit;
  }
  double link(const std::vector<FieldVisit>& tour, int i) const {  // exit of i-1 to entry of i
    return octile(exitOf(tour, i - 1), ends(tour[i]).entry);
  }

  std::vector<FieldVisit> nearestNeighbour() {
    const int n = static_cast<int>(fields_.size());
    const int brows = map_.rows() / kBucket + 1, bcols = map_.cols() / kBucket + 1;
    std::vector<std::vector<FieldVisit>> buckets(static_cast<std::size_t>(brows) * bcols);
    for (int f = 0; f < n; ++f) {
      for (int option = 0; option < 4; ++option) {
        const Cell e = fieldEnds(fields_[f], option).entry;
        buckets[(e.row / kBucket) * bcols + e.col / kBucket].push_back({f, option});
      }
    }
    std::vector<std::uint8_t> used(n, 0);
    std::vector<FieldVisit> tour;
    tour.reserve(n);
    Cell here = from_;
    for (int k = 0; k < n; ++k) {
      if ((k & 255) == 0 && stopped(stop_)) {
        // Stopped: the rest in index order, so every field is still in the tour.
        for (int f = 0; f < n; ++f) {
          if (!used[f]) tour.push_back({f, 0});
        }
        return tour;
      }
      const int br = here.row / kBucket, bc = here.col / kBucket;
      FieldVisit best{-1, 0};
      double best_d = std::numeric_limits<double>::infinity();
      const int max_ring = std::max(brows, bcols);
      for (int ring = 0; ring <= max_ring; ++ring) {
        // Every point in ring r is at least (r - 1) * kBucket away.
        if (best.field >= 0 && (ring - 1) * kBucket > best_d) break;
        for (int r = br - ring; r <= br + ring; ++r) {
          if (r < 0 || r >= brows) continue;
          const bool edge_row = r == br - ring || r == br + ring;
          for (int c = bc - ring; c <= bc + ring; c += edge_row ? 1 : 2 * std::max(ring, 1)) {
            if (c < 0 || c >= bcols) continue;
            std::vector<FieldVisit>& bucket = buckets[r * bcols + c];
            // Drop used fields as they are met so crowded buckets do not stay expensive.
            bucket.erase(std::remove_if(bucket.begin(), bucket.end(),
                                        [&](const FieldVisit& v) { return used[v.field] != 0; }),
                         bucket.end());
            for (const FieldVisit& v : bucket) {
              const double d = octile(here, ends(v).entry);
              if (d < best_d - kEps ||
                  (std::abs(d - best_d) <= kEps &&
                   (v.field < best.field || (v.field == best.field && v.option < best.option)))) {
                best_d = d;
                best = v;
              }
            }
          }
        }
      }
      used[best.field] = 1;
      tour.push_back(best);
      here = ends(best).exit;
    }
    return tour;
  }

  // Reverses tour[i..j] (flying each field the other way round) when that shortens the links.
  bool twoOpt(std::vector<FieldVisit>& tour) {
    const int n = static_cast<int>(tour.size());
    bool improved = false;
    for (int i = 0; i < n; ++i) {
      if ((i & 255) == 0 && stopped(stop_)) return improved;
      for (int j = i + 1; j < std::min(n, i + kWindow); ++j) {
        const Cell a = exitOf(tour, i - 1);
        const double before = octile(a, ends(tour[i]).entry) +
                              (j + 1 < n ? octile(ends(tour[j]).exit, ends(tour[j + 1]).entry) : 0);
        // Reversed, tour[j] flown backwards comes first: its old exit is the new entry.
        const double after = octile(a, ends(tour[j]).exit) +
                             (j + 1 < n ? octile(ends(tour[i]).entry, ends(tour[j + 1]).entry) : 0);
        if (after < before - 1e-7) {
          std::reverse(tour.begin() + i, tour.begin() + j + 1);
          for (int k = i; k <= j; ++k) {
            tour[k].option = reversedOption(fields_[tour[k].field], tour[k].option);
          }
          improved = true;
        }
      }
    }
    return improved;
  }

  // Moves one field to a better place within the window, in its best orientation there.
  bool orOpt(std::vector<FieldVisit>& tour) {
    const int n = static_cast<int>(tour.size());
    bool improved = false;
    for (int i = 0; i < n; ++i) {
      if ((i & 255) == 0 && stopped(stop_)) return improved;
      const Cell prev = exitOf(tour, i - 1);
      const bool has_next = i + 1 < n;
      const double removed = link(tour, i) + (has_next ? link(tour, i + 1) : 0.0) -
                             (has_next ? octile(prev, ends(tour[i + 1]).entry) : 0.0);
      double best_gain = 1e-7;
      int best_at = -1, best_option = 0;
      const int lo = std::max(0, i - kWindow), hi = std::min(n, i + kWindow);
      for (int at = lo; at <= hi; ++at) {  // insert before old index `at` (after at - 1)
        if (at == i || at == i + 1) continue;
        const Cell a = exitOf(tour, at - 1);
        const bool has_b = at < n;
        const Cell b = has_b ? ends(tour[at]).entry : Cell{};
        for (int option = 0; option < 4; ++option) {
          const FieldEnds e = fieldEnds(fields_[tour[i].field], option);
          const double added =
              octile(a, e.entry) + (has_b ? octile(e.exit, b) - octile(a, b) : 0.0);
          if (removed - added > best_gain) {
            best_gain = removed - added;
            best_at = at;
            best_option = option;
          }
        }
      }
      if (best_at >= 0) {
        FieldVisit moved{tour[i].field, best_option};
        tour.erase(tour.begin() + i);
        tour.insert(tour.begin() + (best_at > i ? best_at - 1 : best_at), moved);
        improved = true;
      }
    }
    return improved;
  }

  // For the fixed order, the orientation of every field that minimises the summed links.
  bool orient(std::vector<FieldVisit>& tour) {
    std::vector<const SwathField*> sequence;
    std::vector<int> options;
    for (const FieldVisit& v : tour) {
      sequence.push_back(&fields_[v.field]);
      options.push_back(v.option);
    }
    if (!orientSequence(sequence, options, from_)) return false;
    for (std::size_t i = 0; i < tour.size(); ++i) tour[i].option = options[i];
    return true;
  }

  const grid::TaskMap& map_;
  const std::vector<SwathField>& fields_;
  Cell from_;
  const std::function<bool()>& stop_;
};

// A* for transits with extra cost on ground that should not be crossed: sprayed cells (every
// crossing is a repeated visit) and unsprayed cells of the current level (crossing would spray
// them out of pass order). The search runs over (cell, heading) states so a change of heading
// costs exactly what the energy model's turn term costs in flight time, in cells of transit,
// plus swath.transit_turn_cost as a preference for straight lines (and the tie-break in the
// paper's units, which have no turn term); the turn from the UAV's heading onto the path and
// from the path onto the next pass count too. Costs are >= the move length, so the octile
// heuristic stays admissible. Written by hand: no library A* takes a per-state turn cost
// over a grid this size without copying it into its own graph first.
class TransitFinder {
 public:
  TransitFinder(const Environment& env, const SwathSettings& s)
      : env_(env),
        map_(env.map()),
        sprayed_(s.sprayed_detour),
        uncovered_(s.uncovered_detour),
        turn_cost_(s.transit_turn_cost),
        turn_cost_per_deg_(turnCellsPerDegree(env.energyModel())),
        diagonal_entry_cost_(!s.diagonal_spray && env.energyModel().physical() ? 1.0 : 0.0),
        g_(static_cast<std::size_t>(map_.cellCount()) * grid::kMoveCount, 0.0),
        parent_(static_cast<std::size_t>(map_.cellCount()) * grid::kMoveCount, -1),
        stamp_(static_cast<std::size_t>(map_.cellCount()) * grid::kMoveCount, 0),
        back_cost_(map_.cellCount(), 0.0),
        back_stamp_(map_.cellCount(), 0),
        back_closed_(map_.cellCount(), 0) {}

  enum class Kind { Detours, Shortest, NoSpray };
  // Detours: the settings' costs. Shortest: no detours (when the battery is short). NoSpray:
  // round unsprayed cells of the current level, which a transit would spray at the slower spray
  // speed (at the edge of the battery range that is what makes a pass unreachable).
  // `heading` is the UAV's last move (-1: none, e.g. after a take-off) and `onward` the move
  // it flies after arriving (-1: none).
  std::vector<Move> path(Cell from, Cell to, Kind kind = Kind::Detours, int heading = -1,
                         int onward = -1) {
    if (from == to) return {};
    const double sprayed = kind == Kind::Detours ? sprayed_ : 0.0;
    // On equal paths, keep off the current level's unsprayed cells (crossing them would spray
    // them out of pass order and split their pass): a tie-break of 0.01 cell on top.
    const double uncovered =
        kind == Kind::Detours ? uncovered_ + kUncoveredTieBreak : kind == Kind::NoSpray ? 2.0 : 0.0;
    if (++generation_ == 0) {
      std::fill(stamp_.begin(), stamp_.end(), 0);
      generation_ = 1;
    }
    const int level = env_.currentLevel();
    const int start = map_.index(from), goal = map_.index(to);
    // Cost factor of entering cell ni (the goal itself is never a detour).
    const auto factorOf = [&](int ni) {
      if (ni == goal) return 1.0;
      const Cell nb = map_.cellOf(ni);
      if (!map_.isTask(nb) || !env_.isReachable(nb)) return 1.0;
      if (env_.isCovered(nb)) return 1.0 + sprayed;
      return map_.level(nb) == level ? 1.0 + uncovered : 1.0;
    };
    searchBackwards(start, goal, factorOf);
    const auto turnCost = [&](int from_heading, int to_heading) {
      if (from_heading < 0 || to_heading < 0 || from_heading == to_heading) return 0.0;
      return turn_cost_ + turn_cost_per_deg_ * turnDegrees(from_heading, Move(to_heading));
    };
    // Lower bound of the rest from a cell entered with heading h: its turn-free cost to the goal
    // (exact where the backward search settled it, else the octile distance), plus the cheapest
    // turn unless the goal lies straight ahead (then some heading change is needed).
    const double min_turn = turn_cost_ + 45.0 * turn_cost_per_deg_;
    const auto estimate = [&](Cell c, int h) {
      const int ci = map_.index(c);
      // A cell the backward search did not settle has cost-to-goal + octile(cell, start) at
      // least the start's cost (A* settles in order of that sum).
      const double d = back_closed_[ci] == back_generation_
                           ? back_cost_[ci]
                           : std::max(octile(c, to), back_bound_ - octile(c, from));
      if (h < 0 || min_turn <= 0) return d;
      const int dr = to.row - c.row, dc = to.col - c.col;
      const int k = std::max(std::abs(dr), std::abs(dc));
      const bool ahead = k > 0 && dr == k * grid::rowDelta(Move(h)) &&
                         dc == k * grid::colDelta(Move(h));
      return ahead || k == 0 ? d : d + min_turn;
    };
    // States are cell * 8 + the heading the cell was entered with; the start is its own state
    // (index -1 in `open`), entered with `heading`. Among equal estimates the state farther from
    // the start goes first: many near-equal paths tie, and this follows one of them to the goal
    // instead of widening all of them.
    struct Item {
      double f, g;
      long state;
      bool operator>(const Item& o) const { return f != o.f ? f > o.f : g < o.g; }
    };
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
    open.push({estimate(from, heading), 0.0, -1});
    long found = -1;
    while (!open.empty()) {
      const Item top = open.top();
      const double f = top.f;
      const long state = top.state;
      open.pop();
      const int i = state < 0 ? start : static_cast<int>(state / grid::kMoveCount);
      const int in_heading = state < 0 ? heading : static_cast<int>(state % grid::kMoveCount);
      if (i == goal) {
        found = state;
        break;
      }
      const Cell c = map_.cellOf(i);
      const double g = state < 0 ? 0.0 : g_[state];
      if (state >= 0 && f > g + estimate(c, in_heading) + 1e-9) continue;  // stale
      for (Move m : grid::kAllMoves) {
        // Past the start no leg turns by more than 90 degrees at once: the turn term is linear
        // in the angle, so a sharper turn costs what two 90-degree ones do, and dropping it
        // keeps the search small.
        if (state >= 0 && turnDegrees(in_heading, m) > 90.0) continue;
        const Cell nb = grid::step(c, m);
        if (!map_.isFlyable(nb)) continue;
        const int ni = map_.index(nb);
        if (ni == start) continue;
        const int mi = grid::moveIndex(m);
        double ng = g + grid::moveLength(m) * factorOf(ni) + turnCost(in_heading, mi);
        if (ni == goal) {  // so the first goal state popped is best
          ng += turnCost(mi, onward);
          // A pass opened by a diagonal sprays its first cell from the corner, over the
          // neighbours' corners (swath.diagonal_spray): worth up to a cell's detour to avoid.
          if (onward >= 0 && grid::isDiagonal(m)) ng += diagonal_entry_cost_;
        }
        const long ns = static_cast<long>(ni) * grid::kMoveCount + mi;
        if (stamp_[ns] != generation_ || ng < g_[ns] - 1e-12) {
          stamp_[ns] = generation_;
          g_[ns] = ng;
          parent_[ns] = static_cast<std::int8_t>(state < 0 ? -1 : state % grid::kMoveCount);
          open.push({ng + (ni == goal ? 0.0 : estimate(nb, mi)), ng, ns});
        }
      }
    }
    if (found < 0) {
      throw PlanningError("swath: no flyable path to row " + std::to_string(to.row) + ", col " +
                          std::to_string(to.col));
    }
    std::vector<Move> moves;
    for (long state = found; state >= 0;) {
      const Move m = static_cast<Move>(state % grid::kMoveCount);
      moves.push_back(m);
      const Cell c = map_.cellOf(static_cast<int>(state / grid::kMoveCount));
      const int previous = map_.index({c.row - grid::rowDelta(m), c.col - grid::colDelta(m)});
      if (previous == start) break;
      state = static_cast<long>(previous) * grid::kMoveCount + parent_[state];
    }
    std::reverse(moves.begin(), moves.end());
    return moves;
  }

 private:
  // Turn-free A* from the goal towards the start over the same costs; the cells it settles get
  // their exact cost to the goal (back_cost_), which makes the turn-exact search above narrow:
  // it then expands little beyond the corridor of near-best paths.
  template <typename Factor>
  void searchBackwards(int start, int goal, const Factor& factorOf) {
    if (++back_generation_ == 0) {
      std::fill(back_stamp_.begin(), back_stamp_.end(), 0);
      std::fill(back_closed_.begin(), back_closed_.end(), 0);
      back_generation_ = 1;
    }
    const Cell from = map_.cellOf(start);
    back_bound_ = 0.0;  // stays 0 if the start cannot reach the goal
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
    back_stamp_[goal] = back_generation_;
    back_cost_[goal] = 0.0;
    open.push({octile(map_.cellOf(goal), from), goal});
    while (!open.empty()) {
      const auto [f, v] = open.top();
      open.pop();
      if (back_closed_[v] == back_generation_) continue;
      const Cell vc = map_.cellOf(v);
      back_closed_[v] = back_generation_;
      if (v == start) {  // the start is never entered, so it is never expanded
        back_bound_ = back_cost_[v];
        break;
      }
      const double entering = factorOf(v);  // a forward move into v pays v's factor
      for (Move m : grid::kAllMoves) {
        const Cell u = grid::step(vc, m);
        if (!map_.isFlyable(u)) continue;
        const int ui = map_.index(u);
        if (back_closed_[ui] == back_generation_) continue;
        const double cost = back_cost_[v] + grid::moveLength(m) * entering;
        if (back_stamp_[ui] != back_generation_ || cost < back_cost_[ui] - 1e-12) {
          back_stamp_[ui] = back_generation_;
          back_cost_[ui] = cost;
          open.push({cost + octile(u, from), ui});
        }
      }
    }
  }

  // The energy model's extra flight time per degree of turn, in cells flown at transit speed
  // (0 in the paper's units, which have no turn term).
  static double turnCellsPerDegree(const EnergyModel& model) {
    const double straight = model.moveSeconds(Move::E, false, 0.0);
    if (straight <= 0) return 0.0;
    return (model.moveSeconds(Move::E, false, 90.0) - straight) / straight / 90.0;
  }

  const Environment& env_;
  const grid::TaskMap& map_;
  double sprayed_, uncovered_, turn_cost_, turn_cost_per_deg_;
  double diagonal_entry_cost_;  // cells added to a path that opens a pass by a diagonal
  std::vector<double> g_;
  std::vector<std::int8_t> parent_;  // heading the previous cell was entered with; -1: start
  std::vector<unsigned> stamp_;
  unsigned generation_ = 0;
  std::vector<double> back_cost_;  // turn-free cost to the goal (searchBackwards)
  std::vector<unsigned> back_stamp_, back_closed_;
  unsigned back_generation_ = 0;
  double back_bound_ = 0;  // the start's cost to the goal: f of the last cell settled
};

class SwathPlanner : public Planner {
 public:
  PlanResult plan(const PlanningProblem& problem, const StopCondition& stop) override {
    const auto started = std::chrono::steady_clock::now();
    const SwathSettings& s = problem.settings.swath;
    std::vector<HeadingChoice> choices;
    if (s.heading == "rows") {
      choices = {HeadingChoice::Rows};
    } else if (s.heading == "columns") {
      choices = {HeadingChoice::Columns};
    } else if (problem.map->taskCellCount() <= s.variant_limit) {
      // Small maps: the per-region choice is a heuristic (it counts passes, not the transits
      // and sortie breaks between fields), so fly all-rows and all-columns too, keep the best.
      choices = {HeadingChoice::Auto, HeadingChoice::Rows, HeadingChoice::Columns};
    } else {
      choices = {HeadingChoice::Auto};
    }
    // Small maps are also flown with transits that go further round sprayed crop: the default
    // detour cost is chosen for flight time on large fields, where detours add up (6-7 % more
    // flight time at 1.0 on the real fields of docs/benchmarks.md), but on a small field they
    // often cost a few seconds and spare most overflights.
    std::vector<double> detours = {s.sprayed_detour};
    const bool small = problem.map->taskCellCount() <= s.variant_limit;
    // A detour a little above the default moves where the transits cross sprayed crop; which
    // of the two crosses less is chance (the patches of "Tour orders" in docs/benchmarks.md:
    // 0.25 fewer on four of five at 0.3-0.9 % more flight time, more on the fifth), so both fly.
    for (const double extra : {s.mid_detour, s.low_repeat_detour}) {
      if (small && extra > s.sprayed_detour &&
          std::find(detours.begin(), detours.end(), extra) == detours.end()) {
        detours.push_back(extra);
      }
    }
    // On the real fields of docs/benchmarks.md ("Tour orders") reversed or far_first flew the
    // kept route, on the paper's scenario maps near_first; above variant_limit reversed alone.
    std::vector<TourOrder> orders;
    for (TourOrder order : kTourOrders) {
      if (s.tour_order == tourOrderName(order) ||
          (s.tour_order == "auto" && (small || order == TourOrder::Reversed))) {
        orders.push_back(order);
      }
    }
    if (orders.empty()) {
      throw std::invalid_argument("swath.tour_order '" + s.tour_order +
                                  "': use auto, near_first, reversed or far_first");
    }
    struct Variant {
      TourOrder order;
      double detour;
      std::size_t heading;
    };
    std::vector<Variant> variants;
    for (TourOrder order : orders) {
      for (double detour : detours) {
        for (std::size_t c = 0; c < choices.size(); ++c) variants.push_back({order, detour, c});
      }
    }
    // The variants are independent plans of the same map, flown on every core: up to 27 of
    // them on a small map would otherwise take 27 times one plan. Each has its own
    // environment; only the progress sink is shared.
    std::mutex progress_mutex;
    std::chrono::steady_clock::time_point last_note{};
    PlanningProblem shared = problem;
    if (problem.progress) {
      // Each variant throttles its own notes; together they still get one a second.
      shared.progress = [&](const std::string& line) {
        const std::lock_guard<std::mutex> lock(progress_mutex);
        const auto now = std::chrono::steady_clock::now();
        if (last_note != std::chrono::steady_clock::time_point{} &&
            now - last_note < std::chrono::seconds(1)) {
          return;
        }
        last_note = now;
        problem.progress(line);
      };
    }
    std::vector<std::optional<PlanResult>> flown(variants.size());
    std::vector<std::exception_ptr> failures(variants.size());
    std::atomic<std::size_t> next{0};
    const auto worker = [&] {
      for (std::size_t i = next++; i < variants.size(); i = next++) {
        if (i > 0 && stop.shouldStop()) continue;  // the first is always flown
        try {
          PlanningProblem variant = shared;
          variant.settings.swath.sprayed_detour = variants[i].detour;
          if (shared.progress && variants.size() > 1) {
            // Variants fly at once, each with its own pass count: say whose note it is.
            variant.progress = [&shared, i, count = variants.size()](const std::string& line) {
              const std::string tag =
                  "swath, variant " + std::to_string(i + 1) + " of " + std::to_string(count) + ": ";
              shared.progress(line.rfind("swath: ", 0) == 0 ? tag + line.substr(7) : tag + line);
            };
          }
          flown[i] = planWith(variant, stop, choices[variants[i].heading], variants[i].order);
        } catch (...) {
          failures[i] = std::current_exception();
        }
      }
    };
    // Each plan holds about 150 bytes per map cell (transit search, environment): a sparse map
    // of few task cells on a large raster is planned one variant at a time.
    constexpr int kParallelCellLimit = 2'000'000;
    const std::size_t workers =
        problem.map->cellCount() > kParallelCellLimit
            ? 1
            : std::min<std::size_t>(variants.size(),
                                    std::max(1u, std::thread::hardware_concurrency()));
    std::vector<std::thread> threads;
    for (std::size_t w = 1; w < workers; ++w) {
      try {
        threads.emplace_back(worker);
      } catch (const std::system_error&) {
        break;  // no more threads to be had: the ones started and this one fly the rest
      }
    }
    worker();
    for (std::thread& t : threads) t.join();
    for (const std::exception_ptr& failure : failures) {
      if (failure) std::rethrow_exception(failure);
    }
    std::vector<PlanResult> results;
    std::vector<std::size_t> heading_of, variant_of;
    for (std::size_t i = 0; i < variants.size(); ++i) {
      if (!flown[i]) continue;
      results.push_back(std::move(*flown[i]));
      heading_of.push_back(variants[i].heading);
      variant_of.push_back(i);
    }
    const std::size_t kept = keptVariant(results, heading_of, problem.settings);
    PlanResult best = std::move(results[kept]);
    // The kept variant alone: its heading, detour and order, and no variants (variant_limit 0
    // leaves one heading choice, one detour and the one order named).
    const Variant& v = variants[variant_of[kept]];
    PlannerSettings alone = problem.settings;
    alone.swath.heading = headingName(choices[v.heading]);
    alone.swath.sprayed_detour = v.detour;
    alone.swath.tour_order = tourOrderName(v.order);
    alone.swath.variant_limit = 0;
    best.kept_variant = alone;
    best.route.planning_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return best;
  }

 private:
  // Which of the routes flown for one map is kept; heading_of[i] is the heading choice results[i]
  // was flown with (each heading is flown with every detour and tour order). Per heading, the
  // best route (complete first, then the shorter flight, fewer moves in the paper's units)
  // gives way to the one of the same status with the fewest repeats among those of at most
  // swath.repeat_tolerance more flight time (moves); then the best heading is kept by the same
  // rank. Repeats are only weighed within a heading: across headings they are bought with turns
  // (the 358-cell parcel of docs/benchmarks.md: 11 instead of 46 repeats, but 44 turns instead
  // of 34).
  static std::size_t keptVariant(const std::vector<PlanResult>& results,
                                 const std::vector<std::size_t>& heading_of,
                                 const PlannerSettings& settings) {
    const bool si = settings.energy.units == "si";
    const auto cost = [si](const PlanResult& r) {
      return si ? r.route.metrics.flight_time_s : static_cast<double>(r.route.metrics.path_length);
    };
    // Cells covered rank before flight time: of routes stopped part-way (a time limit stops
    // the variants in flight at once) the one that got furthest is kept.
    const auto rank = [&](const PlanResult& r) {
      return std::make_tuple(static_cast<int>(r.status), -r.route.metrics.covered, cost(r),
                             r.route.metrics.path_length);
    };
    const std::size_t headings = *std::max_element(heading_of.begin(), heading_of.end()) + 1;
    std::size_t kept = results.size();
    for (std::size_t h = 0; h < headings; ++h) {
      std::size_t fastest = results.size();
      for (std::size_t i = 0; i < results.size(); ++i) {
        if (heading_of[i] == h &&
            (fastest == results.size() || rank(results[i]) < rank(results[fastest]))) {
          fastest = i;
        }
      }
      if (fastest == results.size()) continue;
      std::size_t candidate = fastest;
      const double allowed = cost(results[fastest]) * (1.0 + settings.swath.repeat_tolerance);
      for (std::size_t i = 0; i < results.size(); ++i) {
        const PlanResult& r = results[i];
        if (heading_of[i] != h || r.status != results[fastest].status || cost(r) > allowed)
          continue;
        const int repeats = r.route.metrics.repeats;
        const int best_repeats = results[candidate].route.metrics.repeats;
        if (repeats < best_repeats ||
            (repeats == best_repeats && rank(r) < rank(results[candidate]))) {
          candidate = i;
        }
      }
      if (kept == results.size() || rank(results[candidate]) < rank(results[kept]))
        kept = candidate;
    }
    return kept;
  }

  PlanResult planWith(const PlanningProblem& problem, const StopCondition& stop,
                      HeadingChoice choice, TourOrder tour_order) {
    const auto started = std::chrono::steady_clock::now();
    const std::function<bool()> should_stop = [&] { return stop.shouldStop(); };
    Environment env(*problem.map, problem.settings, problem.seed);
    const SwathSettings& s = problem.settings.swath;
    ProgressNote progress(problem.progress);
    Flight flight(env, s, stop, progress);
    std::vector<std::uint8_t> mask(problem.map->cellCount());
    for (int i = 0; i < problem.map->cellCount(); ++i) {
      mask[i] = env.isReachable(problem.map->cellOf(i));
    }

    // Plan every level up front: level k's tour starts where level k-1's ends.
    Cell from = env.position();
    for (int level = 1; level <= problem.map->levels() && !stop.shouldStop(); ++level) {
      std::vector<SwathField> fields =
          decomposeLevel(*problem.map, level, mask, choice, should_stop);
      if (fields.empty()) continue;
      progress.note([&] {
        return "swath: level " + std::to_string(level) + ": " + std::to_string(fields.size()) +
               " fields, ordering them";
      });
      // Reversed plans from the start (so that, flown backwards, it ends near the base); far
      // first rings round where the UAV is, the start for the first level; a level's tour
      // tends to end in its innermost ring, so near there for the next.
      FieldTour tour(*problem.map, fields,
                     tour_order == TourOrder::Reversed ? problem.map->start() : from, should_stop);
      const std::vector<FieldVisit> order = tour.plan(s.improvement_rounds, tour_order);
      if (!order.empty()) from = fieldEnds(fields[order.back().field], order.back().option).exit;
      flight.addLevel(std::move(fields), order);
    }
    flight.fly();

    PlanResult result =
        planResultOf(env, "swath", problem, started, stop.shouldStop() || flight.stopped());
    if (result.status == PlanStatus::Incomplete && flight.unreachablePasses()) {
      result.route.status_message +=
          " (some passes are beyond what one sortie can fly to, spray and return from, starting "
          "from any station the UAV can hop to on one battery: add a station nearer, or raise "
          "the battery)";
    }
    result.message = result.route.status_message;
    return result;
  }

  // Flies the planned passes through the environment.
  class Flight {
   public:
    Flight(Environment& env, const SwathSettings& s, const StopCondition& stop,
           ProgressNote& progress)
        : env_(env),
          model_(env.energyModel()),
          stop_(stop),
          progress_(progress),
          transit_(env, s),
          sprayer_off_(s.sprayer_off_transits && model_.physical()),
          diagonals_off_(!s.diagonal_spray && model_.physical()),
          split_cells_(s.split_share * model_.tankCapacity() /
                       std::max(model_.dosePerCell(), 1e-12)) {}

    void addLevel(std::vector<SwathField> fields, const std::vector<FieldVisit>& order) {
      levels_.push_back({std::move(fields), order});
    }
    bool stopped() const { return stopped_; }
    // Some pass could not be flown even by a fresh sortie (beyond the practical range).
    bool unreachablePasses() const { return unreachable_passes_; }

    void fly() {
      buildPasses();
      splitLongPasses();
      const std::vector<std::uint8_t> home_after = scheduleSorties();
      for (std::size_t k = 0; k < passes_.size(); ++k) {
        if ((k & 63) == 0) {
          progress_.note([&] {
            return "swath: flying pass " + std::to_string(k + 1) + " of " +
                   std::to_string(passes_.size()) + ", " + std::to_string(env_.steps()) + " moves";
          });
        }
        const PlannedPass& pass = passes_[k];
        if (!finishHigherLevels(pass.level)) return;
        if (env_.currentLevel() != pass.level) continue;  // level already done
        if (!flyPass(pass.cells)) return;
        if (home_after[k] && !halted()) {
          if (k + 1 >= passes_.size() || !fillSortie(passes_[k + 1].cells)) goHome();
        }
      }
      finishHigherLevels(grid::kMaxLevels + 1);
    }

   private:
    struct PlannedPass {
      int level = 0;
      std::vector<Cell> cells;  // in flying order, one straight line
    };

    // The passes of every level in flying order: fields in tour order, each serpentine.
    void buildPasses() {
      // The levels' tours were each oriented on their own; across a level change the last
      // field's exit matters too, so orient the whole sequence once more.
      std::vector<const SwathField*> sequence;
      std::vector<int> options;
      for (const PlannedLevel& planned : levels_) {
        for (const FieldVisit& visit : planned.order) {
          sequence.push_back(&planned.fields[visit.field]);
          options.push_back(visit.option);
        }
      }
      orientSequence(sequence, options, env_.position());
      std::size_t next = 0;
      for (PlannedLevel& planned : levels_) {
        for (FieldVisit& visit : planned.order) visit.option = options[next++];
      }
      for (const PlannedLevel& planned : levels_) {
        for (const FieldVisit& visit : planned.order) {
          const SwathField& f = planned.fields[visit.field];
          const int p = f.passes();
          const bool reverse = visit.option & 1;
          bool backwards = visit.option & 2;
          for (int k = 0; k < p; ++k, backwards = !backwards) {
            const int i = reverse ? p - 1 - k : k;
            const auto [b, e] = f.runs[i];
            PlannedPass pass;
            pass.level = f.level;
            pass.cells.reserve(e - b + 1);
            for (int pos = 0; pos <= e - b; ++pos) {
              pass.cells.push_back(f.cell(f.first_line + i, backwards ? e - pos : b + pos));
            }
            passes_.push_back(std::move(pass));
          }
        }
      }
      levels_.clear();  // the passes hold it all now
    }

    // Energy estimates for the sortie schedule. Transit legs are costed as straight and
    // diagonal moves at the worst heading for the wind, with a reversal's worth of turns;
    // the way home is the environment's own bound.
    struct Linear {  // energy = a + b * payload
      double a = 0, b = 0;
      double at(double payload) const { return a + b * payload; }
    };
    Linear moveCost(bool diagonal, bool spraying, double turn) const {
      Linear worst;
      for (Move m : grid::kAllMoves) {
        if (grid::isDiagonal(m) != diagonal) continue;
        const double a = model_.moveEnergy(m, 0.0, spraying, turn);
        const double b = model_.moveEnergy(m, 1.0, spraying, turn) - a;
        worst.a = std::max(worst.a, a);
        worst.b = std::max(worst.b, b);
      }
      return worst;
    }
    // A leg of `steps` moves, `diagonals` of them diagonal, whose last move sprays.
    double legEnergy(int steps, int diagonals, double payload, bool turns) const {
      if (steps == 0) return 0.0;
      const Linear straight = moveCost(false, false, 0), diagonal = moveCost(true, false, 0);
      const Linear last = moveCost(diagonals > 0, true, 0);
      double e = (steps - diagonals) * straight.at(payload) + diagonals * diagonal.at(payload);
      e += last.at(payload) - (diagonals > 0 ? diagonal : straight).at(payload);
      if (turns) e += moveCost(false, false, 180).at(payload) - straight.at(payload);
      return e;
    }
    static int chebyshev(Cell a, Cell b) {
      return std::max(std::abs(a.row - b.row), std::abs(a.col - b.col));
    }
    static int diagonalSteps(Cell a, Cell b) {
      return std::min(std::abs(a.row - b.row), std::abs(a.col - b.col));
    }
    // The moves inside a pass after its first cell, sprayed from `payload` down.
    double passEnergy(const PlannedPass& pass, double payload) const {
      const int n = static_cast<int>(pass.cells.size());
      if (n < 2) return 0.0;
      const Linear move = moveCost(false, true, 0);
      const double dose = model_.dosePerCell();
      // Sum over k = 1..n-1 of a + b * (payload - dose * k).
      return (n - 1) * (move.a + move.b * payload) - move.b * dose * (n - 1) * n / 2.0;
    }
    int homeSteps(Cell c) const { return static_cast<int>(env_.returnPath(c).size()); }

    // A pass longer than a fresh sortie can spray is cut where the sortie would end, so the
    // schedule sees pieces that each fit.
    void splitLongPasses() {
      const grid::TaskMap& map = env_.map();
      if (map.stations().empty()) return;
      const double usable = model_.usableBattery();
      const double dose = model_.dosePerCell();
      const double full = model_.tankCapacity();
      std::vector<PlannedPass> split;
      split.reserve(passes_.size());
      for (std::size_t k = 0; k < passes_.size(); ++k) {
        if ((k & 1023) == 0 && halted()) return;
        PlannedPass& pass = passes_[k];
        std::size_t begin = 0;
        while (begin < pass.cells.size()) {
          const Cell first = pass.cells[begin];
          double used = env_.returnEnergyBound(first, full);  // out: the way home reversed
          double payload = full - dose;
          std::size_t end = begin + 1;  // the first cell always goes in
          const Linear move = moveCost(false, true, 0);
          while (end < pass.cells.size()) {
            const double next = used + move.at(payload);
            const int cells = static_cast<int>(end - begin) + 1;
            if (model_.passLitres(cells) > full + kEps ||
                next + env_.returnEnergyBound(pass.cells[end], payload - dose) > usable) {
              break;
            }
            used = next;
            payload -= dose;
            ++end;
          }
          PlannedPass piece;
          piece.level = pass.level;
          piece.cells.assign(pass.cells.begin() + begin, pass.cells.begin() + end);
          split.push_back(std::move(piece));
          begin = end;
        }
        pass.cells.clear();
        pass.cells.shrink_to_fit();
      }
      passes_ = std::move(split);
    }

    // Where the sorties end: after which passes to fly home, chosen by a shortest-path
    // programme over pass ends (fewest moves in all), every sortie fitting one battery (the way
    // home included, checked at each pass's start and end) and one tank. Only pass ends are
    // considered, so a sortie never ends in the middle of a pass. The flight checks again
    // before each pass and goes home early if the estimate was short.
    std::vector<std::uint8_t> scheduleSorties() {
      const int m = static_cast<int>(passes_.size());
      std::vector<std::uint8_t> home_after(m, 0);
      const grid::TaskMap& map = env_.map();
      if (m == 0 || map.stations().empty()) return home_after;
      const double usable = model_.usableBattery();
      const double full = model_.tankCapacity();
      const bool ends_home = model_.physical();
      std::vector<int> out_steps(m), end_home_steps(m);
      for (int k = 0; k < m; ++k) {
        if ((k & 1023) == 0 && halted()) return home_after;
        out_steps[k] = homeSteps(passes_[k].cells.front());
        end_home_steps[k] = homeSteps(passes_[k].cells.back());
      }
      constexpr long kNone = std::numeric_limits<long>::max();
      std::vector<long> best(m + 1, kNone);
      std::vector<int> choice(m + 1, -1);
      best[0] = 0;
      long best_total = kNone;
      int best_last = -1;
      for (int i = 0; i < m; ++i) {
        if ((i & 255) == 0 && halted()) return home_after;
        if (best[i] == kNone) continue;
        // Sortie starting with pass i: from the start (i = 0) or out from the station.
        double used, payload;
        long steps;
        if (i == 0) {
          const Cell from = env_.position();
          const Cell to = passes_[0].cells.front();
          used = model_.batteryCapacity() - env_.battery();
          payload = env_.payload();
          used += legEnergy(chebyshev(from, to), diagonalSteps(from, to), payload, true);
          steps = chebyshev(from, to);
        } else {
          used = env_.returnEnergyBound(passes_[i].cells.front(), full);
          payload = full;
          steps = out_steps[i];
        }
        for (int j = i; j < m; ++j) {
          const PlannedPass& pass = passes_[j];
          if (j > i) {
            const Cell from = passes_[j - 1].cells.back(), to = pass.cells.front();
            used += legEnergy(chebyshev(from, to), diagonalSteps(from, to), payload, true);
            steps += chebyshev(from, to);
          }
          const int n = static_cast<int>(pass.cells.size());
          // Each pass as if entered and left by diagonals (passLitres): safe, and the flight
          // tops a sortie up where the estimate was short (fillSortie).
          const double litres = model_.passLitres(n);
          if (payload - litres < -kEps) break;
          // A sortie's first pass always goes in (pieces of split passes fit on their own).
          if (j > i && used + env_.returnEnergyBound(pass.cells.front(), payload) > usable) break;
          used += passEnergy(pass, payload);
          payload -= litres;
          steps += n - 1;
          if (used + env_.returnEnergyBound(pass.cells.back(), payload) > usable && j > i) break;
          const long with_trip = best[i] + steps + end_home_steps[j];
          if (with_trip < best[j + 1]) {
            best[j + 1] = with_trip;
            choice[j + 1] = i;
          }
          if (j == m - 1) {
            const long total = best[i] + steps + (ends_home ? end_home_steps[j] : 0);
            if (total < best_total) {
              best_total = total;
              best_last = i;
            }
          }
        }
      }
      if (best_last < 0) return home_after;  // nothing fits: the flight checks decide
      for (int i = best_last; i > 0; i = choice[i]) home_after[i - 1] = 1;
      return home_after;
    }

   private:
    struct PlannedLevel {
      std::vector<SwathField> fields;
      std::vector<FieldVisit> order;
    };

    bool halted() {
      if (env_.done()) return true;
      if (stop_.shouldStop()) stopped_ = true;
      return stopped_;
    }

    // Whatever a higher level still has (cells crossed with an empty tank, a trip forced by
    // noise) is finished first, cell by cell in row-major order, so the priority rule holds.
    bool finishHigherLevels(int level) {
      while (!halted() && env_.currentLevel() > 0 && env_.currentLevel() < level) {
        const int current = env_.currentLevel();
        const grid::TaskMap& map = env_.map();
        const int before = env_.remaining(current);
        for (int i = 0; i < map.cellCount() && !halted() && env_.currentLevel() == current; ++i) {
          const Cell c = map.cellOf(i);
          if (map.level(c) != current || !env_.isReachable(c) || env_.isCovered(c)) continue;
          if (!flyPass({c})) return false;
        }
        // Nothing more of this level can be flown (passes out of practical range): the lower
        // levels must wait, so the route ends here, incomplete.
        if (env_.currentLevel() == current && env_.remaining(current) == before) return false;
      }
      return !halted();
    }

    int heading() const {
      const auto& t = env_.trajectory();
      if (t.empty() || t.back().event == grid::StepEvent::Recharge) return -1;
      return grid::moveIndex(t.back().move);
    }

    bool fresh() const {
      return env_.map().isStation(env_.position()) &&
             env_.battery() >= model_.batteryCapacity() - kEps &&
             env_.payload() >= model_.tankCapacity() - kEps;
    }

    // How many of `cells` (a straight pass after the transit `path`) can be flown from here and
    // still leave the way home with the reserve, as the environment will check it; 0 when the
    // transit itself does not fit.
    int cellsThatFit(const std::vector<Move>& path, const std::vector<Cell>& cells) const {
      const grid::TaskMap& map = env_.map();
      const bool guarded = !map.stations().empty();
      double battery = env_.battery(), payload = env_.payload();
      int heading = this->heading();
      const int level = env_.currentLevel();
      const double reserve = model_.reserve() * model_.batteryCapacity();
      const double sigma = env_.settings().energy.noise_sigma;
      int moves = 0;
      Cell at = env_.position();
      bool last_sprayed = env_.lastMoveSprayed();
      auto fly = [&](Move m, bool pass_cell, bool may_spray) {
        const Cell next = grid::step(at, m);
        const bool target = may_spray && map.level(next) == level && env_.isReachable(next) &&
                            !env_.isCovered(next) && sprayed_stamp_[map.index(next)] != generation_;
        if (pass_cell && target && payload + kEps < model_.litresToSpray(m, last_sprayed))
          return false;
        const bool spray = target && payload + kEps >= model_.litresToSpray(m, last_sprayed);
        const double after =
            battery - model_.moveEnergy(m, payload, spray, turnDegrees(heading, m));
        ++moves;
        const double margin = sigma > 0 ? 3.0 * sigma * std::sqrt(double(moves)) : 0.0;
        if (guarded && !map.isStation(next) &&
            after - env_.returnEnergyBound(next, payload, grid::moveIndex(m)) < reserve + margin) {
          return false;
        }
        battery = after;
        heading = grid::moveIndex(m);
        payload = std::max(0.0, payload - model_.sprayLitres(m, last_sprayed, spray));
        last_sprayed = spray;
        if (spray) sprayed_stamp_[map.index(next)] = generation_;
        if (map.isStation(next)) {
          battery = model_.batteryCapacity();
          payload = model_.tankCapacity();
          heading = -1;
          last_sprayed = false;
        }
        at = next;
        return true;
      };
      if (sprayed_stamp_.empty()) sprayed_stamp_.assign(map.cellCount(), 0);
      if (++generation_ == 0) {
        std::fill(sprayed_stamp_.begin(), sprayed_stamp_.end(), 0);
        generation_ = 1;
      }
      // The transit ends on the pass's first cell (and sprays it).
      for (std::size_t k = 0; k < path.size(); ++k) {
        if (!fly(path[k], false, k + 1 == path.size() || !holdsSprayerOff(path[k]))) return 0;
      }
      int fit = 1;
      for (std::size_t k = 1; k < cells.size(); ++k) {
        const auto m = grid::moveBetween(at, cells[k]);
        if (!m || !fly(*m, true, true)) break;
        ++fit;
      }
      return fit;
    }

    // Whether a transit move is flown with the sprayer off over an unsprayed cell.
    bool holdsSprayerOff(Move m) const {
      return sprayer_off_ || (diagonals_off_ && grid::isDiagonal(m));
    }

    // Flies `from` -> the path's end, move by move; false when a station trip intervened or the
    // episode ended. `spray_end`: the last move enters a pass's first cell and sprays it.
    bool flyMoves(const std::vector<Move>& moves, bool spray_end) {
      for (std::size_t k = 0; k < moves.size(); ++k) {
        const Move m = moves[k];
        if (halted()) return false;
        const Cell expected = grid::step(env_.position(), m);
        env_.step(m, holdsSprayerOff(m) && !(spray_end && k + 1 == moves.size()));
        if (env_.position() != expected) return false;
      }
      return !halted();
    }

    // Home by a transit that avoids sprayed ground, to the station the environment's own way
    // home leads to; the environment takes over if the detour gets too expensive.
    void goHome() {
      if (env_.map().isStation(env_.position())) return;
      Cell station;
      env_.returnPath(env_.position(), &station);
      if (!env_.map().isStation(station)) {
        env_.returnToStation();
        return;
      }
      flyMoves(transit_.path(env_.position(), station, TransitFinder::Kind::Detours, heading()),
               false);
      if (!halted() && !env_.map().isStation(env_.position())) env_.returnToStation();
    }

    // One straight pass (cells in flying order). Before it starts, the pass must fit in what is
    // left of the sortie; if it does not, the UAV goes home first, unless the pass is longer than
    // a sortie or enough of it fits (swath.split_share): then the part that fits is flown.
    // The uncovered rest of a pass, the transit to it and how much of it fits.
    struct Approach {
      std::vector<Cell> rest;
      std::vector<Move> path;
      int fit = 0, want = 0;
    };
    // False when nothing of the pass is left for now (covered, or not the current level).
    bool approach(const std::vector<Cell>& cells, Approach& a) {
      std::size_t next = 0;
      while (next < cells.size() && env_.isCovered(cells[next])) ++next;
      std::size_t last = cells.size();
      while (last > next && env_.isCovered(cells[last - 1])) --last;
      if (next >= last) return false;
      if (env_.currentLevel() != env_.map().level(cells[next])) return false;
      a.rest.assign(cells.begin() + next, cells.begin() + last);
      int onward = -1;
      if (a.rest.size() >= 2) {
        if (const auto m = grid::moveBetween(a.rest[0], a.rest[1])) onward = grid::moveIndex(*m);
      }
      a.path = transit_.path(env_.position(), a.rest.front(), TransitFinder::Kind::Detours,
                             heading(), onward);
      a.fit = cellsThatFit(a.path, a.rest);
      a.want = static_cast<int>(a.rest.size());
      // Detours cost energy: near the end of a sortie or of the range, fly straight, or round
      // the cells a transit would spray.
      for (const auto kind : {TransitFinder::Kind::Shortest, TransitFinder::Kind::NoSpray}) {
        if (a.fit >= a.want) break;
        std::vector<Move> other =
            transit_.path(env_.position(), a.rest.front(), kind, heading(), onward);
        const int other_fit = cellsThatFit(other, a.rest);
        if (other_fit > a.fit) {
          a.path = std::move(other);
          a.fit = other_fit;
        }
      }
      return true;
    }
    // Flies the transit and the first `count` cells; false when a station trip intervened or
    // the episode ended (then plan again from where the UAV is).
    bool flyApproach(const Approach& a, int count) {
      if (!flyMoves(a.path, true)) return false;
      for (int k = 1; k < count; ++k) {
        const auto m = grid::moveBetween(env_.position(), a.rest[k]);
        if (!m) return false;
        env_.step(*m);
        if (halted() || env_.position() != a.rest[k]) return false;
      }
      return !halted();
    }

    // At a scheduled sortie end, before the next pass: what is left of the sortie may still fly
    // all of that pass (the schedule's estimates are conservative: then no trip home now) or a
    // worthwhile part of it (swath.split_share). Returns whether the trip home was dealt with.
    bool fillSortie(const std::vector<Cell>& next) {
      Approach a;
      if (!approach(next, a) || a.fit <= 0) return false;
      if (a.fit >= a.want) return true;  // the whole pass fits: fly it on this sortie
      if (a.fit < std::max(1.0, split_cells_)) return false;
      if (flyApproach(a, a.fit) && !halted()) goHome();
      return true;
    }

    // One straight pass (cells in flying order). Before it starts, the pass must fit in what is
    // left of the sortie; if it does not, the UAV goes home first, unless the pass is longer than
    // a sortie or enough of it fits (swath.split_share): then the part that fits is flown.
    bool flyPass(const std::vector<Cell>& cells) {
      int attempts = 0;
      int chains = 0;
      while (!halted()) {
        Approach a;
        if (!approach(cells, a)) return true;
        if (a.fit < a.want && fresh() && chains < 3 && hopTowards(a)) {
          ++chains;
          continue;  // plan the pass again from the station the hops ended on
        }
        if (a.fit == 0 && fresh()) {
          // Not even a fresh sortie gets there and back: the environment's range check is an
          // estimate. Leave the pass; the route reports its cells uncovered.
          unreachable_passes_ = true;
          return true;
        }
        int fly = a.want;
        if (a.fit < a.want) {
          if (!fresh() && a.fit < std::max(1.0, split_cells_)) {
            goHome();
            if (++attempts > 3)
              fly = a.want;  // the environment decides (stranded, say)
            else
              continue;
          } else {
            fly = std::max(a.fit, 1);  // the part that fits; the environment guards the flight
          }
        }
        if (!flyApproach(a, fly)) continue;  // a station trip intervened: plan again from there
        if (fly < a.want) goHome();
      }
      return false;
    }

    // When the pass lies in another station's range: flies there via the stations StationHops
    // names. False when no hop is needed or none helps.
    bool hopTowards(const Approach& a) {
      const std::vector<Cell> chain = hops_.before(a.rest.front(), a.path);
      for (Cell station : chain) {
        if (!flyMoves(
                transit_.path(env_.position(), station, TransitFinder::Kind::Shortest, heading()),
                false)) {
          break;
        }
      }
      return !chain.empty();
    }

    Environment& env_;
    const EnergyModel& model_;
    const StopCondition& stop_;
    ProgressNote& progress_;
    TransitFinder transit_;
    StationHops hops_{env_};
    // Transits fly over the current level's unsprayed cells with the sprayer off (physical
    // units), so they leave those cells to their passes instead of splitting them.
    bool sprayer_off_;
    bool diagonals_off_;  // the same for diagonal transit moves only (swath.diagonal_spray)
    double split_cells_;
    std::vector<PlannedLevel> levels_;
    std::vector<PlannedPass> passes_;
    bool stopped_ = false;
    bool unreachable_passes_ = false;
    // Cells the look-ahead has sprayed (stamped with its generation), so none counts twice.
    mutable std::vector<unsigned> sprayed_stamp_;
    mutable unsigned generation_ = 0;
  };
};

}  // namespace

std::unique_ptr<Planner> makeSwathPlanner() {
  return std::make_unique<SwathPlanner>();
}

}  // namespace hcpp::planner

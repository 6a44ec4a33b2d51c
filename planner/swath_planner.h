#pragma once
// The `swath` planner's pieces that tests look at directly: the boustrophedon decomposition of a
// level's cells into fields of straight parallel passes. The planner itself is registered as
// "swath" in the planner registry (planner/planner.h); docs/algorithms.md describes it.
#include <cstdint>
#include <functional>
#include <memory>
#include <utility>
#include <vector>

#include "grid/task_map.h"
#include "planner/planner.h"

namespace hcpp::planner {

// The two pass headings on the grid: passes along rows (flown east or west) or along columns
// (flown north or south).
enum class SwathHeading : std::uint8_t { Rows, Columns };

// One field: a boustrophedon cell, i.e. runs of cells on consecutive lines (rows or columns)
// where each run overlaps exactly the run before it and the run after it. Each run is one pass.
struct SwathField {
  int level = 0;
  SwathHeading heading = SwathHeading::Rows;
  int first_line = 0;                     // row (Rows) or column (Columns) of the first pass
  std::vector<std::pair<int, int>> runs;  // per line from first_line: [begin, end] along it

  int passes() const { return static_cast<int>(runs.size()); }
  // The cell at `pos` along line `line`.
  grid::Cell cell(int line, int pos) const {
    return heading == SwathHeading::Rows ? grid::Cell{line, pos} : grid::Cell{pos, line};
  }
};

// Which headings the decomposition may choose from for each connected region of a level.
enum class HeadingChoice : std::uint8_t { Auto, Rows, Columns };

// Splits the cells of `level` where `mask` is set (row-major, e.g. the environment's reachable
// cells) into fields. Each 8-connected region of the level gets the heading with fewer passes
// (Auto; rows on a tie) or the forced one, and is cut into boustrophedon cells along it, so every
// cell lies in exactly one pass of one field. Returns what it has when `stop` says so.
std::vector<SwathField> decomposeLevel(const grid::TaskMap& map, int level,
                                       const std::vector<std::uint8_t>& mask, HeadingChoice choice,
                                       const std::function<bool()>& stop = {});

std::unique_ptr<Planner> makeSwathPlanner();

}  // namespace hcpp::planner

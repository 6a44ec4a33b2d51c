#pragma once
// What the sprayer of a mission puts down, against the ground it should spray. The route sprays
// each cell once, but the missions fly lines: at a headland U-turn the sideways move sprays the
// next pass's first cell while the boom also sweeps a quarter of the cell already sprayed, so
// part of the field gets a double dose and a corner none. Operators and agronomists want that
// share, so `hcpp export` and `hcpp run` report it for every mission they write.
#include <optional>
#include <vector>

#include "geo/export_legs.h"
#include "grid/task_map.h"

namespace hcpp::geo {

struct SprayFootprint {
  double target_ha = 0;        // the task cells, cut to the field boundary the map records
  double unsprayed_share = 0;  // of the target, left without spray
  double twice_share = 0;      // of the target, sprayed two or more times
  double outside_ha = 0;       // sprayed outside the target (within the map's extent)
  int samples_per_cell = 0;    // the ground is sampled this many times along each side of a cell
  bool cut_to_boundary = false;  // the map records a field boundary, and the target is cut to it
};

// The boom is a bar `swath_cells` wide (in cells), square to the heading, carried along each
// polyline of `spray_lines` (grid coordinates: a cell's centre is its row and column), with flat
// ends where the valve switches; where a line bends the bar pivots round the vertex, so the outer
// wedge of the bend is sprayed once and the inner side twice. The ground is sampled up to 10 x 10
// times per cell (fewer on maps of millions of cells, to stay under about 160 MB). Returns none
// for a map too large to sample at least 2 x 2 times per cell within that, or with no task cell.
// Throws InputError when GDAL cannot rasterise (a damaged boundary in the map's metadata).
// `left_out`: task cells the route leaves out of its task (no flight reaches them), not counted
// in the target.
std::optional<SprayFootprint> sprayFootprint(const grid::TaskMap& map,
                                             const std::vector<std::vector<GridPoint>>& spray_lines,
                                             double swath_cells,
                                             const std::vector<grid::Cell>& left_out = {});

}  // namespace hcpp::geo

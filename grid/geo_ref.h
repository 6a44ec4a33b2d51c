#pragma once
// Where a task map sits on the Earth: a north-up grid of square cells in a projected CRS.
#include <string>

#include "grid/move.h"

namespace hcpp::grid {

struct PointXY {
  double x = 0.0;
  double y = 0.0;
};

struct GeoRef {
  // The CRS as WKT; empty for a map with no georeference (a hand-made scenario map).
  std::string crs_wkt;
  // How the user named the CRS when it came from a short form such as "EPSG:32651"; kept so a
  // .map file round-trips byte for byte. Empty when only the WKT is known.
  std::string crs_definition;
  // Top-left corner of cell (0, 0) in CRS units.
  double origin_x = 0.0;
  double origin_y = 0.0;
  // Side of a square cell in metres (CRS units of a projected CRS).
  double cell_size = 1.0;

  bool hasCrs() const { return !crs_wkt.empty(); }
  PointXY cellCenter(Cell c) const {
    return {origin_x + (c.col + 0.5) * cell_size, origin_y - (c.row + 0.5) * cell_size};
  }
  // The cell containing point p (may be outside the map; check bounds separately).
  Cell cellAt(PointXY p) const;
  // GDAL geotransform: {origin_x, cell_size, 0, origin_y, 0, -cell_size}.
  void toGeoTransform(double out[6]) const;
};

// Turns a user CRS definition ("EPSG:32651", WKT, PROJ string) into WKT; throws InputError
// naming `what` (the file or option it came from) when the definition is not understood.
std::string crsToWkt(const std::string& definition, const std::string& what);

// "EPSG:N" when the CRS has an EPSG code, otherwise the WKT on one line.
std::string crsShortName(const std::string& wkt);

}  // namespace hcpp::grid

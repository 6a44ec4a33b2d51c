#pragma once
// Cell centres of a task map in WGS84 longitude/latitude, through OGR/PROJ.
#include <memory>
#include <string>

#include "geo/lon_lat.h"
#include "grid/geo_ref.h"
#include "grid/task_map.h"

namespace hcpp::geo {

// Transforms between a task map's CRS and WGS84 (longitude first, whatever the CRS's axis
// order). Throws InputError when the map has no CRS or PROJ cannot relate the two.
class Wgs84Transform {
 public:
  Wgs84Transform(const grid::TaskMap& map, const std::string& what);
  ~Wgs84Transform();
  Wgs84Transform(const Wgs84Transform&) = delete;
  Wgs84Transform& operator=(const Wgs84Transform&) = delete;

  LonLat toWgs84(grid::PointXY p) const;
  grid::PointXY toGrid(LonLat p) const;
  LonLat cellCentre(grid::Cell c) const { return toWgs84(geo_.cellCenter(c)); }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  grid::GeoRef geo_;
};

}  // namespace hcpp::geo

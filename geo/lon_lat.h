#pragma once
// A WGS84 position, longitude first: the one definition that the task-map builder (stations,
// start) and the exports (Wgs84Transform) share, so a file can include both.

namespace hcpp::geo {

struct LonLat {
  double lon = 0.0;
  double lat = 0.0;
};

}  // namespace hcpp::geo

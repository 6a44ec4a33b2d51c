#include "geo/station_pads.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "grid/errors.h"

namespace hcpp::geo {

std::string padsMetadataValue(const std::vector<grid::PointXY>& pads) {
  std::string value;
  for (const grid::PointXY& p : pads) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    char text[64];
    std::snprintf(text, sizeof text, "%.3f %.3f", p.x, p.y);
    value += (value.empty() ? "" : ";") + std::string(text);
  }
  return value;
}

std::vector<grid::PointXY> padsOf(const grid::TaskMap& map) {
  std::vector<grid::PointXY> pads;
  const auto found = map.metadata().find(kPadsMetadataKey);
  if (found == map.metadata().end() || found->second.empty()) return pads;
  const char* at = found->second.c_str();
  while (*at != '\0') {
    char* end = nullptr;
    const double x = std::strtod(at, &end);
    const bool x_ok = end != at && *end == ' ';
    const char* y_start = x_ok ? end + 1 : end;
    const double y = std::strtod(y_start, &end);
    if (!x_ok || end == y_start || (*end != ';' && *end != '\0') || !std::isfinite(x) ||
        !std::isfinite(y)) {
      throw InputError(std::string("task map metadata '") + kPadsMetadataKey + "' is not a list "
                       "of 'x y' pairs separated by ';' (\"" + found->second +
                       "\"); rebuild the task map with hcpp taskmap");
    }
    pads.push_back({x, y});
    at = *end == ';' ? end + 1 : end;
  }
  return pads;
}

std::optional<grid::PointXY> padIn(const grid::TaskMap& map, grid::Cell c) {
  for (const grid::PointXY& pad : padsOf(map)) {
    if (map.geo().cellAt(pad) == c) return pad;
  }
  return std::nullopt;
}

std::optional<grid::PointXY> padOffCentre(const grid::TaskMap& map, grid::Cell c) {
  const std::optional<grid::PointXY> pad = padIn(map, c);
  const grid::PointXY centre = map.geo().cellCenter(c);
  if (pad && std::hypot(pad->x - centre.x, pad->y - centre.y) < 0.01) return std::nullopt;
  return pad;
}

grid::PointXY padOrCentre(const grid::TaskMap& map, grid::Cell c) {
  return padOffCentre(map, c).value_or(map.geo().cellCenter(c));
}

}  // namespace hcpp::geo

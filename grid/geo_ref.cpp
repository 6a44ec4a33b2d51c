#include "grid/geo_ref.h"

#include <ogr_spatialref.h>

#include <cmath>

#include "grid/errors.h"

namespace hcpp::grid {

Cell GeoRef::cellAt(PointXY p) const {
  return {static_cast<int>(std::floor((origin_y - p.y) / cell_size)),
          static_cast<int>(std::floor((p.x - origin_x) / cell_size))};
}

void GeoRef::toGeoTransform(double out[6]) const {
  out[0] = origin_x;
  out[1] = cell_size;
  out[2] = 0.0;
  out[3] = origin_y;
  out[4] = 0.0;
  out[5] = -cell_size;
}

std::string crsToWkt(const std::string& definition, const std::string& what) {
  OGRSpatialReference srs;
  // Without the limitations GDAL takes a file name or URL as a definition and reads or fetches it,
  // so a `.map` header could make hcpp read any file or go online (seen fuzzing the .map reader).
  if (srs.SetFromUserInput(definition.c_str(),
                           OGRSpatialReference::SET_FROM_USER_INPUT_LIMITATIONS_get()) !=
      OGRERR_NONE) {
    throw InputError(what + ": CRS '" + definition +
                     "' is not understood; use a form such as EPSG:32651 or a WKT string");
  }
  char* wkt = nullptr;
  const char* options[] = {"FORMAT=WKT2_2018", nullptr};
  srs.exportToWkt(&wkt, options);
  std::string result = wkt ? wkt : "";
  CPLFree(wkt);
  return result;
}

std::string crsShortName(const std::string& wkt) {
  OGRSpatialReference srs;
  if (srs.importFromWkt(wkt.c_str()) == OGRERR_NONE) {
    srs.AutoIdentifyEPSG();
    const char* authority = srs.GetAuthorityName(nullptr);
    const char* code = srs.GetAuthorityCode(nullptr);
    if (authority && code && std::string(authority) == "EPSG") return std::string("EPSG:") + code;
  }
  std::string one_line = wkt;
  for (char& c : one_line) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return one_line;
}

}  // namespace hcpp::grid

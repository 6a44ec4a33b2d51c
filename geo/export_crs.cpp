#include "geo/export_crs.h"

#include <cstdio>

#include <cpl_error.h>
#include <ogr_spatialref.h>

#include "grid/errors.h"

namespace hcpp::geo {

struct Wgs84Transform::Impl {
  OGRSpatialReference grid_srs;
  OGRSpatialReference wgs84;
  OGRCoordinateTransformation* forward = nullptr;
  OGRCoordinateTransformation* inverse = nullptr;
  ~Impl() {
    OGRCoordinateTransformation::DestroyCT(forward);
    OGRCoordinateTransformation::DestroyCT(inverse);
  }
};

Wgs84Transform::Wgs84Transform(const grid::TaskMap& map, const std::string& what)
    : impl_(std::make_unique<Impl>()), geo_(map.geo()) {
  if (!geo_.hasCrs()) {
    throw InputError("the task map has no CRS, so the " + what +
                     " cannot place the route on the Earth; give the map a `crs` (and `origin`) "
                     "header or use --format gpkg");
  }
  CPLPushErrorHandler(CPLQuietErrorHandler);
  const bool read = impl_->grid_srs.importFromWkt(geo_.crs_wkt.c_str()) == OGRERR_NONE;
  impl_->wgs84.SetWellKnownGeogCS("WGS84");
  // GIS order (x = longitude/easting) for both, so EPSG:4326's latitude-first axis order never
  // swaps coordinates.
  impl_->grid_srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  impl_->wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  if (read) {
    impl_->forward = OGRCreateCoordinateTransformation(&impl_->grid_srs, &impl_->wgs84);
    impl_->inverse = OGRCreateCoordinateTransformation(&impl_->wgs84, &impl_->grid_srs);
  }
  const std::string message = CPLGetLastErrorMsg();
  CPLPopErrorHandler();
  if (!read || !impl_->forward || !impl_->inverse) {
    throw InputError(what + ": PROJ cannot transform the task map's CRS to WGS84 (" + message +
                     "); check the map's crs");
  }
}

Wgs84Transform::~Wgs84Transform() = default;

LonLat Wgs84Transform::toWgs84(grid::PointXY p) const {
  double x = p.x;
  double y = p.y;
  if (!impl_->forward->Transform(1, &x, &y)) {
    // %g: std::to_string prints a point far off the CRS's area with hundreds of digits.
    char point[64];
    std::snprintf(point, sizeof point, "%.10g, %.10g", p.x, p.y);
    throw InputError(std::string("a map point (") + point +
                     ") cannot be transformed to WGS84; check the map's crs and origin");
  }
  return {x, y};
}

grid::PointXY Wgs84Transform::toGrid(LonLat p) const {
  double x = p.lon;
  double y = p.lat;
  if (!impl_->inverse->Transform(1, &x, &y)) {
    throw InputError("a WGS84 point cannot be transformed to the map's CRS");
  }
  return {x, y};
}

}  // namespace hcpp::geo

#include "geo/gdal_support.h"

namespace hcpp::geo::detail {

OGRSpatialReference wgs84LonLat() {
  OGRSpatialReference srs;
  srs.SetWellKnownGeogCS("WGS84");
  srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  return srs;
}

TransformPtr makeTransform(const OGRSpatialReference& from, const OGRSpatialReference& to) {
  OGRSpatialReference source(from);
  OGRSpatialReference target(to);
  source.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  target.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  return TransformPtr(OGRCreateCoordinateTransformation(&source, &target));
}

}  // namespace hcpp::geo::detail

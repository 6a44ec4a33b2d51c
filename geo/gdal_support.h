#pragma once
// Small RAII helpers around GDAL/OGR shared by geo/ sources. Internal to hcpp_geo.
#include <cpl_error.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <memory>
#include <string>

#include "grid/gdal_support.h"

namespace hcpp::geo::detail {

using grid::DatasetPtr;
using grid::lastGdalMessage;
using grid::QuietGdalErrors;

struct TransformDeleter {
  void operator()(OGRCoordinateTransformation* t) const {
    OGRCoordinateTransformation::DestroyCT(t);
  }
};
using TransformPtr = std::unique_ptr<OGRCoordinateTransformation, TransformDeleter>;

// WGS84 in longitude, latitude order (what GeoJSON and the command line use).
OGRSpatialReference wgs84LonLat();

// A transformation that keeps x = easting/longitude whatever the CRS's official axis order.
TransformPtr makeTransform(const OGRSpatialReference& from, const OGRSpatialReference& to);

}  // namespace hcpp::geo::detail

#pragma once
// Small RAII helpers around GDAL/OGR shared by geo/ sources. Internal to hcpp_geo.
#include <cpl_error.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <memory>
#include <string>

namespace hcpp::geo::detail {

// Library code never prints: GDAL's default error handler writes to stderr, so it is silenced
// while geo/ calls GDAL, and the last message goes into the InputError instead.
class QuietGdalErrors {
 public:
  QuietGdalErrors() {
    CPLPushErrorHandler(CPLQuietErrorHandler);
    CPLErrorReset();
  }
  ~QuietGdalErrors() { CPLPopErrorHandler(); }
  QuietGdalErrors(const QuietGdalErrors&) = delete;
  QuietGdalErrors& operator=(const QuietGdalErrors&) = delete;
};

// GDAL's last error message on one line ("unknown GDAL error" when there is none).
std::string lastGdalMessage();

struct DatasetCloser {
  void operator()(GDALDataset* ds) const {
    if (ds) GDALClose(ds);
  }
};
using DatasetPtr = std::unique_ptr<GDALDataset, DatasetCloser>;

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

#pragma once
// GDAL helpers every module that calls GDAL shares (grid, and geo through geo/gdal_support.h).
#include <cpl_error.h>
#include <gdal_priv.h>

#include <memory>
#include <string>

namespace hcpp::grid {

// Library code never prints: GDAL's default error handler writes to stderr, so it is silenced
// while we call GDAL, and its last message goes into the InputError instead.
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

}  // namespace hcpp::grid

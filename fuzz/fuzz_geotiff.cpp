// libFuzzer target: the task-map GeoTIFF reader (grid/taskmap_geotiff.h, readTaskMapGeoTiff).
// The reader takes a path and checks that it exists before GDAL opens it, so the input goes
// through a scratch file rather than a /vsimem/ buffer. GDAL and libtiff are Debian's
// uninstrumented builds: the fuzzer steers by our code's coverage only.
#include "fuzz/fuzz_support.h"
#include "grid/taskmap_geotiff.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = hcpp::fuzz::writeScratch(data, size, ".tif");
  hcpp::fuzz::expectOnlyInputErrors([&] { (void)hcpp::grid::readTaskMapGeoTiff(path); });
  return 0;
}

// libFuzzer target: the route reader (grid/route.h, readRouteFile) and, for a route it accepts,
// the validator replaying it (planner/validator.h) on a small fixed map with the settings the
// route records, exactly as `hcpp info ROUTE` and `hcpp export` do (cli/route_check.h).
#include "cli/route_check.h"
#include "fuzz/fuzz_support.h"
#include "grid/map_format.h"
#include "grid/route.h"

namespace {

const hcpp::grid::TaskMap& fixedMap() {
  // fuzz/route_map.map: the map the seed routes were planned on (see scripts/fuzz.sh).
  static const hcpp::grid::TaskMap map = hcpp::grid::readMapFile(HCPP_FUZZ_ROUTE_MAP);
  return map;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const hcpp::grid::TaskMap& map = fixedMap();
  const std::string& path = hcpp::fuzz::writeScratch(data, size, ".route.json");
  hcpp::fuzz::expectOnlyInputErrors([&] {
    const hcpp::grid::Route route = hcpp::grid::readRouteFile(path);
    // A report with problems is a valid outcome (the route is refused); only how it is reached
    // is under test.
    (void)hcpp::cli::validateRouteAsPlanned(map, route, path);
  });
  return 0;
}

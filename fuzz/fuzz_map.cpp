// libFuzzer target: the `.map` text reader (grid/map_format.h), then the canonical writer, which
// must read back to the same map (the round trip docs/formats.md promises).
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuzz/fuzz_support.h"
#include "grid/map_format.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  hcpp::fuzz::expectOnlyInputErrors([&] {
    const hcpp::grid::TaskMap map = hcpp::grid::parseMap(text, "fuzz.map");
    const std::string canonical = hcpp::grid::formatMap(map);
    if (!(hcpp::grid::parseMap(canonical, "canonical.map") == map)) {
      std::fprintf(stderr, "hcpp fuzz finding: formatMap output does not read back as the map\n");
      std::abort();
    }
  });
  return 0;
}

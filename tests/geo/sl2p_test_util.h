#pragma once
// Shared by the SL2P and CCC tests: where the (GPL, not shipped) SL2P coefficients are, the skip
// when they are absent, and the message of an expected InputError.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "geo_test_util.h"

namespace hcpp::testing {

inline std::string sl2pDir() {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(HCPP_SOURCE_DIR).parent_path() / "shared" / "snap-biophysical";
  return fs::is_directory(dir / "3_0") ? (dir / "3_0").string() : "";
}

#define SKIP_WITHOUT_SL2P(dir)                                                               \
  if ((dir).empty()) {                                                                       \
    GTEST_SKIP() << "SL2P coefficients not found at ../shared/snap-biophysical/3_0 next to " \
                    "the project; see docs/geo.md (--index ccc) for where to get them";      \
  }

}  // namespace hcpp::testing

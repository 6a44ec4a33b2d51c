// libFuzzer target: the settings file reader behind `hcpp config check FILE` and `--config`
// (grid/settings_registry.h applyFile on the whole tree of cli/settings_tree.h), then the dump
// of what was applied.
#include "cli/settings_tree.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = hcpp::fuzz::writeScratch(data, size, ".config.json");
  hcpp::fuzz::expectOnlyInputErrors([&] {
    hcpp::cli::AllSettings settings;
    hcpp::grid::SettingsRegistry registry;
    hcpp::cli::registerAllSettings(registry, settings);
    registry.applyFile(path);
    (void)registry.dump().dump(2);
  });
  return 0;
}

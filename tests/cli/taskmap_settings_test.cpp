// The task-map options are one struct bound into the settings tree (cli/taskmap_settings.h):
// their defaults are the builder's, flags win over --set, and `hcpp run`'s stage signature
// follows every option, so a new option can never reuse a stale task map.
#include <gtest/gtest.h>
#include <CLI/CLI.hpp>

#include <map>
#include <memory>
#include <string>

#include "cli/settings_tree.h"
#include "cli/taskmap_stage.h"
#include "cli_test_util.h"
#include "grid/errors.h"
#include "planner/settings.h"

namespace hcpp::cli {
namespace {

// The task-map options of one command line, resolved against the tree as `hcpp run` does.
struct Parsed {
  AllSettings settings;
  grid::SettingsRegistry registry;
  TaskMapCliOptions options;
  std::unique_ptr<CLI::App> app = std::make_unique<CLI::App>();

  Parsed(const std::string& args, const std::vector<std::string>& overrides = {}) {
    registerAllSettings(registry, settings);
    app->add_option("INPUT", options.input);
    addTaskMapOptions(*app, options);
    app->parse("in.tif " + args, false);
    SettingsOptions tree_options;
    tree_options.overrides = overrides;
    loadSettings(tree_options, registry);
    resolveTaskMapSettings(options, settings.taskmap, settings.planner.uav.swath_m);
  }
  nlohmann::json signature() const {
    return taskMapSignature(options, registry.toJson()["taskmap"]);
  }
};

TEST(TaskMapSettings, DefaultsAreTheBuildersOwn) {
  const Parsed parsed("");
  const geo::TaskMapOptions built = taskMapOptions(parsed.options);
  const geo::TaskMapOptions library;
  EXPECT_EQ(built.band, library.band);
  EXPECT_EQ(built.index, library.index);
  EXPECT_EQ(built.crs, library.crs);
  EXPECT_EQ(built.resampling, library.resampling);
  EXPECT_EQ(built.levels, library.levels);
  EXPECT_EQ(built.thresholds, library.thresholds);
  EXPECT_EQ(built.quantiles, library.quantiles);
  EXPECT_EQ(built.floor, library.floor);
  EXPECT_EQ(built.invert, library.invert);
  EXPECT_EQ(built.min_valid, library.min_valid);
  EXPECT_EQ(built.min_patch_cells, library.min_patch_cells);
  EXPECT_EQ(built.obstacle_buffer, library.obstacle_buffer);
  EXPECT_EQ(built.ccc_keep_out_of_domain, library.ccc_keep_out_of_domain);
  EXPECT_EQ(built.nodata, library.nodata);
  EXPECT_EQ(built.scale, library.scale);
  EXPECT_EQ(built.offset, library.offset);
  EXPECT_EQ(built.satellite, library.satellite);
  EXPECT_EQ(built.sun_zenith, library.sun_zenith);
  EXPECT_EQ(built.view_azimuth, library.view_azimuth);
  // The one default that differs on purpose: a cell is one swath of the UAV.
  EXPECT_EQ(built.cell_size, planner::UavSettings{}.swath_m);
  EXPECT_EQ(parsed.registry.value("taskmap.cell_size"), planner::UavSettings{}.swath_m);
  // Unresolved options (a library-style caller) still get the default UAV's swath.
  EXPECT_EQ(taskMapOptions(TaskMapCliOptions{}).cell_size, planner::UavSettings{}.swath_m);
}

TEST(TaskMapSettings, FlagsWinOverSetAndSetOverDefaults) {
  const Parsed set_only("", {"taskmap.levels=4", "taskmap.nodata=-9999"});
  EXPECT_EQ(taskMapOptions(set_only.options).levels, 4);
  EXPECT_EQ(taskMapOptions(set_only.options).nodata, -9999.0);
  const Parsed both("--levels 2", {"taskmap.levels=4"});
  EXPECT_EQ(taskMapOptions(both.options).levels, 2);
  EXPECT_EQ(both.registry.value("taskmap.levels"), 2);  // the tree records what is built
  const Parsed swath("", {"uav.swath_m=7"});
  EXPECT_EQ(taskMapOptions(swath.options).cell_size, 7.0);
  const Parsed cell("", {"uav.swath_m=7", "taskmap.cell_size=30"});
  EXPECT_EQ(taskMapOptions(cell.options).cell_size, 30.0);
  // --cell-size 0 is a usage error, not taken for "the swath" (taskmap.cell_size=0 means that).
  EXPECT_THROW(Parsed("--cell-size 0"), CLI::ParseError);
}

TEST(TaskMapSettings, BadConfigValuesNameTheirKey) {
  EXPECT_THROW(Parsed("", {"taskmap.levels=9"}), CLI::ValidationError);
  EXPECT_THROW(Parsed("", {"taskmap.resampling=cubic"}), CLI::ValidationError);
  EXPECT_THROW(Parsed("", {"taskmap.nodata=abc"}), CLI::ValidationError);
  try {
    Parsed("", {"taskmap.min_valid=2"});
    FAIL();
  } catch (const CLI::ValidationError& e) {
    EXPECT_NE(std::string(e.what()).find("taskmap.min_valid"), std::string::npos) << e.what();
  }
}

// The optional numbers (grid::SettingsRegistry::addNumberText): a JSON number or its text, and
// "" for none.
TEST(TaskMapSettings, OptionalNumbersTakeNumbersTextOrNothing) {
  AllSettings settings;
  grid::SettingsRegistry registry;
  registerAllSettings(registry, settings);
  registry.applyJson({{"taskmap", {{"nodata", -9999}, {"scale", "0.004"}}}}, "test");
  EXPECT_EQ(settings.taskmap.nodata, "-9999");
  EXPECT_EQ(settings.taskmap.scale, "0.004");
  registry.applyOverride("taskmap.nodata=\"\"", "--set");
  EXPECT_EQ(settings.taskmap.nodata, "");
  EXPECT_THROW(registry.applyJson({{"taskmap", {{"offset", "1x"}}}}, "test"), InputError);
  EXPECT_THROW(registry.applyJson({{"taskmap", {{"offset", true}}}}, "test"), InputError);
  EXPECT_EQ(settings.taskmap.offset, "");  // nothing changed on error
}

// Every setting under taskmap.*, changed by --set, changes the stage signature.
TEST(TaskMapSettings, EverySettingIsInTheSignature) {
  // A valid value other than the default for each key; a new key must be added here.
  const std::map<std::string, std::string> changed = {{"band", "2"},
                                                      {"index", "ndvi"},
                                                      {"cell_size", "30"},
                                                      {"crs", "EPSG:32651"},
                                                      {"resampling", "nearest"},
                                                      {"levels", "4"},
                                                      {"thresholds", "1,2,3,4,inf"},
                                                      {"quantiles", "true"},
                                                      {"floor", "1"},
                                                      {"invert", "true"},
                                                      {"min_valid", "0.25"},
                                                      {"min_patch_cells", "3"},
                                                      {"obstacle_buffer", "2"},
                                                      {"ccc_domain", "keep"},
                                                      {"nodata", "-1"},
                                                      {"scale", "0.5"},
                                                      {"offset", "1"},
                                                      {"sl2p_dir", "/sl2p"},
                                                      {"satellite", "S2B"},
                                                      {"sun_zenith", "30"},
                                                      {"sun_azimuth", "120"},
                                                      {"view_zenith", "5"},
                                                      {"view_azimuth", "100"}};
  const Parsed base("");
  int keys = 0;
  for (const std::string& key : base.registry.keys()) {
    if (key.rfind("taskmap.", 0) != 0) continue;
    ++keys;
    const std::string field = key.substr(8);
    ASSERT_TRUE(changed.count(field)) << key << ": give it a value in this test";
    const Parsed other("", {key + "=" + changed.at(field)});
    EXPECT_NE(other.signature(), base.signature()) << key;
  }
  EXPECT_EQ(keys, static_cast<int>(changed.size()));
  // uav.swath_m decides the default cell size, so it changes the task map too.
  EXPECT_NE(Parsed("", {"uav.swath_m=7"}).signature(), base.signature());
}

// Every command-line option of the stage, given, changes the signature: those that are
// settings through the tree, the others (files, stations, start) as the signature lists them.
TEST(TaskMapSettings, EveryOptionIsInTheSignature) {
  const std::map<std::string, std::string> given = {{"--band", "2"},
                                                    {"--index", "ndvi"},
                                                    {"--b4", "b4.tif"},
                                                    {"--b5", "b5.tif:2"},
                                                    {"--b6", "3"},
                                                    {"--b8", "b8.tif"},
                                                    {"--b8a", "b8a.tif"},
                                                    {"--b3", "b3.tif"},
                                                    {"--b7", "b7.tif"},
                                                    {"--b11", "b11.tif"},
                                                    {"--b12", "b12.tif"},
                                                    {"--scl", "scl.tif"},
                                                    {"--sl2p", "/sl2p"},
                                                    {"--ccc-domain", "keep"},
                                                    {"--satellite", "S2B"},
                                                    {"--sun-zenith", "30"},
                                                    {"--sun-azimuth", "120"},
                                                    {"--view-zenith", "5"},
                                                    {"--view-azimuth", "100"},
                                                    {"--nodata", "-1"},
                                                    {"--scale", "0.5"},
                                                    {"--offset", "1"},
                                                    {"--cell-size", "30"},
                                                    {"--crs", "EPSG:32651"},
                                                    {"--resampling", "nearest"},
                                                    {"--aoi", "aoi.geojson"},
                                                    {"--levels", "4"},
                                                    {"--thresholds", "1,2,3,4,inf"},
                                                    {"--quantiles", ""},
                                                    {"--floor", "1"},
                                                    {"--invert", ""},
                                                    {"--min-valid", "0.25"},
                                                    {"--min-patch-cells", "3"},
                                                    {"--obstacles", "o.geojson"},
                                                    {"--obstacle-buffer", "2"},
                                                    {"--stations", "s.geojson"},
                                                    {"--station", "125.3,43.9"},
                                                    {"--start", "125.3,43.9"}};
  const Parsed base("");
  int options = 0;
  for (const CLI::Option* option : base.app->get_options()) {
    const std::string name = option->get_name();
    if (name == "--help" || option->get_lnames().empty()) continue;  // INPUT, -h
    ++options;
    ASSERT_TRUE(given.count(name)) << name << ": give it a value in this test";
    const Parsed other(name + " " + given.at(name));
    EXPECT_NE(other.signature(), base.signature()) << name;
  }
  EXPECT_EQ(options, static_cast<int>(given.size()));
}

TEST(TaskMapSettings, ConfigDumpShowsThem) {
  const testing::CommandResult dump = testing::runHcppBinary("config dump");
  ASSERT_EQ(dump.exit_code, 0) << dump.err;
  const nlohmann::json tree = nlohmann::json::parse(dump.out);
  EXPECT_EQ(tree["taskmap"]["levels"], 3);
  EXPECT_EQ(tree["taskmap"]["resampling"], "average");
  EXPECT_EQ(tree["taskmap"]["cell_size"], 0);
  EXPECT_EQ(tree["taskmap"]["sl2p_dir"], "");
}

}  // namespace
}  // namespace hcpp::cli

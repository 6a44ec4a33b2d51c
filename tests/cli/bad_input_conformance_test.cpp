// One table of bad inputs (issue 16's list: routes edited to fly through an obstacle, on a
// negative battery or with lying events; bad --set values; --time-limit nan; --seed -1; invalid
// UTF-8 in an argument; -o to a missing folder or a device; JSON with a wrong type or 1e999 in a
// route and a config; a duplicated config section; a dose larger than the tank; a .map with
// cell_size inf or a huge origin; missing files), applied to every command that takes that kind
// of input. Each row must end with the documented exit code (docs/usage.md: 1 usage, 2 input or
// output), one line on stderr naming the file or option, and nothing written: the test's folder
// holds the same files before and after, hidden temporary files included. The commands run in
// this process (runHcppInProcess: what the binary prints, at a fraction of the cost of starting
// it); CliBasics.ExitCodeContractForOptionsAndFiles checks the same contract on the binary.
#include <algorithm>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_test_util.h"

namespace hcpp::testing {
namespace {

namespace fs = std::filesystem;

// How a command is called with good inputs. Placeholders: {map} a task map, {route} a route
// planned on it, {raster} a CCC raster, {config} a settings file, {out} the output (a file, or
// a folder when `folder_output`). `flags` are the options the command has, so that a bad value
// for one of them is tried on every command that takes it.
struct Command {
  std::string name;
  std::string args;
  std::string out;  // output name in the test's folder, "" when the command writes nothing
  bool folder_output = false;
  std::vector<std::string> flags;
  bool progress_lines = false;         // prints `== stage` / `[i/n]` lines on stderr while it works
  std::vector<std::string> skip = {};  // slots whose rows another command already covers
};

// Test names and failure messages show the command's name, not its bytes.
void PrintTo(const Command& c, std::ostream* os) {
  *os << c.name;
}

const std::string kData = std::string(HCPP_SOURCE_DIR) + "/sample_data/";

const std::vector<Command>& commands() {
  static const std::vector<Command> list = {
      {"info_map", "info {map}", "", false, {}},
      {"info_route", "info {route}", "", false, {}},
      {"plan",
       "plan {map} --algo tsp -o {out}",
       "out.json",
       false,
       {"--set", "--config", "--seed", "--time-limit", "--algo"}},
      {"export", "export {route} -o {out}", "out.plan", false, {"--set", "--config"}},
      {"export_geojson", "export {route} -o {out}", "out.geojson", false, {}},
      {"config_check", "config check {config}", "", false, {}},
      {"taskmap", "taskmap {raster} --cell-size 150 -o {out}", "out.tif", false, {}},
      {"render", "render {map} -o {out}", "out.png", false, {}},
      {"render_route",
       "render {map} --route {route} -o {out}",
       "out.png",
       false,
       {},
       false,
       {"map"}},
      {"run",
       "run {raster} --cell-size 130 --set uav.swath_m=130 --aoi " + kData +
           "field_boundary.geojson --stations " + kData + "stations.geojson --algo tsp -o {out}",
       "out",
       true,
       {"--set", "--config", "--seed", "--algo"},
       true},
      {"train",
       "train {map} --algo dqn --steps 20 -q -o {out}",
       "out.pt",
       false,
       {"--set", "--config", "--seed", "--algo", "--threads"}},
      {"compare",
       "compare {map} --algos tsp --seeds 1 -o {out}",
       "out",
       true,
       {"--set", "--config", "--algos", "--threads"},
       true},
      {"sensitivity",
       "sensitivity {map} --algo dqn --steps 20 --param reward.cover -o {out}",
       "out",
       true,
       {"--set", "--config", "--seed", "--algo", "--threads"},
       true},
      {"generate", "generate --count 1 -o {out}", "out", true, {"--seed", "--size"}},
  };
  return list;
}

// One bad input: which placeholder it replaces ("" when it is appended as options), what goes
// there, and what the command must answer.
struct BadInput {
  std::string what;
  // "map", "route", "raster", "config", "out" (any output), "file_out" (an output that is a
  // file, not a folder), or "" (options, see flag)
  std::string slot;
  std::string flag;   // for options: the flag the command must have
  std::string value;  // a file name in the test's folder, or the options appended
  int code;
  std::string names;                     // part of the one-line error
  std::vector<std::string> except = {};  // commands for which the row does not apply
};

const std::vector<BadInput>& badInputs() {
  // Paths without a folder are files the fixture writes (see SetUp) or leaves missing.
  static const std::vector<BadInput> list = {
      // Task maps.
      {"cell_size inf", "map", "", "inf.map", 2, "inf.map:1: cell_size"},
      {"huge origin", "map", "", "origin.map", 2, "origin.map:3: origin"},
      {"unknown cell character", "map", "", "char.map", 2, "char.map:5:2: unknown character"},
      {"missing map", "map", "", "missing.map", 2, "missing.map: file not found"},
      {"control byte and invalid UTF-8 in a file name", "map", "",
       "a\x01"
       "b\xff.map",
       2, "a\\x01b\\xff.map"},
      // Routes.
      // render draws what a route file says (once it fits the map); replaying it is the job of
      // info and export, the commands whose answer a UAV relies on.
      {"route through an obstacle",
       "route",
       "",
       "obstacle.json",
       2,
       "obstacle.json: the route does not replay on its map",
       {"render_route"}},
      {"route on a negative battery",
       "route",
       "",
       "battery.json",
       2,
       "battery.json: the route does not replay on its map",
       {"render_route"}},
      {"route with lying events",
       "route",
       "",
       "events.json",
       2,
       "events.json: the route does not replay on its map",
       {"render_route"}},
      {"route field of the wrong type", "route", "", "type.json", 2,
       "type.json: 'metrics.sorties' must be a whole number"},
      {"route number 1e999", "route", "", "huge.json", 2, "huge.json: not valid JSON"},
      {"missing route", "route", "", "missing.json", 2, "missing.json"},
      // Rasters.
      {"missing raster", "raster", "", "missing.tif", 2, "missing.tif: file not found"},
      {"text file as a raster", "raster", "", "text.tif", 2, "text.tif: not a raster"},
      {"control byte in a raster name", "raster", "", "r\x01.tif", 2, "r\\x01.tif"},
      // Settings files, given to config check or with --config.
      {"config value of the wrong type", "config", "--config", "ctype.json", 2,
       "ctype.json: setting 'energy.battery_capacity' must be a number"},
      {"config number 1e999", "config", "--config", "chuge.json", 2, "chuge.json: not valid JSON"},
      {"config section written twice", "config", "--config", "ctwice.json", 2,
       "ctwice.json: 'energy' appears twice"},
      // The energy model refuses it with the map's cell size (config check: at the default one).
      // export replays a route with the settings recorded in it and reads only export.* from
      // --config, so it has nothing to refuse.
      {"config dose larger than the tank",
       "config",
       "--config",
       "cdose.json",
       2,
       "energy.dose_per_cell (5) exceeds energy.payload_capacity (1)",
       {"export"}},
      {"missing config", "config", "--config", "cmissing.json", 2, "cmissing.json"},
      // Options.
      {"--set value out of its choices", "", "--set", "--set energy.units=joules", 1,
       "--set: setting 'energy.units'"},
      {"--set without a value", "", "--set", "--set reward.cover", 1, "--set 'reward.cover'"},
      {"--set unknown key", "", "--set", "--set reward.nope=1", 1, "reward.nope"},
      {"--seed -1", "", "--seed", "--seed -1", 1, "--seed"},
      {"--time-limit nan", "", "--time-limit", "--time-limit nan", 1, "--time-limit"},
      {"invalid UTF-8 in --algo", "", "--algo", "--algo '\xff\x01'", 1, "\\xff\\x01"},
      {"invalid UTF-8 in --algos", "", "--algos", "--algos 'tsp,\xff'", 1, "\\xff"},
      {"--threads 0", "", "--threads", "--threads 0", 1, "--threads"},
      {"--size empty range", "", "--size", "--size 9-3", 1, "--size"},
      {"--size below 3", "", "--size", "--size 1-1", 1, "--size"},
      // Outputs.
      // Output folders are created with their parents, so only a file output has a missing
      // folder; a path below a regular file fails for both.
      {"-o in a missing folder", "file_out", "", "no/such/dir/", 2, "no/such/dir"},
      {"-o below a regular file", "out", "", "file.txt/", 2, "file.txt"},
      {"-o a device", "out", "", "/dev/full", 2, "/dev/full"},
  };
  return list;
}

std::string replaceAll(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at)) {
    text.replace(at, from.size(), to);
    at += to.size();
  }
  return text;
}

// `args` without `flag` and its value (" --algo tsp"), so the bad value replaces the good one.
std::string withoutOption(std::string args, const std::string& flag) {
  const std::size_t at = args.find(" " + flag + " ");
  if (at == std::string::npos) return args;
  const std::size_t value_end = args.find(' ', at + flag.size() + 2);
  return args.erase(at, value_end == std::string::npos ? std::string::npos : value_end - at);
}

bool has(const std::vector<std::string>& list, const std::string& item) {
  return std::find(list.begin(), list.end(), item) != list.end();
}

class BadInputConformance : public TempDirTest, public ::testing::WithParamInterface<Command> {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    // A tiny georeferenced field with an obstacle beside the start.
    write("g.map",
          "cell_size 20\ncrs EPSG:32651\norigin 500000 4800000\n"
          "S1.\n"
          "#1.\n");
    write("inf.map", "cell_size inf\nS1\n");
    write("origin.map", "cell_size 20\ncrs EPSG:32651\norigin 1e300 1e300\nS1\n");
    write("char.map", "cell_size 20\ncrs EPSG:32651\norigin 500000 4800000\nS1.\n1x.\n");
    write("text.tif", "not a GeoTIFF\n");
    write("c.json", R"({"env": {}})");
    write("ctype.json", R"({"energy": {"battery_capacity": "lots"}})");
    write("chuge.json", R"({"energy": {"battery_capacity": 1e999}})");
    write("ctwice.json", R"({"energy": {"battery_capacity": 80}, "energy": {"k_load": 0.1}})");
    write("cdose.json",
          R"({"energy": {"units": "cells", "dose_per_cell": 5, "payload_capacity": 1}})");
    write("file.txt", "a file where a folder should be\n");

    const CommandResult planned =
        runHcppInProcess("plan " + path("g.map") + " --algo tsp -o " + path("route.json") +
                         " --set uav.swath_m=20");  // the map's cells: missions may be written
    ASSERT_EQ(planned.exit_code, 0) << planned.err;
    const nlohmann::json route = nlohmann::json::parse(readAll(path("route.json")));
    ASSERT_GE(route["steps"].size(), 2u);
    ASSERT_EQ(route["steps"][0]["event"], "cover");
    // Hand edits a route file can have: the steps still chain and the map still matches, so
    // only the replay can tell.
    nlohmann::json edited = route;
    nlohmann::json crash = route["steps"][0];
    crash["move"] = "S";
    crash["cell"] = {1, 0};  // the obstacle
    crash["event"] = "transit";
    crash["level"] = 0;
    edited["steps"] = nlohmann::json::array({crash});
    write("obstacle.json", edited.dump(1));
    edited = route;
    for (std::size_t i = 1; i < edited["steps"].size(); ++i) edited["steps"][i]["battery"] = -5.0;
    write("battery.json", edited.dump(1));
    edited = route;
    edited["steps"][0]["event"] = "transit";  // claims not to spray a cell it sprays
    write("events.json", edited.dump(1));
    edited = route;
    edited["metrics"]["sorties"] = "one";
    write("type.json", edited.dump(1));
    edited = route;
    edited["initial_battery"] = 12345.5;
    write("huge.json", replaceAll(edited.dump(1), "12345.5", "1e999"));
  }

  std::string command(const Command& c, const std::string& slot, const std::string& value) const {
    const auto file = [&](const std::string& name) {
      return "'" + (name[0] == '/' ? name : path(name)) + "'";
    };
    std::string args = c.args;
    args = replaceAll(args, "{map}", file(slot == "map" ? value : "g.map"));
    args = replaceAll(args, "{route}", file(slot == "route" ? value : "route.json"));
    args =
        replaceAll(args, "{raster}", slot == "raster" ? file(value) : kData + "changchun_ccc.tif");
    args = replaceAll(args, "{config}", file(slot == "config" ? value : "c.json"));
    const std::string out = slot == "out" && value[0] == '/' ? value
                            : slot == "out"                  ? path(value + c.out)
                                                             : path(c.out);
    return replaceAll(args, "{out}", "'" + out + "'");
  }
};

TEST_P(BadInputConformance, EveryBadInputIsRefusedByTheContract) {
  const Command& c = GetParam();
  // With good inputs the command works, so every refusal below is the bad input's doing.
  {
    const CommandResult good = runHcppInProcess(command(c, "", ""));
    ASSERT_EQ(good.exit_code, 0) << command(c, "", "") << "\n" << good.err;
    if (!c.out.empty()) {
      ASSERT_TRUE(fs::exists(path(c.out))) << c.out;
      fs::remove_all(path(c.out));
      for (const char* beside : {".qml", ".points.qml"}) {
        fs::remove(path(fs::path(c.out).stem().string() + beside));
      }
    }
  }
  const std::vector<std::string> before = tree();
  int rows = 0;
  for (const BadInput& bad : badInputs()) {
    if (has(bad.except, c.name) || has(c.skip, bad.slot)) continue;
    std::string args;
    if (bad.slot == "out" || bad.slot == "file_out") {
      if (c.out.empty() || (bad.slot == "file_out" && c.folder_output)) continue;
      args = command(c, "out", bad.value);
    } else if (bad.slot.empty()) {
      if (!has(c.flags, bad.flag)) continue;
      args = withoutOption(command(c, "", ""), bad.flag) + " " + bad.value;
    } else if (c.args.find("{" + bad.slot + "}") != std::string::npos) {
      args = command(c, bad.slot, bad.value);
    } else if (!bad.flag.empty() && has(c.flags, bad.flag)) {
      args = command(c, "", "") + " " + bad.flag + " '" + path(bad.value) + "'";
    } else {
      continue;
    }
    ++rows;
    SCOPED_TRACE(bad.what + ": hcpp " + args);
    const CommandResult r = runHcppInProcess(args);
    EXPECT_EQ(r.exit_code, bad.code) << r.err;
    expectOneErrorLine(r, bad.names, c.progress_lines);
    EXPECT_TRUE(r.out.empty() || c.name == "info_route") << r.out;
    EXPECT_EQ(tree(), before) << "something was written";
  }
  EXPECT_GE(rows, 5) << "the table reaches " << c.name << " with too few rows";
  RecordProperty("rows", rows);
  EXPECT_TRUE(fs::is_character_file("/dev/full"));
}

INSTANTIATE_TEST_SUITE_P(Commands, BadInputConformance, ::testing::ValuesIn(commands()),
                         [](const ::testing::TestParamInfo<Command>& info) {
                           return info.param.name;
                         });

TEST(BadInputConformanceBasics, UnknownCommandIsAUsageError) {
  for (const std::string args : {"frobnicate", "'fr\xff\x01'", "plan2 x.map"}) {
    SCOPED_TRACE(args);
    const CommandResult r = runHcppInProcess(args);
    EXPECT_EQ(r.exit_code, 1);
    expectOneErrorLine(r, "is not a command; choose one of info");
    EXPECT_TRUE(r.out.empty());
  }
}

}  // namespace
}  // namespace hcpp::testing

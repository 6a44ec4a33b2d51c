#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_test_util.h"

namespace hcpp::testing {
namespace {

class CliBasics : public TempDirTest {};

TEST_F(CliBasics, VersionAndHelpExitZero) {
  CommandResult version = runHcppBinary("--version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_EQ(version.out, std::string("hcpp ") + HCPP_VERSION + "\n");
  CommandResult help = runHcppBinary("--help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("info"), std::string::npos);
  EXPECT_NE(help.out.find("Exit codes"), std::string::npos);
}

TEST_F(CliBasics, UsageErrorsExitOne) {
  for (const std::string args : {"", "frobnicate", "info", "info a.map --no-such-flag"}) {
    CommandResult r = runHcppBinary(args);
    EXPECT_EQ(r.exit_code, 1) << args;
    EXPECT_TRUE(r.out.empty()) << args;
    // One line on stderr.
    ASSERT_FALSE(r.err.empty()) << args;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << args << ": " << r.err;
  }
}

// The exit-code contract (docs/usage.md): a mistake on the command line is 1, a bad file 2,
// each with one line that names the option or file, and nothing written.
TEST_F(CliBasics, ExitCodeContractForOptionsAndFiles) {
  const std::string map = write("f.map", "cell_size 20\nS11\n");
  const std::string out = path("route.json");
  struct Case {
    std::string args;
    int code;
    std::string names;
  };
  write("huge.json", R"({"energy": {"battery_capacity": 1e999}})");
  write("inf.map", "cell_size inf\nS1\n");
  write("big.map", "cell_size 1e300\nS1\n");
  const Case cases[] = {
      {"frobnicate", 1, "'frobnicate' is not a command"},
      {"plan " + map + " --set energy.units=joules -o " + out, 1, "--set"},
      {"plan " + map + " --set reward.cover -o " + out, 1, "--set"},
      {"plan " + map + " --time-limit nan -o " + out, 1, "--time-limit"},
      {"plan " + map + " --time-limit inf -o " + out, 1, "--time-limit"},
      {"plan " + map + " --seed -1 -o " + out, 1, "--seed"},
      // A range error quotes the value, not the largest double (309 digits).
      {"plan " + map + " --time-limit 1e400 -o " + out, 1, "'1e400' is not a non-negative"},
      {"train " + map + " --steps -5 -o " + path("m.pt"), 1, "--steps"},
      // A general model trains on generated maps, not on a map; map options need --generated.
      {"train " + map + " --generated -o " + path("m.pt"), 1, "MAP"},
      {"train -o " + path("m.pt"), 1, "MAP"},
      {"train " + map + " --size 10-20 -o " + path("m.pt"), 1, "--size"},
      {"train --generated --size 20-10 -o " + path("m.pt"), 1, "--size"},
      {"train --generated --steps 10 -o " + path("m.pt"), 2, "observation.mode=general"},
      {"train " + map + " --init " + path("none.pt") + " -o " + path("m.pt"), 2, "none.pt"},
      {"train " + map + " --algo d3qn --init general -o " + path("m.pt"), 1, "--init"},
      // Bytes that would drive the terminal are shown escaped.
      {"info '" +
           path("a\x01"
                "b\xff.map") +
           "'",
       2, "a\\x01b\\xff.map"},
      {"plan " + map + " --config " + path("huge.json") + " -o " + out, 2, "huge.json"},
      {"plan " + path("inf.map") + " -o " + out, 2, "cell_size"},
      {"plan " + path("big.map") + " -o " + out, 2, "cell_size"},
      // Outputs are checked before the work: a device stays a device, a missing folder costs no
      // training run.
      {"plan " + map + " -o /dev/full", 2, "not a regular file"},
      {"train " + map + " --algo dqn --steps 50000 -o " + path("no/dir/m.pt"), 2, "does not exist"},
      {"train " + map + " --algo dqn --steps 50000 --log " + path("no/dir/log.csv") + " -o " +
           path("m.pt"),
       2, "--log"},
  };
  for (const Case& c : cases) {
    const CommandResult r = runHcppBinary(c.args);
    SCOPED_TRACE(c.args);
    EXPECT_EQ(r.exit_code, c.code) << r.err;
    expectOneErrorLine(r, c.names);
    EXPECT_FALSE(std::filesystem::exists(out)) << c.args;
    EXPECT_FALSE(std::filesystem::exists(path("m.pt"))) << c.args;
  }
  EXPECT_TRUE(std::filesystem::is_character_file("/dev/full"));
}

TEST_F(CliBasics, InfoPrintsCountsOfAMap) {
  const std::string map = write("field.map",
                                "cell_size 20\n"
                                "..11#\n"
                                "S.22C\n"
                                "3..2#\n");
  CommandResult r = runHcppBinary("info " + map);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("3 rows x 5 cols, cell 20 m, 0.60 ha"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("priority I       2 cells  0.08 ha"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("priority II      3 cells  0.12 ha"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("priority III     1 cells  0.04 ha"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("task total       6 cells"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("non-task         7 cells"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("obstacle         2 cells"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stations    1 (row 1, col 4)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("start       (row 1, col 0)\n"), std::string::npos) << r.out;
  // A six-digit count still stands apart from its level's numeral.
  std::string big = "cell_size 20\nS" + std::string(399, '3') + "\n";
  for (int row = 1; row < 300; ++row) big += std::string(400, '3') + "\n";
  const CommandResult large = runHcppBinary("info " + write("big.map", big));
  ASSERT_EQ(large.exit_code, 0) << large.err;
  EXPECT_NE(large.out.find("priority III 119999 cells"), std::string::npos) << large.out;
  // By hand: 1 empty move to reach level I, none to level II, 1 on to level III's cell at
  // (2, 0) when level II ends at (1, 2): 6 cells + 2 = 8 moves.
  EXPECT_NE(r.out.find("best route  >= 8 moves for 6 reachable task cells in 3 fields: coverage "
                       "efficiency <= 0.7500; recharge trips not counted"),
            std::string::npos)
      << r.out;
}

TEST_F(CliBasics, InfoJsonIsMachineReadable) {
  const std::string map = write("field.map", "B1\n.2\n");
  CommandResult r = runHcppBinary("info --json " + map);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json info = nlohmann::json::parse(r.out);
  EXPECT_EQ(info["task_cells"], 2);
  EXPECT_EQ(info["levels"][1]["cells"], 1);
  EXPECT_EQ(info["start_on_station"], true);
  EXPECT_EQ(info["coverage_bound"]["min_moves"], 2);
  EXPECT_EQ(info["coverage_bound"]["max_coverage_efficiency"], 1.0);
  EXPECT_EQ(info["coverage_bound"]["field_order"], "exact");
}

TEST_F(CliBasics, BadFilesExitTwoWithOneLineNamingTheFile) {
  const std::string bad = write("bad.map", "S1\n1x\n");
  const std::string missing = path("missing.map");
  const std::string wrong_type = write("notes.txt", "hello");
  struct Case {
    std::string file;
    std::string expected;
  };
  for (const Case& c :
       {Case{bad, bad + ":2:2: unknown character 'x'"}, Case{missing, missing + ": file not found"},
        Case{wrong_type, wrong_type + ": not a task map"}}) {
    CommandResult r = runHcppBinary("info " + c.file);
    EXPECT_EQ(r.exit_code, 2) << c.file;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  }
}

}  // namespace
}  // namespace hcpp::testing

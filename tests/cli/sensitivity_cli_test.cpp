#include <gtest/gtest.h>

#include <filesystem>

#include "cli_test_util.h"

namespace hcpp::testing {
namespace {

class SensitivityCli : public TempDirTest {};

// A few hundred steps do not teach anything; this checks the study's mechanics (variants,
// values, table, resume), not learning.
TEST_F(SensitivityCli, VariantsAroundTheDefaultAndResume) {
  const std::string map = write("tiny.map", "B.1\n.21\n...\n");
  const std::string out = path("sens");
  CommandResult r = runHcppBinary("sensitivity " + map +
                                  " --param reward.cover,training.tau_min --delta 0.5 --steps 150 "
                                  "--set training.warmup_steps=50 -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string table = readAll(out + "/table.md");
  EXPECT_NE(table.find("| default | - |"), std::string::npos) << table;
  EXPECT_NE(table.find("| reward.cover +50 % | 15 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| reward.cover -50 % | 5 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| training.tau_min -50 % |"), std::string::npos) << table;
  CommandResult again = runHcppBinary("sensitivity " + map +
                                      " --param reward.cover,training.tau_min --delta 0.5 "
                                      "--steps 150 --set training.warmup_steps=50 -o " + out);
  EXPECT_NE(again.err.find("[5/5] training.tau_min -50 %: kept from an earlier run"),
            std::string::npos)
      << again.err;
  // Another seed, budget or map is another study: nothing is kept.
  for (const std::string& change :
       {std::string("--steps 150 --seed 4"), std::string("--steps 160")}) {
    const CommandResult changed = runHcppBinary(
        "sensitivity " + map + " --param reward.cover --delta 0.5 " + change +
        " --set training.warmup_steps=50 -o " + out);
    ASSERT_EQ(changed.exit_code, 0) << changed.err;
    EXPECT_EQ(changed.err.find("kept from an earlier run"), std::string::npos)
        << change << "\n" << changed.err;
  }
  // Another config file is another study too (here: the same budget, another reward).
  const std::string config = write("other.json", "{\"reward\": {\"repeat\": -3}}");
  const CommandResult other_config = runHcppBinary(
      "sensitivity " + map + " --param reward.cover --delta 0.5 --steps 160 --config " + config +
      " --set training.warmup_steps=50 -o " + out);
  ASSERT_EQ(other_config.exit_code, 0) << other_config.err;
  EXPECT_EQ(other_config.err.find("kept from an earlier run"), std::string::npos)
      << other_config.err;
  write("tiny.map", "B.1\n.22\n...\n");
  const CommandResult other_map = runHcppBinary(
      "sensitivity " + map + " --param reward.cover --delta 0.5 --steps 160 "
      "--set training.warmup_steps=50 -o " + out);
  ASSERT_EQ(other_map.exit_code, 0) << other_map.err;
  EXPECT_EQ(other_map.err.find("kept from an earlier run"), std::string::npos) << other_map.err;
}

TEST_F(SensitivityCli, BadArguments) {
  const std::string map = write("tiny.map", "B.1\n.21\n");
  CommandResult not_numeric = runHcppBinary("sensitivity " + map + " --param env.distance -o " + path("s"));
  EXPECT_EQ(not_numeric.exit_code, 2);
  EXPECT_NE(not_numeric.err.find("--param env.distance: not a numeric setting"), std::string::npos);
  CommandResult classical = runHcppBinary("sensitivity " + map + " --algo tsp -o " + path("s"));
  EXPECT_EQ(classical.exit_code, 1);
  EXPECT_FALSE(std::filesystem::exists(path("s")));
}

}  // namespace
}  // namespace hcpp::testing

#include <gtest/gtest.h>

#include <chrono>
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

// --init: every variant starts from the model, with the fine-tune defaults, and the model is part
// of what a kept variant must match.
TEST_F(SensitivityCli, InitFineTunesEveryVariant) {
  const std::string map = std::string(HCPP_SOURCE_DIR) + "/sample_data/scenarios/two_level.map";
  const std::string out = path("tuned");
  const std::string command = "sensitivity " + map +
                              " --preset paper --param reward.cover --delta 0.5 --steps 30 "
                              "--set training.demo_pretrain=3 -o " + out;
  CommandResult r = runHcppBinary(command + " --init general");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string table = readAll(out + "/table.md");
  EXPECT_NE(table.find("30 training steps per variant, each fine-tuned from `"), std::string::npos)
      << table;
  EXPECT_NE(table.find("moe-d3qn-general.pt`"), std::string::npos) << table;
  // The shipped policy is evaluated before the first step, so 30 steps cannot lose its route.
  EXPECT_NE(table.find("| default | - | yes | 31/31 |"), std::string::npos) << table;
  const std::string run = readAll(out + "/runs/default.json");
  EXPECT_NE(run.find("\"demo_share\": 0.25"), std::string::npos);  // a fine-tune default

  CommandResult again = runHcppBinary(command + " --init general");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find("[3/3] reward.cover -50 %: kept from an earlier run"), std::string::npos)
      << again.err;
  const std::string copy = path("copy.pt");
  std::filesystem::copy_file(std::string(HCPP_SOURCE_DIR) + "/models/moe-d3qn-general.pt", copy);
  // Older than the runs: only the signature, not the file's time, can tell them apart.
  std::filesystem::last_write_time(
      copy, std::filesystem::last_write_time(out + "/table.md") - std::chrono::hours(24));
  CommandResult other = runHcppBinary(command + " --init " + copy);
  ASSERT_EQ(other.exit_code, 0) << other.err;
  EXPECT_EQ(other.err.find("kept from an earlier run"), std::string::npos) << other.err;
  EXPECT_NE(readAll(out + "/table.md").find("fine-tuned from `" + copy + "`"), std::string::npos);
  // From nothing is another study.
  CommandResult scratch = runHcppBinary(command);
  ASSERT_EQ(scratch.exit_code, 0) << scratch.err;
  EXPECT_EQ(scratch.err.find("kept from an earlier run"), std::string::npos) << scratch.err;
  EXPECT_EQ(readAll(out + "/table.md").find("fine-tuned"), std::string::npos);

  CommandResult unshipped =
      runHcppBinary("sensitivity " + map + " --algo dqn --init general -o " + path("s2"));
  EXPECT_EQ(unshipped.exit_code, 1);
  EXPECT_NE(unshipped.err.find("no general model is shipped for dqn"), std::string::npos)
      << unshipped.err;
  EXPECT_FALSE(std::filesystem::exists(path("s2")));
}

TEST_F(SensitivityCli, BadArguments) {
  const std::string map = write("tiny.map", "B.1\n.21\n");
  CommandResult not_numeric = runHcppBinary("sensitivity " + map + " --param env.distance -o " + path("s"));
  EXPECT_EQ(not_numeric.exit_code, 2);
  EXPECT_NE(not_numeric.err.find("--param env.distance: not a numeric setting"), std::string::npos);
  CommandResult classical = runHcppBinary("sensitivity " + map + " --algo tsp -o " + path("s"));
  EXPECT_EQ(classical.exit_code, 1);
  // Variants that could not change the table are usage errors, before any training.
  for (const auto& [args, message] :
       {std::pair<std::string, std::string>{" --param training.steps --steps 100",
                                            "training.steps is varied, and --steps would fix it"},
        {" --param reward.cover,reward.cover", "reward.cover is given twice"},
        {" --param export.altitude_m", "export.altitude_m only shapes exported files"},
        {" --preset paper --param uav.battery_wh",
         "uav.battery_wh is a setting of the physical UAV, which the paper's units"}}) {
    const CommandResult r = runHcppBinary("sensitivity " + map + args + " -o " + path("s"));
    EXPECT_EQ(r.exit_code, 1) << args << ": " << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(path("s")));
}

}  // namespace
}  // namespace hcpp::testing

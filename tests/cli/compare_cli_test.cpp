#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>

#include "cli_test_util.h"

namespace hcpp::testing {
namespace {

class CompareCli : public TempDirTest {};

TEST_F(CompareCli, ClassicalPlannersTableAndPicturesAndResume) {
  const std::string map = std::string(HCPP_SOURCE_DIR) + "/sample_data/scenarios/two_level.map";
  const std::string out = path("cmp");
  CommandResult r = runHcppBinary("compare " + map + " --preset paper --algos astar,tsp --seeds 2 -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string table = readAll(out + "/table.md");
  EXPECT_NE(table.find("| tsp | 2/2 | 47 | 0.6596 | 0.00 % |"), std::string::npos) << table;
  EXPECT_NE(table.find("| astar | 2/2 |"), std::string::npos) << table;
  EXPECT_NE(table.find("(paper)"), std::string::npos);
  // tsp's 47 moves (with a recharge) against the map's bound of 42 without one.
  EXPECT_NE(table.find("No complete route on this map has fewer than 42 moves, so no complete "
                       "route's coverage efficiency exceeds 0.7381"),
            std::string::npos)
      << table;
  const std::string csv = readAll(out + "/table.csv");
  EXPECT_NE(csv.find("two_level.map,tsp,2,47,47,47,"), std::string::npos) << csv;
  EXPECT_TRUE(std::filesystem::exists(out + "/two_level_tsp.png"));
  EXPECT_TRUE(std::filesystem::exists(out + "/runs/two_level__astar__s1.json"));

  // A second run keeps every finished run instead of redoing it.
  CommandResult again = runHcppBinary("compare " + map + " --preset paper --algos astar,tsp --seeds 2 -o " + out);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find("[4/4] two_level tsp seed 1: kept from an earlier run"),
            std::string::npos)
      << again.err;

  // A run's record damaged since (cut short, or not a record) is run again, not fatal.
  const std::string record = out + "/runs/two_level__tsp__s1.json";
  const std::string intact = readAll(record);
  for (const std::string& damaged : {intact.substr(0, 100), std::string("{}\n")}) {
    write("damaged.json", damaged);
    std::filesystem::copy_file(path("damaged.json"), record,
                               std::filesystem::copy_options::overwrite_existing);
    CommandResult redone =
        runHcppBinary("compare " + map + " --preset paper --algos astar,tsp --seeds 2 -o " + out);
    ASSERT_EQ(redone.exit_code, 0) << redone.err;
    EXPECT_EQ(redone.err.find("[4/4] two_level tsp seed 1: kept"), std::string::npos) << redone.err;
    EXPECT_EQ(nlohmann::json::parse(readAll(record))["route"]["metrics"],
              nlohmann::json::parse(intact)["route"]["metrics"]);
  }

  // --only-finished writes the tables from what is there and runs nothing.
  CommandResult tables =
      runHcppBinary("compare " + map + " --preset paper --algos astar,ga,tsp --seeds 2 --only-finished -o " + out);
  ASSERT_EQ(tables.exit_code, 0) << tables.err;
  EXPECT_NE(tables.err.find("two_level ga seed 1: not run (--only-finished)"), std::string::npos)
      << tables.err;
  EXPECT_NE(tables.out.find(": 4 of 6 runs in "), std::string::npos) << tables.out;
  EXPECT_NE(tables.out.find("(2 not run: --only-finished)"), std::string::npos) << tables.out;
  const std::string partial = readAll(out + "/table.md");
  EXPECT_NE(partial.find("| tsp | 2/2 | 47 |"), std::string::npos) << partial;
  EXPECT_EQ(partial.find("| ga |"), std::string::npos) << partial;
  EXPECT_FALSE(std::filesystem::exists(out + "/runs/two_level__ga__s0.json"));

  // Other settings make the earlier runs stale: they are redone, not reused.
  CommandResult changed =
      runHcppBinary("compare " + map + " --preset paper --algos tsp --seeds 1 --set reward.repeat=-3 -o " + out);
  ASSERT_EQ(changed.exit_code, 0) << changed.err;
  EXPECT_EQ(changed.err.find("kept from an earlier run"), std::string::npos) << changed.err;
}

// ALGO+beam:W rows plan with the model the plain ALGO row trained (one training for both) and
// are never worse than it; a search on a classical planner or without the plain row is refused.
TEST_F(CompareCli, BeamRowsReuseThePlainRowsModel) {
  const std::string map = std::string(HCPP_SOURCE_DIR) + "/sample_data/scenarios/two_level.map";
  const std::string out = path("beam");
  CommandResult r = runHcppBinary("compare " + map +
                                  " --preset paper --algos d3qn,d3qn+beam:4 --seeds 1 --steps 1200"
                                  " -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("[2/2] two_level d3qn+beam:4 seed 0: training"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out + "/models/two_level__d3qn+beam:4__s0.pt"));
  const std::string csv = readAll(out + "/table.csv");
  EXPECT_NE(csv.find("two_level.map,d3qn+beam:4,1,"), std::string::npos) << csv;
  const auto covered = [&](const std::string& algo) {
    const std::string run = readAll(out + "/runs/two_level__" + algo + "__s0.json");
    const std::size_t at = run.find("\"covered\":");
    return std::stoi(run.substr(at + 10));
  };
  EXPECT_GE(covered("d3qn+beam:4"), covered("d3qn"));

  CommandResult classical =
      runHcppBinary("compare " + map + " --algos tsp+beam:4 -o " + path("c2"));
  EXPECT_EQ(classical.exit_code, 1);
  EXPECT_NE(classical.err.find("needs a learned algorithm"), std::string::npos) << classical.err;
  CommandResult alone = runHcppBinary("compare " + map +
                                      " --preset paper --algos dqn+beam:4 --steps 100 -o " +
                                      path("c3"));
  EXPECT_EQ(alone.exit_code, 2);
  EXPECT_NE(alone.err.find("list dqn before it in --algos"), std::string::npos) << alone.err;
}

// --init fine-tunes every learned row from the shipped model with the fine-tune defaults, says
// so in the table, and a run tuned from another model file is not kept.
TEST_F(CompareCli, InitFineTunesTheLearnedRows) {
  const std::string map = std::string(HCPP_SOURCE_DIR) + "/sample_data/scenarios/two_level.map";
  const std::string out = path("tuned");
  const std::string command = "compare " + map +
                              " --preset paper --algos tsp,moe-d3qn --seeds 1 --steps 30 --set "
                              "training.demo_pretrain=3 -o " + out + " --init ";
  CommandResult r = runHcppBinary(command + "general");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string table = readAll(out + "/table.md");
  EXPECT_NE(table.find("learned algorithms fine-tuned from `"), std::string::npos) << table;
  EXPECT_NE(table.find("moe-d3qn-general.pt` for 30 steps each"), std::string::npos) << table;
  // The shipped policy is evaluated before the first step, so 30 steps cannot lose its route.
  EXPECT_NE(table.find("| moe-d3qn | 1/1 |"), std::string::npos) << table;
  const std::string run = readAll(out + "/runs/two_level__moe-d3qn__s0.json");
  EXPECT_NE(run.find("\"demo_share\":0.25"), std::string::npos);  // a fine-tune default

  CommandResult again = runHcppBinary(command + "general");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find("[2/2] two_level moe-d3qn seed 0: kept from an earlier run"),
            std::string::npos)
      << again.err;
  const std::string copy = path("copy.pt");
  std::filesystem::copy_file(std::string(HCPP_SOURCE_DIR) + "/models/moe-d3qn-general.pt", copy);
  // Older than the runs: only the signature, not the file's time, can tell them apart.
  std::filesystem::last_write_time(
      copy, std::filesystem::last_write_time(out + "/table.md") - std::chrono::hours(24));
  CommandResult other = runHcppBinary(command + copy);
  ASSERT_EQ(other.exit_code, 0) << other.err;
  EXPECT_NE(other.err.find("[2/2] two_level moe-d3qn seed 0: training"), std::string::npos)
      << other.err;
  EXPECT_NE(readAll(out + "/table.md").find("fine-tuned from `" + copy + "`"), std::string::npos);

  CommandResult classical =
      runHcppBinary("compare " + map + " --algos tsp --init general -o " + path("c1"));
  EXPECT_EQ(classical.exit_code, 1);
  EXPECT_NE(classical.err.find("no algorithm in --algos trains"), std::string::npos)
      << classical.err;
  CommandResult unshipped =
      runHcppBinary("compare " + map + " --algos dqn --init general -o " + path("c2"));
  EXPECT_EQ(unshipped.exit_code, 1);
  EXPECT_NE(unshipped.err.find("no general model is shipped for dqn"), std::string::npos)
      << unshipped.err;
  EXPECT_FALSE(std::filesystem::exists(path("c1")));
  EXPECT_FALSE(std::filesystem::exists(path("c2")));
}

TEST_F(CompareCli, BadArguments) {
  const std::string map = std::string(HCPP_SOURCE_DIR) + "/sample_data/scenarios/two_level.map";
  CommandResult unknown = runHcppBinary("compare " + map + " --algos astar,nope -o " + path("c"));
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_NE(unknown.err.find("'nope' is not an algorithm"), std::string::npos) << unknown.err;
  // Two maps of one file name would write one set of runs: refused, both named.
  std::filesystem::create_directory(path("other"));
  const std::string twin = path("other/two_level.map");
  std::filesystem::copy_file(map, twin);
  CommandResult twins =
      runHcppBinary("compare " + map + " " + twin + " --algos tsp -o " + path("c"));
  EXPECT_EQ(twins.exit_code, 1);
  EXPECT_NE(twins.err.find("share the name 'two_level'"), std::string::npos) << twins.err;
  EXPECT_FALSE(std::filesystem::exists(path("c")));
  const std::string file = write("file.txt", "x");
  CommandResult is_file = runHcppBinary("compare " + map + " --algos tsp -o " + file);
  EXPECT_EQ(is_file.exit_code, 2);
  EXPECT_NE(is_file.err.find("is a file; give a folder"), std::string::npos) << is_file.err;
  CommandResult missing =
      runHcppBinary("compare " + path("none.map") + " --algos tsp -o " + path("c"));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(path("c")));
}

}  // namespace
}  // namespace hcpp::testing

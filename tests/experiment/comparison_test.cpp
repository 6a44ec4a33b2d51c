// The comparison's runs: each finished one kept in OUT/runs/ and reused by the resume rule, only
// what is kept with only_finished, a changed setting runs again, an interrupt stops the rest.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <string>
#include <vector>

#include "../planner/paper_settings.h"
#include "../scratch_dir.h"
#include "../tiny_map.h"
#include "experiment/comparison.h"
#include "grid/errors.h"
#include "grid/map_format.h"
#include "solve/solve.h"

namespace hcpp::experiment {
namespace {

using hcpp::testing::ScratchDirTest;

const char* const kMap = hcpp::testing::kTinyMapText;

// What the callbacks said, one line per event: "started 1/4 tiny tsp 0", "kept ...", ...
struct Log {
  std::vector<std::string> lines;
  ComparisonCallbacks callbacks() {
    ComparisonCallbacks c;
    const auto line = [this](const char* what) {
      return [this, what](const RunKey& k) {
        lines.push_back(std::string(what) + " " + std::to_string(k.index) + "/" +
                        std::to_string(k.total) + " " + k.map_stem + " " + k.algo + " " +
                        std::to_string(k.seed));
      };
    };
    c.run_started = line("started");
    c.run_kept = line("kept");
    c.run_skipped = line("skipped");
    c.run_finished = [line](const RunKey& k, const RunRecord&) { line("finished")(k); };
    c.run_interrupted = [line](const RunKey& k, bool) { line("interrupted")(k); };
    return c;
  }
  std::vector<std::string> outcomes() const {  // the lines other than "started"
    std::vector<std::string> out;
    for (const std::string& l : lines) {
      if (l.rfind("started", 0) != 0) out.push_back(l);
    }
    return out;
  }
};

class Comparison : public ScratchDirTest {
 protected:
  void SetUp() override {
    ScratchDirTest::SetUp();
    solve::registerAllPlanners();
    std::filesystem::create_directories(dir_ / "runs");
    std::filesystem::create_directories(dir_ / "models");
  }
  ComparisonRequest request(const std::vector<std::string>& algos) const {
    ComparisonRequest r;
    r.maps = {&map_};
    r.map_paths = {"maps/tiny.map"};
    for (const std::string& a : algos) r.algos.push_back({a, a, 0});
    r.seeds = 2;
    r.planner = planner::paperSettings();
    r.settings_tree = {{"note", "the tree"}};
    r.output_dir = dir_.string();
    return r;
  }
  const grid::TaskMap map_ = grid::parseMap(kMap, "tiny.map");
};

TEST_F(Comparison, FinishedRunsAreKeptAndReused) {
  Log first;
  const ComparisonResult fresh =
      runComparison(request({"tsp", "astar"}), planner::StopCondition(), first.callbacks());
  EXPECT_EQ(first.lines.front(), "started 1/4 tiny tsp 0");
  EXPECT_EQ(first.outcomes(),
            (std::vector<std::string>{"finished 1/4 tiny tsp 0", "finished 2/4 tiny tsp 1",
                                      "finished 3/4 tiny astar 0", "finished 4/4 tiny astar 1"}));
  EXPECT_EQ(fresh.total, 4);
  EXPECT_EQ(fresh.visited, 4);
  EXPECT_FALSE(fresh.interrupted);
  ASSERT_EQ(fresh.maps.size(), 1u);
  EXPECT_EQ(fresh.maps[0].map_path, "maps/tiny.map");
  EXPECT_GT(fresh.maps[0].min_moves, 0);
  ASSERT_EQ(fresh.maps[0].rows.size(), 2u);
  EXPECT_EQ(fresh.maps[0].rows[0].algo, "tsp");
  ASSERT_EQ(fresh.maps[0].rows[0].runs.size(), 2u);
  EXPECT_EQ(fresh.maps[0].rows[0].runs[1].route.seed, 1u);
  EXPECT_EQ(fresh.maps[0].rows[0].runs[0].route.settings, request({}).settings_tree);
  EXPECT_TRUE(std::filesystem::exists(path("runs/tiny__astar__s1.json")));
  EXPECT_TRUE(std::filesystem::exists(path("runs/run_state.json")));

  // The same request again keeps every run, with the same routes.
  Log again;
  const ComparisonResult kept =
      runComparison(request({"tsp", "astar"}), planner::StopCondition(), again.callbacks());
  EXPECT_EQ(again.outcomes(),
            (std::vector<std::string>{"kept 1/4 tiny tsp 0", "kept 2/4 tiny tsp 1",
                                      "kept 3/4 tiny astar 0", "kept 4/4 tiny astar 1"}));
  EXPECT_EQ(grid::routeToJson(kept.maps[0].rows[1].runs[0].route),
            grid::routeToJson(fresh.maps[0].rows[1].runs[0].route));

  // only_finished runs nothing: ga has no row.
  ComparisonRequest tables = request({"tsp", "ga"});
  tables.only_finished = true;
  Log partial;
  const ComparisonResult from_kept =
      runComparison(tables, planner::StopCondition(), partial.callbacks());
  EXPECT_EQ(partial.outcomes(),
            (std::vector<std::string>{"kept 1/4 tiny tsp 0", "kept 2/4 tiny tsp 1",
                                      "skipped 3/4 tiny ga 0", "skipped 4/4 tiny ga 1"}));
  ASSERT_EQ(from_kept.maps[0].rows.size(), 1u);
  EXPECT_EQ(from_kept.maps[0].rows[0].algo, "tsp");
  EXPECT_FALSE(std::filesystem::exists(path("runs/tiny__ga__s0.json")));

  // Another settings tree makes the kept runs stale: they run again.
  ComparisonRequest changed = request({"tsp"});
  changed.seeds = 1;
  changed.settings_tree = {{"note", "another tree"}};
  Log redone;
  runComparison(changed, planner::StopCondition(), redone.callbacks());
  EXPECT_EQ(redone.outcomes(), (std::vector<std::string>{"finished 1/1 tiny tsp 0"}));
}

TEST_F(Comparison, AnInterruptStopsTheRestAndKeepsNothingOfIt) {
  const std::atomic<bool> cancel{true};
  Log log;
  const ComparisonResult result =
      runComparison(request({"ga", "tsp"}), planner::StopCondition(&cancel), log.callbacks());
  EXPECT_EQ(log.lines,
            (std::vector<std::string>{"started 1/4 tiny ga 0", "interrupted 1/4 tiny ga 0"}));
  EXPECT_TRUE(result.interrupted);
  EXPECT_EQ(result.visited, 1);
  ASSERT_EQ(result.maps.size(), 1u);  // every map is in the result, for its table
  EXPECT_TRUE(result.maps[0].rows.empty());
  EXPECT_FALSE(std::filesystem::exists(path("runs/tiny__ga__s0.json")));
}

// A beam row plans with the model its plain row trained; without one it is refused.
TEST_F(Comparison, ABeamRowNeedsThePlainRowsModel) {
  ComparisonRequest beam = request({});
  beam.algos = {{"d3qn+beam:2", "d3qn", 2}};
  try {
    runComparison(beam, planner::StopCondition());
    FAIL() << "a beam row without a model ran";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("list d3qn before it in --algos"), std::string::npos)
        << e.what();
  }
}

TEST(ComparisonNames, MapStemIsTheFileNameWithoutItsFolderAndExtension) {
  EXPECT_EQ(mapStem("sample_data/scenarios/two_level.map"), "two_level");
  EXPECT_EQ(mapStem("field.tif"), "field");
}

}  // namespace
}  // namespace hcpp::experiment

// The comparison's table.md and table.csv, its figures' data and the sensitivity table, on a
// small hand-made set of results.
#include <gtest/gtest.h>

#include "experiment/run_record.h"
#include "experiment/sensitivity.h"
#include "experiment/tables.h"
#include "grid/errors.h"
#include "planner/settings.h"

namespace hcpp::experiment {
namespace {

struct Figures {
  int path_length;
  double efficiency, redundancy, energy, plan_seconds;
  int recharges, violations, turns, passes, manoeuvres;
  double transit_over_sprayed;
  grid::RouteStatus status;
};

RunRecord run(std::uint64_t seed, const Figures& f) {
  RunRecord r;
  r.route.seed = seed;
  r.route.status = f.status;
  r.route.planning_seconds = f.plan_seconds;
  grid::RouteMetrics& m = r.route.metrics;
  m.path_length = f.path_length;
  m.coverage_efficiency = f.efficiency;
  m.redundancy_rate = f.redundancy;
  m.coverage_rate = 1.0;
  m.energy_used = f.energy;
  m.recharges = f.recharges;
  m.priority_violations = f.violations;
  m.turns = f.turns;
  m.passes = f.passes;
  m.manoeuvres = f.manoeuvres;
  m.transit_over_sprayed = f.transit_over_sprayed;
  m.flight_time_s = 12.0 * f.path_length;  // 12 s a move
  m.sorties = f.recharges + 1;
  return r;
}

// Two seeds of tsp that differ, one of astar, on the paper's two-level map; a second map with no
// finished run.
std::vector<MapResults> results() {
  MapResults two_level;
  two_level.map_path = "maps/two_level.map";
  two_level.min_moves = 42;
  two_level.max_efficiency = 31.0 / 42;
  two_level.rows.push_back(
      {"tsp",
       {run(0, {47, 0.6596, 0.0, 50.0, 0.012, 1, 0, 10, 6, 8, 0.25, grid::RouteStatus::Complete}),
        run(1, {51, 0.6078, 0.125, 54.0, 0.014, 1, 0, 12, 6, 10, 0.3,
                grid::RouteStatus::Incomplete})}});
  two_level.rows.push_back({"astar",
                            {run(0, {60, 0.5167, 0.4194, 60.5, 0.5, 0, 2, 20, 9, 15, 0.5,
                                     grid::RouteStatus::Complete})}});
  MapResults other;
  other.map_path = "other.map";
  return {two_level, other};
}

TEST(CompareTables, MarkdownOfMediansRangesBoundsAndThePapersRows) {
  const std::string expected =
      "# hcpp compare\n\n"
      "Median [range] over the seeds run of 0..1 (the complete column counts them) per "
      "algorithm; learned algorithms trained for 60000 steps each; coverage efficiency over the "
      "complete runs only (an incomplete route's is no measure of it). Rows marked (paper) are "
      "the paper's figures on its own maps.\n"
      "\n## maps/two_level.map\n\n"
      "No complete route on this map has fewer than 42 moves, so no complete route's coverage "
      "efficiency exceeds 0.7381 (recharge trips not counted; see `hcpp info`).\n\n"
      "| algorithm | complete | path length | coverage efficiency | redundancy | coverage | "
      "recharges | energy | priority violations | plan time (s) | training time (s) | turns "
      "(U-turn once) | heading changes | passes | transit over sprayed | flight time (min) | "
      "sorties |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n"
      "| tsp | 1/2 | 49 [47-51] | 0.6596 | 6.25 % [0.00-12.50] | 100.0 % | 1 | "
      "52.0 [50.0-54.0] | 0 | 0.013 [0.012-0.014] | 0.0 | 9 [8-10] | 11 [10-12] | 6 | "
      "27.50 % [25.00-30.00] | 9.8 [9.4-10.2] | 2 |\n"
      "| astar | 1/1 | 60 | 0.5167 | 41.94 % | 100.0 % | 0 | 60.5 | 2 | 0.500 | 0.0 | 15 | 20 | "
      "9 | 50.00 % | 12.0 | 1 |\n"
      "| moe-d3qn (paper) | - | - | 0.8378 | 3.23 % | - | - | - | - | - | - | - | - | - | - | - |\n"
      "| astar (paper) | - | - | - | 41.94 % | - | - | - | - | - | - | - | - | - | - | - |\n"
      "| ga (paper) | - | - | - | 38.71 % | - | - | - | - | - | - | - | - | - | - | - |\n"
      "\n## other.map\n\n"
      "No complete route on this map has fewer than 0 moves, so no complete route's coverage "
      "efficiency exceeds 0.0000 (recharge trips not counted; see `hcpp info`).\n\n"
      "| algorithm | complete | path length | coverage efficiency | redundancy | coverage | "
      "recharges | energy | priority violations | plan time (s) | training time (s) | turns "
      "(U-turn once) | heading changes | passes | transit over sprayed | flight time (min) | "
      "sorties |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  EXPECT_EQ(compareMarkdown(results(), 2, 60000), expected);
}

// A field no planner covers (the paper's battery on a real field): its bound line is of routes
// that do not exist there, so the table says why the runs stopped, and shows no efficiency.
TEST(CompareTables, AMapWithNoCompleteRunSaysWhyAndShowsNoEfficiency) {
  MapResults field;
  field.map_path = "field.tif";
  field.min_moves = 23309;
  field.max_efficiency = 0.9786;
  RunRecord stranded =
      run(0, {776, 0.3209, 0.0964, 1739.4, 0.2, 21, 0, 95, 56, 78, 0.05,
              grid::RouteStatus::Incomplete});
  stranded.route.status_message = "22562 task cells cannot be covered: beyond battery range";
  field.rows.push_back({"swath", {stranded}});
  const std::string md = compareMarkdown({field}, 1, 0);
  EXPECT_NE(md.find("**No run on this map is complete.** swath seed 0: 22562 task cells cannot "
                    "be covered: beyond battery range.\n"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| swath | 0/1 | 776 | n/a | 9.64 % |"), std::string::npos) << md;
  // A map with a complete run has no such line.
  EXPECT_EQ(compareMarkdown(results(), 2, 0).find("No run on this map"), std::string::npos);
}

TEST(CompareTables, NoTrainingBudgetIsNamedWithoutALearnedRow) {
  const std::string md = compareMarkdown(results(), 2, 0);
  EXPECT_EQ(md.find("learned algorithms"), std::string::npos) << md;
  EXPECT_NE(md.find("(the complete column counts them) per algorithm; coverage efficiency over"),
            std::string::npos)
      << md;
}

TEST(CompareTables, CsvOfMedians) {
  EXPECT_EQ(compareCsv(results()),
            "map,algorithm,seeds,path_length,path_length_min,path_length_max,coverage_efficiency,"
            "coverage_efficiency_min,coverage_efficiency_max,redundancy_rate,coverage_rate,"
            "recharges,energy,priority_violations,complete_runs,plan_seconds,train_seconds,"
            "heading_changes,"
            "passes,transit_over_sprayed,manoeuvres,flight_time_min,sorties\n"
            "maps/two_level.map,tsp,2,49,47,51,0.6337,0.6078,0.6596,0.0625,1,1,52,0,1,0.013,0,11,"
            "6,0.275,9,9.8,2\n"
            "maps/two_level.map,astar,1,60,60,60,0.5167,0.5167,0.5167,0.4194,1,0,60.5,2,1,0.5,0,20,"
            "9,0.5,15,12,1\n");
}

TEST(CompareTables, PapersRowsOnlyOnThePapersMaps) {
  EXPECT_NE(paperRows("three_level").find("| moe-d3qn (paper) | - | - | 0.8261 | 5.26 % |"),
            std::string::npos);
  EXPECT_EQ(paperRows("field"), "");
}

TEST(CompareFigures, ThePictureShowsTheFirstRunOfTheMedianLength) {
  std::vector<RunRecord> runs = results()[0].rows[0].runs;
  // Two seeds: the median 49 is no run's length, so the first run is shown.
  EXPECT_EQ(medianRun(runs).route.seed, 0u);
  RunRecord third = runs[1];
  third.route.seed = 2;
  runs.push_back(third);  // lengths 47, 51, 51: median 51, first at seed 1
  EXPECT_EQ(medianRun(runs).route.seed, 1u);
}

TEST(CompareFigures, RewardCurvesOfTheLearnedRowsFirstRun) {
  MapResults map = results()[0];
  RunRecord learned = run(0, {40, 0.7, 0, 0, 0, 0, 0, 0, 0, 0, 0, grid::RouteStatus::Complete});
  learned.curve_steps = {10, 20, 30};
  learned.curve_rewards = {-4, 2, 8};
  RunRecord second = learned;
  second.curve_rewards = {100, 100, 100};  // only the first run is drawn
  map.rows.push_back({"moe-d3qn", {learned, second}});
  const std::vector<RewardCurve> curves = rewardCurves(map);
  ASSERT_EQ(curves.size(), 1u);  // the classical rows have no curve
  EXPECT_EQ(curves[0].algo, "moe-d3qn");
  EXPECT_TRUE(curves[0].emphasised);
  EXPECT_EQ(curves[0].steps, (std::vector<double>{10, 20, 30}));
  EXPECT_EQ(curves[0].rewards, (std::vector<double>{-4, -1, 2}));
}

TEST(RunRecordFile, RoundTripsThroughJson) {
  RunRecord r = results()[0].rows[0].runs[1];
  r.route.planner = "tsp";
  r.route.planners = {"tsp"};
  r.train_seconds = 12.5;
  r.curve_steps = {5, 9};
  r.curve_rewards = {-1.5, 3};
  const RunRecord back = runRecordFromJson(runRecordToJson(r), "r.json");
  EXPECT_EQ(grid::routeToJson(back.route), grid::routeToJson(r.route));
  EXPECT_DOUBLE_EQ(back.train_seconds, 12.5);
  EXPECT_EQ(back.curve_steps, r.curve_steps);
  EXPECT_EQ(back.curve_rewards, r.curve_rewards);
  // A record of a classical run written without the training fields still reads.
  nlohmann::json bare = runRecordToJson(r);
  bare.erase("train_seconds");
  bare.erase("curve_steps");
  EXPECT_DOUBLE_EQ(runRecordFromJson(bare, "r.json").train_seconds, 0);
  EXPECT_TRUE(runRecordFromJson(bare, "r.json").curve_steps.empty());
}

TEST(Sensitivity, VariantsMoveEachSettingBothWays) {
  planner::PlannerSettings settings;
  grid::SettingsRegistry registry;
  planner::registerPlannerSettings(registry, settings);
  settings.reward.cover = 10;
  settings.reward.repeat = -2;
  const std::vector<SensitivityVariant> variants =
      sensitivityVariants(registry, "reward.cover,,reward.repeat", 0.3);
  ASSERT_EQ(variants.size(), 5u);
  EXPECT_EQ(variants[0].name, "default");
  EXPECT_EQ(variants[0].tag, "default");
  EXPECT_EQ(variants[1].name, "reward.cover +30 %");
  EXPECT_DOUBLE_EQ(variants[1].value, 13);
  EXPECT_EQ(variants[1].tag, "reward.cover_plus");
  EXPECT_EQ(variants[2].name, "reward.cover -30 %");
  EXPECT_DOUBLE_EQ(variants[2].value, 7);
  EXPECT_EQ(variants[2].tag, "reward.cover_minus");
  // A negative weight moved by +30 % is lower: its files are named by where it went.
  EXPECT_EQ(variants[3].name, "reward.repeat +30 %");
  EXPECT_DOUBLE_EQ(variants[3].value, -2.6);
  EXPECT_EQ(variants[3].tag, "reward.repeat_minus");
  EXPECT_EQ(variants[4].tag, "reward.repeat_plus");
  EXPECT_THROW(sensitivityVariants(registry, "energy.units", 0.3), InputError);
}

TEST(Sensitivity, TableHeadAndRows) {
  EXPECT_EQ(sensitivityTableHead("moe-d3qn", "two_level.map", 0.3, 0, 800),
            "# hcpp sensitivity: moe-d3qn on two_level.map\n\n"
            "One setting at a time moved by +-30 %; seed 0, 800 training steps per variant; "
            "greedy routes, no repair.\n\n"
            "| variant | value | complete | covered | coverage efficiency | redundancy | path "
            "length |\n|---|---|---|---|---|---|---|\n");
  grid::Route route;
  route.status = grid::RouteStatus::Complete;
  route.metrics.covered = 31;
  route.metrics.task_cells = 31;
  route.metrics.coverage_efficiency = 31.0 / 47;
  route.metrics.redundancy_rate = 1.0 / 31;
  route.metrics.path_length = 47;
  EXPECT_EQ(sensitivityTableRow({"default", "", 0, "default"}, route),
            "| default | - | yes | 31/31 | 0.6596 | 3.23 % | 47 |\n");
  route.status = grid::RouteStatus::Incomplete;
  route.metrics.covered = 30;
  EXPECT_EQ(sensitivityTableRow({"reward.cover +30 %", "reward.cover", 13.0000001, "x"}, route),
            "| reward.cover +30 % | 13 | no | 30/31 | n/a (incomplete) | 3.23 % | 47 |\n");
}

}  // namespace
}  // namespace hcpp::experiment

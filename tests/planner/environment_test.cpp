#include "../planner/paper_settings.h"
#include "planner/environment.h"

#include <gtest/gtest.h>

#include <cmath>

#include "grid/errors.h"
#include "grid/map_format.h"

namespace hcpp::planner {
namespace {

using grid::Cell;
using grid::Move;
using grid::StepEvent;

// Settings where only the term under test is non-zero, so each expectation is exact.
PlannerSettings quiet() {
  PlannerSettings s = paperSettings();
  s.reward = RewardSettings{0, 0, 0, 0, 0, 0, 0, 0, 0};
  s.energy.battery_capacity = 1000;
  s.energy.k_load = 0;
  s.energy.k_wind = 0;
  return s;
}

grid::TaskMap map(const char* text) { return grid::parseMap(text, "test.map"); }

TEST(Environment, CoverRewardAndStateUpdate) {
  const grid::TaskMap m = map("S1.\n...\n");
  PlannerSettings s = quiet();
  s.reward.cover = 10;
  s.reward.completion = 100;
  Environment env(m, s, 1);
  EXPECT_EQ(env.currentLevel(), 1);
  const StepResult r = env.step(Move::E);
  EXPECT_DOUBLE_EQ(r.reward, 10 + 100);
  EXPECT_TRUE(r.done);
  EXPECT_EQ(r.termination, Termination::Complete);
  EXPECT_TRUE(env.isCovered({0, 1}));
  EXPECT_EQ(env.trajectory().back().event, StepEvent::Cover);
  EXPECT_DOUBLE_EQ(env.payload(), s.energy.payload_capacity - s.energy.dose_per_cell);
}

TEST(Environment, PriorityRuleLowerLevelIsNotCoveredEarly) {
  const grid::TaskMap m = map("S21\n");
  PlannerSettings s = quiet();
  s.reward.early = -3;
  Environment env(m, s, 1);
  StepResult r = env.step(Move::E);  // level 2 while level 1 is open
  EXPECT_DOUBLE_EQ(r.reward, -3);
  EXPECT_FALSE(env.isCovered({0, 1}));
  EXPECT_EQ(env.trajectory().back().event, StepEvent::Early);
  EXPECT_EQ(env.currentLevel(), 1);
  env.step(Move::E);  // covers level 1
  EXPECT_EQ(env.currentLevel(), 2);
  env.step(Move::W);  // now level 2 is current and gets covered
  EXPECT_TRUE(env.isCovered({0, 1}));
  EXPECT_EQ(env.termination(), Termination::Complete);
  EXPECT_EQ(env.toRoute("test").metrics.priority_violations, 0);
}

TEST(Environment, RepeatAndNonTaskPenalties) {
  const grid::TaskMap m = map("S11\n...\n");
  PlannerSettings s = quiet();
  s.reward.repeat = -2;
  s.reward.non_task = -1;
  Environment env(m, s, 1);
  env.step(Move::E);
  EXPECT_DOUBLE_EQ(env.step(Move::S).reward, -1);  // non-task ground
  EXPECT_DOUBLE_EQ(env.step(Move::N).reward, -2);  // back onto the covered cell
  EXPECT_EQ(env.trajectory().back().event, StepEvent::Repeat);
}

TEST(Environment, DistanceGuidanceRewardsApproach) {
  const grid::TaskMap m = map("S...1\n");
  PlannerSettings s = quiet();
  s.reward.distance = 2;
  Environment env(m, s, 1);
  EXPECT_DOUBLE_EQ(env.nearestTaskDistance(), 4);
  EXPECT_DOUBLE_EQ(env.step(Move::E).reward, 2 * (4 - 3));
  EXPECT_DOUBLE_EQ(env.step(Move::W).reward, 2 * (3 - 4));
}

TEST(Environment, GeodesicDistanceGoesAroundObstacles) {
  const grid::TaskMap m = map("S#1\n.#.\n...\n");
  PlannerSettings s = quiet();
  s.env.distance = "geodesic";
  Environment geodesic(m, s, 1);
  EXPECT_NEAR(geodesic.nearestTaskDistance(), 2 + 2 * std::sqrt(2.0), 1e-9);
  s.env.distance = "euclidean";
  Environment euclidean(m, s, 1);
  EXPECT_DOUBLE_EQ(euclidean.nearestTaskDistance(), 2);
}

TEST(Environment, EnergyWithPayloadAndDiagonals) {
  const grid::TaskMap m = map("S..\n..1\n");
  PlannerSettings s = quiet();
  s.energy.e_base = 1.5;
  s.energy.k_load = 0.1;
  s.energy.payload_capacity = 10;
  s.reward.energy = -1;
  Environment env(m, s, 1);
  const StepResult r = env.step(Move::SE);
  const double expected = (1.5 + 0.1 * 10) * std::sqrt(2.0);
  EXPECT_NEAR(env.trajectory().back().energy, expected, 1e-12);
  EXPECT_NEAR(r.reward, -expected, 1e-12);
  EXPECT_NEAR(env.battery(), 1000 - expected, 1e-12);
}

TEST(Environment, HeadwindFromEachSide) {
  const grid::TaskMap m = map("...\n.S.\n..1\n");
  PlannerSettings s = quiet();
  s.energy.e_base = 1;
  s.energy.k_wind = 0.5;
  s.energy.wind_speed = 4;
  struct Case {
    double from_deg;
    Move into_wind;
    Move with_wind;
  };
  for (const Case& c : {Case{0, Move::N, Move::S}, Case{90, Move::E, Move::W},
                        Case{180, Move::S, Move::N}, Case{270, Move::W, Move::E}}) {
    s.energy.wind_from_deg = c.from_deg;
    Environment env(m, s, 1);
    EXPECT_NEAR(env.moveEnergy(c.into_wind, 0), 1 + 0.5 * 4, 1e-12) << c.from_deg;
    EXPECT_NEAR(env.moveEnergy(c.with_wind, 0), 1, 1e-12) << c.from_deg;
    // A crosswind move has no headwind component.
    const Move cross = static_cast<Move>((grid::moveIndex(c.into_wind) + 2) % 8);
    EXPECT_NEAR(env.moveEnergy(cross, 0), 1, 1e-12) << c.from_deg;
  }
  // Diagonal into a northerly wind: headwind is 4 / sqrt(2) over a sqrt(2) move.
  s.energy.wind_from_deg = 0;
  Environment env(m, s, 1);
  EXPECT_NEAR(env.moveEnergy(Move::NE, 0), std::sqrt(2.0) + 0.5 * 4, 1e-12);
}

TEST(Environment, NoiseIsSeededAndDeterministic) {
  const grid::TaskMap m = map("S....\n....1\n");
  PlannerSettings s = quiet();
  s.energy.noise_sigma = 0.3;
  Environment a(m, s, 42), b(m, s, 42), c(m, s, 43);
  for (Move mv : {Move::E, Move::E, Move::SE}) {
    a.step(mv);
    b.step(mv);
    c.step(mv);
  }
  EXPECT_EQ(a.battery(), b.battery());
  EXPECT_NE(a.battery(), c.battery());
}

TEST(Environment, CollisionAndBoundaryEndTheEpisode) {
  const grid::TaskMap m = map("S#1\n...\n");
  PlannerSettings s = quiet();
  s.reward.collision = -50;
  Environment env(m, s, 1);
  StepResult r = env.step(Move::E);
  EXPECT_TRUE(r.done);
  EXPECT_EQ(r.termination, Termination::Collision);
  EXPECT_DOUBLE_EQ(r.reward, -50);
  EXPECT_EQ(env.toRoute("t").status, grid::RouteStatus::Crashed);
  Environment edge(m, s, 1);
  EXPECT_EQ(edge.step(Move::N).termination, Termination::Collision);
}

TEST(Environment, StepLimitAndNoProgress) {
  const grid::TaskMap m = map("S....\n....1\n");
  PlannerSettings s = quiet();
  s.env.t_max = 3;
  Environment limited(m, s, 1);
  for (int i = 0; i < 4; ++i) limited.step(i % 2 ? Move::W : Move::E);
  EXPECT_EQ(limited.termination(), Termination::StepLimit);

  s.env.t_max = 100;
  s.env.n_max = 2;
  Environment idle(m, s, 1);
  idle.step(Move::E);
  idle.step(Move::E);  // not back home: landing there would count as a recharge, i.e. progress
  EXPECT_FALSE(idle.done());
  idle.step(Move::W);
  EXPECT_EQ(idle.termination(), Termination::NoProgress);
}

TEST(Environment, BatteryDepletionInAgentMode) {
  const grid::TaskMap m = map("B.....1\n");
  PlannerSettings s = quiet();
  s.env.recharge = "agent";
  s.energy.battery_capacity = 2.5;
  s.reward.depletion = -40;
  Environment env(m, s, 1);
  EXPECT_FALSE(env.step(Move::E).done);
  EXPECT_FALSE(env.step(Move::E).done);
  const StepResult r = env.step(Move::E);
  EXPECT_EQ(r.termination, Termination::Depleted);
  EXPECT_DOUBLE_EQ(r.reward, -40);
}

TEST(Environment, AgentModeRechargesOnlyWhenTheAgentFliesToAStation) {
  const grid::TaskMap m = map("B.1.11\n");
  PlannerSettings s = quiet();
  s.env.recharge = "agent";
  s.energy.battery_capacity = 4.5;
  Environment env(m, s, 1);
  env.step(Move::E);
  env.step(Move::E);  // covers, battery 2.5
  EXPECT_NEAR(env.battery(), 2.5, 1e-12);
  EXPECT_EQ(env.recharges(), 0);
  env.step(Move::W);
  env.step(Move::W);  // back on the station
  EXPECT_EQ(env.trajectory().back().event, StepEvent::Recharge);
  EXPECT_DOUBLE_EQ(env.battery(), 4.5);
  EXPECT_EQ(env.recharges(), 1);
}

TEST(Environment, AutoModeFliesToTheStationBeforeTheBatteryRunsOut) {
  // Both ends together need more than one battery; the station is off the way between them.
  const grid::TaskMap m = map("11.S.11\n...C...\n");
  PlannerSettings s = quiet();
  s.energy.battery_capacity = 7;
  s.energy.safety_margin = 0;
  Environment env(m, s, 1);
  bool trip_seen = false;
  PathFinder paths(m);
  for (int i = 0; i < 40 && !env.done(); ++i) {
    Cell target{0, 6};
    for (Cell c : {Cell{0, 0}, Cell{0, 1}, Cell{0, 5}}) {
      if (!env.isCovered(c)) {
        target = c;
        break;
      }
    }
    env.step(paths.shortestPath(env.position(), target).front());
    if (!env.trajectory().empty() && env.trajectory().back().to_station) {
      trip_seen = true;
      EXPECT_TRUE(m.isStation(env.position()));
    }
  }
  EXPECT_TRUE(trip_seen);
  EXPECT_EQ(env.termination(), Termination::Complete);
  EXPECT_GE(env.recharges(), 1);
  for (const grid::RouteStep& step : env.trajectory()) EXPECT_GE(step.battery, 0.0);
}

TEST(Environment, CellsBeyondBatteryRangeAreLeftOutNotChased) {
  // 8 cells out and 8 back do not fit in a battery of 12.
  const grid::TaskMap m = map("B1......1\n");
  PlannerSettings s = quiet();
  s.energy.battery_capacity = 12;
  s.energy.safety_margin = 0;
  Environment env(m, s, 1);
  ASSERT_EQ(env.unreachableTaskCells().size(), 1u);
  EXPECT_EQ(env.unreachableTaskCells()[0], (Cell{0, 8}));
  env.step(Move::E);
  EXPECT_EQ(env.termination(), Termination::Complete);
  EXPECT_EQ(env.toRoute("t").status, grid::RouteStatus::Incomplete);
}

TEST(Environment, OnlyStationsAFlightCanGetToCount) {
  // Energy 1 per cell. B -> C at col 5 is 5, C -> C at col 18 is 13: a battery of 12 flies the
  // first hop but not the second, so the cell at col 19, one cell from the far station, is out.
  const grid::TaskMap m = map("B.1..C............C1\n");
  PlannerSettings s = quiet();
  s.energy.battery_capacity = 12;
  s.energy.safety_margin = 0;
  Environment short_legs(m, s, 1);
  ASSERT_EQ(short_legs.unreachableTaskCells().size(), 1u);
  EXPECT_EQ(short_legs.unreachableTaskCells()[0], (Cell{0, 19}));
  EXPECT_TRUE(short_legs.isReachable({0, 2}));
  short_legs.step(Move::E);
  short_legs.step(Move::E);
  ASSERT_EQ(short_legs.termination(), Termination::Complete);
  const std::string reason = short_legs.toRoute("t").status_message;
  EXPECT_NE(reason.find("1 in range only of stations the UAV cannot get to"), std::string::npos)
      << reason;
  EXPECT_NE(reason.find("station at row 0, col 18"), std::string::npos) << reason;
  EXPECT_EQ(reason.find("beyond battery range"), std::string::npos) << reason;

  s.energy.battery_capacity = 14;  // now the 13-cell hop fits
  const Environment long_legs(m, s, 1);
  EXPECT_TRUE(long_legs.unreachableTaskCells().empty());
}

TEST(Environment, ReturnPathsAvoidTheHeadwindWhenCheaper) {
  PlannerSettings s = quiet();
  s.energy.e_base = 1;
  s.energy.k_wind = 1;
  s.energy.wind_speed = 5;
  s.energy.wind_from_deg = 270;  // from the west: flying west is into the wind
  const grid::TaskMap m = map("B..1\n");
  Environment env(m, s, 1);
  // Three cells west into a 5 m/s wind: 3 * (1 + 5).
  EXPECT_NEAR(env.returnEnergyBound({0, 3}, 0), 18, 1e-9);
  EXPECT_DOUBLE_EQ(env.stationDistance({0, 3}), 3);
}

TEST(Environment, UnreachableCellsAreReportedAndDoNotBlockCompletion) {
  const grid::TaskMap m = map("S1.###\n...#2#\n...###\n");
  Environment env(m, quiet(), 1);
  ASSERT_EQ(env.unreachableTaskCells().size(), 1u);
  EXPECT_EQ(env.unreachableTaskCells()[0], (Cell{1, 4}));
  env.step(Move::E);
  EXPECT_EQ(env.termination(), Termination::Complete);
  EXPECT_EQ(env.toRoute("t").status, grid::RouteStatus::Incomplete);
}

TEST(Environment, RefusesADoseLargerThanTheTank) {
  const grid::TaskMap m = map("S1\n");
  PlannerSettings s = quiet();
  s.energy.dose_per_cell = 20;
  // Settings no flight can have, whatever the map holds: a bad input (exit 2), refused before any
  // planning, as `hcpp config check` refuses the same settings (issue 16).
  EXPECT_THROW(Environment(m, s, 1), InputError);
}

TEST(Environment, ResetRestoresTheStart) {
  const grid::TaskMap m = map("S11\n");
  Environment env(m, quiet(), 1);
  env.step(Move::E);
  env.reset(1);
  EXPECT_EQ(env.position(), m.start());
  EXPECT_FALSE(env.isCovered({0, 1}));
  EXPECT_EQ(env.steps(), 0);
  EXPECT_TRUE(env.trajectory().empty());
}

}  // namespace
}  // namespace hcpp::planner

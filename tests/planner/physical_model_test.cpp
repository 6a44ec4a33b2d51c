// The physical UAV model (energy.units = si, the default): Eq. 7 in Wh from the spec sheet, the
// dose from L/ha and the cell area, turns, the home base, the final landing and honest outcomes.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <string>
#include <vector>

#include "grid/errors.h"
#include "grid/map_format.h"
#include "grid/route.h"
#include "planner/energy_model.h"
#include "planner/environment.h"
#include "planner/load_search.h"
#include "planner/metrics.h"
#include "planner/planner.h"
#include "planner/validator.h"

namespace hcpp::planner {
namespace {

using grid::Move;

grid::TaskMap mapWithCells(const char* text, double cell_m) {
  grid::TaskMap map = grid::parseMap(text, "si.map");
  map.geo().cell_size = cell_m;
  return map;
}

// 12 rows of 28 task cells at 11 m beside the start: with a 400 Wh battery the battery, not the
// tank, ends every sortie.
grid::TaskMap batteryLimitedField() {
  std::string text = "S" + std::string(29, '.') + "\n";
  for (int r = 0; r < 12; ++r) text += "." + std::string(28, '1') + ".\n";
  return mapWithCells(text.c_str(), 11.0);
}

PlanResult plan(const std::string& planner, const grid::TaskMap& map,
                const PlannerSettings& settings) {
  PlanningProblem problem;
  problem.map = &map;
  problem.settings = settings;
  return makePlanner(planner)->plan(problem, StopCondition());
}

TEST(EnergyModel, PowerFromTheSpecSheetTimesTheMoveDuration) {
  const PlannerSettings s;  // the T40 defaults
  const EnergyModel model(s.energy, s.uav, 10.0);
  ASSERT_TRUE(model.physical());
  EXPECT_DOUBLE_EQ(model.batteryCapacity(), 1566.0);
  EXPECT_DOUBLE_EQ(model.tankCapacity(), 40.0);
  // 15 L/ha on 10 m x 10 m = 0.01 ha.
  EXPECT_NEAR(model.dosePerCell(), 0.15, 1e-12);
  // Empty: 1566 Wh over 18 min is 5220 W; full: over 7 min, 13 422.9 W.
  const double empty_w = 5220.0;
  const double full_w = 13422.9;
  // A 10 m spraying move at 7 m/s, empty, no turn.
  EXPECT_NEAR(model.moveEnergy(Move::E, 0.0, true, 0.0), empty_w * (10.0 / 7.0) / 3600.0, 1e-9);
  // Full tank, transit at 10 m/s, diagonal.
  EXPECT_NEAR(model.moveEnergy(Move::NE, 40.0, false, 0.0),
              full_w * (std::sqrt(2.0) * 10.0 / 10.0) / 3600.0, 1e-9);
  // A reversal adds uav.turn_s_per_180 seconds, a right angle half of that.
  EXPECT_NEAR(model.moveSeconds(Move::E, true, 180.0) - model.moveSeconds(Move::E, true, 0.0), 4.0,
              1e-12);
  EXPECT_NEAR(model.moveSeconds(Move::E, true, 90.0) - model.moveSeconds(Move::E, true, 0.0), 2.0,
              1e-12);
  EXPECT_NEAR(model.moveEnergy(Move::E, 0.0, true, 90.0) - model.moveEnergy(Move::E, 0.0, true, 0),
              empty_w * 2.0 / 3600.0, 1e-9);
}

// uav.load_l: each sortie takes off with that many litres, at the spec sheet's power per litre
// (the full-tank power belongs to uav.tank_l), and more than the tank holds is refused.
TEST(EnergyModel, APartialLoadIsWhatASortieCarriesAtTheSamePowerPerLitre) {
  PlannerSettings s;
  s.uav.load_l = 25.0;
  const EnergyModel partial(s.energy, s.uav, 10.0);
  EXPECT_DOUBLE_EQ(partial.tankCapacity(), 25.0);
  const EnergyModel full(PlannerSettings{}.energy, PlannerSettings{}.uav, 10.0);
  EXPECT_DOUBLE_EQ(partial.moveEnergy(Move::E, 25.0, true, 0.0),
                   full.moveEnergy(Move::E, 25.0, true, 0.0));
  EXPECT_LT(partial.moveEnergy(Move::E, partial.tankCapacity(), true, 0.0),
            full.moveEnergy(Move::E, full.tankCapacity(), true, 0.0));
  s.uav.load_l = 41.0;
  try {
    EnergyModel(s.energy, s.uav, 10.0);
    FAIL() << "a load over the tank was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("uav.load_l"), std::string::npos) << e.what();
  }
}

TEST(EnergyModel, TurnAnglesAndHeadwind) {
  EXPECT_DOUBLE_EQ(turnDegrees(-1, Move::S), 0.0);  // a take-off
  EXPECT_DOUBLE_EQ(turnDegrees(grid::moveIndex(Move::N), Move::N), 0.0);
  EXPECT_DOUBLE_EQ(turnDegrees(grid::moveIndex(Move::N), Move::E), 90.0);
  EXPECT_DOUBLE_EQ(turnDegrees(grid::moveIndex(Move::NW), Move::NE), 90.0);
  EXPECT_DOUBLE_EQ(turnDegrees(grid::moveIndex(Move::N), Move::S), 180.0);
  EXPECT_DOUBLE_EQ(turnDegrees(grid::moveIndex(Move::W), Move::SE), 135.0);
  PlannerSettings s;
  s.energy.wind_speed = 5.0;
  s.energy.wind_from_deg = 90.0;  // from the east
  const EnergyModel model(s.energy, s.uav, 10.0);
  EXPECT_NEAR(model.headwind(Move::E), 5.0, 1e-12);
  EXPECT_NEAR(model.headwind(Move::W), 0.0, 1e-12);
  // 200 W per m/s of headwind over the move's 10/7 s.
  EXPECT_NEAR(model.moveEnergy(Move::E, 0.0, true, 0.0) - model.moveEnergy(Move::N, 0.0, true, 0),
              200.0 * 5.0 * (10.0 / 7.0) / 3600.0, 1e-9);
}

TEST(EnergyModel, ImpossibleUavsAreRefusedWithTheSettingNamed) {
  PlannerSettings s;
  s.uav.tank_l = 0.1;  // less than one 20 m cell's 0.6 L
  try {
    EnergyModel(s.energy, s.uav, 20.0);
    FAIL() << "a tank smaller than one cell's dose was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("uav.tank_l"), std::string::npos) << e.what();
  }
  s = PlannerSettings{};
  s.uav.hover_min_empty = 18;
  s.uav.hover_min_full = 30;
  EXPECT_THROW(EnergyModel(s.energy, s.uav, 20.0), InputError);
  s = PlannerSettings{};
  s.uav.power_full_w = 100;
  EXPECT_THROW(EnergyModel(s.energy, s.uav, 20.0), InputError);
}

TEST(EnergyModel, FlightTimesFromASpecSheetGiveThePowers) {
  PlannerSettings s;
  s.uav.battery_wh = 1000;
  s.uav.hover_min_empty = 20;  // 3000 W
  s.uav.hover_min_full = 10;   // 6000 W
  const EnergyModel model(s.energy, s.uav, 7.0);
  // 7 m at 7 m/s is one second.
  EXPECT_NEAR(model.moveEnergy(Move::N, 0.0, true, 0.0), 3000.0 / 3600.0, 1e-9);
  EXPECT_NEAR(model.moveEnergy(Move::N, 40.0, true, 0.0), 6000.0 / 3600.0, 1e-9);
  EXPECT_NEAR(model.moveEnergy(Move::N, 20.0, true, 0.0), 4500.0 / 3600.0, 1e-9);
  // One time alone is refused, naming the one missing, rather than ignored.
  s.uav.hover_min_empty = 0;
  try {
    EnergyModel(s.energy, s.uav, 7.0);
    FAIL() << "hover_min_full alone was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(
        std::string(e.what()).find("uav.hover_min_full is set but uav.hover_min_empty is not"),
        std::string::npos)
        << e.what();
  }
}

TEST(HomeBase, AMapWithoutStationsHasOneAtItsStart) {
  const grid::TaskMap map = mapWithCells("S11\n.11\n", 11.0);
  ASSERT_FALSE(map.hasExplicitStations());
  ASSERT_EQ(map.stations().size(), 1u);
  EXPECT_EQ(map.stations()[0], map.start());
  EXPECT_TRUE(map.isStation(map.start()));
  // Written and read back, it is the same map.
  EXPECT_EQ(grid::parseMap(grid::formatMap(map), "again.map"), map);
}

class PhysicalPlanners : public ::testing::TestWithParam<std::string> {};

// 23 cells of 11 m with a 2 L tank (11 cells of 0.18 L each) need several sorties. Every planner
// must cover them, land at the end and pass the validator, with the metrics a user plans with.
TEST_P(PhysicalPlanners, CompleteLandedAndValidWithSorties) {
  const grid::TaskMap map = mapWithCells(
      "S.........\n"
      ".1111222..\n"
      ".1111222..\n"
      ".11#1222..\n"
      "..........\n",
      11.0);
  PlannerSettings s;
  s.uav.tank_l = 2.0;  // 0.18 L per cell: 11 cells per tank
  const PlanResult result = plan(GetParam(), map, s);
  ASSERT_EQ(result.status, PlanStatus::Complete) << result.message;
  const grid::Route& route = result.route;
  EXPECT_EQ(route.energy_units, "si");
  const ValidationReport report = validateRoute(map, route, s);
  EXPECT_TRUE(report.ok()) << (report.ok() ? "" : report.problems.front());
  // The last sortie lands at home, and landing is no recharge.
  EXPECT_TRUE(map.isStation(route.steps.back().cell));
  EXPECT_NE(route.steps.back().event, grid::StepEvent::Recharge);
  const grid::RouteMetrics& m = route.metrics;
  const int cells = map.taskCellCount();
  EXPECT_GE(m.sorties, (cells + 10) / 11);  // the tank alone needs this many
  EXPECT_EQ(m.sorties, m.recharges + 1);
  // The litres a mission sprays: the sprayer runs from the edge where the flight enters a
  // sprayed cell to the edge where it leaves, so a diagonal leg puts down its length.
  const double dose = 15.0 * 11 * 11 / 10000.0;
  double litres = 0, sortie_litres = 0;
  bool last_sprayed = false;
  for (const grid::RouteStep& step : route.steps) {
    const bool sprays = step.event == grid::StepEvent::Cover;
    const double move = 0.5 * dose * grid::moveLength(step.move) * (last_sprayed + sprays);
    litres += move;
    sortie_litres += move;
    last_sprayed = sprays;
    if (step.event == grid::StepEvent::Recharge) {
      EXPECT_LE(sortie_litres, 2.0 + 1e-9) << "a sortie sprays more than its tank";
      sortie_litres = 0;
    }
  }
  EXPECT_LE(sortie_litres, 2.0 + 1e-9);
  EXPECT_NEAR(m.sprayed_l, litres, 1e-9);
  EXPECT_GE(m.sprayed_l, cells * dose - 1e-9);
  // Flight time: every move at its speed, plus the turns.
  double seconds = 0;
  for (const grid::RouteStep& step : route.steps) {
    const double metres = grid::moveLength(step.move) * 11.0;
    seconds += metres / (step.event == grid::StepEvent::Cover ? 7.0 : 10.0);
  }
  EXPECT_NEAR(m.flight_time_s, seconds + 4.0 * m.turn_angle_deg / 180.0, 1e-6);
  EXPECT_GT(m.turns, 0);
  // Never below the reserve before landing: 20 % of 1566 Wh.
  for (const grid::RouteStep& step : route.steps) EXPECT_GE(step.battery, 0.2 * 1566.0 - 1e-6);
}

// A battery-limited field: loading less than a tank leaves each sortie lighter, so it sprays
// more and the field needs fewer sorties; the route takes off with the load and validates.
TEST_P(PhysicalPlanners, LoadingLessThanATankSavesSortiesWhenTheBatteryLimits) {
  const grid::TaskMap map = batteryLimitedField();
  PlannerSettings s;
  s.uav.battery_wh = 400;  // a few minutes of flight: far less than a tank's 220 cells a sortie
  const PlanResult full = plan(GetParam(), map, s);
  s.uav.load_l = 10;
  const PlanResult light = plan(GetParam(), map, s);
  ASSERT_EQ(full.status, PlanStatus::Complete) << full.message;
  ASSERT_EQ(light.status, PlanStatus::Complete) << light.message;
  EXPECT_DOUBLE_EQ(light.route.initial_payload, 10.0);
  EXPECT_TRUE(validateRoute(map, light.route, s).ok());
  EXPECT_LT(light.route.metrics.sorties, full.route.metrics.sorties);
  EXPECT_LT(light.route.metrics.flight_time_s, full.route.metrics.flight_time_s);
}

// With a battery for a few dozen moves, the flights home cross cells still to spray: they are
// flown with the valve closed (at the transit speed the return bound assumes), so no landing
// eats into the reserve.
TEST_P(PhysicalPlanners, FlightsHomeKeepTheValveClosedAndTheReserve) {
  const grid::TaskMap map = mapWithCells(
      "S111111111111111111111111\n"
      "1111111111111111111111111\n"
      "1111111111111111111111111\n",
      11.0);
  PlannerSettings s;
  s.uav.battery_wh = 400;
  s.uav.tank_l = 4;  // 22 cells a tank
  const PlanResult result = plan(GetParam(), map, s);
  ASSERT_EQ(result.status, PlanStatus::Complete) << result.message;
  EXPECT_GE(result.route.metrics.sorties, 3);
  EXPECT_TRUE(validateRoute(map, result.route, s).ok());
  for (const grid::RouteStep& step : result.route.steps) {
    EXPECT_GE(step.battery, 0.2 * 400 - 1e-6);
    if (step.to_station) {
      EXPECT_NE(step.event, grid::StepEvent::Cover);
    }
  }
}

TEST_P(PhysicalPlanners, ATinyBatteryIsAnIncompleteRouteWithTheReason) {
  const grid::TaskMap map = mapWithCells("S.......11\n..........\n", 11.0);
  PlannerSettings s;
  s.uav.battery_wh = 20;  // about 10 s of flight with a full tank
  const PlanResult result = plan(GetParam(), map, s);
  EXPECT_NE(result.status, PlanStatus::Complete);
  EXPECT_EQ(result.route.status, grid::RouteStatus::Incomplete);
  EXPECT_EQ(result.route.metrics.covered, 0);
  EXPECT_NE(result.route.status_message.find("beyond battery range"), std::string::npos)
      << result.route.status_message;
  EXPECT_NE(result.route.status_message.find("uav.battery_wh"), std::string::npos);
  EXPECT_TRUE(validateRoute(map, result.route, s).ok());
}

TEST_P(PhysicalPlanners, WalledOffCellsAreNamedAsSuch) {
  const grid::TaskMap map = mapWithCells("S.1.###\n....#1#\n....###\n", 11.0);
  const PlanResult result = plan(GetParam(), map, PlannerSettings{});
  EXPECT_EQ(result.route.status, grid::RouteStatus::Incomplete);
  EXPECT_NE(result.route.status_message.find("walled off by obstacles"), std::string::npos)
      << result.route.status_message;
  EXPECT_NE(result.route.status_message.find("row 1, col 5"), std::string::npos);
  // One of two task cells walled off: the start is not blamed.
  EXPECT_EQ(result.route.status_message.find("the start"), std::string::npos);
}

// A start in a pocket that most of the field cannot be reached from is named as the problem.
TEST_P(PhysicalPlanners, AStartCutOffFromMostOfTheFieldIsNamed) {
  const grid::TaskMap map = mapWithCells("S#111\n##111\n..111\n", 11.0);
  const PlanResult result = plan(GetParam(), map, PlannerSettings{});
  EXPECT_EQ(result.route.metrics.covered, 0);
  EXPECT_NE(result.route.status_message.find("the start (row 0, col 0) is cut off from it"),
            std::string::npos)
      << result.route.status_message;
}

INSTANTIATE_TEST_SUITE_P(Classical, PhysicalPlanners, ::testing::Values("astar", "ga", "tsp"),
                         [](const auto& info) { return info.param; });

// uav.auto_load on a battery-limited field (the map above): the search settles on a lighter load
// than the tank, its route is faster than the full tank's and replays with the load it records.
TEST(LoadSearch, ALighterLoadIsChosenWhereTheBatteryEndsTheSorties) {
  const grid::TaskMap map = batteryLimitedField();
  PlanningProblem problem;
  problem.map = &map;
  problem.settings.uav.battery_wh = 400;
  problem.settings.uav.auto_load = true;
  const PlanResult full = makePlanner("swath")->plan(problem, StopCondition());
  ASSERT_EQ(full.status, PlanStatus::Complete) << full.message;
  std::vector<std::string> notes;
  const LoadSearchResult searched =
      planWithBestLoad(*makePlanner("swath"), problem, StopCondition(),
                       [&notes](const std::string& line) { notes.push_back(line); });
  ASSERT_EQ(searched.plan.status, PlanStatus::Complete) << searched.plan.message;
  EXPECT_GT(searched.load_l, 0.0);
  EXPECT_LT(searched.load_l, 40.0);
  EXPECT_DOUBLE_EQ(searched.plan.route.initial_payload, searched.load_l);
  EXPECT_LT(searched.plan.route.metrics.flight_time_s, full.route.metrics.flight_time_s);
  EXPECT_GT(searched.plans, 3);
  EXPECT_EQ(notes.size(), static_cast<std::size_t>(searched.plans));
  PlannerSettings flown = problem.settings;
  flown.uav.load_l = searched.load_l;
  EXPECT_TRUE(validateRoute(map, searched.plan.route, flown).ok());
  // Same problem, same load and route.
  const LoadSearchResult again = planWithBestLoad(*makePlanner("swath"), problem, StopCondition());
  EXPECT_EQ(again.load_l, searched.load_l);
  EXPECT_EQ(again.plan.route.steps.size(), searched.plan.route.steps.size());
}

// Nothing to search: one sortie covers the field, the paper's per-cell units have no litres, or
// the user stopped the search. The full tank's route is the answer, planned once.
TEST(LoadSearch, OneSortieThePapersUnitsOrAStopPlanOnceWithAFullTank) {
  const grid::TaskMap map = mapWithCells("S.11\n.111\n", 11.0);
  PlanningProblem problem;
  problem.map = &map;
  const LoadSearchResult one_sortie = planWithBestLoad(*makePlanner("swath"), problem, {});
  EXPECT_EQ(one_sortie.plans, 1);
  EXPECT_EQ(one_sortie.load_l, 0.0);
  EXPECT_EQ(one_sortie.plan.status, PlanStatus::Complete);

  const grid::TaskMap field = batteryLimitedField();
  problem.map = &field;
  problem.settings.uav.battery_wh = 400;
  std::atomic<bool> cancel{true};
  EXPECT_EQ(planWithBestLoad(*makePlanner("swath"), problem, StopCondition(&cancel)).plans, 1);
  problem.settings.energy.units = "cells";
  problem.settings.energy.battery_capacity = 150;
  const LoadSearchResult cells = planWithBestLoad(*makePlanner("swath"), problem, {});
  EXPECT_EQ(cells.plans, 1);
  EXPECT_EQ(cells.plan.status, PlanStatus::Complete) << cells.plan.message;
  EXPECT_GT(cells.plan.route.metrics.sorties, 1);
}

// A field beyond a full tank's range: the lighter load's longer range reaches it, so the search
// keeps that complete route over the full tank's incomplete one.
TEST(LoadSearch, ALighterLoadThatReachesWhatAFullTankCannotIsFound) {
  const std::string text = "B" + std::string(199, '.') + "111\n" + std::string(203, '.') + "\n";
  const grid::TaskMap map = mapWithCells(text.c_str(), 11.0);
  PlanningProblem problem;
  problem.map = &map;
  problem.settings.uav.auto_load = true;
  const PlanResult full = makePlanner("swath")->plan(problem, StopCondition());
  ASSERT_NE(full.status, PlanStatus::Complete);
  const LoadSearchResult searched = planWithBestLoad(*makePlanner("swath"), problem, {});
  ASSERT_EQ(searched.plan.status, PlanStatus::Complete) << searched.plan.message;
  EXPECT_GT(searched.load_l, 0.0);
  PlannerSettings flown = problem.settings;
  flown.uav.load_l = searched.load_l;
  EXPECT_TRUE(validateRoute(map, searched.plan.route, flown).ok());
}

// Loads below one cell's dose are never tried (the energy model refuses them): at 150 m cells a
// dose is 33.75 L, so only 34-40 L are; and a load_l given as well is refused by name.
TEST(LoadSearch, NoLoadBelowOneDoseAndNoLoadLBesideIt) {
  std::string text = "S" + std::string(9, '.') + "\n";
  for (int r = 0; r < 4; ++r) text += "." + std::string(9, '1') + "\n";
  const grid::TaskMap map = mapWithCells(text.c_str(), 130.0);  // 25.35 L a cell
  PlanningProblem problem;
  problem.map = &map;
  problem.settings.uav.auto_load = true;
  problem.settings.uav.battery_wh = 20000;
  const LoadSearchResult searched = planWithBestLoad(*makePlanner("tsp"), problem, {});
  // Any take-off must be able to spray a cell entered and left by diagonals: sqrt(2) doses.
  const double to_spray = 25.35 * std::sqrt(2.0);
  EXPECT_TRUE(searched.load_l == 0.0 || searched.load_l >= to_spray - 1e-9) << searched.load_l;
  EXPECT_GT(searched.plan.route.metrics.covered, 0);
  problem.settings.uav.load_l = 30;
  try {
    planWithBestLoad(*makePlanner("tsp"), problem, {});
    ADD_FAILURE() << "load_l beside auto_load was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("uav.load_l"), std::string::npos) << e.what();
  }
}

TEST(PhysicalValidator, CatchesATamperedFlightTimeAndUnits) {
  const grid::TaskMap map = mapWithCells("S.11\n.111\n", 11.0);
  const PlannerSettings s;
  const grid::Route good = plan("tsp", map, s).route;
  ASSERT_TRUE(validateRoute(map, good, s).ok());
  grid::Route time = good;
  time.metrics.flight_time_s *= 0.9;
  EXPECT_FALSE(validateRoute(map, time, s).ok());
  grid::Route energy = good;
  energy.steps[1].energy *= 0.5;
  EXPECT_FALSE(validateRoute(map, energy, s).ok());
  // The same route checked against the paper's per-cell settings is not that route.
  PlannerSettings paper;
  applyPaperPreset(paper);
  EXPECT_FALSE(validateRoute(map, good, paper).ok());
}

// swath.sprayer_off_transits: a move flown with the sprayer off over an unsprayed cell of the
// current level leaves it unsprayed (a transit) with the physical UAV, and marks the step; the
// validator accepts the mark only there, and route.json keeps it.
// The tank holds what the mission sprays: a move sprays half its length for each of its two
// cells that is sprayed, so diagonals put down sqrt(2) times an orthogonal move's litres.
TEST(SprayLitres, DiagonalMovesSprayTheirLengthAndTheTankKeepsTheWayOut) {
  const grid::TaskMap map = mapWithCells("S...\n.1..\n..1.\n...1\n", 10.0);
  PlannerSettings s;  // 15 L/ha: 0.15 L a 10 m cell
  const double dose = 0.15, tank = s.uav.tank_l;
  Environment env(map, s, 0);
  env.step(Move::SE);  // sprays (1, 1) from the corner it enters by: half a diagonal
  EXPECT_TRUE(env.isCovered({1, 1}));
  EXPECT_NEAR(env.payload(), tank - dose * std::sqrt(2.0) / 2, 1e-12);
  env.step(Move::SE);  // leaves (1, 1) and enters (2, 2), both by a diagonal
  EXPECT_NEAR(env.payload(), tank - dose * 1.5 * std::sqrt(2.0), 1e-12);
  env.step(Move::E);  // leaves (2, 2): its half of the move is sprayed, the rest is not
  EXPECT_NEAR(env.payload(), tank - dose * (1.5 * std::sqrt(2.0) + 0.5), 1e-12);
  env.returnToStation();  // leaves (3, 3) for another sortie
  const grid::Route route = env.toRoute("hand");
  const ValidationReport report = validateRoute(map, route, s);
  EXPECT_TRUE(report.ok()) << (report.ok() ? "" : report.problems.front());
  EXPECT_NEAR(route.metrics.sprayed_l, dose * (1.5 * std::sqrt(2.0) + 0.5), 1e-12);
  // A route that claims one dose a cell is refused.
  grid::Route lying = route;
  for (std::size_t i = 0; i < lying.steps.size(); ++i) {
    lying.steps[i].payload = tank - dose * (i == 0 ? 1 : 2);
  }
  EXPECT_FALSE(validateRoute(map, lying, s).ok());

  // The paper's units keep one dose per cell.
  PlannerSettings paper;
  paper.energy.units = "cells";
  Environment cells(map, paper, 0);
  cells.step(Move::SE);
  cells.step(Move::SE);
  cells.step(Move::E);
  EXPECT_NEAR(cells.payload(), paper.energy.payload_capacity - 2 * paper.energy.dose_per_cell,
              1e-12);

  EXPECT_NEAR(env.energyModel().litresToSpray(Move::E, false), dose * (0.5 + std::sqrt(0.5)),
              1e-12);
  EXPECT_NEAR(env.energyModel().litresToSpray(Move::E, true), dose * (1 + std::sqrt(0.5)), 1e-12);
  // A take-off must be able to spray a cell entered and left by diagonals (0.21 L here).
  PlannerSettings small = s;
  small.uav.tank_l = 0.2;
  EXPECT_THROW(EnergyModel(small.energy, small.uav, 10.0), InputError);
  // With 0.25 L: the first cell (0.075 L in) leaves 0.175 L, less than the second needs with
  // the way out of it kept (0.15 + 0.106 L), so it is flown over unsprayed and only the first
  // cell's half of the move is sprayed.
  small.uav.tank_l = 0.25;
  small.env.recharge = "agent";
  const grid::TaskMap row = mapWithCells("S11\n...\n", 10.0);
  Environment straight(row, small, 0);
  straight.step(Move::E);
  EXPECT_TRUE(straight.isCovered({0, 1}));
  EXPECT_NEAR(straight.payload(), 0.175, 1e-12);
  straight.step(Move::E);
  EXPECT_FALSE(straight.isCovered({0, 2}));
  EXPECT_NEAR(straight.payload(), 0.1, 1e-12);
}

TEST(SprayerOff, AMoveOverAnUnsprayedCellLeavesItForItsPass) {
  const grid::TaskMap map = mapWithCells("S11\n...\n", 11.0);
  const PlannerSettings s;
  Environment env(map, s, 0);
  env.step(Move::E, /*sprayer_off=*/true);
  EXPECT_FALSE(env.isCovered({0, 1}));
  EXPECT_EQ(env.trajectory().back().event, grid::StepEvent::Transit);
  EXPECT_TRUE(env.trajectory().back().sprayer_off);
  env.step(Move::E);
  EXPECT_TRUE(env.isCovered({0, 2}));
  env.step(Move::W);  // back over (0, 1), sprayer on: sprayed now
  EXPECT_TRUE(env.isCovered({0, 1}));
  EXPECT_FALSE(env.trajectory().back().sprayer_off);

  env.returnToStation();  // a UAV lands
  const grid::Route route = env.toRoute("hand");
  const ValidationReport report = validateRoute(map, route, s);
  EXPECT_TRUE(report.ok()) << (report.ok() ? "" : report.problems.front());
  // The mark where nothing would be sprayed (a covered cell) is refused.
  grid::Route lying = route;
  lying.steps.back().sprayer_off = true;
  EXPECT_FALSE(validateRoute(map, lying, s).ok());
  // Written and read back, the mark stays.
  grid::Route with_map = route;
  EXPECT_TRUE(grid::routeFromJson(grid::routeToJson(with_map), "r.json").steps[0].sprayer_off);
}

TEST(SprayerOff, SwathWithSprayerOffTransitsIsCompleteAndSpraysEveryCellOnce) {
  const grid::TaskMap map = batteryLimitedField();
  PlannerSettings s;
  s.uav.battery_wh = 400;
  s.swath.sprayer_off_transits = true;
  s.swath.sprayed_detour = 1.0;
  const PlanResult result = plan("swath", map, s);
  ASSERT_EQ(result.status, PlanStatus::Complete) << result.message;
  const grid::Route& route = result.route;
  EXPECT_TRUE(validateRoute(map, route, s).ok());
  ASSERT_GT(route.metrics.sorties, 1);
  int covers = 0, held_off = 0;
  for (const grid::RouteStep& step : route.steps) {
    covers += step.event == grid::StepEvent::Cover;
    held_off += step.sprayer_off;
  }
  EXPECT_EQ(covers, map.taskCellCount());  // every cell sprayed, none twice
  // Off by default: the same plan without it (and spraying on diagonals) marks no step.
  s.swath.sprayer_off_transits = false;
  s.swath.diagonal_spray = true;
  for (const grid::RouteStep& step : plan("swath", map, s).route.steps) {
    EXPECT_FALSE(step.sprayer_off);
  }
  EXPECT_GT(held_off, 0);  // the field's later sorties fly over unsprayed rows to their passes
}

// A diagonal's spray band does not fit the cells it crosses, so by default (swath.diagonal_spray
// false) swath holds the sprayer off on a diagonal transit over unsprayed cells and leaves them
// to their passes; only the move into a pass's first cell sprays whatever its direction.
TEST(SprayerOff, SwathSpraysNoDiagonalTransitsByDefault) {
  // The suite's map-1002: the way from level 2's first pass to its next crosses unsprayed cells
  // of level 2 by a diagonal.
  const grid::TaskMap map = mapWithCells(
      "....3.....\n"
      "..333.....\n"
      "..333.....\n"
      "...33..1..\n"
      ".......1..\n"
      "....11....\n"
      "....11....\n"
      "....111...\n"
      "........##\n"
      "#......222\n"
      "#.....2222\n"
      "#......22B\n",
      11.0);
  struct Counts {
    int diagonal_covers = 0, held_off = 0, held_off_orthogonal = 0;
  };
  auto count = [&](const PlannerSettings& s) {
    const PlanResult result = plan("swath", map, s);
    EXPECT_EQ(result.status, PlanStatus::Complete) << result.message;
    EXPECT_TRUE(validateRoute(map, result.route, s).ok());
    Counts c;
    int covers = 0;
    for (const grid::RouteStep& step : result.route.steps) {
      const bool diagonal = grid::isDiagonal(step.move);
      covers += step.event == grid::StepEvent::Cover;
      c.diagonal_covers += step.event == grid::StepEvent::Cover && diagonal;
      c.held_off += step.sprayer_off;
      c.held_off_orthogonal += step.sprayer_off && !diagonal;
    }
    EXPECT_EQ(covers, map.taskCellCount());  // every cell sprayed once
    return c;
  };
  PlannerSettings s;
  EXPECT_FALSE(s.swath.diagonal_spray);
  const Counts by_default = count(s);
  EXPECT_GT(by_default.held_off, 0);
  EXPECT_EQ(by_default.held_off_orthogonal, 0);
  s.swath.diagonal_spray = true;
  const Counts spraying = count(s);
  EXPECT_EQ(spraying.held_off, 0);
  EXPECT_LT(by_default.diagonal_covers, spraying.diagonal_covers);
}

}  // namespace
}  // namespace hcpp::planner

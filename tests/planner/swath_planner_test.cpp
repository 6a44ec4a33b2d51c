// The swath planner: the boustrophedon decomposition, straight serpentine passes, the priority
// order, pass-end sortie breaks, the stop condition, and the passes metric on hand-made routes.
#include <gtest/gtest.h>

#include <chrono>
#include <map>
#include <random>
#include <set>

#include "../planner/paper_settings.h"
#include "grid/map_format.h"
#include "planner/grid_paths.h"
#include "planner/metrics.h"
#include "planner/planner.h"
#include "planner/swath_planner.h"
#include "planner/validator.h"

namespace hcpp::planner {
namespace {

using grid::Cell;

PlanResult planSwath(const grid::TaskMap& map, const PlannerSettings& settings,
                     const StopCondition& stop = StopCondition()) {
  PlanningProblem problem;
  problem.map = &map;
  problem.settings = settings;
  return makePlanner("swath")->plan(problem, stop);
}

std::vector<std::uint8_t> everywhere(const grid::TaskMap& map) {
  return std::vector<std::uint8_t>(map.cellCount(), 1);
}

// Each field: consecutive lines, one run per line, each run overlapping the next; every cell of
// the level in exactly one pass.
void expectExactDecomposition(const grid::TaskMap& map, int level,
                              const std::vector<SwathField>& fields) {
  std::map<int, int> seen;
  for (const SwathField& f : fields) {
    EXPECT_EQ(f.level, level);
    ASSERT_GT(f.passes(), 0);
    for (int i = 0; i < f.passes(); ++i) {
      const auto [b, e] = f.runs[i];
      ASSERT_LE(b, e);
      if (i > 0) {
        const auto [pb, pe] = f.runs[i - 1];
        EXPECT_TRUE(b <= pe && pb <= e) << "passes " << i - 1 << " and " << i << " do not overlap";
      }
      for (int pos = b; pos <= e; ++pos) {
        const Cell c = f.cell(f.first_line + i, pos);
        ASSERT_TRUE(map.inBounds(c));
        EXPECT_EQ(map.level(c), level);
        ++seen[map.index(c)];
      }
    }
  }
  int level_cells = 0;
  for (int i = 0; i < map.cellCount(); ++i) {
    if (map.level(map.cellOf(i)) != level) continue;
    ++level_cells;
    EXPECT_EQ(seen[i], 1) << "cell " << i << " in " << seen[i] << " passes";
  }
  EXPECT_EQ(static_cast<int>(seen.size()), level_cells);
}

TEST(SwathDecomposition, CoversEveryCellOfEachLevelExactlyOnce) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 40; ++trial) {
    const int rows = 3 + static_cast<int>(rng() % 12), cols = 3 + static_cast<int>(rng() % 12);
    grid::TaskMap map(rows, cols, 3);
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        const int roll = static_cast<int>(rng() % 10);
        if (roll < 6) map.set({r, c}, grid::CellClass::priority(1 + roll % 3));
        if (roll == 9) map.set({r, c}, grid::CellClass::obstacle());
      }
    }
    for (int level = 1; level <= 3; ++level) {
      for (HeadingChoice choice :
           {HeadingChoice::Auto, HeadingChoice::Rows, HeadingChoice::Columns}) {
        expectExactDecomposition(map, level, decomposeLevel(map, level, everywhere(map), choice));
      }
    }
  }
}

TEST(SwathDecomposition, AutoPicksTheHeadingWithFewerPasses) {
  // Tall and narrow: 2 columns beat 9 rows.
  const grid::TaskMap tall =
      grid::parseMap("S...\n.11.\n.11.\n.11.\n.11.\n.11.\n.11.\n.11.\n.11.\n.11.\n", "tall.map");
  const std::vector<SwathField> fields =
      decomposeLevel(tall, 1, everywhere(tall), HeadingChoice::Auto);
  ASSERT_EQ(fields.size(), 1u);
  EXPECT_EQ(fields[0].heading, SwathHeading::Columns);
  EXPECT_EQ(fields[0].passes(), 2);
}

TEST(SwathDecomposition, AConcaveFieldIsSplitNotDoubleCovered) {
  // A U open to the north: two arms and the base are three boustrophedon cells along rows.
  const grid::TaskMap u = grid::parseMap(
      "S.......\n"
      ".11..11.\n"
      ".11..11.\n"
      ".11..11.\n"
      ".111111.\n",
      "u.map");
  const std::vector<SwathField> fields = decomposeLevel(u, 1, everywhere(u), HeadingChoice::Rows);
  EXPECT_EQ(fields.size(), 3u);
  expectExactDecomposition(u, 1, fields);

  PlannerSettings settings = paperSettings();
  settings.energy.battery_capacity = 1e6;  // one sortie
  settings.energy.dose_per_cell = 1e-3;
  settings.swath.heading = "rows";
  const PlanResult result = planSwath(u, settings);
  ASSERT_EQ(result.status, PlanStatus::Complete) << result.message;
  EXPECT_TRUE(validateRoute(u, result.route, settings).ok());
  // No cell sprayed twice (the environment sprays a cell once) and no zig-zag over sprayed
  // ground between the arms.
  EXPECT_EQ(result.route.metrics.covered, u.taskCellCount());
  EXPECT_LE(result.route.metrics.repeats, 1);
}

TEST(SwathPlanner, ARectangleIsFlownInStraightSerpentinePasses) {
  // 6 rows of 10: six east-west passes, joined by two 90-degree turns each; not one step wasted.
  std::string text = "S1111111111\n";
  for (int r = 1; r < 6; ++r) text += ".1111111111\n";
  const grid::TaskMap map = grid::parseMap(text, "rect.map");
  PlannerSettings settings = paperSettings();
  settings.energy.battery_capacity = 1e6;
  settings.energy.dose_per_cell = 1e-3;
  const PlanResult result = planSwath(map, settings);
  ASSERT_EQ(result.status, PlanStatus::Complete) << result.message;
  const ValidationReport report = validateRoute(map, result.route, settings);
  EXPECT_TRUE(report.ok()) << (report.ok() ? "" : report.problems.front());
  const grid::RouteMetrics& m = result.route.metrics;
  EXPECT_EQ(m.passes, 6);
  EXPECT_EQ(m.turns, 2 * (m.passes - 1));
  EXPECT_EQ(m.manoeuvres, m.passes - 1);  // one headland U-turn per join, as an operator counts
  EXPECT_DOUBLE_EQ(m.turn_angle_deg, 180.0 * (m.passes - 1));
  EXPECT_EQ(m.path_length, 60);
  EXPECT_EQ(m.repeats, 0);
  // Every pass is one row flown straight: all its moves but the first go the same way.
  for (const grid::RouteStep& s : result.route.steps) {
    EXPECT_TRUE(s.move == grid::Move::E || s.move == grid::Move::W || s.move == grid::Move::S)
        << grid::moveName(s.move);
  }
}

TEST(SwathPlanner, PriorityOrderHoldsAndRoutesValidate) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 10; ++trial) {
    grid::TaskMap map(14, 16, 3);
    for (int r = 0; r < 14; ++r) {
      for (int c = 0; c < 16; ++c) {
        const int roll = static_cast<int>(rng() % 12);
        if (roll < 7) map.set({r, c}, grid::CellClass::priority(1 + (r / 5 + c / 6 + roll) % 3));
        if (roll == 11) map.set({r, c}, grid::CellClass::obstacle());
      }
    }
    map.set({0, 0}, grid::CellClass::nonTask());
    map.setStart({0, 0});
    for (const bool physical : {false, true}) {
      PlannerSettings settings = physical ? PlannerSettings() : paperSettings();
      const PlanResult result = planSwath(map, settings);
      const ValidationReport report = validateRoute(map, result.route, settings);
      EXPECT_TRUE(report.ok()) << (report.ok() ? "" : report.problems.front());
      EXPECT_EQ(result.route.metrics.priority_violations, 0);
      EXPECT_EQ(result.route.metrics.covered + static_cast<int>(result.route.unreachable.size()),
                map.taskCellCount());
      // Covers never go back up a level.
      int level = 1;
      for (const grid::RouteStep& s : result.route.steps) {
        if (s.event != grid::StepEvent::Cover) continue;
        EXPECT_GE(s.level, level);
        level = s.level;
      }
    }
  }
}

TEST(SwathPlanner, SortiesEndAtPassEndsOnASmallBattery) {
  // 8 passes of 11 cells; the paper's battery (90) and tank (50 cells) cover about 3 a sortie.
  std::string text = "B...........\n";
  for (int r = 0; r < 8; ++r) text += ".11111111111\n";
  const grid::TaskMap map = grid::parseMap(text, "rows.map");
  const PlannerSettings settings = paperSettings();
  const PlanResult result = planSwath(map, settings);
  ASSERT_EQ(result.status, PlanStatus::Complete) << result.message;
  const ValidationReport report = validateRoute(map, result.route, settings);
  EXPECT_TRUE(report.ok()) << (report.ok() ? "" : report.problems.front());
  EXPECT_GE(result.route.metrics.recharges, 1);
  // Every pass (row) is sprayed within one sortie: no break in the middle of one.
  std::map<int, std::set<int>> sorties_of_row;
  for (const grid::RouteStep& s : result.route.steps) {
    if (s.event == grid::StepEvent::Cover) sorties_of_row[s.cell.row].insert(s.segment);
  }
  ASSERT_EQ(sorties_of_row.size(), 8u);
  for (const auto& [row, segments] : sorties_of_row) {
    EXPECT_EQ(segments.size(), 1u) << "row " << row << " is split across sorties";
  }
  EXPECT_EQ(result.route.metrics.passes, 8);
}

// With the physical UAV a turn costs flight time, and the transits are searched exactly in
// turns: out to a field across open ground and home again, each transit is an octile leg with
// at most one change of heading, so the route turns only onto and off its passes.
TEST(SwathPlanner, TransitsAcrossOpenGroundAreStraightLegs) {
  std::string text;
  for (int r = 0; r < 20; ++r) {
    std::string row(30, '.');
    if (r == 0) row[0] = 'S';
    if (r >= 14 && r <= 16) row.replace(22, 6, "111111");
    text += row + "\n";
  }
  grid::TaskMap map = grid::parseMap(text, "open.map");
  map.geo().cell_size = 11.0;
  PlannerSettings settings;  // the physical UAV
  settings.uav.battery_wh = 20000;
  settings.uav.tank_l = 200;
  const PlanResult result = planSwath(map, settings);
  ASSERT_EQ(result.status, PlanStatus::Complete) << result.message;
  const ValidationReport report = validateRoute(map, result.route, settings);
  EXPECT_TRUE(report.ok()) << (report.ok() ? "" : report.problems.front());
  const grid::RouteMetrics& m = result.route.metrics;
  EXPECT_EQ(m.sorties, 1);
  EXPECT_EQ(m.passes, 3);
  // Heading changes inside each transit (a maximal run of moves that spray nothing).
  int leg_changes = 0, worst_leg = 0;
  for (std::size_t i = 0; i < result.route.steps.size(); ++i) {
    const grid::RouteStep& s = result.route.steps[i];
    if (s.event == grid::StepEvent::Cover) {
      leg_changes = 0;
      continue;
    }
    if (i > 0 && result.route.steps[i - 1].event != grid::StepEvent::Cover &&
        result.route.steps[i - 1].move != s.move) {
      worst_leg = std::max(worst_leg, ++leg_changes);
    }
  }
  EXPECT_LE(worst_leg, 1);
  // Two U-turns between the passes, a turn onto the first and off the last, one in each leg.
  EXPECT_LE(m.manoeuvres, (m.passes - 1) + 4);
}

TEST(SwathPlanner, PassesLongerThanASortieAreSplitNotStranded) {
  // One row of 80 cells; a tank sprays 50: the pass must be split.
  const grid::TaskMap map =
      grid::parseMap("B" + std::string(80, '1') + "\n." + std::string(80, '.') + "\n", "long.map");
  PlannerSettings settings = paperSettings();
  settings.energy.battery_capacity = 400;
  const PlanResult result = planSwath(map, settings);
  ASSERT_EQ(result.status, PlanStatus::Complete) << result.message;
  EXPECT_TRUE(validateRoute(map, result.route, settings).ok());
  EXPECT_GE(result.route.metrics.recharges, 1);
}

TEST(SwathPlanner, StopConditionEndsPlanningSoon) {
  grid::TaskMap map(600, 600, 2);
  for (int r = 1; r < 600; ++r) {
    for (int c = 0; c < 600; ++c)
      map.set({r, c}, grid::CellClass::priority(1 + (r / 40 + c / 40) % 2));
  }
  map.setStart({0, 0});
  const PlannerSettings settings;
  const auto started = std::chrono::steady_clock::now();
  const PlanResult result = planSwath(map, settings, StopCondition(std::chrono::milliseconds(300)));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  EXPECT_LT(seconds, 5.0);
  EXPECT_EQ(result.status, PlanStatus::Incomplete);
  EXPECT_NE(result.message.find("time limit"), std::string::npos) << result.message;
}

TEST(SwathPlanner, SameMapSameRoute) {
  const grid::TaskMap map =
      grid::readMapFile(std::string(HCPP_SOURCE_DIR) + "/sample_data/scenarios/three_level.map");
  const PlannerSettings settings;
  const PlanResult a = planSwath(map, settings);
  const PlanResult b = planSwath(map, settings);
  EXPECT_EQ(grid::routeToJson(a.route)["steps"], grid::routeToJson(b.route)["steps"]);
}

// On a small map the planner flies several variants (headings, and transits that keep further off
// sprayed crop) and keeps the one with the fewest repeats among those within
// swath.repeat_tolerance of the fastest. Suite map 1010 (physical UAV): the fastest variant
// flies 303.3 s with 10 repeats; one 1.9 % slower has none.
TEST(SwathPlanner, FewerRepeatsWithinTheFlightTimeTolerance) {
  const grid::TaskMap map =
      grid::readMapFile(std::string(HCPP_SOURCE_DIR) + "/sample_data/scenarios/suite/map-1010.map");
  // One tour order, so that only the detour twins compete (the orders are tested below).
  PlannerSettings defaults;
  defaults.swath.tour_order = "near_first";
  PlannerSettings fastest = defaults;
  fastest.swath.repeat_tolerance = 0;
  const PlanResult quick = planSwath(map, fastest);
  PlannerSettings tight = defaults;
  tight.swath.repeat_tolerance = 0.001;
  const PlanResult close = planSwath(map, tight);
  const PlanResult kept = planSwath(map, defaults);
  for (const PlanResult* r : {&quick, &close, &kept}) {
    ASSERT_EQ(r->status, PlanStatus::Complete) << r->message;
    EXPECT_TRUE(validateRoute(map, r->route, defaults).ok());
  }
  EXPECT_GT(quick.route.metrics.repeats, 0);
  EXPECT_EQ(close.route.metrics.repeats, quick.route.metrics.repeats);
  EXPECT_LT(kept.route.metrics.repeats, quick.route.metrics.repeats);
  EXPECT_GT(kept.route.metrics.flight_time_s, quick.route.metrics.flight_time_s);
  EXPECT_LE(kept.route.metrics.flight_time_s,
            quick.route.metrics.flight_time_s * (1 + defaults.swath.repeat_tolerance));
}

// Separate 3 x 4 blocks of three levels, the base on the west edge, many sorties.
grid::TaskMap blocksWithTheBaseOnTheEdge() {
  std::string text = "cell_size 11\n";
  for (int r = 0; r < 36; ++r) {
    for (int c = 0; c < 60; ++c) {
      if (c == 0) {
        text += r == 18 ? 'S' : '.';
      } else {
        text += r % 4 == 3 || c % 5 == 0 ? '.' : static_cast<char>('1' + (r / 4 + 2 * (c / 5)) % 3);
      }
    }
    text += "\n";
  }
  return grid::parseMap(text, "blocks.map");
}

// Mean distance from the base of the first and the last third of a level's sprayed cells.
std::pair<double, double> firstAndLastThird(const grid::TaskMap& map, const grid::Route& route,
                                            int level) {
  std::vector<double> d;
  for (const grid::RouteStep& step : route.steps) {
    if (step.event == grid::StepEvent::Cover && map.level(step.cell) == level) {
      d.push_back(octileDistance(step.cell, map.start()));
    }
  }
  const std::size_t third = d.size() / 3;
  double first = 0, last = 0;
  for (std::size_t i = 0; i < third; ++i) {
    first += d[i] / third;
    last += d[d.size() - 1 - i] / third;
  }
  return {first, last};
}

TEST(SwathPlanner, FarFirstToursWorkBackTowardsTheBase) {
  const grid::TaskMap map = blocksWithTheBaseOnTheEdge();
  PlannerSettings settings;
  settings.uav.tank_l = 4;  // about 20 cells a sortie
  settings.swath.variant_limit = 0;
  // Transits that spray nothing, so that the cells are sprayed in the tour's order.
  settings.swath.sprayer_off_transits = true;
  for (const char* order : {"near_first", "far_first"}) {
    settings.swath.tour_order = order;
    const PlanResult r = planSwath(map, settings);
    ASSERT_EQ(r.status, PlanStatus::Complete) << r.message;
    EXPECT_TRUE(validateRoute(map, r.route, settings).ok());
    EXPECT_GT(r.route.metrics.sorties, 30);
    for (int level = 1; level <= 3; ++level) {
      const auto [first, last] = firstAndLastThird(map, r.route, level);
      if (std::string(order) == "far_first") {
        EXPECT_GT(first, last + 10) << order << " level " << level;
      } else if (level == 1) {
        EXPECT_LT(first, last) << order << " level " << level;  // from the base outwards
      }
    }
  }
}

// auto flies every order on small maps and keeps, per heading, the route with the fewest
// repeats within swath.repeat_tolerance of the fastest; on larger maps reversed alone.
TEST(SwathPlanner, AutoTourOrderKeepsFewerRepeatsWithinTheTolerance) {
  const grid::TaskMap map = blocksWithTheBaseOnTheEdge();
  PlannerSettings settings;
  settings.uav.tank_l = 4;
  settings.swath.repeat_tolerance = 0.05;
  std::map<std::string, PlanResult> by_order;
  for (const char* order : {"auto", "near_first", "reversed", "far_first"}) {
    settings.swath.tour_order = order;
    by_order[order] = planSwath(map, settings);
    ASSERT_EQ(by_order[order].status, PlanStatus::Complete) << by_order[order].message;
    EXPECT_TRUE(validateRoute(map, by_order[order].route, settings).ok());
  }
  const grid::RouteMetrics& automatic = by_order["auto"].route.metrics;
  const grid::RouteMetrics& reversed = by_order["reversed"].route.metrics;
  const grid::RouteMetrics& far_first = by_order["far_first"].route.metrics;
  const grid::RouteMetrics& near_first = by_order["near_first"].route.metrics;
  // The orders differ here, and auto keeps one of them.
  EXPECT_NE(reversed.repeats, far_first.repeats);
  EXPECT_NE(near_first.repeats, far_first.repeats);
  EXPECT_TRUE(automatic.repeats == reversed.repeats || automatic.repeats == far_first.repeats ||
              automatic.repeats == near_first.repeats);
  const grid::RouteMetrics* fastest = &near_first;
  for (const grid::RouteMetrics* m : {&reversed, &far_first}) {
    if (m->flight_time_s < fastest->flight_time_s) fastest = m;
  }
  EXPECT_LE(automatic.repeats, fastest->repeats);
  EXPECT_LE(automatic.flight_time_s,
            fastest->flight_time_s * (1 + settings.swath.repeat_tolerance) + 1e-9);

  settings.swath.variant_limit = 0;
  settings.swath.tour_order = "auto";
  const PlanResult large_auto = planSwath(map, settings);
  settings.swath.tour_order = "reversed";
  const PlanResult large_reversed = planSwath(map, settings);
  EXPECT_EQ(large_auto.route.steps.size(), large_reversed.route.steps.size());
  EXPECT_EQ(large_auto.route.metrics.repeats, large_reversed.route.metrics.repeats);
}

// The kept variant's settings make the kept route in one plan (the load search plans its probes
// with them).
TEST(SwathPlanner, TheKeptVariantAloneFliesTheKeptRoute) {
  const grid::TaskMap map = blocksWithTheBaseOnTheEdge();
  PlannerSettings settings;
  settings.uav.tank_l = 4;
  const PlanResult all = planSwath(map, settings);
  ASSERT_EQ(all.status, PlanStatus::Complete) << all.message;
  ASSERT_TRUE(all.kept_variant.has_value());
  EXPECT_EQ(all.kept_variant->swath.variant_limit, 0);
  EXPECT_NE(all.kept_variant->swath.tour_order, "auto");
  const PlanResult alone = planSwath(map, *all.kept_variant);
  ASSERT_EQ(alone.route.steps.size(), all.route.steps.size());
  for (std::size_t i = 0; i < all.route.steps.size(); ++i) {
    ASSERT_EQ(alone.route.steps[i].cell, all.route.steps[i].cell) << "step " << i;
    ASSERT_EQ(alone.route.steps[i].event, all.route.steps[i].event) << "step " << i;
  }
  EXPECT_DOUBLE_EQ(alone.route.metrics.flight_time_s, all.route.metrics.flight_time_s);
}

// The settings registry refuses an unknown order; a caller that sets the field directly gets
// an error that names it, not an empty plan.
TEST(SwathPlanner, AnUnknownTourOrderIsRefusedByName) {
  const grid::TaskMap map = blocksWithTheBaseOnTheEdge();
  PlannerSettings settings;
  settings.swath.tour_order = "outwards";
  try {
    planSwath(map, settings);
    FAIL() << "planned with swath.tour_order 'outwards'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("swath.tour_order 'outwards'"), std::string::npos)
        << e.what();
  }
}

// Turns and passes counted on hand-made routes.
TEST(RouteMetrics, PassesAndTurnsOfAHandMadeRoute) {
  const grid::TaskMap map = grid::parseMap("S111\n.111\n", "hand.map");
  const PlannerSettings settings = paperSettings();
  const EnergyModel model(settings.energy, settings.uav, map.geo().cell_size);
  using grid::Move;
  using grid::StepEvent;
  auto step = [](Move m, Cell c, StepEvent e) {
    grid::RouteStep s;
    s.move = m;
    s.cell = c;
    s.event = e;
    return s;
  };
  // E E E (one pass), S (turn 90, a new pass starts), W W (turn 90, the same pass), then back
  // E over a sprayed cell (a 180-degree turn, a transit over sprayed ground).
  const std::vector<grid::RouteStep> steps = {
      step(Move::E, {0, 1}, StepEvent::Cover), step(Move::E, {0, 2}, StepEvent::Cover),
      step(Move::E, {0, 3}, StepEvent::Cover), step(Move::S, {1, 3}, StepEvent::Cover),
      step(Move::W, {1, 2}, StepEvent::Cover), step(Move::W, {1, 1}, StepEvent::Cover),
      step(Move::E, {1, 2}, StepEvent::Repeat)};
  const grid::RouteMetrics m = computeMetrics(map, steps, {}, model);
  EXPECT_EQ(m.passes, 2);
  EXPECT_EQ(m.turns, 3);
  EXPECT_EQ(m.manoeuvres, 2);  // the S-W U-turn once, then the reversal
  EXPECT_DOUBLE_EQ(m.turn_angle_deg, 360.0);
  EXPECT_DOUBLE_EQ(m.transit_over_sprayed, 1.0);
  // A zig-zag: every change of heading after a pass's second cell starts a new pass.
  const std::vector<grid::RouteStep> zigzag = {
      step(Move::E, {0, 1}, StepEvent::Cover), step(Move::SE, {1, 2}, StepEvent::Cover),
      step(Move::NE, {0, 3}, StepEvent::Cover), step(Move::S, {1, 3}, StepEvent::Cover)};
  EXPECT_EQ(computeMetrics(map, zigzag, {}, model).passes, 2);
}

// Which heading changes make one manoeuvre: a U-turn's two halves (same side, one move apart,
// 180 degrees at most), not a staircase, not two changes with a straight leg between them.
TEST(RouteMetrics, AUTurnIsOneManoeuvreAStaircaseIsNot) {
  const grid::TaskMap map = grid::parseMap("S1111\n.1111\n.1111\n", "hand.map");
  const PlannerSettings settings = paperSettings();
  const EnergyModel model(settings.energy, settings.uav, map.geo().cell_size);
  using grid::Move;
  auto metricsOf = [&](const std::vector<Move>& moves) {
    std::vector<grid::RouteStep> steps;
    Cell c{0, 0};
    for (Move m : moves) {
      c = grid::step(c, m);
      grid::RouteStep s;
      s.move = m;
      s.cell = c;
      s.event = grid::StepEvent::Transit;
      steps.push_back(s);
    }
    return computeMetrics(map, steps, {}, model);
  };
  // E E, S, W W: a right U-turn through one sidestep.
  grid::RouteMetrics m = metricsOf({Move::E, Move::E, Move::S, Move::W, Move::W});
  EXPECT_EQ(m.turns, 2);
  EXPECT_EQ(m.manoeuvres, 1);
  // The diagonal U-turn: E, SE (45 right), W (135 right): 180 in all, one manoeuvre.
  m = metricsOf({Move::E, Move::E, Move::SE, Move::W, Move::W});
  EXPECT_EQ(m.turns, 2);
  EXPECT_EQ(m.manoeuvres, 1);
  // A staircase E S E S: alternate sides, so each of its three changes is its own turn.
  m = metricsOf({Move::E, Move::S, Move::E, Move::S});
  EXPECT_EQ(m.turns, 3);
  EXPECT_EQ(m.manoeuvres, 3);
  // Two right turns with a two-cell leg between them are two turns.
  m = metricsOf({Move::E, Move::S, Move::S, Move::W});
  EXPECT_EQ(m.manoeuvres, 2);
  // Three right turns one move apart: the first two make a U-turn, the third is its own.
  m = metricsOf({Move::E, Move::S, Move::W, Move::N});
  EXPECT_EQ(m.turns, 3);
  EXPECT_EQ(m.manoeuvres, 2);
  // Two 135-degree changes to the same side exceed 180 together: two manoeuvres.
  m = metricsOf({Move::E, Move::SW, Move::N});
  EXPECT_EQ(m.turns, 2);
  EXPECT_EQ(m.manoeuvres, 2);
}

TEST(RouteMetrics, OlderRoutesWithoutPassesStillReadAndValidate) {
  const grid::TaskMap map = grid::parseMap("S11\n", "old.map");
  const PlannerSettings settings = paperSettings();
  grid::Route route = planSwath(map, settings).route;
  nlohmann::json j = grid::routeToJson(route);
  j["metrics"].erase("passes");
  j["metrics"].erase("transit_over_sprayed");
  j["metrics"].erase("manoeuvres");
  const grid::Route old = grid::routeFromJson(j, "old.json");
  EXPECT_EQ(old.metrics.passes, -1);
  EXPECT_EQ(old.metrics.manoeuvres, -1);
  EXPECT_TRUE(validateRoute(map, old, settings).ok());
}

}  // namespace
}  // namespace hcpp::planner

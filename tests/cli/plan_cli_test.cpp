#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli/training_support.h"
#include "cli_test_util.h"
#include "grid/map_format.h"

namespace hcpp::testing {
namespace {

class PlanCli : public TempDirTest {
 protected:
  std::string scenario(const std::string& name) const {
    return std::string(HCPP_SOURCE_DIR) + "/sample_data/scenarios/" + name;
  }
};

TEST_F(PlanCli, PlansAScenarioAndWritesAValidRoute) {
  const std::string route = path("route.json");
  CommandResult r = runHcppBinary("plan " + scenario("two_level.map") + " --algo tsp -o " + route);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("status               complete"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("covered              31 / 31 task cells"), std::string::npos) << r.out;
  const nlohmann::json j = nlohmann::json::parse(readAll(route));
  EXPECT_EQ(j["planner"], "tsp");
  EXPECT_EQ(j["metrics"]["covered"], 31);
  EXPECT_EQ(j["settings"]["energy"]["battery_capacity"], 90.0);

  CommandResult info = runHcppBinary("info " + route);
  EXPECT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NE(info.out.find("validation           ok"), std::string::npos) << info.out;
}

// Without --algo, hcpp plan flies the swath planner: straight passes, with their count printed.
TEST_F(PlanCli, SwathIsTheDefaultAndPassesAreReported) {
  const std::string route = path("route.json");
  CommandResult r = runHcppBinary("plan " + scenario("two_level.map") + " -o " + route);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("swath route on"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  passes               "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  transit over sprayed "), std::string::npos) << r.out;
  const nlohmann::json j = nlohmann::json::parse(readAll(route));
  EXPECT_EQ(j["planner"], "swath");
  EXPECT_EQ(j["metrics"]["covered"], 31);
  EXPECT_GT(j["metrics"]["passes"].get<int>(), 0);
  EXPECT_TRUE(j["metrics"].contains("transit_over_sprayed"));
  CommandResult info = runHcppBinary("info " + route);
  EXPECT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NE(info.out.find("validation           ok"), std::string::npos) << info.out;
  // The paper's preset: within 10 % of tsp's 47 moves on this map.
  CommandResult paper =
      runHcppBinary("plan " + scenario("two_level.map") + " --preset paper -o " + route);
  ASSERT_EQ(paper.exit_code, 0) << paper.err;
  EXPECT_LE(nlohmann::json::parse(readAll(route))["metrics"]["path_length"].get<int>(), 51);
}

// Passes fly one cell apart: a cell size other than the swath over- or under-sprays, and the
// user is told by how much; at the swath, or in the paper's abstract units, nothing is said.
TEST_F(PlanCli, ACellSizeOffTheSwathIsWarnedAbout) {
  const auto planAt = [&](const std::string& cell, const std::string& extra) {
    write("m.map", "cell_size " + cell + "\nS.11\n..11\n");
    return runHcppBinary("plan " + path("m.map") + " --algo tsp -o " + path("r.json") + extra);
  };
  const CommandResult narrow = planAt("4", "");
  EXPECT_EQ(narrow.exit_code, 0) << narrow.err;
  EXPECT_NE(narrow.err.find("warning: cells of 4 m are narrower than the 11 m swath"),
            std::string::npos)
      << narrow.err;
  EXPECT_NE(narrow.err.find("2.75 x the planned dose"), std::string::npos) << narrow.err;
  const CommandResult wide = planAt("22", "");
  EXPECT_NE(wide.err.find("leave 50 % of each cell unsprayed"), std::string::npos) << wide.err;
  EXPECT_EQ(planAt("11", "").err.find("warning"), std::string::npos);
  EXPECT_EQ(planAt("4", " --set uav.swath_m=4").err.find("warning"), std::string::npos);
  EXPECT_EQ(planAt("4", " --preset paper").err.find("warning"), std::string::npos);
}

// The paper's per-cell units take the battery and tank from energy.*: a --set uav.* that does
// nothing there is said (the speeds, which time the flight, are not).
TEST_F(PlanCli, UavSettingsThePaperUnitsIgnoreAreNamed) {
  write("m.map", "S.11\n..11\n");
  const CommandResult paper =
      runHcppBinary("plan " + path("m.map") + " --preset paper -o " + path("r.json") +
                    " --set uav.tank_l=0.1 uav.spray_speed_m_s=4 uav.battery_wh=100");
  EXPECT_EQ(paper.exit_code, 0) << paper.err;
  EXPECT_NE(paper.err.find("note: uav.tank_l, uav.battery_wh do nothing in the paper's per-cell "
                           "units"),
            std::string::npos)
      << paper.err;
  const CommandResult speeds = runHcppBinary("plan " + path("m.map") + " --preset paper -o " +
                                             path("r.json") + " --set uav.spray_speed_m_s=4");
  EXPECT_EQ(speeds.err.find("do nothing"), std::string::npos) << speeds.err;
}

// Flight times set the powers; a power given beside them would be recorded in the route as flown
// with while the plan used another: refused. A dumped config (every setting at its value) is not
// a power given.
TEST_F(PlanCli, HoverTimesWithAPowerBesideThemAreRefused) {
  const std::string map =
      std::string(HCPP_SOURCE_DIR) + "/sample_data/scenarios/suite/map-1002.map";
  const CommandResult both =
      runHcppBinary("plan " + map + " -o " + path("r.json") +
                    " --set uav.hover_min_full=9 uav.hover_min_empty=18 uav.power_full_w=20000");
  EXPECT_EQ(both.exit_code, 2) << both.err;
  EXPECT_NE(both.err.find("uav.power_full_w 20000 W is given with uav.hover_min_full"),
            std::string::npos)
      << both.err;
  EXPECT_FALSE(std::filesystem::exists(path("r.json")));
  const CommandResult dumped = runHcppBinary("config dump");
  ASSERT_EQ(dumped.exit_code, 0) << dumped.err;
  write("all.json", dumped.out);
  const CommandResult times =
      runHcppBinary("plan " + map + " -o " + path("r.json") + " --config " + path("all.json") +
                    " --set uav.hover_min_full=9 uav.hover_min_empty=18");
  EXPECT_EQ(times.exit_code, 0) << times.err;
}

// A plan-time search over the shipped model takes seconds on a 100-cell map: it says how far it
// is, as every planner that runs over a second does.
TEST_F(PlanCli, PlanTimeSearchesShowProgress) {
  const std::string map =
      std::string(HCPP_SOURCE_DIR) + "/sample_data/scenarios/suite/map-1011.map";
  const CommandResult rollout = runHcppBinary("plan " + map +
                                              " --preset paper --algo moe-d3qn "
                                              "--search rollout:4 -o " +
                                              path("r.json"));
  ASSERT_EQ(rollout.exit_code, 0) << rollout.err;
  EXPECT_NE(rollout.err.find("rollout search: "), std::string::npos) << rollout.err;
  EXPECT_NE(rollout.err.find(" decisions searched, "), std::string::npos) << rollout.err;
}

// uav.auto_load: the route records the load the search chose, plan and info tell the operator
// to load it, and the route replays with it.
TEST_F(PlanCli, AutoLoadRecordsTheChosenLoadAndReplaysWithIt) {
  std::string text =
      "cell_size 11\ncrs EPSG:32651\norigin 500000 4800000\nS" + std::string(29, '.') + "\n";
  for (int r = 0; r < 12; ++r) text += "." + std::string(28, '1') + ".\n";
  const std::string map = write("field.map", text);
  const std::string route = path("route.json");
  // With full tanks the battery ends these sorties with most of the tank left: the hint says so.
  const CommandResult full =
      runHcppBinary("plan " + map + " -o " + route + " --set uav.battery_wh=400");
  ASSERT_EQ(full.exit_code, 0) << full.err;
  EXPECT_NE(full.err.find("note: half of the "), std::string::npos) << full.err;
  EXPECT_NE(full.err.find("uav.auto_load=true"), std::string::npos) << full.err;
  // A uav.load_l of the whole tank is a full tank too, and the hint says to unset it, which
  // auto_load needs.
  const CommandResult whole_tank =
      runHcppBinary("plan " + map + " -o " + route + " --set uav.battery_wh=400 uav.load_l=40");
  ASSERT_EQ(whole_tank.exit_code, 0) << whole_tank.err;
  EXPECT_NE(whole_tank.err.find("--set uav.load_l=0 uav.auto_load=true"), std::string::npos)
      << whole_tank.err;
  const CommandResult r = runHcppBinary("plan " + map + " -o " + route +
                                        " --set uav.battery_wh=400 uav.auto_load=true");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("note: half of the "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("load search: a full tank: "), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("(chosen by uav.auto_load)"), std::string::npos) << r.out;
  const nlohmann::json written = nlohmann::json::parse(readAll(route));
  const double load = written["settings"]["uav"]["load_l"].get<double>();
  EXPECT_GT(load, 0.0);
  EXPECT_LT(load, 40.0);
  const CommandResult info = runHcppBinary("info " + route + " --map " + map);
  EXPECT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NE(info.out.find("load per sortie"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("validation           ok"), std::string::npos) << info.out;
  // The missions' crew is told the load too, not only the planner's user.
  const CommandResult exported =
      runHcppBinary("export " + route + " --map " + map + " -o " + path("m.plan"));
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  EXPECT_NE(exported.err.find("note: load "), std::string::npos) << exported.err;
  EXPECT_NE(exported.err.find(" L before every sortie, the first too, not a full 40.0 L tank"),
            std::string::npos)
      << exported.err;
}

// A map above the size hcpp plan was measured on is refused before planning, with the limit.
TEST_F(PlanCli, MapsAboveThePlanLimitAreRefusedWithTheReason) {
  const int side = 3163;  // 3163 x 3163 - 1 = 10 004 568 task cells
  std::string text = "cell_size 5\nS" + std::string(side - 1, '1') + "\n";
  text.reserve(static_cast<std::size_t>(side + 1) * side + 16);
  for (int r = 1; r < side; ++r) text += std::string(side, '1') + "\n";
  const std::string map = write("huge.map", text);
  const std::string route = path("route.json");
  CommandResult r = runHcppBinary("plan " + map + " -o " + route);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("10004568 task cells"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("at most 10000000"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(route));
}

TEST_F(PlanCli, SettingsFromConfigAndSetReachTheRoute) {
  const std::string config = write("c.json", R"({"energy": {"battery_capacity": 200}})");
  const std::string route = path("route.json");
  CommandResult r =
      runHcppBinary("plan " + scenario("two_level.map") + " --preset paper --config " + config +
                    " --set reward.cover=11 -o " + route);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(readAll(route));
  EXPECT_EQ(j["settings"]["energy"]["battery_capacity"], 200.0);
  EXPECT_EQ(j["settings"]["reward"]["cover"], 11.0);
  EXPECT_EQ(j["metrics"]["recharges"], 0);  // a big battery needs no station
}

TEST_F(PlanCli, AnIncompleteRouteIsAPlanningFailureUnlessAllowed) {
  const std::string map = write("far.map", "cell_size 11\nS.........11\n");
  const std::string route = path("route.json");
  CommandResult r =
      runHcppBinary("plan " + map + " --algo tsp --set uav.battery_wh=20 -o " + route);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("the route is incomplete (0 of 2 task cells covered)"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("beyond battery range"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  // No efficiency or gap that would compare it with complete routes.
  EXPECT_NE(r.out.find("coverage efficiency  n/a"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("gap"), std::string::npos) << r.out;
  CommandResult allowed = runHcppBinary("plan " + map + " --algo tsp --set uav.battery_wh=20 " +
                                        "--allow-incomplete -o " + route);
  EXPECT_EQ(allowed.exit_code, 0) << allowed.err;
}

TEST_F(PlanCli, PhysicalUnitsByDefaultAndThePaperPresetOnRequest) {
  const std::string route = path("route.json");
  CommandResult si = runHcppBinary("plan " + scenario("two_level.map") + " --algo tsp -o " + route);
  ASSERT_EQ(si.exit_code, 0) << si.err;
  EXPECT_NE(si.out.find(" Wh"), std::string::npos) << si.out;
  EXPECT_NE(si.out.find("flight time"), std::string::npos) << si.out;
  EXPECT_EQ(nlohmann::json::parse(readAll(route))["energy_units"], "si");
  CommandResult paper =
      runHcppBinary("plan " + scenario("two_level.map") + " --preset paper --algo tsp -o " + route);
  ASSERT_EQ(paper.exit_code, 0) << paper.err;
  const nlohmann::json j = nlohmann::json::parse(readAll(route));
  EXPECT_EQ(j["energy_units"], "cells");
  EXPECT_EQ(j["metrics"]["path_length"], 47);  // the paper-preset benchmark row
}

// Same command, same route.json, but for the timing block (which is where timings live).
TEST_F(PlanCli, SameCommandTwiceGivesTheSameRouteButForTiming) {
  for (const std::string algo : {"astar", "ga", "tsp", "swath"}) {
    nlohmann::json routes[2];
    for (int run = 0; run < 2; ++run) {
      const std::string route = path(algo + std::to_string(run) + ".json");
      const CommandResult r =
          runHcppBinary("plan " + scenario("three_level.map") + " --algo " + algo +
                        " --seed 3 --set energy.noise_sigma=0.05 -o " + route);
      ASSERT_EQ(r.exit_code, 0) << r.err;
      routes[run] = nlohmann::json::parse(readAll(route));
      ASSERT_TRUE(routes[run].contains("timing")) << algo;
      routes[run].erase("timing");
    }
    EXPECT_EQ(routes[0], routes[1]) << algo;
  }
}

// A training too short to pass the replay's warm-up never updates the network: warned, not
// passed off as a trained model; a model of another algorithm names the one to give.
TEST_F(PlanCli, ATrainingThatNeverLearnsIsWarnedAbout) {
  const std::string model = path("short.pt");
  const CommandResult r =
      runHcppBinary("train " + scenario("two_level.map") +
                    " --preset paper --algo dqn --steps 300 --threads 1 -q -o " + model);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: 300 steps do not pass training.warmup_steps (1000): the network "
                       "was never updated"),
            std::string::npos)
      << r.err;
  const CommandResult other =
      runHcppBinary("plan " + scenario("two_level.map") + " --preset paper --algo d3qn --model " +
                    model + " -o " + path("r.json"));
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_NE(other.err.find("the model was trained with dqn, not d3qn; give --algo dqn"),
            std::string::npos)
      << other.err;
}

// The learned path too: the same seed on one thread trains the same network, whose greedy route
// is the same route.
TEST_F(PlanCli, TrainThenPlanTwiceGivesTheSameRoute) {
  nlohmann::json routes[2];
  for (int run = 0; run < 2; ++run) {
    const std::string model = path("m" + std::to_string(run) + ".pt");
    const std::string route = path("r" + std::to_string(run) + ".json");
    const CommandResult trained = runHcppBinary(
        "train " + scenario("two_level.map") +
        " --preset paper --algo d3qn --steps 800 --seed 2 --threads 1 -q -o " + model);
    ASSERT_EQ(trained.exit_code, 0) << trained.err;
    const CommandResult planned =
        runHcppBinary("plan " + scenario("two_level.map") + " --preset paper --algo d3qn --model " +
                      model + " --repair --seed 2 -o " + route);
    ASSERT_EQ(planned.exit_code, 0) << planned.err;
    routes[run] = nlohmann::json::parse(readAll(route));
    routes[run].erase("timing");
    // The route names the model that planned it (given by an absolute path, it stays one).
    EXPECT_EQ(routes[run]["model"]["path"], model);
    EXPECT_NE(routes[run]["model"]["fingerprint"], "");
    routes[run].erase("model");
  }
  EXPECT_EQ(routes[0], routes[1]);
  // info says which model it was, and when the file there is no longer that model.
  const CommandResult same = runHcppBinary("info " + path("r0.json"));
  EXPECT_NE(same.out.find("  model                " + path("m0.pt") + "\n"), std::string::npos)
      << same.out;
  std::ofstream(path("m0.pt"), std::ios::app) << "more";
  const CommandResult changed = runHcppBinary("info " + path("r0.json"));
  EXPECT_NE(changed.out.find("  model                " + path("m0.pt") + " (CHANGED since planning)\n"),
            std::string::npos)
      << changed.out;
}

// --init brings the fine-tune's own defaults (cli/training_support.h), and --set still beats
// them: a quarter of every batch from tsp's tour is on (training.demo_share=0.25, where a
// training from scratch has none), so the 7 pre-training updates asked for are run and counted,
// all there are in a run of 50 steps (learning starts after 1000).
TEST_F(PlanCli, FineTuneDefaultsApplyUnderTheCommandLine) {
  const std::string model = path("tuned.pt");
  const CommandResult tuned = runHcppBinary(
      "train " + scenario("two_level.map") +
      " --preset paper --init general --steps 50 --set training.demo_pretrain=7 -q -o " + model);
  ASSERT_EQ(tuned.exit_code, 0) << tuned.err;
  EXPECT_NE(tuned.out.find("for 50 steps"), std::string::npos) << tuned.out;
  EXPECT_NE(tuned.out.find(", 7 updates"), std::string::npos) << tuned.out;
  const CommandResult scratch = runHcppBinary(
      "train " + scenario("two_level.map") +
      " --preset paper --steps 50 --set training.demo_pretrain=7 -q -o " + path("scratch.pt"));
  ASSERT_EQ(scratch.exit_code, 0) << scratch.err;
  EXPECT_NE(scratch.out.find(", 0 updates"), std::string::npos) << scratch.out;
}

// A fine-tune evaluates every 500 steps where an evaluation is cheap, on a map the shipped
// model flies whole (up to 24 cells a side), and every 2000 on anything larger, where each
// evaluation plans the whole field.
TEST(FineTuneEvaluations, OftenOnlyWhereTheyAreCheap) {
  const auto row = [](int cells) {
    return grid::parseMap("B" + std::string(cells - 1, '1') + "\n", "row.map");
  };
  EXPECT_EQ(cli::fineTuneEvalEvery(row(24)), 500);
  EXPECT_EQ(cli::fineTuneEvalEvery(row(25)), 2000);
}

TEST_F(PlanCli, BadInputsExitWithOneLineAndWriteNothing) {
  const std::string route = path("route.json");
  const std::string bad_config = write("bad.json", R"({"reward": {"cuver": 1}})");
  struct Case {
    std::string args;
    int code;
    std::string message;
  };
  for (const Case& c : {
           Case{"plan " + scenario("two_level.map") + " --algo dijkstra -o " + route, 1, "--algo"},
           Case{"plan " + path("none.map") + " -o " + route, 2, "none.map: file not found"},
           Case{"plan " + scenario("two_level.map") + " --config " + bad_config + " -o " + route, 2,
                "unknown setting 'reward.cuver'"},
           // A bad --set is a usage error (1); the same value in a config file an input one.
           Case{"plan " + scenario("two_level.map") + " --set ga.population=1 -o " + route, 1,
                "setting 'ga.population' is 1"},
           Case{"plan " + scenario("two_level.map") + " -o " + path("no/such/dir/r.json"), 2,
                "does not exist"},
           Case{"plan " + scenario("two_level.map") + " -o " + scenario("two_level.map"), 2,
                "is also an input"},
       }) {
    CommandResult r = runHcppBinary(c.args);
    EXPECT_EQ(r.exit_code, c.code) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << ": " << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(route)) << c.args;
  }
}

TEST_F(PlanCli, InfoNoticesAChangedMap) {
  const std::string map = write("m.map", "B.1\n..2\n");
  const std::string route = path("route.json");
  ASSERT_EQ(runHcppBinary("plan " + map + " -o " + route).exit_code, 0);
  write("m.map", "B.1\n.22\n");
  CommandResult r = runHcppBinary("info " + route);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("CHANGED since planning"), std::string::npos) << r.out;
}

TEST_F(PlanCli, ConfigDumpReadsBackAndCheckNamesBadKeys) {
  CommandResult dump = runHcppBinary("config dump");
  ASSERT_EQ(dump.exit_code, 0) << dump.err;
  const nlohmann::json j = nlohmann::json::parse(dump.out);
  EXPECT_TRUE(j["reward"]["_doc"].contains("cover"));
  const std::string file = write("dump.json", dump.out);
  EXPECT_EQ(runHcppBinary("config check " + file).exit_code, 0);
  const std::string bad = write("bad.json", R"({"env": {"t_max": -1}})");
  CommandResult r = runHcppBinary("config check " + bad);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("setting 'env.t_max' is -1"), std::string::npos) << r.err;

  // A section written twice would lose the first one's settings: refused, by name.
  const std::string twice =
      write("twice.json", R"({"uav": {"tank_l": 30}, "env": {"t_max": 5}, "uav": {"swath_m": 9}})");
  r = runHcppBinary("config check " + twice);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("'uav' appears twice"), std::string::npos) << r.err;
  const std::string nested = write("nested.json", R"({"uav": {"tank_l": 30, "tank_l": 20}})");
  r = runHcppBinary("config check " + nested);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("'uav.tank_l' appears twice"), std::string::npos) << r.err;
  // Equal keys in different objects are fine.
  const std::string apart = write("apart.json", R"({"uav": {"tank_l": 30}, "export": {}})");
  EXPECT_EQ(runHcppBinary("config check " + apart).exit_code, 0);

  // A task-map CRS taskmap would refuse: not understood, or not in metres.
  for (const std::string crs : {"32633", "EPSG:4326"}) {
    const std::string crs_file = write("crs.json", R"({"taskmap": {"crs": ")" + crs + R"("}})");
    r = runHcppBinary("config check " + crs_file);
    EXPECT_EQ(r.exit_code, 2) << crs;
    EXPECT_NE(r.err.find("crs.json: taskmap.crs"), std::string::npos) << r.err;
  }
  EXPECT_EQ(
      runHcppBinary("config check " + write("utm.json", R"({"taskmap": {"crs": "EPSG:32633"}})"))
          .exit_code,
      0);

  // What plan would refuse about the settings alone: a tank smaller than one cell's dose.
  const std::string small_tank = write("tank.json", R"({"uav": {"tank_l": 0.1}})");
  r = runHcppBinary("config check " + small_tank);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("uav.tank_l"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("tank.json"), std::string::npos) << r.err;

  // Equal servo pulse widths: a pump that never switches.
  const std::string pwm =
      write("pwm.json", R"({"export": {"servo_pwm_on": 1500, "servo_pwm_off": 1500}})");
  r = runHcppBinary("config check " + pwm);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("the sprayer would never switch"), std::string::npos) << r.err;

  // Thresholds that a task-map build would refuse (two values for three levels).
  const std::string thresholds = write("thresholds.json", R"({"taskmap": {"thresholds": "1,2"}})");
  r = runHcppBinary("config check " + thresholds);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("taskmap.thresholds: 2 values given for 3 levels"), std::string::npos)
      << r.err;

  // Every problem of a file in one check, one line each, the value checks on the valid settings
  // included; a command that reads the file names the first and says how many more there are.
  const std::string three = write(
      "three.json",
      R"({"env": {"t_max": -1, "t_maxx": 5}, "uav": {"tank_l": 0.1}, "uav": {"tank_l": 0.1}})");
  r = runHcppBinary("config check " + three);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 4) << r.err;
  for (const char* part : {"'uav' appears twice", "setting 'env.t_max' is -1",
                           "unknown setting 'env.t_maxx'", "uav.tank_l"}) {
    EXPECT_NE(r.err.find(part), std::string::npos) << part << "\n" << r.err;
  }
  r = runHcppBinary("plan " + write("p.map", "S.1\n...\n") + " --config " + three + " -o " +
                    path("p.json"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(
      r.err.find(three +
                 ": 'uav' appears twice in one object; merge them (only the last "
                 "would count) (and at least 2 more; `hcpp config check` lists every problem)"),
      std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(path("p.json")));
}

}  // namespace
}  // namespace hcpp::testing

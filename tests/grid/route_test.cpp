#include "grid/route.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "../scratch_dir.h"
#include "grid/atomic_file.h"
#include "grid/errors.h"
#include "grid/map_format.h"

namespace hcpp::grid {
namespace {

Route sampleRoute() {
  Route route;
  route.planner = "astar";
  route.planners = {"astar", "tsp"};
  route.seed = 7;
  route.map_path = "m.map";
  route.map_checksum = "0123456789abcdef";
  route.start = {1, 0};
  route.initial_battery = 100;
  route.initial_payload = 10;
  route.steps.push_back({Move::E, {1, 1}, StepEvent::Cover, 1, 1.5, 98.5, 9.5, 0, false, 0});
  route.steps.push_back({Move::NE, {0, 2}, StepEvent::Recharge, 0, 2.25, 100, 10, 1, true, 1});
  route.metrics.path_length = 2;
  route.metrics.covered = 1;
  route.metrics.coverage_efficiency = 0.5;
  route.status = RouteStatus::Incomplete;
  route.status_message = "stopped";
  route.unreachable = {{3, 3}};
  route.settings = {{"env", {{"t_max", 10}}}};
  return route;
}

TEST(Route, JsonRoundTripKeepsEveryField) {
  const Route route = sampleRoute();
  const Route back = routeFromJson(routeToJson(route), "r.json");
  EXPECT_EQ(routeToJson(back), routeToJson(route));
  ASSERT_EQ(back.steps.size(), 2u);
  EXPECT_EQ(back.steps[1].move, Move::NE);
  EXPECT_EQ(back.steps[1].event, StepEvent::Recharge);
  EXPECT_TRUE(back.steps[1].to_station);
  EXPECT_EQ(back.steps[1].planner, 1);
  EXPECT_EQ(back.unreachable[0], (Cell{3, 3}));
}

TEST(Route, RejectsOtherJsonAndNewerSchemas) {
  EXPECT_THROW(routeFromJson(nlohmann::json::object(), "r.json"), InputError);
  nlohmann::json j = routeToJson(sampleRoute());
  j["schema_version"] = 99;
  EXPECT_THROW(routeFromJson(j, "r.json"), InputError);
  j = routeToJson(sampleRoute());
  j["steps"][0]["move"] = "UP";
  EXPECT_THROW(routeFromJson(j, "r.json"), InputError);
  j = routeToJson(sampleRoute());
  j["steps"][0]["planner"] = 5;
  EXPECT_THROW(routeFromJson(j, "r.json"), InputError);
  j = routeToJson(sampleRoute());
  j.erase("metrics");
  EXPECT_THROW(routeFromJson(j, "r.json"), InputError);
}

// A wrong type is an input error that names the field, never the JSON library's message alone
// (and never an internal error).
TEST(Route, WrongTypesNameTheField) {
  const auto message = [](const nlohmann::json& j) {
    try {
      routeFromJson(j, "r.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  nlohmann::json j = routeToJson(sampleRoute());
  j["metrics"]["sorties"] = "x";
  EXPECT_NE(message(j).find("metrics.sorties' must be a whole number"), std::string::npos)
      << message(j);
  j = routeToJson(sampleRoute());
  j["steps"][1]["energy"] = nlohmann::json::array({1});
  EXPECT_NE(message(j).find("steps[1].energy has the wrong type"), std::string::npos) << message(j);
  j = routeToJson(sampleRoute());
  j["map"].erase("checksum");
  EXPECT_NE(message(j).find("map.checksum is missing"), std::string::npos) << message(j);
  j = routeToJson(sampleRoute());
  j["schema_version"] = "2";
  EXPECT_NE(message(j).find("schema version"), std::string::npos) << message(j);
  j = routeToJson(sampleRoute());
  j["schema"] = 7;
  EXPECT_NE(message(j).find("not an hcpp route file"), std::string::npos) << message(j);
}

// route.json is written and read a step at a time (a field-scale route as one JSON tree took
// about 2 KB per step); the file must still be exactly the tree's text, and read back the same.
TEST(Route, FileIsTheTreesTextAndReadsBackWithTheSameErrors) {
  const std::filesystem::path dir = testing::scratchDirFor("hcpp_route_file_");
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "route.json").string();
  Route route = sampleRoute();
  for (int i = 0; i < 50; ++i) {
    route.steps.push_back(
        {Move::S, {i, 3}, StepEvent::Transit, 2, 0.25 * i, 90.0 - i, 5, 2, i % 7 == 0, i % 2});
  }
  for (const Route& r : {route, Route{}}) {  // many steps, and none ("steps": [])
    writeRouteFile(path, r);
    EXPECT_EQ(readTextFile(path), routeToJson(r).dump(1) + "\n");
  }
  writeRouteFile(path, route);
  const Route back = readRouteFile(path);
  EXPECT_EQ(routeToJson(back), routeToJson(route));
  ASSERT_EQ(back.steps.size(), route.steps.size());
  EXPECT_EQ(back.steps[9].cell, (Cell{7, 3}));
  EXPECT_TRUE(back.steps[9].to_station);
  EXPECT_EQ(back.steps[9].planner, 1);

  const auto errorOfFile = [&](const nlohmann::json& j) -> std::string {
    writeTextAtomically(path, j.dump(1));
    try {
      readRouteFile(path);
    } catch (const InputError& e) {
      return e.what();
    }
    return "accepted";
  };
  nlohmann::json j = routeToJson(route);
  j["steps"][12]["energy"] = "x";
  EXPECT_NE(errorOfFile(j).find("route.json: steps[12].energy has the wrong type"),
            std::string::npos)
      << errorOfFile(j);
  j["schema"] = "other";  // the head's checks come first, whatever is wrong with the steps
  EXPECT_NE(errorOfFile(j).find("not an hcpp route file"), std::string::npos) << errorOfFile(j);
  j = routeToJson(route);
  j["steps"][4] = 17;
  EXPECT_NE(errorOfFile(j).find("steps[4] is not an object"), std::string::npos) << errorOfFile(j);
  j = routeToJson(route);
  j["steps"][30].erase("cell");
  EXPECT_NE(errorOfFile(j).find("malformed route file at steps[30]"), std::string::npos)
      << errorOfFile(j);
  j = routeToJson(route);
  j["steps"][3]["planner"] = 2;  // only two planners are listed
  EXPECT_NE(errorOfFile(j).find("step 3 names planner 2"), std::string::npos) << errorOfFile(j);
  std::filesystem::remove_all(dir);
}

// Fuzzing findings: a cell of 1.2e20 was cast to int (undefined behaviour), 4294967296 wrapped to
// 0, and a non-string "schema" escaped as a json type_error; each is an InputError naming the key.
TEST(Route, OutOfRangeNumbersAndWrongTypesAreInputErrors) {
  const nlohmann::json good = routeToJson(sampleRoute());
  auto errorOf = [](const nlohmann::json& j) -> std::string {
    try {
      routeFromJson(j, "r.json");
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  for (const nlohmann::json& bad : {nlohmann::json(1.18e20), nlohmann::json(4294967296LL),
                                    nlohmann::json(-2147483649LL), nlohmann::json(2.5)}) {
    nlohmann::json j = good;
    j["steps"][0]["cell"][0] = bad;
    EXPECT_NE(errorOf(j).find("'cell' must be a whole number"), std::string::npos) << bad;
    j = good;
    j["metrics"]["path_length"] = bad;
    EXPECT_NE(errorOf(j).find("metrics.path_length' must be a whole number"), std::string::npos)
        << bad;
  }
  nlohmann::json j = good;
  j["seed"] = -1;
  EXPECT_NE(errorOf(j).find("'seed' must be a whole number"), std::string::npos);
  j = good;
  j["schema"] = 3;
  EXPECT_NE(errorOf(j).find("not an hcpp route file"), std::string::npos);
  j = good;
  j["schema_version"] = 1e300;
  EXPECT_NE(errorOf(j).find("route schema version 0 is not supported"), std::string::npos);
}

TEST(Route, ChecksumChangesWithTheMapNotTheFormat) {
  const TaskMap a = parseMap("S11\n.2.\n", "a.map");
  TaskMap b = parseMap("S11\n.2.\n", "b.map");
  EXPECT_EQ(taskMapChecksum(a), taskMapChecksum(b));
  EXPECT_EQ(taskMapChecksum(a).size(), 16u);
  b.set({1, 0}, CellClass::obstacle());
  EXPECT_NE(taskMapChecksum(a), taskMapChecksum(b));
}

}  // namespace
}  // namespace hcpp::grid

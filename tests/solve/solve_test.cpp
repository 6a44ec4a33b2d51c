// The one solve pipeline (planner from the registry -> plan -> validate -> route.json) and the
// one resume rule of run, compare and sensitivity.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "../planner/paper_settings.h"
#include "../scratch_dir.h"
#include "../tiny_map.h"
#include "grid/checksum.h"
#include "grid/errors.h"
#include "grid/map_format.h"
#include "grid/route.h"
#include "solve/resume_book.h"
#include "solve/solve.h"

namespace hcpp::solve {
namespace {

using hcpp::testing::ScratchDirTest;
namespace fs = std::filesystem;

const char* const kMap = hcpp::testing::kTinyMapText;

class Solve : public ScratchDirTest {
 protected:
  SolveRequest request(const std::string& algorithm) const {
    SolveRequest r;
    r.map = &map_;
    r.map_path = path("tiny.map");
    r.algorithm = algorithm;
    r.settings = planner::paperSettings();
    r.settings_tree = {{"note", "recorded"}};
    return r;
  }
  const grid::TaskMap map_ = grid::parseMap(kMap, "tiny.map");
};

TEST_F(Solve, PlansValidatesRecordsTheSettingsAndWritesTheRoute) {
  SolveRequest r = request("tsp");
  r.route_path = path("route.json");
  const SolveResult solved = solve(r, planner::StopCondition());
  EXPECT_FALSE(solved.interrupted);
  EXPECT_EQ(solved.plan.status, planner::PlanStatus::Complete) << solved.plan.message;
  EXPECT_EQ(solved.plan.route.settings, r.settings_tree);
  const grid::Route written = grid::readRouteFile(r.route_path);
  EXPECT_EQ(grid::routeToJson(written), grid::routeToJson(solved.plan.route));
  EXPECT_EQ(written.map_path, r.map_path);  // given absolute: kept so
  EXPECT_TRUE(routeAccepted(written, false));

  // Without a route path the caller keeps the route; nothing is written.
  SolveRequest kept = request("tsp");
  EXPECT_EQ(solve(kept, planner::StopCondition()).plan.status, planner::PlanStatus::Complete);
  EXPECT_EQ(files(), std::vector<std::string>{"route.json"});
}

// A route names its map from its own folder, whatever the current folder, so that a folder
// holding both (or a tree of maps and routes) can be moved or copied.
TEST(MapPathSeenFromRoute, IsRelativeToTheRoutesFolder) {
  EXPECT_EQ(mapPathSeenFromRoute("out/taskmap.tif", "out/route.json"), "taskmap.tif");
  EXPECT_EQ(mapPathSeenFromRoute("maps/a.map", "routes/r.json"), "../maps/a.map");
  EXPECT_EQ(mapPathSeenFromRoute("/data/a.map", "/data/x/r.json"), "/data/a.map");  // as given
  EXPECT_EQ(mapPathSeenFromRoute("a.map", "r.json"), "a.map");
}

// A route written through a symlinked folder names its map from where the folder really is,
// as the system resolves the ".." of the path it records.
class MapPathThroughALink : public ScratchDirTest {};
TEST_F(MapPathThroughALink, FollowsTheLinkLikeTheSystemDoes) {
  fs::create_directories(path("a"));
  fs::create_directories(path("b/runs"));
  std::ofstream(path("a/field.map")) << "S.1\n";
  fs::create_directory_symlink(path("b/runs"), path("a/runs"));
  const fs::path before = fs::current_path();
  fs::current_path(path("a"));
  const std::string recorded = mapPathSeenFromRoute("field.map", "runs/r.json");
  fs::current_path(before);
  EXPECT_EQ(recorded, "../../a/field.map");
  EXPECT_TRUE(fs::exists(fs::path(path("b/runs")) / recorded));
}

// The learned planners are in the same registry: without a model they are refused, not trained.
TEST_F(Solve, OnePlannerFactoryForEveryAlgorithm) {
  registerAllPlanners();
  EXPECT_TRUE(planner::isLearnedPlanner("moe-d3qn"));
  // A learned planner without a model is refused (moe-d3qn has the shipped general model; the
  // others have none).
  EXPECT_THROW(solve(request("d3qn"), planner::StopCondition()), InputError);
  SolveRequest classical = request("astar");
  classical.options.repair = true;
  EXPECT_THROW(solve(classical, planner::StopCondition()), InputError);
  EXPECT_THROW(solve(request("dijkstra"), planner::StopCondition()), InputError);
  SolveRequest missing_model = request("dqn");
  missing_model.options.model_path = path("none.pt");
  EXPECT_THROW(solve(missing_model, planner::StopCondition()), InputError);
}

// A route cut short by Ctrl-C is no result: nothing is written, so no later run can keep it (hcpp
// sensitivity wrote and later kept the route of a variant whose planning Ctrl-C had cut short).
TEST_F(Solve, AnInterruptWritesNothing) {
  const std::atomic<bool> cancel{true};
  SolveRequest r = request("ga");
  r.route_path = path("route.json");
  const SolveResult solved = solve(r, planner::StopCondition(&cancel));
  EXPECT_TRUE(solved.interrupted);
  EXPECT_TRUE(solved.plan.route.steps.empty());
  EXPECT_TRUE(files().empty());

  // A deadline is not an interrupt: the route planned so far is the result, written.
  const SolveResult timed = solve(r, planner::StopCondition(std::chrono::seconds(0)));
  EXPECT_FALSE(timed.interrupted);
  EXPECT_EQ(timed.plan.status, planner::PlanStatus::Incomplete);
  EXPECT_TRUE(std::filesystem::exists(r.route_path));
  EXPECT_FALSE(routeAccepted(timed.plan.route, false));
  EXPECT_TRUE(routeAccepted(timed.plan.route, true));
}

TEST_F(Solve, TheSignatureNamesEverythingTheRouteDependsOn) {
  const SolveRequest base = request("tsp");
  const nlohmann::json signature = solveSignature(base);
  EXPECT_EQ(solveSignature(base), signature);
  SolveRequest seed = base;
  seed.seed = 4;
  SolveRequest algorithm = base;
  algorithm.algorithm = "astar";
  SolveRequest settings = base;
  settings.settings_tree["training"] = {{"steps", 160}};
  SolveRequest model = base;
  model.options.model_path = "other.pt";
  SolveRequest search = base;
  search.options.beam_width = 4;
  const grid::TaskMap other = grid::parseMap("B.1\n.22\n...\n", "tiny.map");
  SolveRequest map = base;
  map.map = &other;
  for (const SolveRequest* changed : {&seed, &algorithm, &settings, &model, &search, &map}) {
    EXPECT_NE(solveSignature(*changed), signature) << solveSignature(*changed).dump();
  }
}

TEST_F(Solve, OneResumeRule) {
  const ResumeBook book(path("state.json"));
  const std::string input = write("input.txt", "in");
  const nlohmann::json signature = {{"seed", 0}};
  EXPECT_FALSE(book.upToDate("stage", signature, {input}, {path("out.txt")}));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const std::string output = write("out.txt", "out");
  book.done("stage", signature, {input});
  EXPECT_TRUE(book.upToDate("stage", signature, {input}, {output}));
  EXPECT_FALSE(book.upToDate("stage", {{"seed", 1}}, {input}, {output}));     // other options
  EXPECT_FALSE(book.upToDate("other", signature, {input}, {output}));         // never recorded
  EXPECT_FALSE(book.upToDate("stage", signature, {path("gone")}, {output}));  // missing input
  EXPECT_FALSE(book.upToDate("stage", signature, {input}, {output, path("gone")}));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  write("input.txt", "changed");  // an input newer than the output
  EXPECT_FALSE(book.upToDate("stage", signature, {input}, {output}));

  // Two processes sharing one book (compare in parts) keep each other's entries.
  const ResumeBook second(path("state.json"));
  second.done("another", signature, {});
  EXPECT_TRUE(book.upToDate("another", signature, {}, {output}));
  book.done("stage", signature, {});
  EXPECT_TRUE(book.upToDate("stage", signature, {}, {output}));
  EXPECT_TRUE(second.upToDate("another", signature, {}, {output}));

  // An unreadable book only costs a re-run.
  write("state.json", "{not json");
  EXPECT_FALSE(book.upToDate("stage", signature, {}, {output}));
  book.done("stage", signature, {});
  EXPECT_TRUE(book.upToDate("stage", signature, {}, {output}));
}

// Paths compare by the file they name: typed another way, in a run folder that was moved, or
// recorded by an older hcpp as typed, a stage is still up to date; another file is not.
TEST_F(Solve, ThePathsOfABookNameFilesNotSpellings) {
  namespace fs = std::filesystem;
  fs::create_directories(path("run"));
  fs::create_directories(path("elsewhere"));
  const std::string field = write("field.geojson", "{}");
  const std::string map = write("run/map.tif", "map");
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const std::string out = write("run/out.txt", "out");
  const nlohmann::json signature = {{"aoi", field}, {"map", map}, {"seed", 0}};
  {
    const ResumeBook book(path("run/state.json"));
    book.done("stage", signature, {field, map});
    const std::string field_again = path("elsewhere/../field.geojson");
    const std::string map_again = path("run/./map.tif");
    EXPECT_TRUE(book.upToDate("stage", {{"aoi", field_again}, {"map", map_again}, {"seed", 0}},
                              {field_again, map_again}, {path("./run/out.txt")}));
    const std::string other = write("other.geojson", "{}");
    EXPECT_FALSE(
        book.upToDate("stage", {{"aoi", other}, {"map", map}, {"seed", 0}}, {other, map}, {out}));
  }
  // The run folder moved: what is in it is recorded relative to it.
  fs::rename(path("run"), path("moved"));
  {
    const ResumeBook book(path("moved/state.json"));
    const std::string moved_map = path("moved/map.tif");
    EXPECT_TRUE(book.upToDate("stage", {{"aoi", field}, {"map", moved_map}, {"seed", 0}},
                              {field, moved_map}, {path("moved/out.txt")}));
  }
  // A book of an older hcpp, which kept the paths as typed.
  const std::string typed_map = path("moved/../moved/map.tif");
  const nlohmann::json legacy = {
      {"stage",
       {{"signature", {{"aoi", field}, {"map", typed_map}, {"seed", 0}}},
        {"inputs",
         {{field, grid::fileFingerprint(field)}, {typed_map, grid::fileFingerprint(typed_map)}}}}}};
  write("moved/state.json", legacy.dump());
  const ResumeBook book(path("moved/state.json"));
  const std::string moved_map = path("moved/map.tif");
  EXPECT_TRUE(book.upToDate("stage", {{"aoi", field}, {"map", moved_map}, {"seed", 0}},
                            {field, moved_map}, {path("moved/out.txt")}));
}

// A field boundary replaced by another with an older modification time (`mv`, `cp -p`, `tar x`
// keep the source's) is a changed input, though no output is older than it.
TEST_F(Solve, AnInputReplacedByAnOlderFileIsChanged) {
  const ResumeBook book(path("state.json"));
  const std::string replacement = write("v2.geojson", "{\"two parcels\": true}");
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const std::string input = write("field.geojson", "{\"one\": 1}");
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const std::string output = write("out.txt", "out");
  book.done("stage", {}, {input});
  ASSERT_TRUE(book.upToDate("stage", {}, {input}, {output}));
  std::filesystem::rename(replacement, input);
  EXPECT_FALSE(book.upToDate("stage", {}, {input}, {output}));
  // The same size and an old time, other bytes: still changed.
  const std::string same_size = write("v3.geojson", "{\"one\": 2}");
  book.done("stage", {}, {same_size});
  std::filesystem::last_write_time(
      same_size, std::filesystem::file_time_type::min() + std::chrono::hours(24 * 365 * 100));
  ASSERT_TRUE(book.upToDate("stage", {}, {same_size}, {output}));
  {
    std::fstream edit(same_size, std::ios::in | std::ios::out | std::ios::binary);
    edit.seekp(9);
    edit.put('3');
  }
  std::filesystem::last_write_time(
      same_size, std::filesystem::file_time_type::min() + std::chrono::hours(24 * 365 * 100));
  EXPECT_FALSE(book.upToDate("stage", {}, {same_size}, {output}));
}

}  // namespace
}  // namespace hcpp::solve

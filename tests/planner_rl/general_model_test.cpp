// The general model (issue 15): training on a stream of generated maps, a model that plans maps
// of other sizes (hierarchically beyond what it was trained on), fine-tuning from a model's
// weights, and the shipped model in models/.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>

#include "../planner/paper_settings.h"
#include "grid/errors.h"
#include "grid/map_format.h"
#include "planner/map_generator.h"
#include "planner/rl/hierarchical.h"
#include "planner/rl/learned_planner.h"
#include "planner/rl/agent.h"
#include "planner/rl/model_file.h"
#include "planner/validator.h"
#include "rl_test_support.h"

namespace hcpp::planner::rl {
namespace {

using testing::smallSettings;
using testing::tinyMap;

const testing::OneThread kOneThread;

ObservationSettings generalObservation() {
  ObservationSettings o;
  o.mode = "general";
  o.local_size = 5;
  o.global_size = 5;
  o.global_block = 3;
  return o;
}

MapStream smallStream() {
  MapStream stream;
  stream.generator.min_size = 6;
  stream.generator.max_size = 8;
  stream.generator.min_task = 8;
  stream.generator.max_task = 14;
  stream.generator.max_obstacles = 1;
  stream.validation_maps = 2;
  stream.demo_maps = 4;
  return stream;
}

TrainRequest streamRequest(const MapStream& stream, int steps, const std::string& model) {
  TrainRequest request;
  request.stream = &stream;
  request.planner = paperSettings();
  request.observation = generalObservation();
  request.rl = smallSettings();
  request.rl.training.steps = steps;
  request.rl.training.demo_share = 0.25;
  request.rl.training.demo_pretrain = 200;
  request.rl.training.t_max = 80;  // short episodes: a short run flies several maps
  request.rl.training.n_max = 15;
  request.algorithm = Algorithm::MoeD3qn;
  request.model_path = model;
  request.eval_every = steps;
  return request;
}

PlanResult planWith(const std::string& model, const grid::TaskMap& map,
                    const PlannerSettings& settings = paperSettings()) {
  registerLearnedPlanners();
  PlannerOptions options;
  options.model_path = model;
  PlanningProblem problem;
  problem.map = &map;
  problem.map_path = "m.map";
  problem.settings = settings;
  return makePlanner("moe-d3qn", options)->plan(problem, StopCondition());
}

TEST(GeneralModel, StreamTrainingNeedsTheGeneralObservation) {
  const MapStream stream = smallStream();
  TrainRequest request = streamRequest(stream, 10, testing::tempPath("no_general.pt"));
  request.observation = ObservationSettings();
  EXPECT_THROW(train(request, StopCondition()), InputError);
}

// A model trained on 6-8 cell maps plans a 5 x 5 map directly and a 30 x 30 one window by
// window: complete (tsp finishes what the young policy cannot), validator-clean, every step
// labelled with the part of the planner that flew it.
TEST(GeneralModel, StreamModelPlansSmallerAndLargerMaps) {
  const MapStream stream = smallStream();
  const std::string model = testing::tempPath("stream.pt");
  const TrainResult result = train(streamRequest(stream, 300, model), StopCondition());
  EXPECT_EQ(result.steps, 300);
  EXPECT_GT(result.episodes, 1);
  ASSERT_FALSE(result.best_evaluation.is_null());
  EXPECT_EQ(result.best_evaluation["maps"], 2);
  const LoadedModel loaded = loadModel(model);
  EXPECT_EQ(generalModelMaxSide(loaded.meta), 8);

  const grid::TaskMap small = tinyMap();
  const PlanResult direct = planWith(model, small);
  EXPECT_TRUE(validateRoute(small, direct.route, paperSettings()).ok());
  EXPECT_EQ(direct.route.status_message.find("hierarchical"), std::string::npos);

  MapGeneratorOptions big;
  big.min_size = big.max_size = 30;
  big.min_task = big.max_task = 120;
  const grid::TaskMap large = generatePaperLikeMap(big, 7);
  PlannerSettings long_range = paperSettings();
  long_range.energy.battery_capacity *= 4;  // every cell of the 30 x 30 map within range
  const PlanResult windows = planWith(model, large, long_range);
  EXPECT_EQ(windows.status, PlanStatus::Complete) << windows.message;
  const ValidationReport report = validateRoute(large, windows.route, long_range);
  EXPECT_TRUE(report.ok()) << (report.ok() ? "" : report.problems.front());
  EXPECT_NE(windows.route.status_message.find("hierarchical"), std::string::npos)
      << windows.route.status_message;
  // The parts that flew steps, the policy first; each named part flew some.
  const std::vector<std::string>& parts = windows.route.planners;
  ASSERT_FALSE(parts.empty());
  EXPECT_EQ(parts.front(), "moe-d3qn");
  EXPECT_NE(std::find(parts.begin(), parts.end(), "a*"), parts.end()) << "no transit";
  std::set<int> used;
  for (const grid::RouteStep& s : windows.route.steps) {
    ASSERT_GE(s.planner, 0);
    ASSERT_LT(s.planner, static_cast<int>(parts.size()));
    used.insert(s.planner);
  }
  EXPECT_EQ(used.size(), parts.size());
  std::remove(model.c_str());
}

// An alternating stream: odd maps of the second kind in their own units (here the physical UAV
// on denser maps); the model records both kinds and the larger side.
TEST(GeneralModel, AlternatingStreamRecordsBothKinds) {
  MapStream stream = smallStream();
  stream.alternate = true;
  stream.alternate_generator = stream.generator;
  stream.alternate_generator.min_size = stream.alternate_generator.max_size = 9;
  stream.alternate_generator.min_task = 20;
  stream.alternate_generator.max_task = 30;
  stream.alternate_generator.cell_size = 11;
  stream.alternate_units = "si";
  const std::string model = testing::tempPath("alternate.pt");
  const TrainResult result = train(streamRequest(stream, 200, model), StopCondition());
  EXPECT_GT(result.episodes, 1);
  const LoadedModel loaded = loadModel(model);
  EXPECT_EQ(generalModelMaxSide(loaded.meta), 9);
  EXPECT_EQ(loaded.meta["map_stream"]["alternate"]["units"], "si");
  std::remove(model.c_str());
}

TEST(GeneralModel, ResumeRefusesAnotherStream) {
  const MapStream stream = smallStream();
  TrainRequest first = streamRequest(stream, 400, testing::tempPath("part_stream.pt"));
  first.checkpoint_path = testing::tempPath("part_stream.ckpt");
  std::atomic<bool> cancel{false};
  TrainCallbacks callbacks;
  callbacks.episode = [&](const EpisodeRecord&) { cancel = true; };
  const TrainResult part = train(first, StopCondition(&cancel), callbacks);
  ASSERT_TRUE(part.interrupted);

  MapStream other = smallStream();
  other.first_seed += 1;
  TrainRequest wrong = streamRequest(other, 400, testing::tempPath("wrong_stream.pt"));
  wrong.resume_path = first.checkpoint_path;
  EXPECT_THROW(train(wrong, StopCondition()), InputError);
  // Field-like patches instead of blobs are another stream too.
  MapStream solid = smallStream();
  solid.generator.solid = true;
  TrainRequest patches = streamRequest(solid, 400, testing::tempPath("solid_stream.pt"));
  patches.resume_path = first.checkpoint_path;
  try {
    train(patches, StopCondition());
    ADD_FAILURE() << "resumed a blob stream's checkpoint on patches";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("another map stream"), std::string::npos) << e.what();
  }
  TrainRequest same = streamRequest(stream, 400, testing::tempPath("resumed_stream.pt"));
  same.resume_path = first.checkpoint_path;
  EXPECT_EQ(train(same, StopCondition()).steps, 400);
  for (const std::string& p : {first.model_path, first.checkpoint_path, same.model_path}) {
    std::remove(p.c_str());
  }
}

// --init: training starts from the model's weights and takes its network settings; with no
// update in the run the model written plans exactly as the one it started from.
TEST(GeneralModel, InitStartsFromTheModelsWeights) {
  const MapStream stream = smallStream();
  const std::string base = testing::tempPath("init_base.pt");
  train(streamRequest(stream, 200, base), StopCondition());

  const grid::TaskMap map = tinyMap();
  TrainRequest tune;
  tune.map = &map;
  tune.planner = paperSettings();
  tune.rl = smallSettings();
  tune.rl.network.expert_hidden = 48;  // replaced by the model's, or its weights could not load
  tune.rl.training.steps = 5;
  tune.rl.training.warmup_steps = 1000;  // no update: the weights stay the model's
  tune.algorithm = Algorithm::MoeD3qn;
  tune.init_path = base;
  tune.eval_every = 0;
  tune.model_path = testing::tempPath("init_tuned.pt");
  train(tune, StopCondition());
  const PlanResult before = planWith(base, map);
  const PlanResult after = planWith(tune.model_path, map);
  ASSERT_EQ(before.route.steps.size(), after.route.steps.size());
  for (std::size_t i = 0; i < before.route.steps.size(); ++i) {
    EXPECT_EQ(before.route.steps[i].cell, after.route.steps[i].cell) << i;
  }
  // The fine-tune plans (and trained) at the starting model's gate temperature, not at its own
  // schedule's (here 2.5 throughout), unless told to anneal afresh.
  const auto planTau = [](const std::string& path) {
    return nlohmann::json::parse(Agent::readMeta(path)).at("plan_tau").get<double>();
  };
  const double base_tau = planTau(base);
  ASSERT_LT(base_tau, 2.0);
  tune.rl.training.tau_start = 3.0;
  tune.rl.training.tau_min = 2.5;
  train(tune, StopCondition());
  EXPECT_DOUBLE_EQ(planTau(tune.model_path), base_tau);
  tune.rl.training.tau_from_init = false;
  train(tune, StopCondition());
  EXPECT_DOUBLE_EQ(planTau(tune.model_path), 2.5);

  tune.algorithm = Algorithm::D3qn;
  EXPECT_THROW(train(tune, StopCondition()), InputError);
  std::remove(base.c_str());
  std::remove(tune.model_path.c_str());
}

// A fine-tune of a general model is judged as `hcpp plan` flies it (window by window, with A*'s
// nudges where the policy stalls), so the evaluation it keeps is the route the tuned model plans,
// and the model it started from is the first candidate.
TEST(GeneralModel, FineTuneKeepsThePolicyThatPlansBest) {
  const MapStream stream = smallStream();
  const std::string base = testing::tempPath("judged_base.pt");
  train(streamRequest(stream, 200, base), StopCondition());
  const grid::TaskMap map = tinyMap();
  const PlanResult before = planWith(base, map);
  TrainRequest tune;
  tune.map = &map;
  tune.planner = paperSettings();
  tune.rl = smallSettings();
  tune.rl.training.steps = 300;
  tune.rl.training.stop_at_bound = 0;
  tune.algorithm = Algorithm::MoeD3qn;
  tune.init_path = base;
  tune.eval_every = 100;
  tune.model_path = testing::tempPath("judged_tuned.pt");
  const TrainResult tuned = train(tune, StopCondition());
  const PlanResult after = planWith(tune.model_path, map);
  EXPECT_EQ(tuned.best_evaluation.at("path_length").get<int>(), after.route.metrics.path_length);
  EXPECT_EQ(tuned.best_evaluation.at("complete").get<bool>(),
            after.route.status == grid::RouteStatus::Complete);
  // Never worse than the start: complete if it was, and no longer.
  if (before.route.status == grid::RouteStatus::Complete) {
    EXPECT_EQ(after.route.status, grid::RouteStatus::Complete);
    EXPECT_LE(after.route.metrics.path_length, before.route.metrics.path_length);
  }
  // The start is a candidate before any update, demonstrations' pretraining included: the
  // evaluation at step 0 is of the starting weights, so a model kept from step 0 plans as the
  // start did, and one kept from later plans no worse.
  tune.rl.training.steps = 1;
  tune.rl.training.demo_share = 0.25;
  tune.rl.training.demo_pretrain = 200;
  tune.rl.training.learning_rate = 1;
  const TrainResult pretrained = train(tune, StopCondition());
  const PlanResult kept = planWith(tune.model_path, map);
  if (pretrained.best_evaluation.at("step").get<long>() == 0) {
    EXPECT_EQ(kept.route.status, before.route.status);
    EXPECT_EQ(kept.route.metrics.path_length, before.route.metrics.path_length);
  } else if (before.route.status == grid::RouteStatus::Complete) {
    EXPECT_EQ(kept.route.status, grid::RouteStatus::Complete);
    EXPECT_LE(kept.route.metrics.path_length, before.route.metrics.path_length);
  }
  std::remove(base.c_str());
  std::remove(tune.model_path.c_str());
}

// The policy's move with hierarchy.turn_penalty, repeat_penalty and pass_penalty: Q traded
// against the turn, against entering a sprayed cell and against leaving an open pass.
TEST(Hierarchy, PenalisedMoveTradesQAgainstTurnsAndRepeats) {
  const int north = grid::moveIndex(grid::Move::N);
  const int east = grid::moveIndex(grid::Move::E);
  const int south = grid::moveIndex(grid::Move::S);
  std::vector<float> q(kActions, 0.0f);
  q[north] = 1.0f;
  q[east] = 1.4f;
  const auto turn = [](double t) { return MovePenalties{t, 0.0}; };
  EXPECT_EQ(penalisedMove(q, 0, north, 0, turn(0.0)), east);  // no penalty: the greedy move
  EXPECT_EQ(penalisedMove(q, 0, north, 0, turn(1.0)), north);  // turning east costs 0.5 > 0.4
  EXPECT_EQ(penalisedMove(q, 0, north, 0, turn(0.5)), east);   // costs 0.25 < 0.4
  EXPECT_EQ(penalisedMove(q, 0, -1, 0, turn(1.0)), east);      // just took off: no heading
  EXPECT_EQ(penalisedMove(q, 0, south, 0, turn(1.0)), east);   // reversing north costs 1.0
  const std::uint8_t no_north = static_cast<std::uint8_t>(0xff & ~(1 << north));
  EXPECT_EQ(penalisedMove(q, no_north, north, 0, turn(1.0)), east);
  // East enters a sprayed cell: charged 0.5 it scores 0.9 and north (1.0) wins; charged 0.3 it
  // scores 1.1 and wins.
  const std::uint8_t east_sprayed = static_cast<std::uint8_t>(1 << east);
  EXPECT_EQ(penalisedMove(q, 0, -1, east_sprayed, MovePenalties{0.0, 0.5}), north);
  EXPECT_EQ(penalisedMove(q, 0, -1, east_sprayed, MovePenalties{0.0, 0.3}), east);
  // Both: heading east, north costs a 90-degree turn (0.5) and east is sprayed (1.0).
  EXPECT_EQ(penalisedMove(q, 0, east, east_sprayed, MovePenalties{1.0, 1.0}), north);
  // Heading north with an open cell ahead: east (1.4) pays 0.5 for leaving the pass and loses
  // to north (1.0); with nothing open ahead, or charged 0.3, east wins.
  const MovePenalties pass{0.0, 0.0, 0.5};
  EXPECT_EQ(penalisedMove(q, 0, north, 0, pass, /*open_ahead=*/true), north);
  EXPECT_EQ(penalisedMove(q, 0, north, 0, pass, /*open_ahead=*/false), east);
  EXPECT_EQ(penalisedMove(q, 0, north, 0, MovePenalties{0.0, 0.0, 0.3}, true), east);
}

// A 30 x 30 map, larger than the shipped model's 24: three blocks of level 1, two of them in the
// same 12 x 12 tile, and `far` cells of level 2 in the far corner from the station.
grid::TaskMap threeBlocksMap() {
  std::vector<std::string> rows(30, std::string(30, '.'));
  rows[15][15] = 'B';
  for (int r = 1; r <= 3; ++r) {
    for (int c = 1; c <= 3; ++c) rows[r][c] = '1';
    for (int c = 7; c <= 9; ++c) rows[r][c] = '1';
  }
  for (int r = 20; r <= 22; ++r) {
    for (int c = 20; c <= 22; ++c) rows[r][c] = '1';
  }
  for (int r = 24; r <= 28; ++r) {
    for (int c = 24; c <= 28; ++c) rows[r][c] = '2';
  }
  std::string text;
  for (const std::string& row : rows) text += row + "\n";
  return grid::parseMap(text, "three_blocks.map");
}

HierarchicalOutcome flyShipped(const grid::TaskMap& map, const PlannerSettings& settings,
                               Environment& env) {
  const LoadedModel model = loadModel(shippedModelPath(Algorithm::MoeD3qn));
  const ObservationBuilder builder(map, model.observation);
  return flyHierarchically(env, builder, *model.agent, model.plan_tau, settings.hierarchy,
                           /*transits=*/true, StopCondition());
}

// With hierarchy.split_pieces a tile's two blocks are two windows, flown one after the other.
TEST(Hierarchy, SplitPiecesGivesAWindowPerConnectedPiece) {
  ::unsetenv("HCPP_MODELS_DIR");
  const grid::TaskMap map = threeBlocksMap();
  PlannerSettings settings = paperSettings();
  settings.energy.battery_capacity *= 10;  // no station trips: the windows alone
  for (const bool split : {false, true}) {
    settings.hierarchy.split_pieces = split;
    Environment env(map, settings, 0);
    const HierarchicalOutcome outcome = flyShipped(map, settings, env);
    EXPECT_TRUE(env.done());
    // Level 1: the shared tile and the middle one (three pieces when split); level 2: one.
    EXPECT_EQ(outcome.windows, split ? 4 : 3);
    // The one leg from a station is the take-off, A*'s flight (if any) from the start.
    ASSERT_EQ(outcome.sources.size(), env.trajectory().size());
    const auto first_leg = std::find_if(outcome.sources.begin(), outcome.sources.end(),
                                        [](StepSource s) { return s != StepSource::Transit; });
    EXPECT_EQ(outcome.station_returns, first_leg - outcome.sources.begin());
  }
}

// The paper's battery cannot reach the far corner and back in one go: A* flies back from the
// station after each trip, and those steps are counted apart from the windows' transits.
TEST(Hierarchy, CountsTheLegsBackFromAStation) {
  ::unsetenv("HCPP_MODELS_DIR");
  const grid::TaskMap map = threeBlocksMap();
  const PlannerSettings settings = paperSettings();
  Environment env(map, settings, 0);
  const HierarchicalOutcome outcome = flyShipped(map, settings, env);
  EXPECT_TRUE(env.done());
  const auto count = [&](StepSource source) {
    return std::count(outcome.sources.begin(), outcome.sources.end(), source);
  };
  EXPECT_GT(count(StepSource::Station), 0);
  EXPECT_GT(outcome.station_returns, 0);
  EXPECT_LE(outcome.station_returns, count(StepSource::Transit));
}

// hierarchy.policy_reach: how far a window's next open cell may be for the policy to fly there
// itself. Close to 0, A* flies every take-off; very large, the policy flies even the first one.
TEST(Hierarchy, PolicyReachDecidesWhoFliesToAWindow) {
  ::unsetenv("HCPP_MODELS_DIR");
  const grid::TaskMap map = threeBlocksMap();
  PlannerSettings settings = paperSettings();
  settings.energy.battery_capacity *= 10;
  settings.hierarchy.policy_reach = 0.1;
  Environment near(map, settings, 0);
  EXPECT_GT(flyShipped(map, settings, near).station_returns, 0);
  settings.hierarchy.policy_reach = 1000;
  Environment far(map, settings, 0);
  const HierarchicalOutcome outcome = flyShipped(map, settings, far);
  EXPECT_EQ(outcome.station_returns, 0);
  EXPECT_TRUE(far.done());
}

// Large penalties reach the policy's choice: with a turn penalty it flies fewer turns, with a
// repeat penalty fewer moves into sprayed cells, than the plain greedy policy on the same map.
TEST(Hierarchy, PenaltiesStraightenThePolicyAndKeepItOffSprayedCells) {
  ::unsetenv("HCPP_MODELS_DIR");
  // A 20 x 20 patch of a solid field, where the plain policy re-enters sprayed cells.
  MapGeneratorOptions patch;
  patch.min_size = patch.max_size = 20;
  patch.solid = true;
  const grid::TaskMap map = generatePaperLikeMap(patch, 3);
  PlannerSettings settings = paperSettings();
  settings.energy.battery_capacity *= 10;
  const auto fly = [&](double turn, double repeat, int& turns, int& repeats, double pass = 0) {
    settings.hierarchy.turn_penalty = turn;
    settings.hierarchy.repeat_penalty = repeat;
    settings.hierarchy.pass_penalty = pass;
    Environment env(map, settings, 0);
    const HierarchicalOutcome outcome = flyShipped(map, settings, env);
    EXPECT_TRUE(env.done());
    const std::vector<grid::RouteStep>& steps = env.trajectory();
    turns = repeats = 0;
    for (std::size_t i = 0; i < steps.size(); ++i) {
      if (outcome.sources[i] != StepSource::Policy) continue;
      if (steps[i].event == grid::StepEvent::Repeat) ++repeats;
      if (i > 0 && outcome.sources[i - 1] == StepSource::Policy &&
          steps[i].move != steps[i - 1].move) {
        ++turns;
      }
    }
  };
  int plain_turns = 0, plain_repeats = 0, turns = 0, repeats = 0;
  fly(0.0, 0.0, plain_turns, plain_repeats);
  fly(50.0, 0.0, turns, repeats);
  EXPECT_LT(turns, plain_turns);
  ASSERT_GT(plain_repeats, 0) << "the map no longer makes the plain policy repeat";
  fly(0.0, 50.0, turns, repeats);
  EXPECT_LT(repeats, plain_repeats);
  fly(0.0, 0.0, turns, repeats, 50.0);  // passes flown to their ends
  EXPECT_LT(turns, plain_turns);
}

// hierarchy.window_trials flies each window with several penalty sets and keeps the flight that
// spends the least energy there. With one window on the map that is the whole flight, so it
// spends no more than the one flight of the settings alone (here less); and the same map gives
// the same route.
TEST(Hierarchy, WindowTrialsKeepTheCheapestFlightOfAWindow) {
  ::unsetenv("HCPP_MODELS_DIR");
  std::vector<std::string> rows(30, std::string(30, '.'));
  rows[15][15] = 'B';
  for (int r = 2; r <= 10; ++r) {
    for (int c = 1; c <= 10; ++c) rows[r][c] = '1';
  }
  std::string text;
  for (const std::string& row : rows) text += row + "\n";
  const grid::TaskMap map = grid::parseMap(text, "one_window.map");
  PlannerSettings settings = paperSettings();
  settings.energy.battery_capacity *= 10;  // no station trips
  const auto fly = [&](int trials) {
    settings.hierarchy.window_trials = trials;
    Environment env(map, settings, 0);
    const HierarchicalOutcome outcome = flyShipped(map, settings, env);
    EXPECT_TRUE(env.done());
    EXPECT_EQ(outcome.windows, 1);
    return env.trajectory();
  };
  const auto energy = [](const std::vector<grid::RouteStep>& steps) {
    double total = 0;
    for (const grid::RouteStep& step : steps) total += step.energy;
    return total;
  };
  const std::vector<grid::RouteStep> one = fly(1);
  const std::vector<grid::RouteStep> four = fly(4);
  // No more by construction; on this map another penalty set flies the block cheaper.
  EXPECT_LT(energy(four), energy(one));
  const std::vector<grid::RouteStep> again = fly(4);
  ASSERT_EQ(again.size(), four.size());
  for (std::size_t i = 0; i < four.size(); ++i) EXPECT_EQ(again[i].cell, four[i].cell) << i;
}

// The model shipped in models/ loads with this build and plans a scenario map it never saw,
// without training: complete and validator-clean. CI fails here when a change leaves the code
// unable to read it (retrain it with scripts/train-general.sh).
TEST(ShippedModel, PlansAnUnseenScenarioMapCompleteAndValid) {
  ::unsetenv("HCPP_MODELS_DIR");
  const std::string shipped = shippedModelPath(Algorithm::MoeD3qn);
  ASSERT_FALSE(shipped.empty()) << "models/moe-d3qn-general.pt is missing";
  const LoadedModel model = loadModel(shipped);
  EXPECT_GE(generalModelMaxSide(model.meta), 24);
  const grid::TaskMap map =
      grid::readMapFile(std::string(HCPP_SOURCE_DIR) + "/sample_data/scenarios/two_level.map");
  registerLearnedPlanners();
  PlanningProblem problem;
  problem.map = &map;
  problem.map_path = "two_level.map";
  problem.settings = paperSettings();
  // No model option: the registry's factory takes the shipped one.
  const PlanResult result = makePlanner("moe-d3qn")->plan(problem, StopCondition());
  EXPECT_EQ(result.status, PlanStatus::Complete) << result.message;
  const ValidationReport report = validateRoute(map, result.route, paperSettings());
  EXPECT_TRUE(report.ok()) << (report.ok() ? "" : report.problems.front());
  // The policy flew every step but the environment's automatic station trips.
  for (const std::string& part : result.route.planners) {
    EXPECT_TRUE(part == "moe-d3qn" || part == "station") << part;
  }
}

// The rollout search improves on the shipped model's own flight where that flight wastes moves:
// on map-1002 of the suite the policy flies 58 moves (tsp 43) and two candidate moves a
// decision find a shorter route (docs/benchmarks.md, "Generalisation"), still the policy's.
TEST(ShippedModel, RolloutSearchShortensItsFlightOnASuiteMap) {
  ::unsetenv("HCPP_MODELS_DIR");
  const grid::TaskMap map =
      grid::readMapFile(std::string(HCPP_SOURCE_DIR) + "/sample_data/scenarios/suite/map-1002.map");
  registerLearnedPlanners();
  PlanningProblem problem;
  problem.map = &map;
  problem.map_path = "map-1002.map";
  problem.settings = paperSettings();
  const PlanResult greedy = makePlanner("moe-d3qn")->plan(problem, StopCondition());
  PlannerOptions options;
  options.rollout_candidates = 2;
  const PlanResult searched = makePlanner("moe-d3qn", options)->plan(problem, StopCondition());
  ASSERT_EQ(searched.status, PlanStatus::Complete) << searched.message;
  const ValidationReport report = validateRoute(map, searched.route, paperSettings());
  EXPECT_TRUE(report.ok()) << (report.ok() ? "" : report.problems.front());
  EXPECT_LT(searched.route.metrics.path_length, greedy.route.metrics.path_length);
  for (const std::string& part : searched.route.planners) {
    EXPECT_TRUE(part == "moe-d3qn" || part == "station") << part;
  }
}

}  // namespace
}  // namespace hcpp::planner::rl

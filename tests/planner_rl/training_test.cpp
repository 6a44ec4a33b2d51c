// Training end to end on a tiny map: a seeded run learns a complete greedy route (a random policy
// does not), resume continues counters and schedules exactly, and every learned planner's routes
// pass the validator (the conformance suite for learned planners).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>

#include "../planner/paper_settings.h"
#include "grid/errors.h"
#include "grid/map_format.h"
#include "planner/map_generator.h"
#include "planner/rl/demonstrations.h"
#include "planner/rl/learned_planner.h"
#include "planner/rl/model_file.h"
#include "planner/rl/rl_settings.h"
#include "planner/rl/rollout.h"
#include "planner/validator.h"
#include "rl_test_support.h"

namespace hcpp::planner::rl {
namespace {

using testing::smallSettings;
using testing::tinyMap;

const testing::OneThread kOneThread;

TrainRequest tinyRequest(const grid::TaskMap& map, Algorithm algorithm, int steps,
                         const std::string& model) {
  TrainRequest request;
  request.map = &map;
  request.map_path = "tiny.map";
  request.planner = paperSettings();
  request.rl = smallSettings();
  request.rl.training.steps = steps;
  request.algorithm = algorithm;
  request.seed = 0;
  request.model_path = model;
  request.eval_every = 500;
  return request;
}

PlanResult planWith(const std::string& algorithm, const std::string& model,
                    const grid::TaskMap& map, bool repair = false, int beam_width = 0,
                    int rollout_candidates = 0) {
  registerLearnedPlanners();
  PlannerOptions options;
  options.model_path = model;
  options.repair = repair;
  options.beam_width = beam_width;
  options.rollout_candidates = rollout_candidates;
  PlanningProblem problem;
  problem.map = &map;
  problem.map_path = "tiny.map";
  problem.settings = paperSettings();
  return makePlanner(algorithm, options)->plan(problem, StopCondition());
}

TEST(Training, TinyMapLearnsACompleteRouteRandomDoesNot) {
  const grid::TaskMap map = tinyMap();
  const std::string model = testing::tempPath("tiny_d3qn.pt");
  // D3QN with the CLI's batch and replay sizes: the smallest seeded setting we measured to learn
  // this map within the time budget (see docs/algorithms.md, "Learned planners").
  TrainRequest request = tinyRequest(map, Algorithm::D3qn, 20000, model);
  request.rl.training.batch_size = 64;
  request.rl.training.replay_capacity = 60000;
  request.rl.training.stop_at_bound = 0;  // the budget this was measured with, whole
  const TrainResult result = train(request, StopCondition());
  // Its wall time (about 16 s on an idle core) is a benchmark figure, not asserted here: a
  // timed unit test fails on a busy machine for reasons that have nothing to do with learning.
  EXPECT_EQ(result.steps, 20000);
  EXPECT_FALSE(result.interrupted);

  const PlanResult learned = planWith("d3qn", model, map);
  EXPECT_EQ(learned.status, PlanStatus::Complete) << learned.message;
  EXPECT_EQ(learned.route.metrics.covered, map.taskCellCount());
  const PlannerSettings settings = paperSettings();
  const ValidationReport report = validateRoute(map, learned.route, settings);
  EXPECT_TRUE(report.ok()) << (report.ok() ? "" : report.problems.front());

  // A uniformly random valid-move policy under the same episode rules.
  Environment env(map, settings, 0);
  std::mt19937_64 rng(0);
  while (!env.done()) {
    grid::Move m;
    do {
      m = static_cast<grid::Move>(rng() % 8);
    } while (!env.isValidMove(m));
    env.step(m);
  }
  EXPECT_LT(coveredCells(env), map.taskCellCount());
  std::remove(model.c_str());
}

// On a map where the only valid first move covers the only task cell, the first greedy
// evaluation is at the coverage bound, so training ends there; with the stop off it runs on.
// DQfD (training.demo_share): the tsp tour flown into its own replay, pre-training on it and a
// margin loss that ranks the demonstrated move first. After the pre-training and one step, the
// greedy D3QN route is complete; plain D3QN needs about 20 000 steps on this map (above).
// MoE-D3QN imitates far more slowly (its margin loss stays near the margin after 500 updates,
// where D3QN's falls to 0.03; docs/benchmarks.md), so it gets the shared expert, three times the
// pre-training, 500 steps and a fixed gate temperature: a Q learned at one temperature is not the
// Q at another, and Eq. 13's schedule would fall from 2 to 0.5 within this short run.
TEST(Training, TspDemonstrationsGiveACompleteRouteBeforeTraining) {
  const grid::TaskMap map = tinyMap();
  for (Algorithm algorithm : {Algorithm::D3qn, Algorithm::MoeD3qn}) {
    const std::string model = testing::tempPath("tiny_demo.pt");
    const bool moe = algorithm == Algorithm::MoeD3qn;
    const int steps = moe ? 500 : 1;
    TrainRequest request = tinyRequest(map, algorithm, steps, model);
    request.eval_every = steps;
    request.rl.training.demo_share = 0.25;
    request.rl.training.demo_pretrain = moe ? 1500 : 500;
    request.rl.training.stop_at_bound = 0;
    if (moe) {
      request.rl.network.shared_expert = true;
      request.rl.training.tau_start = request.rl.training.tau_min = 1.0;
    }
    const TrainResult result = train(request, StopCondition());
    EXPECT_EQ(result.steps, steps);
    EXPECT_GE(result.updates, request.rl.training.demo_pretrain);
    const PlanResult learned = planWith(algorithmName(algorithm), model, map);
    EXPECT_EQ(learned.status, PlanStatus::Complete)
        << algorithmName(algorithm) << ": " << learned.message;
    const ValidationReport report = validateRoute(map, learned.route, paperSettings());
    EXPECT_TRUE(report.ok()) << (report.ok() ? "" : report.problems.front());
    std::remove(model.c_str());
  }
}

// A whole planned route is replayed as it was flown, station trips included: astar's route on a
// map with recharges, flown again in a fresh environment, enters the same cells in the same
// order and ends the episode.
TEST(Training, ReplayFliesAPlannedRouteCellForCell) {
  const grid::TaskMap map =
      grid::readMapFile(std::string(HCPP_SOURCE_DIR) + "/sample_data/scenarios/three_level.map");
  PlanningProblem problem;
  problem.map = &map;
  problem.settings = paperSettings();
  const PlanResult astar = makePlanner("astar")->plan(problem, StopCondition());
  ASSERT_EQ(astar.status, PlanStatus::Complete) << astar.message;
  const std::vector<grid::RouteStep>& steps = astar.route.steps;
  const auto trips = std::count_if(steps.begin(), steps.end(),
                                   [](const grid::RouteStep& s) { return s.to_station; });
  ASSERT_GT(trips, 0);
  Environment env(map, problem.settings, 0);
  std::size_t issued = 0;
  EXPECT_EQ(replayRoute(env, steps, [&](grid::Move, const StepResult&) { ++issued; }),
            steps.size());
  EXPECT_LE(issued, steps.size());
  ASSERT_EQ(env.trajectory().size(), steps.size());
  for (std::size_t i = 0; i < steps.size(); ++i) {
    EXPECT_EQ(env.trajectory()[i].cell, steps[i].cell) << "step " << i;
  }
  EXPECT_TRUE(env.done());
}

// training.demo_planner=swath demonstrates swath's whole route. On a patch of a field in the
// physical units it takes several sorties, whose breaks swath flies itself at pass ends, and the
// replay follows every step of it. The transitions are the moves the replay issued, so no more
// than the route's steps.
TEST(Training, SwathDemonstrationsFollowTheWholeRoute) {
  MapGeneratorOptions patch;
  patch.solid = true;
  patch.min_size = patch.max_size = 20;
  patch.cell_size = 11;
  const grid::TaskMap map = generatePaperLikeMap(patch, 4);
  const PlannerSettings physical;  // the default UAV, energy.units si
  PlanningProblem problem;
  problem.map = &map;
  problem.settings = physical;
  const PlanResult swath = makePlanner("swath")->plan(problem, StopCondition());
  ASSERT_EQ(swath.status, PlanStatus::Complete) << swath.message;
  ASSERT_GT(swath.route.metrics.sorties, 1);

  const ObservationSettings observation;
  AgentSpec spec;
  spec.algorithm = Algorithm::D3qn;
  spec.training = smallSettings().training;
  spec.shape = ObservationBuilder(map, observation).shape();
  const std::vector<DemoSource> sources = {{&map, 0, physical}};
  std::vector<std::size_t> replayed;
  spec.training.demo_planner = "swath";
  const auto demos = demonstrations(sources, spec, observation, StopCondition(), &replayed);
  ASSERT_EQ(replayed.size(), 1u);
  EXPECT_EQ(replayed[0], swath.route.steps.size());
  EXPECT_GT(demos->size(), 0);
  EXPECT_LE(static_cast<std::size_t>(demos->size()), swath.route.steps.size());

  // tsp's tour, replayed as the moves it issued, is followed to its end too.
  spec.training.demo_planner = "tsp";
  replayed.clear();
  EXPECT_GT(demonstrations(sources, spec, observation, StopCondition(), &replayed)->size(), 0);
  ASSERT_EQ(replayed.size(), 1u);
  EXPECT_GT(replayed[0], 0u);
}

TEST(Training, StopsEarlyWhenTheGreedyRouteReachesTheBound) {
  const grid::TaskMap corridor = grid::parseMap("B1\n", "corridor.map");
  TrainRequest request = tinyRequest(corridor, Algorithm::D3qn, 900, "");
  request.rl.training.warmup_steps = 100;
  request.eval_every = 300;
  const TrainResult stopped = train(request, StopCondition());
  EXPECT_TRUE(stopped.stopped_at_bound);
  EXPECT_EQ(stopped.steps, 300);
  ASSERT_FALSE(stopped.best_evaluation.is_null());
  EXPECT_EQ(stopped.best_evaluation["path_length"], 1);

  request.rl.training.stop_at_bound = 0;
  const TrainResult full = train(request, StopCondition());
  EXPECT_FALSE(full.stopped_at_bound);
  EXPECT_EQ(full.steps, 900);
}

// The diagnostics a researcher reads to see why a network learns or not: present for every
// window of updates, gate statistics only for MoE-D3QN, gradients for every part.
TEST(Training, DiagnosticsRecordQScaleGateAndGradientsPerPart) {
  const grid::TaskMap map = tinyMap();
  for (Algorithm algorithm : {Algorithm::MoeD3qn, Algorithm::D3qn}) {
    TrainRequest request = tinyRequest(map, algorithm, 600, "");
    request.eval_every = 0;
    request.diagnostics_every = 25;
    const TrainResult result = train(request, StopCondition());
    // 600 steps, warm-up 200, one update every 4th step from step 200: 101 updates, 4 windows.
    ASSERT_EQ(result.updates, 101);
    ASSERT_EQ(result.diagnostics.size(), 4u);
    long previous_step = 0;
    for (const DiagnosticRecord& d : result.diagnostics) {
      EXPECT_GT(d.step, previous_step);
      previous_step = d.step;
      EXPECT_TRUE(std::isfinite(d.q_mean));
      EXPECT_GE(d.q_abs_max, std::abs(d.q_mean));
      EXPECT_GT(d.td_abs, 0.0);
      EXPECT_GT(d.grad_norm, 0.0);
      std::vector<std::string> groups;
      for (const auto& [group, norm] : d.grad_groups) {
        groups.push_back(group);
        EXPECT_GE(norm, 0.0) << group;
      }
      EXPECT_NE(std::find(groups.begin(), groups.end(), "grid_encoder"), groups.end());
      if (algorithm == Algorithm::MoeD3qn) {
        ASSERT_EQ(d.usage.size(), 3u);  // smallSettings: three experts
        EXPECT_NEAR(d.usage[0] + d.usage[1] + d.usage[2], 1.0, 1e-4);
        EXPECT_GT(d.gate_entropy, 0.0);
        EXPECT_LE(d.gate_entropy, std::log(3.0) + 1e-6);
        EXPECT_NE(std::find(groups.begin(), groups.end(), "lstm"), groups.end());
        EXPECT_NE(std::find(groups.begin(), groups.end(), "experts.2"), groups.end());
      } else {
        EXPECT_TRUE(d.usage.empty());
        EXPECT_EQ(d.gate_entropy, 0.0);
      }
    }
  }
}

TEST(Training, TrainingLimitsTruncateEpisodesOnly) {
  const grid::TaskMap map = tinyMap();
  TrainRequest request = tinyRequest(map, Algorithm::D3qn, 600, "");
  request.rl.training.t_max = 20;
  request.rl.training.n_max = 6;
  request.eval_every = 0;
  const TrainResult result = train(request, StopCondition());
  ASSERT_FALSE(result.history.empty());
  int cut = 0;
  for (const EpisodeRecord& r : result.history) {
    EXPECT_LE(r.steps, 20);
    if (r.termination == "train_limit") ++cut;
  }
  EXPECT_GT(cut, 0);
}

// A checkpoint by wall time as well as by steps, so a kill on a slow machine loses little; and a
// checkpointed run learns exactly what an unbroken one does.
TEST(Training, CheckpointsByTimeDoNotChangeTheTraining) {
  const grid::TaskMap map = tinyMap();
  TrainRequest plain = tinyRequest(map, Algorithm::D3qn, 200, testing::tempPath("plain.pt"));
  plain.rl.training.checkpoint_every = 0;
  plain.rl.training.checkpoint_minutes = 0;
  const TrainResult unbroken = train(plain, StopCondition());

  TrainRequest timed = tinyRequest(map, Algorithm::D3qn, 200, testing::tempPath("timed.pt"));
  timed.rl.training.checkpoint_every = 0;
  timed.rl.training.checkpoint_minutes = 1e-9;  // due after every step
  timed.checkpoint_path = testing::tempPath("timed.ckpt");
  int written = 0;
  TrainCallbacks callbacks;
  callbacks.checkpoint = [&](const std::string& path) {
    EXPECT_EQ(path, timed.checkpoint_path);
    ++written;
  };
  const TrainResult checkpointed = train(timed, StopCondition(), callbacks);
  EXPECT_GE(written, 150);  // one per step but the last
  ASSERT_EQ(checkpointed.history.size(), unbroken.history.size());
  for (std::size_t i = 0; i < unbroken.history.size(); ++i) {
    EXPECT_EQ(checkpointed.history[i].end_step, unbroken.history[i].end_step) << i;
    EXPECT_DOUBLE_EQ(checkpointed.history[i].reward, unbroken.history[i].reward) << i;
  }
  for (const std::string& p : {plain.model_path, timed.model_path, timed.checkpoint_path}) {
    std::remove(p.c_str());
  }
}

TEST(Training, ResumeContinuesCountersAndSchedules) {
  const grid::TaskMap map = tinyMap();
  TrainRequest full = tinyRequest(map, Algorithm::MoeD3qn, 1200, testing::tempPath("full.pt"));
  const TrainResult uninterrupted = train(full, StopCondition());

  // The same run, stopped after the first episode that ends past step 500, then resumed.
  TrainRequest first = tinyRequest(map, Algorithm::MoeD3qn, 1200, testing::tempPath("part.pt"));
  first.checkpoint_path = testing::tempPath("part.ckpt");
  std::atomic<bool> cancel{false};
  TrainCallbacks callbacks;
  callbacks.episode = [&](const EpisodeRecord& r) {
    if (r.end_step > 500) cancel = true;
  };
  const TrainResult part = train(first, StopCondition(&cancel), callbacks);
  ASSERT_TRUE(part.interrupted);
  ASSERT_LT(part.steps, 1200);

  TrainRequest second = tinyRequest(map, Algorithm::MoeD3qn, 1200, testing::tempPath("res.pt"));
  second.resume_path = first.checkpoint_path;
  const TrainResult resumed = train(second, StopCondition());
  EXPECT_EQ(resumed.steps, 1200);
  EXPECT_EQ(resumed.updates, uninterrupted.updates);
  EXPECT_EQ(resumed.episodes, uninterrupted.episodes);
  ASSERT_EQ(resumed.history.size(), uninterrupted.history.size());
  for (std::size_t i = 0; i < resumed.history.size(); ++i) {
    EXPECT_EQ(resumed.history[i].end_step, uninterrupted.history[i].end_step) << i;
    EXPECT_DOUBLE_EQ(resumed.history[i].epsilon, uninterrupted.history[i].epsilon) << i;
    EXPECT_DOUBLE_EQ(resumed.history[i].tau, uninterrupted.history[i].tau) << i;
    EXPECT_NEAR(resumed.history[i].reward, uninterrupted.history[i].reward, 1e-6) << i;
  }
  // A checkpoint of another map is refused.
  const grid::TaskMap other = grid::parseMap("B.1\n.1.\n2..\n", "other.map");
  TrainRequest wrong = tinyRequest(other, Algorithm::MoeD3qn, 1200, testing::tempPath("w.pt"));
  wrong.resume_path = first.checkpoint_path;
  EXPECT_THROW(train(wrong, StopCondition()), InputError);
  // So is one whose episodes ran with other planner settings, or of another algorithm: both
  // would go on training something else than the checkpoint's run, without a word.
  EXPECT_EQ(resumeMismatch(second), "");
  TrainRequest other_reward = second;
  other_reward.planner.reward.cover += 1;
  const std::string reward_mismatch = resumeMismatch(other_reward);
  EXPECT_NE(reward_mismatch.find("the checkpoint was trained with reward.cover="),
            std::string::npos)
      << reward_mismatch;
  EXPECT_THROW(train(other_reward, StopCondition()), InputError);
  TrainRequest other_algo = second;
  other_algo.algorithm = Algorithm::Dqn;
  EXPECT_NE(resumeMismatch(other_algo).find("the checkpoint trains moe-d3qn, not dqn"),
            std::string::npos)
      << resumeMismatch(other_algo);
  for (const std::string& p :
       {full.model_path, first.model_path, first.checkpoint_path, second.model_path}) {
    std::remove(p.c_str());
  }
}

// Every learned planner: a short training, then greedy routes that pass the validator, with and
// without --repair; --repair always completes and labels tsp's steps.
class LearnedConformance : public ::testing::TestWithParam<std::string> {};

TEST_P(LearnedConformance, RoutesPassTheValidator) {
  const grid::TaskMap map = tinyMap();
  const std::string model = testing::tempPath(GetParam() + ".pt");
  train(tinyRequest(map, parseAlgorithm(GetParam()), 1500, model), StopCondition());
  const PlannerSettings settings = paperSettings();
  for (bool repair : {false, true}) {
    const PlanResult result = planWith(GetParam(), model, map, repair);
    EXPECT_NE(result.status, PlanStatus::Failed) << result.message;
    const ValidationReport report = validateRoute(map, result.route, settings);
    EXPECT_TRUE(report.ok()) << (report.ok() ? "" : report.problems.front());
    EXPECT_EQ(result.route.metrics.priority_violations, 0);
    EXPECT_EQ(result.route.planner, GetParam());
    if (repair) {
      EXPECT_EQ(result.status, PlanStatus::Complete) << result.message;
      if (result.route.planners.size() == 2) {
        EXPECT_EQ(result.route.planners[1], "tsp");
        EXPECT_EQ(result.route.steps.back().planner, 1);
      }
    }
  }
  // Same model, same seed, same route.
  EXPECT_EQ(grid::routeToJson(planWith(GetParam(), model, map).route)["steps"],
            grid::routeToJson(planWith(GetParam(), model, map).route)["steps"]);
  // A model for another algorithm or another map shape is refused.
  const std::string other = GetParam() == "dqn" ? "ddqn" : "dqn";
  EXPECT_THROW(planWith(other, model, map), InputError);
  const grid::TaskMap bigger =
      grid::parseMap("B.1..1\n.1....\n2.....\n......\n......\n.....2\n", "bigger.map");
  EXPECT_THROW(planWith(GetParam(), model, bigger), InputError);
  std::remove(model.c_str());
}

INSTANTIATE_TEST_SUITE_P(Learned, LearnedConformance,
                         ::testing::Values("dqn", "ddqn", "dueling", "d3qn", "moe-d3qn"),
                         [](const auto& info) {
                           std::string name = info.param;
                           for (char& c : name) {
                             if (c == '-') c = '_';
                           }
                           return name;
                         });

// The beam search keeps the greedy flight as a candidate and drops dominated states, so on the
// same model it is never worse than greedy, and it is deterministic.
TEST(BeamSearch, NeverWorseThanGreedyOnTheSameModel) {
  const grid::TaskMap map = tinyMap();
  const PlannerSettings settings = paperSettings();
  for (const std::string algo : {"d3qn", "moe-d3qn"}) {
    const std::string model = testing::tempPath("beam_" + algo + ".pt");
    train(tinyRequest(map, parseAlgorithm(algo), 1500, model), StopCondition());
    const PlanResult greedy = planWith(algo, model, map);
    for (int width : {1, 4, 16}) {
      const PlanResult beam = planWith(algo, model, map, false, width);
      SCOPED_TRACE(algo + " beam:" + std::to_string(width));
      const ValidationReport report = validateRoute(map, beam.route, settings);
      EXPECT_TRUE(report.ok()) << (report.ok() ? "" : report.problems.front());
      EXPECT_GE(beam.route.metrics.covered, greedy.route.metrics.covered);
      if (greedy.status == PlanStatus::Complete) {
        EXPECT_EQ(beam.status, PlanStatus::Complete) << beam.message;
        EXPECT_LE(beam.route.metrics.path_length, greedy.route.metrics.path_length);
      }
      EXPECT_EQ(grid::routeToJson(beam.route)["steps"],
                grid::routeToJson(planWith(algo, model, map, false, width).route)["steps"]);
    }
    // Wider search on this 8-cell map finishes it even from a briefly trained model.
    EXPECT_EQ(planWith(algo, model, map, false, 16).status, PlanStatus::Complete);
    std::remove(model.c_str());
  }
}

// The rollout search follows the best flight it has seen, the policy's own flight first, so on
// the same model it is never worse than greedy, and it is deterministic.
TEST(RolloutSearch, NeverWorseThanGreedyOnTheSameModel) {
  const grid::TaskMap map = tinyMap();
  const PlannerSettings settings = paperSettings();
  for (const std::string algo : {"d3qn", "moe-d3qn"}) {
    const std::string model = testing::tempPath("rollout_" + algo + ".pt");
    train(tinyRequest(map, parseAlgorithm(algo), 1500, model), StopCondition());
    const PlanResult greedy = planWith(algo, model, map);
    for (int candidates : {1, 3, 8}) {
      const PlanResult searched = planWith(algo, model, map, false, 0, candidates);
      SCOPED_TRACE(algo + " rollout:" + std::to_string(candidates));
      const ValidationReport report = validateRoute(map, searched.route, settings);
      EXPECT_TRUE(report.ok()) << (report.ok() ? "" : report.problems.front());
      EXPECT_GE(searched.route.metrics.covered, greedy.route.metrics.covered);
      if (greedy.status == PlanStatus::Complete) {
        EXPECT_EQ(searched.status, PlanStatus::Complete) << searched.message;
        EXPECT_LE(searched.route.metrics.path_length, greedy.route.metrics.path_length);
      }
      EXPECT_NE(searched.message.find("rollout search"), std::string::npos) << searched.message;
      EXPECT_EQ(grid::routeToJson(searched.route)["steps"],
                grid::routeToJson(planWith(algo, model, map, false, 0, candidates).route)["steps"]);
    }
    std::remove(model.c_str());
  }
}

TEST(PlanSearch, ParsesGreedyBeamAndRollout) {
  EXPECT_FALSE(parseSearch("greedy").any());
  EXPECT_EQ(parseSearch("beam:8").beam_width, 8);
  EXPECT_EQ(parseSearch("beam:8").rollout_candidates, 0);
  EXPECT_EQ(parseSearch("rollout:3").rollout_candidates, 3);
  EXPECT_EQ(parseSearch("rollout:3").beam_width, 0);
  for (const char* bad : {"beam:", "beam:0", "beam:x", "beam:2000", "wide", "rollout:0",
                          "rollout:9", "rollout:", "rollout:2x"}) {
    EXPECT_THROW(parseSearch(bad), InputError) << bad;
  }
}

TEST(LearnedPlanners, RegisterWithThePlannerRegistry) {
  registerLearnedPlanners();
  const std::vector<std::string> names = plannerNames();
  for (const std::string& algo : algorithmNames()) {
    EXPECT_NE(std::find(names.begin(), names.end(), algo), names.end()) << algo;
    EXPECT_TRUE(isLearnedPlanner(algo)) << algo;
  }
  EXPECT_FALSE(isLearnedPlanner("tsp"));
  EXPECT_FALSE(isLearnedPlanner("nope"));
}

// Issue 17: a learned planner built through the registry without a model trained one from
// scratch, silently, through a file in $TMPDIR. It is refused instead: the model is an option of
// the one factory, and training is hcpp train's (or run's and compare's training stage).
TEST(LearnedPlanners, TheRegistryRefusesALearnedPlannerWithoutAModel) {
  registerLearnedPlanners();
  // With no shipped model either (an empty models folder): moe-d3qn has one in models/.
  const std::filesystem::path empty = testing::tempPath("no_models");
  std::filesystem::create_directories(empty);
  ::setenv("HCPP_MODELS_DIR", empty.c_str(), 1);
  for (const std::string& algo : algorithmNames()) {
    try {
      const grid::TaskMap map = tinyMap();
      PlanningProblem problem;
      problem.map = &map;
      problem.settings = paperSettings();
      makePlanner(algo)->plan(problem, StopCondition());
      ADD_FAILURE() << algo << " planned without a model";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("needs a trained model"), std::string::npos) << e.what();
    }
  }
  ::unsetenv("HCPP_MODELS_DIR");
  std::filesystem::remove(empty);
  // A classical planner is given none of a learned planner's options.
  PlannerOptions with_model;
  with_model.model_path = "m.pt";
  EXPECT_THROW(makePlanner("tsp", with_model), InputError);
}

}  // namespace
}  // namespace hcpp::planner::rl

// Speed of the learned planners on the two-level scenario map with the default network settings:
// gradient updates per second, training environment steps per second (acting + observation +
// replay, without updates), and the greedy action latency. Google Benchmark; torch on 1 thread
// unless HCPP_TORCH_THREADS is set. HCPP_BENCH_SET="key=value;key=value" overrides network.*,
// training.* and observation.* settings (to measure other network sizes).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <random>
#include <sstream>

#include "grid/map_format.h"
#include "grid/settings_registry.h"
#include "planner/rl/agent.h"
#include "planner/rl/replay_buffer.h"
#include "planner/rl/rollout.h"
#include "tests/planner_rl/random_walk_replay.h"

namespace hcpp::planner::rl {
namespace {

RlSettings g_rl;
ObservationSettings g_observation;

// Reads HCPP_BENCH_SET once, before any Setup is built.
bool applyBenchOverrides() {
  grid::SettingsRegistry registry;
  registerRlSettings(registry, g_rl);
  registerObservationSettings(registry, g_observation);
  if (const char* text = std::getenv("HCPP_BENCH_SET")) {
    std::stringstream in(text);
    for (std::string item; std::getline(in, item, ';');) {
      if (!item.empty()) registry.applyOverride(item, "HCPP_BENCH_SET");
    }
  }
  return true;
}
const bool g_overrides_applied = applyBenchOverrides();

struct Setup {
  grid::TaskMap map =
      grid::readMapFile(std::string(HCPP_SOURCE_DIR) + "/sample_data/scenarios/two_level.map");
  PlannerSettings settings;
  ObservationSettings observation = g_observation;
  ObservationBuilder builder{map, observation};
  Environment env{map, settings, 0};
  Setup() {
    const char* threads = std::getenv("HCPP_TORCH_THREADS");
    setTorchThreads(threads ? std::atoi(threads) : 1);
  }
  AgentSpec spec(Algorithm a) const {
    AgentSpec s;
    s.algorithm = a;
    s.network = g_rl.network;
    s.training = g_rl.training;
    s.shape = builder.shape();
    return s;
  }
};

void BM_Update(benchmark::State& state) {
  Setup s;
  const AgentSpec spec = s.spec(static_cast<Algorithm>(state.range(0)));
  Agent agent(spec, 0);
  ReplayBuffer replay = testing::randomWalkReplay(s.env, s.builder, spec.frames(), 2000, 1);
  std::mt19937_64 rng(2);
  Batch batch;
  for (auto _ : state) {
    replay.sample(spec.training.batch_size, rng, batch);
    benchmark::DoNotOptimize(agent.learn(batch, 1.0));
  }
  state.SetLabel(algorithmName(spec.algorithm));
  state.counters["updates/s"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_GreedyAction(benchmark::State& state) {
  Setup s;
  const AgentSpec spec = s.spec(static_cast<Algorithm>(state.range(0)));
  const Agent agent(spec, 0);
  Observation obs;
  Frame frame;
  s.builder.build(s.env, obs);
  quantise(obs, validMoveMask(s.env), frame);
  FrameHistory history(spec.frames());
  history.reset(frame);
  StateBatch batch;
  for (auto _ : state) {
    s.builder.build(s.env, obs);
    quantise(obs, validMoveMask(s.env), frame);
    history.push(frame);
    history.toState(batch);
    benchmark::DoNotOptimize(agent.greedyAction(batch, frame.valid_mask, 1.0));
  }
  state.SetLabel(algorithmName(spec.algorithm));
}

BENCHMARK(BM_Update)
    ->Arg(int(Algorithm::D3qn))
    ->Arg(int(Algorithm::MoeD3qn))
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0);
BENCHMARK(BM_GreedyAction)
    ->Arg(int(Algorithm::D3qn))
    ->Arg(int(Algorithm::MoeD3qn))
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace hcpp::planner::rl

BENCHMARK_MAIN();

// Planner benchmarks (docs/benchmarks.md): environment steps per second with random valid
// actions, and the TSP planner on a large map. Build with -DHCPP_BUILD_BENCHMARKS=ON.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "grid/map_format.h"
#include "planner/environment.h"
#include "planner/observation.h"
#include "planner/planner.h"

namespace {

using hcpp::grid::Cell;
using hcpp::grid::CellClass;
using hcpp::grid::TaskMap;
using namespace hcpp::planner;

// A seeded random map: `task` task cells over `levels` levels, a few obstacles, one station.
TaskMap randomMap(int size, int task, int levels, unsigned seed) {
  TaskMap map(size, size, levels);
  std::mt19937 rng(seed);
  map.addStation({size - 1, 0});
  map.setStart({size - 1, 0});
  int placed = 0;
  while (placed < task) {
    const Cell c{int(rng() % size), int(rng() % size)};
    if (map.isTask(c) || map.isStation(c)) continue;
    map.set(c, CellClass::priority(1 + int(rng() % levels)));
    ++placed;
  }
  for (int i = 0; i < size * size / 100; ++i) {
    const Cell c{int(rng() % size), int(rng() % size)};
    if (!map.isTask(c) && !map.isStation(c) && c != map.start()) map.set(c, CellClass::obstacle());
  }
  return map;
}

void runRandomSteps(benchmark::State& state, const TaskMap& map) {
  PlannerSettings settings;
  applyPaperPreset(settings);  // the per-cell model these numbers have always measured
  settings.env.t_max = 1 << 30;
  settings.env.n_max = 1 << 30;
  Environment env(map, settings, 1);
  env.setRecording(false);
  std::mt19937 rng(7);
  for (auto _ : state) {
    hcpp::grid::Move m = static_cast<hcpp::grid::Move>(rng() & 7);
    for (int tries = 0; tries < 8 && !env.isValidMove(m); ++tries) {
      m = static_cast<hcpp::grid::Move>((static_cast<int>(m) + 1) & 7);
    }
    const StepResult r = env.step(m);
    benchmark::DoNotOptimize(r.reward);
    if (r.done) env.reset(1);
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_EnvStepScenario12x12(benchmark::State& state) {
  const TaskMap map =
      hcpp::grid::readMapFile(std::string(HCPP_SOURCE_DIR) + "/sample_data/scenarios/two_level.map");
  runRandomSteps(state, map);
}
BENCHMARK(BM_EnvStepScenario12x12);

void BM_EnvStep256x256(benchmark::State& state) {
  const TaskMap map = randomMap(256, 30000, 3, 11);
  runRandomSteps(state, map);
}
BENCHMARK(BM_EnvStep256x256);

// Observation building per step (what a learned planner pays on top of the environment).
void runObservations(benchmark::State& state, const TaskMap& map) {
  PlannerSettings settings;
  applyPaperPreset(settings);
  Environment env(map, settings, 1);
  env.setRecording(false);
  ObservationBuilder builder(map, ObservationSettings{});
  Observation observation;
  std::mt19937 rng(3);
  for (auto _ : state) {
    hcpp::grid::Move m = static_cast<hcpp::grid::Move>(rng() & 7);
    for (int tries = 0; tries < 8 && !env.isValidMove(m); ++tries) {
      m = static_cast<hcpp::grid::Move>((static_cast<int>(m) + 1) & 7);
    }
    if (env.step(m).done) env.reset(1);
    builder.build(env, observation);
    benchmark::DoNotOptimize(observation.grid.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(builder.shape().describe());
}

void BM_ObservationScenario12x12(benchmark::State& state) {
  runObservations(state, hcpp::grid::readMapFile(std::string(HCPP_SOURCE_DIR) +
                                                 "/sample_data/scenarios/two_level.map"));
}
BENCHMARK(BM_ObservationScenario12x12);

void BM_Observation256x256LocalGlobal(benchmark::State& state) {
  runObservations(state, randomMap(256, 30000, 3, 11));
}
BENCHMARK(BM_Observation256x256LocalGlobal);

// A field-like map: a smooth seeded "chlorophyll" surface cut into contiguous level bands, about
// half of the cells task cells, as a real classified raster gives (not salt and pepper).
TaskMap fieldMap(int size, unsigned seed) {
  TaskMap map(size, size, 3);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> phase(0, 6.283);
  const double p1 = phase(rng), p2 = phase(rng), p3 = phase(rng);
  map.addStation({size - 1, 0});
  map.setStart({size - 1, 0});
  for (int r = 0; r < size; ++r) {
    for (int c = 0; c < size; ++c) {
      const double v = std::sin(r / 17.0 + p1) + std::cos(c / 23.0 + p2) +
                       0.5 * std::sin((r + c) / 11.0 + p3);
      const Cell cell{r, c};
      if (cell == map.start()) continue;
      if (v > 1.2) {
        map.set(cell, CellClass::priority(1));
      } else if (v > 0.5) {
        map.set(cell, CellClass::priority(2));
      } else if (v > 0.0) {
        map.set(cell, CellClass::priority(3));
      }
    }
  }
  return map;
}

void BM_TspPlan200x200(benchmark::State& state) {
  const TaskMap map = fieldMap(200, 5);
  PlanningProblem problem;
  problem.map = &map;
  // One battery and tank for the whole map: this measures the tour, not the station trips
  // (with the default 10 kg tank at 0.2 kg a cell the UAV refills every 50 cells).
  applyPaperPreset(problem.settings);
  problem.settings.energy.battery_capacity = 100000;
  problem.settings.energy.dose_per_cell = 0.0004;
  double efficiency = 0;
  for (auto _ : state) {
    const PlanResult result = makePlanner("tsp")->plan(problem, StopCondition());
    efficiency = result.route.metrics.coverage_efficiency;
  }
  state.counters["coverage_efficiency"] = efficiency;
  state.counters["task_cells"] = map.taskCellCount();
}
BENCHMARK(BM_TspPlan200x200)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();

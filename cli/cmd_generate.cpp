// `hcpp generate -o DIR`: seeded paper-like task maps (planner/map_generator.h), for benchmark
// suites (sample_data/scenarios/suite/, scripts/make-suite.sh) and training streams.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <ostream>

#include "cli/app.h"
#include "cli/exit_codes.h"
#include "cli/option_checks.h"
#include "cli/output_folder.h"
#include "grid/errors.h"
#include "grid/map_format.h"
#include "planner/coverage_bound.h"
#include "planner/map_generator.h"

namespace hcpp::cli {

namespace {

struct GenerateOptions {
  std::string output_dir;
  int count = 1;
  std::uint64_t seed = 0;
  std::string size = "10-16";
  std::string levels = "2-3";
  std::string task_cells = "25-60";
  std::string stations = "1-1";
  int extra_fields = 2;
  int obstacles = 3;
  bool random_start = false;
};

// "A-B" or "A" -> [A, B]; throws CLI::ValidationError naming the option.
std::pair<int, int> parseRange(const std::string& text, const std::string& option) {
  int low = 0, high = 0;
  char dash = 0, rest = 0;
  const int n = std::sscanf(text.c_str(), "%d%c%d%c", &low, &dash, &high, &rest);
  if (n == 1) return {low, low};
  if (n == 3 && dash == '-' && low <= high) return {low, high};
  throw CLI::ValidationError(option, "'" + text + "': give a number or a range LOW-HIGH");
}

}  // namespace

CommandRunner registerGenerateCommand(CLI::App& app) {
  auto o = std::make_shared<GenerateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "generate", "Seeded paper-like task maps: blob fields per level, obstacles, a station");
  cmd->add_option("-o,--output", o->output_dir, "Folder for the .map files (created)")->required();
  cmd->add_option("--count", o->count, "Number of maps")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed of the first map; map i has seed + i")
      ->check(nonNegativeNumber())
      ->capture_default_str();
  cmd->add_option("--size", o->size, "Rows and cols, each drawn from LOW-HIGH")
      ->capture_default_str();
  cmd->add_option("--levels", o->levels, "Priority levels, LOW-HIGH (1-5)")->capture_default_str();
  cmd->add_option("--task-cells", o->task_cells, "Task cells, LOW-HIGH")->capture_default_str();
  cmd->add_option("--stations", o->stations, "Charging stations, LOW-HIGH (the first in a corner)")
      ->capture_default_str();
  cmd->add_option("--extra-fields", o->extra_fields, "Fields beyond one per level, at most")
      ->check(CLI::Range(0, 50))
      ->capture_default_str();
  cmd->add_option("--obstacles", o->obstacles, "Obstacle walls (2-3 cells), at most; at least one when > 0")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  cmd->add_flag("--random-start", o->random_start,
                "Start on a random free cell instead of the first station");
  return [o](Terminal& terminal) {
    planner::MapGeneratorOptions g;
    std::tie(g.min_size, g.max_size) = parseRange(o->size, "--size");
    std::tie(g.min_levels, g.max_levels) = parseRange(o->levels, "--levels");
    std::tie(g.min_task, g.max_task) = parseRange(o->task_cells, "--task-cells");
    std::tie(g.min_stations, g.max_stations) = parseRange(o->stations, "--stations");
    g.max_extra_fields = o->extra_fields;
    g.max_obstacles = o->obstacles;
    g.random_start = o->random_start;
    // Options that cannot work are a usage error (exit 1), found before the folder is made.
    try {
      planner::checkMapGeneratorOptions(g);
    } catch (const InputError& e) {
      // "task cells: ..." -> "--task-cells: ...", the option the user typed.
      std::string message = e.what();
      const std::size_t colon = message.find(':');
      if (colon == std::string::npos) throw CLI::ValidationError(message);
      std::string name = message.substr(0, colon);
      for (char& c : name) c = c == ' ' ? '-' : c;
      throw CLI::ValidationError("--" + name + message.substr(colon));
    }
    const OutputFolder out_folder(o->output_dir);
    for (int i = 0; i < o->count; ++i) {
      const std::uint64_t seed = o->seed + static_cast<std::uint64_t>(i);
      const grid::TaskMap map = planner::generatePaperLikeMap(g, seed);
      const std::string file =
          (std::filesystem::path(o->output_dir) / ("map-" + std::to_string(seed) + ".map"))
              .string();
      grid::writeMapFile(file, map);
      const planner::CoverageBound bound = planner::coverageBound(map);
      terminal.out << file << ": " << map.rows() << " x " << map.cols() << ", " << map.levels()
                   << " levels, " << map.taskCellCount() << " task cells in " << bound.fields
                   << " fields, " << map.counts().obstacle << " obstacle cells, "
                   << map.stations().size() << " station(s); no route under " << bound.min_moves
                   << " moves\n";
    }
    return kExitOk;
  };
}

}  // namespace hcpp::cli

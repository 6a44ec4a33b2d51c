#include "cli/generator_options.h"

#include <cstdio>
#include <tuple>
#include <utility>

#include "cli/option_checks.h"
#include "grid/errors.h"

namespace hcpp::cli {

namespace {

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

void addGeneratorOptions(CLI::App& cmd, GeneratorCliOptions& o) {
  cmd.add_option("--size", o.size, "Rows and cols, each drawn from LOW-HIGH")
      ->capture_default_str();
  cmd.add_option("--levels", o.levels, "Priority levels, LOW-HIGH (1-5)")->capture_default_str();
  cmd.add_option("--task-cells", o.task_cells, "Task cells, LOW-HIGH")->capture_default_str();
  cmd.add_option("--stations", o.stations, "Charging stations, LOW-HIGH (the first in a corner)")
      ->capture_default_str();
  cmd.add_option("--extra-fields", o.extra_fields, "Fields beyond one per level, at most")
      ->check(CLI::Range(0, 50))
      ->capture_default_str();
  cmd.add_option("--obstacles", o.obstacles,
                 "Obstacle walls (2-3 cells), at most; at least one when > 0")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  cmd.add_flag("--random-start", o.random_start,
               "Start on a random free cell instead of the first station");
  cmd.add_flag("--solid", o.solid,
               "Patches of a real field instead of the paper's blobs: every cell a task cell "
               "(levels in smooth patches) but a headland strip with the station and a few "
               "obstacles; --task-cells and --extra-fields do not apply");
}

planner::MapGeneratorOptions generatorOptions(const GeneratorCliOptions& o) {
  planner::MapGeneratorOptions g;
  std::tie(g.min_size, g.max_size) = parseRange(o.size, "--size");
  std::tie(g.min_levels, g.max_levels) = parseRange(o.levels, "--levels");
  std::tie(g.min_task, g.max_task) = parseRange(o.task_cells, "--task-cells");
  std::tie(g.min_stations, g.max_stations) = parseRange(o.stations, "--stations");
  g.max_extra_fields = o.extra_fields;
  g.max_obstacles = o.obstacles;
  g.random_start = o.random_start;
  g.solid = o.solid;
  // Options that cannot work are a usage error (exit 1), found before anything is written.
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
  return g;
}

}  // namespace hcpp::cli

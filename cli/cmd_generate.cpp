// `hcpp generate -o DIR`: seeded paper-like task maps (planner/map_generator.h), for benchmark
// suites (sample_data/scenarios/suite/, scripts/make-suite.sh) and training streams.
#include <CLI/CLI.hpp>

#include <filesystem>
#include <memory>
#include <ostream>

#include "cli/app.h"
#include "cli/exit_codes.h"
#include "cli/generator_options.h"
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
  GeneratorCliOptions generator;
};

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
  addGeneratorOptions(*cmd, o->generator);
  return [o](Terminal& terminal) {
    const planner::MapGeneratorOptions g = generatorOptions(o->generator);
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

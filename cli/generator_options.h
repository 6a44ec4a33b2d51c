#pragma once
// The map generator's command-line options, shared by `hcpp generate` (maps to files) and
// `hcpp train --generated` (a stream of training maps), so both spell and check them alike.
#include <CLI/CLI.hpp>

#include <cstdint>
#include <string>

#include "planner/map_generator.h"

namespace hcpp::cli {

struct GeneratorCliOptions {
  std::string size = "10-16";
  std::string levels = "2-3";
  std::string task_cells = "25-60";
  std::string stations = "1-1";
  int extra_fields = 2;
  int obstacles = 3;
  bool random_start = false;
  bool solid = false;
};

// Adds --size, --levels, --task-cells, --stations, --extra-fields, --obstacles, --random-start,
// --solid.
void addGeneratorOptions(CLI::App& command, GeneratorCliOptions& options);

// The generator's options; throws CLI::ValidationError naming the option the user typed when a
// range is malformed or the options cannot work together.
planner::MapGeneratorOptions generatorOptions(const GeneratorCliOptions& options);

}  // namespace hcpp::cli

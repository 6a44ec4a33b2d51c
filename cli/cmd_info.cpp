// `hcpp info FILE`: a summary of a task map (size, counts per class, stations, start).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <iomanip>
#include <memory>
#include <ostream>
#include <sstream>

#include "cli/app.h"
#include "cli/exit_codes.h"
#include "cli/task_map_loader.h"
#include "grid/task_map.h"

namespace hcpp::cli {

namespace {

struct InfoOptions {
  std::string path;
  bool json = false;
};

const char* romanLevel(int level) {
  static const char* kRoman[] = {"I", "II", "III", "IV", "V"};
  return kRoman[level - 1];
}

std::string cellText(grid::Cell c) {
  return "(row " + std::to_string(c.row) + ", col " + std::to_string(c.col) + ")";
}

std::string hectaresText(const grid::TaskMap& map, int cells) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(2) << map.hectares(cells) << " ha";
  return out.str();
}

nlohmann::json taskMapJson(const grid::TaskMap& map, const std::string& path) {
  const grid::ClassCounts counts = map.counts();
  nlohmann::json levels = nlohmann::json::array();
  for (int k = 1; k <= map.levels(); ++k) {
    levels.push_back({{"level", k}, {"cells", counts.per_level[k - 1]},
                      {"hectares", map.hectares(counts.per_level[k - 1])}});
  }
  nlohmann::json stations = nlohmann::json::array();
  for (grid::Cell s : map.stations()) stations.push_back({s.row, s.col});
  return {{"file", path},
          {"format", taskMapFormatName(path)},
          {"rows", map.rows()},
          {"cols", map.cols()},
          {"cell_size_m", map.geo().cell_size},
          {"crs", map.geo().hasCrs() ? grid::crsShortName(map.geo().crs_wkt) : ""},
          {"origin", {map.geo().origin_x, map.geo().origin_y}},
          {"levels", levels},
          {"task_cells", counts.task()},
          {"non_task_cells", counts.non_task},
          {"obstacle_cells", counts.obstacle},
          {"stations", stations},
          {"start", {map.start().row, map.start().col}},
          {"start_on_station", map.isStation(map.start())},
          {"metadata", map.metadata()}};
}

void printTaskMap(std::ostream& out, const grid::TaskMap& map, const std::string& path) {
  const grid::ClassCounts counts = map.counts();
  const grid::GeoRef& geo = map.geo();
  out << path << ": task map (" << taskMapFormatName(path) << ")\n";
  out << "  size        " << map.rows() << " rows x " << map.cols() << " cols, cell "
      << geo.cell_size << " m, " << hectaresText(map, map.cellCount()) << "\n";
  if (geo.hasCrs()) {
    out << "  crs         " << grid::crsShortName(geo.crs_wkt) << ", top-left corner "
        << std::fixed << std::setprecision(3) << geo.origin_x << " " << geo.origin_y
        << std::defaultfloat << "\n";
  } else {
    out << "  crs         none (not georeferenced)\n";
  }
  out << "  levels      " << map.levels() << "\n";
  for (int k = 1; k <= map.levels(); ++k) {
    out << "  priority " << std::left << std::setw(3) << romanLevel(k) << std::right
        << std::setw(6) << counts.per_level[k - 1] << " cells  "
        << hectaresText(map, counts.per_level[k - 1]) << "\n";
  }
  out << "  task total  " << std::setw(6) << counts.task() << " cells  "
      << hectaresText(map, counts.task()) << "\n";
  out << "  non-task    " << std::setw(6) << counts.non_task << " cells\n";
  out << "  obstacle    " << std::setw(6) << counts.obstacle << " cells\n";
  out << "  stations    " << map.stations().size();
  for (grid::Cell s : map.stations()) out << " " << cellText(s);
  out << "\n";
  out << "  start       " << cellText(map.start())
      << (map.isStation(map.start()) ? " on a charging station" : "") << "\n";
  for (const auto& [key, value] : map.metadata()) out << "  " << key << ": " << value << "\n";
}

}  // namespace

CommandRunner registerInfoCommand(CLI::App& app) {
  auto options = std::make_shared<InfoOptions>();
  CLI::App* cmd = app.add_subcommand("info", "Summarise a task map (.map or task-map GeoTIFF)");
  cmd->add_option("FILE", options->path, "Task map to describe")->required();
  cmd->add_flag("--json", options->json, "Print the summary as JSON");
  return [options](Terminal& terminal) {
    const grid::TaskMap map = loadTaskMap(options->path);
    if (options->json) {
      terminal.out << taskMapJson(map, options->path).dump(2) << "\n";
    } else {
      printTaskMap(terminal.out, map, options->path);
    }
    return kExitOk;
  };
}

}  // namespace hcpp::cli

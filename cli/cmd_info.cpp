// `hcpp info FILE`: a summary of a task map (size, counts per class, stations, start).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <iomanip>
#include <memory>
#include <ostream>
#include <sstream>

#include "cli/app.h"
#include "cli/exit_codes.h"
#include "cli/route_check.h"
#include "cli/route_summary.h"
#include "cli/task_map_loader.h"
#include "geo/export_crs.h"
#include "geo/export_legs.h"
#include "geo/station_pads.h"
#include "grid/checksum.h"
#include "grid/errors.h"
#include "grid/route.h"
#include "grid/task_map.h"
#include "planner/coverage_bound.h"
#include "planner/validator.h"

namespace hcpp::cli {

namespace {

struct InfoOptions {
  std::string path;
  std::string map_path;
  bool json = false;
};

bool isRouteFile(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".json";
}

// A route's summary, and whether it is still valid on its map (re-checked from scratch).
int describeRoute(Terminal& terminal, const InfoOptions& options) {
  const grid::Route route = grid::readRouteFile(options.path);
  const std::string map_path = resolveRouteMapPath(options.path, route, options.map_path);
  const grid::TaskMap map = loadTaskMap(map_path);
  const bool same_map = grid::taskMapChecksum(map) == route.map_checksum;
  const planner::ValidationReport report =
      same_map ? validateRouteAsPlanned(map, route, options.path) : planner::ValidationReport{};
  if (options.json) {
    nlohmann::json j = grid::routeToJson(route);
    j.erase("steps");
    j["map"]["resolved_path"] = map_path;
    j["map"]["matches"] = same_map;
    j["valid"] = same_map && report.ok();
    j["problems"] = report.problems;
    terminal.out << j.dump(2) << "\n";
  } else {
    terminal.out << options.path << ": route by " << route.planner << " (seed " << route.seed
                 << ") on " << map_path << "\n";
    if (!route.model_path.empty()) {
      // Whether the file there is still the one that planned it.
      const std::string found = findFileOfRoute(options.path, route.model_path);
      const std::string now = found.empty() ? "" : grid::fileFingerprint(found);
      terminal.out << "  model                " << route.model_path
                   << (now.empty()                            ? " (no longer there)"
                       : now == route.model_fingerprint ? ""
                                                        : " (CHANGED since planning)")
                   << "\n";
    }
    printRouteMetrics(terminal.out, route);
    if (!same_map) {
      terminal.out << "  map                  CHANGED since planning (checksum "
                   << grid::taskMapChecksum(map) << ", route has " << route.map_checksum << ")\n";
    } else if (report.ok()) {
      terminal.out << "  validation           ok (replayed from scratch)\n";
    } else {
      terminal.out << "  validation           " << report.problems.size()
                   << " problems, first: " << report.problems.front() << "\n";
    }
  }
  // The summary above is for reading; the refusal, like every error, is one line on stderr (and
  // exit 2), worded as `hcpp export` words it.
  if (!same_map) geo::checkRouteMatchesMap(map, route, options.path, map_path);
  if (!report.ok()) throw InputError(replayFailureMessage(report, options.path));
  return kExitOk;
}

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

nlohmann::json coverageBoundJson(const planner::CoverageBound& b) {
  return {
      {"reachable_task_cells", b.task_cells},
      {"fields", b.fields},
      {"min_moves", b.min_moves},
      {"max_coverage_efficiency", b.maxEfficiency()},
      {"field_order", b.order == planner::CoverageBound::Order::Exact           ? "exact"
                      : b.order == planner::CoverageBound::Order::SpanningTrees ? "spanning_trees"
                                                                                : "not_bounded"}};
}

// "no complete route is shorter than N moves": the line researchers compare efficiencies with.
void printCoverageBound(std::ostream& out, const planner::CoverageBound& b) {
  out << "  best route  >= " << b.min_moves << " moves for " << b.task_cells
      << " reachable task cells in " << b.fields << " fields: coverage efficiency <= " << std::fixed
      << std::setprecision(4) << b.maxEfficiency() << std::defaultfloat
      << (b.order == planner::CoverageBound::Order::SpanningTrees
              ? " (field order bounded by spanning trees)"
          : b.order == planner::CoverageBound::Order::NotBounded
              ? " (field order not bounded: too many fields)"
              : "")
      << "; recharge trips not counted\n";
}

nlohmann::json taskMapJson(const grid::TaskMap& map, const std::string& path) {
  const grid::ClassCounts counts = map.counts();
  nlohmann::json levels = nlohmann::json::array();
  for (int k = 1; k <= map.levels(); ++k) {
    levels.push_back({{"level", k},
                      {"cells", counts.per_level[k - 1]},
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
          {"coverage_bound", coverageBoundJson(planner::coverageBound(map))},
          {"metadata", map.metadata()}};
}

void printTaskMap(std::ostream& out, const grid::TaskMap& map, const std::string& path) {
  const grid::ClassCounts counts = map.counts();
  const grid::GeoRef& geo = map.geo();
  out << path << ": task map (" << taskMapFormatName(path) << ")\n";
  out << "  size        " << map.rows() << " rows x " << map.cols() << " cols, cell "
      << geo.cell_size << " m, " << hectaresText(map, map.cellCount()) << "\n";
  if (geo.hasCrs()) {
    out << "  crs         " << grid::crsShortName(geo.crs_wkt) << ", top-left corner " << std::fixed
        << std::setprecision(3) << geo.origin_x << " " << geo.origin_y << std::defaultfloat << "\n";
  } else {
    out << "  crs         none (not georeferenced)\n";
  }
  out << "  levels      " << map.levels() << "\n";
  for (int k = 1; k <= map.levels(); ++k) {
    // Roman numeral and count keep a space between them at any count (III 324783).
    out << "  priority " << std::left << std::setw(4) << romanLevel(k) << std::right << std::setw(5)
        << counts.per_level[k - 1] << " cells  " << hectaresText(map, counts.per_level[k - 1])
        << "\n";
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
  // Where the stations and start were given, which the missions take off from and land on: in
  // latitude and longitude, for the operator to check against the ground.
  const std::vector<grid::PointXY> pads = geo::padsOf(map);
  const bool pads_shown = !pads.empty() && geo.hasCrs();  // then not among the metadata below
  if (pads_shown) {
    const geo::Wgs84Transform wgs84(map, path);
    out << "  given at   ";
    for (std::size_t i = 0; i < pads.size(); ++i) {
      const geo::LonLat ll = wgs84.toWgs84(pads[i]);
      out << (i ? "; " : " ") << std::fixed << std::setprecision(6) << ll.lat << ", " << ll.lon
          << std::defaultfloat << " " << cellText(geo.cellAt(pads[i]));
    }
    out << " (lat, lon; take-offs and landings)\n";
  }
  printCoverageBound(out, planner::coverageBound(map));
  for (const auto& [key, value] : map.metadata()) {
    if (key == geo::kPadsMetadataKey && pads_shown) continue;
    out << "  " << key << ": " << value << "\n";
  }
}

}  // namespace

CommandRunner registerInfoCommand(CLI::App& app) {
  auto options = std::make_shared<InfoOptions>();
  CLI::App* cmd = app.add_subcommand(
      "info", "Summarise a task map (.map or task-map GeoTIFF) or a route (route.json)");
  cmd->add_option("FILE", options->path, "Task map or route to describe")->required();
  cmd->add_option("--map", options->map_path, "For a route: its task map, if it has moved");
  cmd->add_flag("--json", options->json, "Print the summary as JSON");
  return [options](Terminal& terminal) -> int {
    if (isRouteFile(options->path)) return describeRoute(terminal, *options);
    const grid::TaskMap map = loadTaskMap(options->path, "a route (route.json)");
    if (options->json) {
      terminal.out << taskMapJson(map, options->path).dump(2) << "\n";
    } else {
      printTaskMap(terminal.out, map, options->path);
    }
    return kExitOk;
  };
}

}  // namespace hcpp::cli

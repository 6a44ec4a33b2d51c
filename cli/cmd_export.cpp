// `hcpp export ROUTE.json -o OUT [--format ...]`: a planned route as GeoJSON, KML or GeoPackage
// for QGIS and Google Earth, or as QGroundControl .plan / .waypoints missions for the UAV, one per
// sortie. Only a route that replays on its map (as `hcpp info` checks it) is exported.
#include <CLI/CLI.hpp>

#include <filesystem>
#include <memory>
#include <ostream>
#include <sstream>

#include "cli/app.h"
#include "cli/exit_codes.h"
#include "cli/interrupt.h"
#include "cli/option_checks.h"
#include "cli/route_check.h"
#include "cli/route_summary.h"
#include "cli/settings_tree.h"
#include "cli/task_map_loader.h"
#include "geo/export.h"
#include "geo/export_legs.h"
#include "geo/sorties.h"
#include "grid/atomic_file.h"
#include "grid/errors.h"
#include "grid/route.h"
#include "planner/energy_model.h"
#include "planner/metrics.h"

namespace fs = std::filesystem;

namespace hcpp::cli {

namespace {

struct ExportCommandOptions {
  std::string route_path;
  std::string output;
  std::string format;
  std::string map_path;
  bool simplify = false;
  bool footprints = false;
  bool allow_incomplete = false;
  geo::ExportSettings settings;  // the flags, typed for CLI11 and --help; they go into the tree
  SettingsOptions tree;
};

}  // namespace

CommandRunner registerExportCommand(CLI::App& app) {
  auto options = std::make_shared<ExportCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "export", "Export a route as GeoJSON, KML, GeoPackage or an autopilot mission file");
  cmd->add_option("ROUTE", options->route_path, "route.json written by hcpp plan")->required();
  cmd->add_option("-o,--output", options->output, "File to write")->required();
  cmd->add_option("--format", options->format,
                  "geojson, kml, gpkg, plan or waypoints (default: from the extension)")
      ->check(CLI::IsMember({"geojson", "kml", "gpkg", "plan", "waypoints"}));
  cmd->add_option("--map", options->map_path,
                  "Task map the route was planned on (default: the one the route names)");
  cmd->add_option("--altitude", options->settings.altitude_m,
                  "Flight altitude above home in metres (mission files)")
      ->capture_default_str();
  cmd->add_option("--speed", options->settings.speed_m_s,
                  "Ground speed in m/s for the whole mission and the leg times (default: the "
                  "spray and transit speeds a physical route was planned with, uav.*; for a "
                  "--preset paper route export.speed_m_s, 4)");
  cmd->add_option("--spray-command", options->settings.spray_command,
                  "servo (MAV_CMD_DO_SET_SERVO), sprayer (MAV_CMD_DO_SPRAYER; both ArduPilot) or "
                  "actuator (MAV_CMD_DO_SET_ACTUATOR, PX4)")
      ->capture_default_str();
  cmd->add_option("--servo-channel", options->settings.servo_channel,
                  "Servo output that switches the pump (servo), or PX4's actuator set 1-6 "
                  "(actuator)")
      ->capture_default_str();
  cmd->add_option("--max-items", options->settings.max_mission_items,
                  "Warn when a mission has more items than this")
      ->capture_default_str();
  cmd->add_flag("--simplify", options->simplify,
                "Merge collinear moves into one leg (mission files always do)");
  cmd->add_flag("--footprints", options->footprints,
                "Add a polygon for every sprayed cell (vector formats)");
  cmd->add_flag("--allow-incomplete", options->allow_incomplete,
                "Export a route that does not cover every task cell");
  addSettingsOptions(*cmd, options->tree);
  return [options, cmd](Terminal& terminal) -> int {
    // The settings tree (--config, --set export.*) first; a flag given on this command is its
    // export.* setting set last, checked by the registry like any other.
    AllSettings tree;
    grid::SettingsRegistry registry;
    registerAllSettings(registry, tree);
    loadSettings(options->tree, registry);
    // Only export.* shapes the output: the route is replayed and drawn with the settings it was
    // planned with, so any other --set would be silently lost.
    if (!options->tree.preset.empty()) {
      terminal.err << "hcpp export: warning: --preset " << options->tree.preset
                   << " has no effect here: a route is exported with the settings it was planned "
                      "with (its route.json); re-plan with it to change the route\n";
    }
    // A setting of the UAV or the planner cannot change a planned route: refused, so that no
    // one flies missions believed re-cut for another battery or tank.
    for (const std::string& item : options->tree.overrides) {
      if (item.rfind("export.", 0) != 0) {
        throw CLI::ValidationError("--set", item +
                                                ": export draws and writes the route as it "
                                                "was planned (its route.json); only export.* "
                                                "settings apply here; re-plan with --set " +
                                                item + " to change the route");
      }
    }
    for (const auto& [flag, key] :
         {std::pair{"--altitude", "export.altitude_m"}, std::pair{"--speed", "export.speed_m_s"},
          std::pair{"--spray-command", "export.spray_command"},
          std::pair{"--servo-channel", "export.servo_channel"},
          std::pair{"--max-items", "export.max_mission_items"}}) {
      if (cmd->count(flag)) {
        // Out of range on the command line is a usage error (exit 1), as with --set.
        try {
          registry.applyOverride(std::string(key) + "=" + cmd->get_option(flag)->as<std::string>(),
                                 flag);
        } catch (const InputError& e) {
          throw CLI::ValidationError(e.what());
        }
      }
    }
    const geo::ExportSettings& settings = tree.export_settings;
    geo::ExportOptions export_options;
    // A device or a missing folder is an unusable output (exit 2) before its name says a format.
    checkOutputPath(options->output, "-o");
    asUsageError([&] {
      export_options.format = options->format.empty()
                                  ? geo::exportFormatFromPath(options->output)
                                  : geo::parseExportFormat(options->format, "--format");
    });
    export_options.settings = settings;
    export_options.simplify = options->simplify;
    export_options.footprints = options->footprints;
    const bool mission = export_options.format == geo::ExportFormat::Plan ||
                         export_options.format == geo::ExportFormat::Waypoints;
    // An autopilot takes one take-off to landing per mission; a route with recharges becomes
    // one file per sortie.
    export_options.per_sortie = mission;
    geo::validateExportSettings(export_options.settings, "the export settings");

    const grid::Route route = grid::readRouteFile(options->route_path);
    const std::string map_path = resolveRouteMapPath(options->route_path, route, options->map_path);
    std::vector<std::string> outputs;
    if (mission) {
      const std::size_t sorties = geo::summarizeSorties(route, 1.0).size();
      if (sorties <= 1) outputs.push_back(options->output);
      for (std::size_t i = 1; sorties > 1 && i <= sorties; ++i) {
        outputs.push_back(geo::sortieMissionPath(options->output, static_cast<int>(i),
                                                 static_cast<int>(sorties)));
      }
    } else {
      outputs = {options->output, geo::qgisStylePath(options->output),
                 geo::qgisPointStylePath(options->output)};
      if (options->footprints) outputs.push_back(geo::qgisFootprintStylePath(options->output));
    }
    for (const std::string& output : outputs) {
      refuseToOverwrite(output, {options->route_path, map_path});
      // A route drawing named like the task map would replace the raster's QGIS style beside it.
      std::error_code style_ec;
      if (output.size() > 4 && output.compare(output.size() - 4, 4, ".qml") == 0 &&
          fs::is_regular_file(output, style_ec) &&
          grid::readTextFile(output).find("<rasterrenderer") != std::string::npos) {
        throw InputError(output + " is a raster's QGIS style (the task map's?), which this " +
                         "export would replace with the route's; choose another -o name");
      }
    }
    const grid::TaskMap map = loadTaskMap(map_path);
    geo::checkRouteMatchesMap(map, route, options->route_path, map_path);
    // The same replay `hcpp info` does: a route edited by hand (through an obstacle, on an empty
    // battery, with events the priority rule does not give) must not reach an autopilot.
    const planner::ValidationReport report =
        validateRouteAsPlanned(map, route, options->route_path);
    if (!report.ok()) {
      throw InputError(replayFailureMessage(report, options->route_path));
    }
    if (route.status != grid::RouteStatus::Complete && !options->allow_incomplete) {
      throw PlanningError(options->route_path + ": the route is incomplete: " +
                          (route.status_message.empty() ? grid::routeStatusName(route.status)
                                                        : route.status_message) +
                          "; re-plan, or pass --allow-incomplete to export it anyway");
    }

    std::string load_note;  // for the crew, once the missions are written
    if (route.energy_units == "si") {
      const planner::PlannerSettings planned = routePlannerSettings(route, options->route_path);
      // A UAV flying passes one cell apart at another swath would not put down what the route
      // plans, nor use the litres it counts: no mission for it (the drawings are still fine).
      const std::string swath =
          planner::swathMismatchWarning(planned.energy, planned.uav, map.geo().cell_size);
      if (mission && !swath.empty()) {
        throw InputError(options->route_path + ": " + missionSwathRefusal(swath) +
                         " (the route's settings decide: re-plan it with --set uav.swath_m=" +
                         [&] {
                           std::ostringstream cell;
                           cell << map.geo().cell_size;
                           return cell.str();
                         }() +
                         " if that is the sprayer's swath)");
      }
      if (mission) load_note = routeLoadNote(route, planned);
      // (--speed is export.speed_m_s by now.)
      const std::string speeds = plannedSpeedsRefusal(tree.export_settings, planned.uav, registry);
      if (!speeds.empty()) {
        throw CLI::ValidationError(
            speeds.rfind("export.speed_m_s", 0) == 0 && cmd->count("--speed") ? "--speed" : "--set",
            speeds);
      }
      // The mission flies the speeds the route was planned with.
      export_options.settings.speed_m_s = planned.uav.spray_speed_m_s;
      export_options.settings.transit_speed_m_s = planned.uav.transit_speed_m_s;
      // The drawings' leg times are the planner's, so the last ends at the flight time.
      export_options.step_seconds = planner::stepSeconds(
          route.steps, planner::EnergyModel(planned.energy, planned.uav, map.geo().cell_size));
    }
    if (mission && route.energy_units != "si") {
      terminal.err << "hcpp export: warning: " << paperUnitsMissionWarning(map) << "\n";
    }
    const std::string altitude = mission ? missionAltitudeWarning(export_options.settings) : "";
    if (!altitude.empty()) terminal.err << "hcpp export: warning: " << altitude << "\n";
    // Ctrl-C between mission files removes the ones written: all sorties or none.
    const InterruptGuard interrupt_guard;
    export_options.should_stop = [] { return interruptFlag().load(); };
    const geo::ExportResult result = geo::exportRoute(map, route, options->output, export_options);
    if (result.interrupted) {
      terminal.err << "hcpp export: interrupted; no mission file written\n";
      return interruptExitCode();
    }
    for (const std::string& warning : result.warnings) {
      terminal.err << "hcpp export: warning: " << warning << "\n";
    }
    if (!load_note.empty()) terminal.err << "hcpp export: note: " << load_note << "\n";
    const char* format = geo::exportFormatName(export_options.format);
    if (mission && result.files.size() > 1) {
      for (std::size_t i = 0; i < result.files.size(); ++i) {
        terminal.out << result.files[i] << ": " << format << ", sortie " << i + 1 << " of "
                     << result.files.size() << ", " << result.sortie_items[i] << " mission items\n";
      }
    } else if (mission) {
      terminal.out << options->output << ": " << format << ", " << result.mission_items
                   << " mission items\n";
    }
    if (mission) {
      terminal.out << "turns flown: " << result.mission_manoeuvres << ", "
                   << std::lround(result.mission_turn_deg)
                   << " degrees in all (the route: " << route.metrics.manoeuvres << ", "
                   << std::lround(route.metrics.turn_angle_deg) << "; a U-turn counts once)\n";
      if (result.footprint) terminal.out << footprintLine(*result.footprint) << "\n";
    } else {
      terminal.out << options->output << ": " << format << ", " << result.features << " features\n";
      const char* kStyleNames[] = {"QGIS style, route lines", "QGIS style, points",
                                   "QGIS style, footprints"};
      for (std::size_t i = 1; i < result.files.size() && i <= 3; ++i) {
        terminal.out << result.files[i] << ": " << kStyleNames[i - 1] << "\n";
      }
    }
    return kExitOk;
  };
}

}  // namespace hcpp::cli

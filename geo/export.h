#pragma once
// Exports of planned routes: georeferenced vector files for QGIS and Google Earth (GeoJSON, KML,
// GeoPackage, written with GDAL/OGR drivers) and mission files for MAVLink autopilots
// (QGroundControl .plan and the QGC WPL 110 .waypoints text format). See docs/qgis.md.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "geo/spray_footprint.h"
#include "grid/route.h"
#include "grid/settings_registry.h"
#include "grid/task_map.h"

namespace hcpp::geo {

// Everything an export needs beyond the route. One struct so the project-wide settings tree can
// hold it under "export".
struct ExportSettings {
  double altitude_m = 3.0;  // flight altitude above home; spray UAVs work 2-4 m over the crop
  double speed_m_s = 4.0;   // cruise speed, for the mission and the legs' estimated times
  // Ground speed between spray legs; 0: speed_m_s throughout. With it, missions change speed at
  // every spray switch (hcpp run and export give a physical route's uav.* speeds).
  double transit_speed_m_s = 0.0;
  // How mission files switch the sprayer at spray on/off boundaries:
  //   "servo":   MAV_CMD_DO_SET_SERVO (183) on servo_channel with the on/off PWM (any autopilot
  //              that drives a pump or valve from a servo output);
  //   "sprayer": MAV_CMD_DO_SPRAYER (216), ArduCopter's sprayer library (SPRAY_ENABLE=1).
  std::string spray_command = "servo";
  int servo_channel = 9;
  int servo_pwm_on = 1900;
  int servo_pwm_off = 1100;
  // Warn when a mission has more items than this (a common autopilot limit).
  int max_mission_items = 700;
  // Missions fly the sprayer-off parts as straight lines where the line crosses no obstacle
  // (geo/straight_transits.h) instead of the route's corners; false flies every corner.
  bool straight_transits = true;
};

// Binds the fields to the project-wide settings tree as "export.<key>" with their ranges, so
// `--config` and `--set export.altitude_m=4` reach them; the tree is their one JSON form.
void registerExportSettings(grid::SettingsRegistry& registry, ExportSettings& settings);
// Throws InputError (prefixed with `source`, naming the setting) when a value breaks the ranges
// registerExportSettings binds, or transit_speed_m_s is neither 0 nor a speed. For settings that
// did not come through the tree (exportRoute checks its options with it).
void validateExportSettings(const ExportSettings& settings, const std::string& source);

enum class ExportFormat { GeoJson, Kml, Gpkg, Plan, Waypoints };

const char* exportFormatName(ExportFormat format);
// "geojson", "kml", "gpkg", "plan", "waypoints"; throws InputError naming `option`.
ExportFormat parseExportFormat(const std::string& name, const std::string& option);
// From the file extension (.geojson/.json, .kml, .gpkg, .plan, .waypoints); throws InputError
// asking for --format when the extension is not one of these.
ExportFormat exportFormatFromPath(const std::string& path);

struct ExportOptions {
  ExportFormat format = ExportFormat::GeoJson;
  ExportSettings settings;
  bool simplify = false;    // vector formats: drop collinear vertices (mission files always do)
  bool footprints = false;  // vector formats: add a polygon per sprayed cell
  // Mission formats: one complete mission per sortie (geo/sorties.h), each taking off where the
  // sortie starts and ending with a landing on its station, or a return to launch when the route
  // ends in the field. Written to sortieMissionPath(output, 1..n); a route of one sortie is
  // written to `output` itself. Without it, one mission holds the whole route.
  bool per_sortie = false;
  // Close the sprayer where the flight is outside the field boundary the task map was built from
  // (its metadata, geo/export_legs.h): border cells count when their centre is in the field, so
  // up to half of one may lie outside. No effect on maps without a recorded boundary.
  bool clip_to_boundary = true;
  // Mission formats: asked before each mission file is written; when it says stop, the files
  // this export already wrote are removed and ExportResult::interrupted is set (a partial set of
  // sorties would be flown with a gap). Empty: never stops.
  std::function<bool()> should_stop;
  // Vector formats: the airborne seconds of each route step (planner::stepSeconds: the spraying
  // and transit speeds, turns included), for each leg's start_s and end_s. Empty: each move's
  // length at settings.speed_m_s.
  std::vector<double> step_seconds;
};

struct ExportResult {
  bool interrupted = false;           // should_stop said stop: nothing was written
  std::vector<std::string> files;     // every file written, the main output first
  std::vector<std::string> warnings;  // one line each, for the caller to show
  int features = 0;                   // vector formats: features written, all layers
  int mission_items = 0;              // mission files: items, not counting home, in all files
  std::vector<int> sortie_items;      // per_sortie missions: items of each file, as in `files`
  // Mission files: the turns they fly, counted as RouteMetrics::manoeuvres counts a route's (a
  // headland U-turn once). Below the route's own count where transits fly straight.
  int mission_manoeuvres = 0;
  double mission_turn_deg = 0;  // and their heading changes, summed (RouteMetrics::turn_angle_deg)
  // Mission files: what their sprayer puts down against the field (geo/spray_footprint.h);
  // none on a map too large to sample.
  std::optional<SprayFootprint> footprint;
};

// Writes `route` (planned on `map`) to `output` (or, per sortie, to the files named in
// ExportOptions::per_sortie), and for vector formats QGIS styles beside it: qgisStylePath for the
// route lines, qgisPointStylePath for the points, qgisFootprintStylePath with footprints. Every
// file appears whole or not at all, and a failure leaves none of the files of this call. Throws
// InputError when the route does not fit the map, the map has no CRS (needed for every format but
// GeoPackage), an output cannot be written, or GDAL fails.
ExportResult exportRoute(const grid::TaskMap& map, const grid::Route& route,
                         const std::string& output, const ExportOptions& options);

// The QGIS style files written beside vector outputs. QGIS gives every layer of a file the style
// of the file's name, which only suits the line layer, so points and footprints have their own:
// `route.geojson` -> `route.qml` (lines), `route.points.qml`, `route.footprints.qml`.
std::string qgisStylePath(const std::string& output);
std::string qgisPointStylePath(const std::string& output);
std::string qgisFootprintStylePath(const std::string& output);

// The mission file of sortie `index` (1-based) of a per-sortie export of `count` sorties to
// `output`: `out/mission.plan` -> `out/mission.sortie-01.plan`. The number has as many digits as
// `count` needs (at least two), so the files sort in flying order (`sortie-007` of 243).
std::string sortieMissionPath(const std::string& output, int index, int count = 0);
// Every existing file that a per-sortie export to `output` could have written (`<stem>.sortie-`
// digits `<ext>` beside it), sorted: what an earlier, longer export may have left.
std::vector<std::string> existingSortieMissionFiles(const std::string& output);

}  // namespace hcpp::geo

// Mission files for MAVLink autopilots (ArduPilot, PX4): QGroundControl's JSON .plan and the
// plain-text QGC WPL 110 format that QGroundControl and Mission Planner both load. Neither GDAL
// nor any other library here writes these, so they are produced here: the .plan through
// nlohmann::json, the .waypoints as tab-separated text lines (its whole grammar is one header line
// and twelve fields per item).
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

#include "geo/export.h"
#include "geo/export_crs.h"
#include "geo/export_legs.h"
#include "geo/export_writers.h"
#include "grid/atomic_file.h"
#include "grid/errors.h"

namespace hcpp::geo::detail {

namespace {

// MAVLink command and frame numbers (common.xml and ardupilotmega.xml).
constexpr int kNavWaypoint = 16;
constexpr int kNavLand = 21;
constexpr int kNavTakeoff = 22;
constexpr int kDoChangeSpeed = 178;
constexpr int kDoSetServo = 183;
constexpr int kDoSprayer = 216;
constexpr int kFrameGlobal = 0;             // absolute altitude (used for home only)
constexpr int kFrameMission = 2;            // DO_ commands, no position
constexpr int kFrameGlobalRelativeAlt = 3;  // altitude above home
constexpr int kSpeedTypeGround = 1;

constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();

struct MissionItem {
  int command = kNavWaypoint;
  int frame = kFrameMission;
  std::array<double, 7> params{};
  bool has_position = false;
};

struct Mission {
  LonLat home;
  std::vector<MissionItem> items;
};

MissionItem navItem(int command, LonLat at, double altitude) {
  MissionItem item;
  item.command = command;
  item.frame = kFrameGlobalRelativeAlt;
  // Yaw unset: the autopilot keeps its own heading logic; a sprayer does not care.
  item.params = {0, 0, 0, kUnset, at.lat, at.lon, altitude};
  item.has_position = true;
  return item;
}

MissionItem speedItem(double speed) {
  MissionItem item;
  item.command = kDoChangeSpeed;
  item.params = {kSpeedTypeGround, speed, -1, 0, 0, 0, 0};  // throttle -1: no change
  return item;
}

MissionItem sprayItem(const ExportSettings& s, bool on) {
  MissionItem item;
  if (s.spray_command == "sprayer") {
    item.command = kDoSprayer;
    item.params = {on ? 1.0 : 0.0, 0, 0, 0, 0, 0, 0};
  } else {
    item.command = kDoSetServo;
    item.params = {static_cast<double>(s.servo_channel),
                   static_cast<double>(on ? s.servo_pwm_on : s.servo_pwm_off),
                   0,
                   0,
                   0,
                   0,
                   0};
  }
  return item;
}

// Take off at home, set the speed, then fly the simplified legs. A DO_ command runs when the
// NAV item before it is reached, so each spray switch sits just before the first waypoint of the
// leg it applies to. A recharge lands on the station; after the battery and tank are swapped the
// operator restarts the mission at the following take-off item.
Mission buildMission(const grid::TaskMap& map, const grid::Route& route,
                     const ExportSettings& settings) {
  const Wgs84Transform wgs84(map, "export");
  const std::vector<RouteLeg> legs =
      splitRouteIntoLegs(map, route, settings.speed_m_s, /*simplify=*/true);
  Mission mission;
  mission.home = wgs84.cellCentre(route.start);
  auto& items = mission.items;
  items.push_back(navItem(kNavTakeoff, mission.home, settings.altitude_m));
  items.push_back(speedItem(settings.speed_m_s));
  bool spraying = false;
  for (std::size_t i = 0; i < legs.size(); ++i) {
    const RouteLeg& leg = legs[i];
    if (leg.spray != spraying) {
      items.push_back(sprayItem(settings, leg.spray));
      spraying = leg.spray;
    }
    for (std::size_t v = 1; v < leg.vertices.size(); ++v) {
      items.push_back(
          navItem(kNavWaypoint, wgs84.cellCentre(leg.vertices[v]), settings.altitude_m));
    }
    if (leg.recharges > 0) {
      const LonLat station = wgs84.cellCentre(leg.vertices.back());
      items.push_back(navItem(kNavLand, station, 0));
      if (i + 1 < legs.size()) {
        items.push_back(navItem(kNavTakeoff, station, settings.altitude_m));
        items.push_back(speedItem(settings.speed_m_s));
      }
    }
  }
  if (spraying) items.push_back(sprayItem(settings, false));
  return mission;
}

nlohmann::json paramJson(double value) {
  return std::isnan(value) ? nlohmann::json(nullptr) : nlohmann::json(value);
}

std::string planText(const grid::TaskMap& map, const Mission& mission,
                     const ExportSettings& settings) {
  const Wgs84Transform wgs84(map, "export");
  nlohmann::json items = nlohmann::json::array();
  for (std::size_t i = 0; i < mission.items.size(); ++i) {
    const MissionItem& m = mission.items[i];
    nlohmann::json params = nlohmann::json::array();
    for (double p : m.params) params.push_back(paramJson(p));
    nlohmann::json item = {{"type", "SimpleItem"}, {"command", m.command},
                           {"frame", m.frame},     {"params", params},
                           {"autoContinue", true}, {"doJumpId", static_cast<int>(i) + 1}};
    if (m.has_position) {
      item["Altitude"] = m.params[6];
      item["AltitudeMode"] = 1;  // relative to home
      item["AMSLAltAboveTerrain"] = nullptr;
    }
    items.push_back(std::move(item));
  }
  nlohmann::json rally = nlohmann::json::array();
  for (grid::Cell s : map.stations()) {
    const LonLat at = wgs84.cellCentre(s);
    rally.push_back({at.lat, at.lon, settings.altitude_m});
  }
  const nlohmann::json plan = {
      {"fileType", "Plan"},
      {"version", 1},
      {"groundStation", "hcpp"},
      {"geoFence",
       {{"circles", nlohmann::json::array()},
        {"polygons", nlohmann::json::array()},
        {"version", 2}}},
      {"rallyPoints", {{"points", rally}, {"version", 2}}},
      {"mission",
       {{"version", 2},
        {"firmwareType", 3},  // MAV_AUTOPILOT_ARDUPILOTMEGA; QGC also loads it for PX4
        {"vehicleType", 2},   // MAV_TYPE_QUADROTOR
        {"cruiseSpeed", settings.speed_m_s},
        {"hoverSpeed", settings.speed_m_s},
        {"globalPlanAltitudeMode", 1},
        {"plannedHomePosition", {mission.home.lat, mission.home.lon, 0}},
        {"items", items}}}};
  return plan.dump(2) + "\n";
}

std::string waypointLine(int index, bool current, const MissionItem& m) {
  // Unset values become 0, which ArduPilot reads as "default".
  const auto value = [](double v) { return std::isnan(v) ? 0.0 : v; };
  char line[320];
  std::snprintf(line, sizeof line, "%d\t%d\t%d\t%d\t%.8g\t%.8g\t%.8g\t%.8g\t%.9f\t%.9f\t%.3f\t1\n",
                index, current ? 1 : 0, m.frame, m.command, value(m.params[0]), value(m.params[1]),
                value(m.params[2]), value(m.params[3]), value(m.params[4]), value(m.params[5]),
                value(m.params[6]));
  return line;
}

std::string waypointsText(const Mission& mission) {
  std::string text = "QGC WPL 110\n";
  // Line 0 is home; Mission Planner replaces it with the armed position on upload.
  MissionItem home = navItem(kNavWaypoint, mission.home, 0);
  home.frame = kFrameGlobal;
  text += waypointLine(0, true, home);
  for (std::size_t i = 0; i < mission.items.size(); ++i) {
    text += waypointLine(static_cast<int>(i) + 1, false, mission.items[i]);
  }
  return text;
}

}  // namespace

ExportResult writeMissionExport(const grid::TaskMap& map, const grid::Route& route,
                                const std::string& output, const ExportOptions& options) {
  const ExportSettings& settings = options.settings;
  const Mission mission = buildMission(map, route, settings);
  ExportResult result;
  result.mission_items = static_cast<int>(mission.items.size());
  if (result.mission_items > settings.max_mission_items) {
    result.warnings.push_back(output + ": the mission has " + std::to_string(result.mission_items) +
                              " items, more than " + "export.max_mission_items = " +
                              std::to_string(settings.max_mission_items) +
                              "; many autopilots refuse it, so split the route or raise the limit");
  }
  grid::writeTextAtomically(output, options.format == ExportFormat::Plan
                                        ? planText(map, mission, settings)
                                        : waypointsText(mission));
  result.files = {output};
  return result;
}

}  // namespace hcpp::geo::detail

// Mission files for MAVLink autopilots (ArduPilot, PX4): QGroundControl's JSON .plan and the
// plain-text QGC WPL 110 format that QGroundControl and Mission Planner both load. Neither GDAL
// nor any other library here writes these, so they are produced here: the .plan through
// nlohmann::json, the .waypoints as tab-separated text lines (its whole grammar is one header line
// and twelve fields per item).
#include <algorithm>
#include <array>
#include <optional>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "geo/export.h"
#include "geo/export_crs.h"
#include "geo/export_legs.h"
#include "geo/export_writers.h"
#include "geo/sorties.h"
#include "geo/spray_footprint.h"
#include "geo/station_pads.h"
#include "geo/straight_transits.h"
#include "grid/atomic_file.h"
#include "grid/errors.h"

namespace hcpp::geo::detail {

namespace {

// MAVLink command and frame numbers (common.xml and ardupilotmega.xml).
constexpr int kNavWaypoint = 16;
constexpr int kNavReturnToLaunch = 20;
constexpr int kNavLand = 21;
constexpr int kNavTakeoff = 22;
constexpr int kDoChangeSpeed = 178;
constexpr int kDoSetServo = 183;
constexpr int kDoSprayer = 216;
constexpr int kDoSetActuator = 187;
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
  FlownTurns turns;  // flownTurns, summed a sortie at a time
  std::vector<std::vector<GridPoint>> spray_lines;  // flown with the sprayer on, grid coordinates
};

LonLat padOrCentre(const grid::TaskMap& map, const Wgs84Transform& wgs84, grid::Cell c) {
  return wgs84.toWgs84(geo::padOrCentre(map, c));
}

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
  } else if (s.spray_command == "actuator") {
    // PX4's generic actuator control: param N drives the outputs assigned "Peripheral via
    // Actuator Set N", from -1 to 1; the other sets are left as they are (NaN: no change).
    constexpr double kNoChange = std::numeric_limits<double>::quiet_NaN();
    item.command = kDoSetActuator;
    item.params = {kNoChange, kNoChange, kNoChange, kNoChange, kNoChange, kNoChange, 0};
    item.params[static_cast<std::size_t>(s.servo_channel - 1)] = on ? 1.0 : -1.0;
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

MissionItem returnToLaunchItem() {
  MissionItem item;
  item.command = kNavReturnToLaunch;
  return item;
}

// The legs of one sortie, [first, last) into the route's legs. Legs split at every landing, so
// each sortie owns whole legs: those whose first move is one of its steps.
struct SortieLegs {
  std::size_t first = 0;
  std::size_t last = 0;
  grid::Cell takeoff;
  std::optional<grid::Cell> landing;
};

std::vector<SortieLegs> sortieLegs(const grid::TaskMap& map, const grid::Route& route,
                                   const std::vector<RouteLeg>& legs) {
  std::vector<SortieLegs> ranges;
  std::size_t leg = 0;
  for (const SortieSummary& sortie : summarizeSorties(route, map.geo().cell_size)) {
    SortieLegs range;
    range.first = leg;
    while (leg < legs.size() && legs[leg].first_step <= sortie.last_step) ++leg;
    range.last = leg;
    range.takeoff = sortie.takeoff;
    range.landing = sortie.landing;
    ranges.push_back(range);
  }
  return ranges;
}

// How a sortie that does not land on a station ends.
enum class SortieEnd { ReturnToLaunch, OverLastCell };

// A stretch of one sortie's flight with the sprayer in one state: consecutive legs' polylines
// joined, points.front() being where the stretch before it ended.
struct FlightRun {
  bool spray = false;
  std::vector<GridPoint> points;
  // Spraying runs: the sprayed cells whose edges its first and last switches lie on, when the
  // flight passes their centres next to them (a field boundary's switch is not on such an edge).
  std::optional<grid::Cell> first_cell;
  std::optional<grid::Cell> last_cell;
};

bool isEdgePointOf(GridPoint p, grid::Cell c) {
  const double dr = std::abs(p.row - c.row), dc = std::abs(p.col - c.col);
  const auto half_or_zero = [](double d) { return d == 0 || d == 0.5; };
  return half_or_zero(dr) && half_or_zero(dc) && (dr > 0 || dc > 0);
}

// True when `m` lies on the segment a-b (both ends included).
bool passesThrough(GridPoint a, GridPoint b, GridPoint m) {
  const double cross = (b.row - a.row) * (m.col - a.col) - (b.col - a.col) * (m.row - a.row);
  const double dot = (m.row - a.row) * (b.row - a.row) + (m.col - a.col) * (b.col - a.col);
  const double ab2 = (b.row - a.row) * (b.row - a.row) + (b.col - a.col) * (b.col - a.col);
  return std::abs(cross) < 1e-9 && dot >= -1e-9 && dot <= ab2 + 1e-9;
}

bool passesCentre(GridPoint a, GridPoint b, grid::Cell c) {
  return passesThrough(a, b, centreOf(c));
}

std::vector<FlightRun> flightRuns(const grid::Route& route, const std::vector<RouteLeg>& legs,
                                  const SortieLegs& sortie) {
  std::vector<FlightRun> runs;
  for (std::size_t i = sortie.first; i < sortie.last; ++i) {
    const RouteLeg& leg = legs[i];
    if (leg.vertices.empty()) continue;
    const bool new_run = runs.empty() || runs.back().spray != leg.spray;
    if (new_run) {
      runs.push_back({leg.spray, leg.vertices, std::nullopt, std::nullopt});
    } else {
      runs.back().points.insert(runs.back().points.end(), leg.vertices.begin() + 1,
                                leg.vertices.end());
    }
    FlightRun& run = runs.back();
    if (!leg.spray || leg.step_count == 0 || leg.vertices.size() < 2) {
      if (leg.spray) run.last_cell.reset();
      continue;
    }
    const grid::Cell first = route.steps[leg.first_step].cell;
    const grid::Cell last = route.steps[leg.first_step + leg.step_count - 1].cell;
    const std::vector<GridPoint>& v = leg.vertices;
    if (new_run && isEdgePointOf(v[0], first) && passesCentre(v[0], v[1], first)) {
      run.first_cell = first;
    }
    if (isEdgePointOf(v.back(), last) && passesCentre(v[v.size() - 2], v.back(), last)) {
      run.last_cell = last;
    } else {
      run.last_cell.reset();
    }
  }
  return runs;
}

// Takes off at the sortie's take-off cell, sets the speed and flies its simplified legs. A DO_
// command runs when the NAV item before it is reached, and every leg ends at a waypoint on the
// cell edge where the spray state changes, so each switch sits right after that waypoint. With
// export.straight_transits the stretches between a switch off and the next switch on (or the
// landing) fly straight where no obstacle is in the way, and their switches may move round the
// edges of the cells they sit on where that turns less (flyableJoin). A sortie ending on a
// station lands there; one ending in the field returns to launch (per-sortie missions) or stays
// over its last cell (the whole-route mission, as it always did). Returns the flown polyline in
// grid coordinates, take-off first (for flownTurns), and adds the lines flown with the sprayer on
// to `spray_lines` (for sprayFootprint).
std::vector<GridPoint> appendSortie(std::vector<MissionItem>& items,
                                    std::vector<std::vector<GridPoint>>& spray_lines,
                                    const grid::TaskMap& map, const Wgs84Transform& wgs84,
                                    const grid::Route& route, const std::vector<RouteLeg>& legs,
                                    const SortieLegs& sortie, const ExportSettings& settings,
                                    bool clipped, SortieEnd field_end) {
  std::vector<FlightRun> runs = flightRuns(route, legs, sortie);
  if (settings.straight_transits) {
    // Where the spray is clipped to the field boundary, a switch moves only to a point every
    // cell round which is a task cell, so that it cannot open the sprayer outside the field.
    const auto may_switch_at = [&](GridPoint at, grid::Cell) {
      if (!clipped) return true;
      const auto cells_at = [](double x) {
        const double below = std::floor(x), frac = x - below;
        return frac == 0.5 ? std::vector<int>{int(below), int(below) + 1}
                           : std::vector<int>{int(std::lround(x))};
      };
      for (int r : cells_at(at.row)) {
        for (int c : cells_at(at.col)) {
          if (!map.inBounds({r, c}) || !map.isTask({r, c})) return false;
        }
      }
      return true;
    };
    for (std::size_t k = 0; k < runs.size(); ++k) {
      if (runs[k].spray) continue;
      FlightRun* before = k > 0 ? &runs[k - 1] : nullptr;
      FlightRun* after = k + 1 < runs.size() ? &runs[k + 1] : nullptr;
      const JoinedTransit joined = flyableJoin(
          map, runs[k].points, before ? SprayJoin{before->points, before->last_cell} : SprayJoin{},
          after ? SprayJoin{after->points, after->first_cell} : SprayJoin{}, may_switch_at);
      if (before) before->points = joined.before;
      runs[k].points = joined.stretch;
      if (after) after->points = joined.after;
    }
    // A switch moved on along its pass leaves the pass's last corner on a straight line.
    for (FlightRun& run : runs) {
      std::vector<GridPoint> kept;
      for (std::size_t v = 0; v < run.points.size(); ++v) {
        if (kept.size() >= 1 && v + 1 < run.points.size() &&
            passesThrough(kept.back(), run.points[v + 1], run.points[v])) {
          continue;
        }
        kept.push_back(run.points[v]);
      }
      run.points = std::move(kept);
    }
  }

  std::vector<GridPoint> flown = {centreOf(sortie.takeoff)};
  // With a transit speed the UAV flies it between spray legs and slows to the spraying speed
  // (the dose per hectare depends on it) as the sprayer opens.
  const bool two_speeds =
      settings.transit_speed_m_s > 0 && settings.transit_speed_m_s != settings.speed_m_s;
  // Off a pad the UAV climbs over it and flies to its cell's centre, where the route's lines
  // begin: every line the mission flies is one the route's cells were checked along.
  const bool takeoff_pad = padOffCentre(map, sortie.takeoff).has_value();
  const bool landing_pad = sortie.landing && padOffCentre(map, *sortie.landing).has_value();
  items.push_back(
      navItem(kNavTakeoff, padOrCentre(map, wgs84, sortie.takeoff), settings.altitude_m));
  items.push_back(speedItem(two_speeds ? settings.transit_speed_m_s : settings.speed_m_s));
  if (takeoff_pad) {
    items.push_back(navItem(kNavWaypoint, wgs84.cellCentre(sortie.takeoff), settings.altitude_m));
  }
  bool spraying = false;
  for (const FlightRun& run : runs) {
    if (run.spray) {
      if (!spraying || spray_lines.empty()) spray_lines.emplace_back();
      std::vector<GridPoint>& line = spray_lines.back();
      for (const GridPoint& p : run.points) {
        if (line.empty() || line.back() != p) line.push_back(p);
      }
    }
    if (run.spray != spraying) {
      items.push_back(sprayItem(settings, run.spray));
      if (two_speeds) {
        items.push_back(speedItem(run.spray ? settings.speed_m_s : settings.transit_speed_m_s));
      }
      spraying = run.spray;
    }
    for (std::size_t v = 1; v < run.points.size(); ++v) {
      const GridPoint p = run.points[v];
      // A waypoint where the UAV already is (a stretch of no length between two switches), or
      // on the station it lands on next (the landing flies there itself), would be an item
      // that flies nothing; over a pad's cell it is where the UAV turns to the pad.
      const bool lands_here = sortie.landing && !landing_pad && &run == &runs.back() &&
                              v + 1 == run.points.size() && p == centreOf(*sortie.landing);
      if (p == flown.back() || lands_here) continue;
      items.push_back(
          navItem(kNavWaypoint, wgs84.toWgs84(mapPoint(map.geo(), p)), settings.altitude_m));
      flown.push_back(p);
    }
  }
  if (spraying) items.push_back(sprayItem(settings, false));
  if (sortie.landing) {
    items.push_back(navItem(kNavLand, padOrCentre(map, wgs84, *sortie.landing), 0));
    flown.push_back(centreOf(*sortie.landing));
  } else if (field_end == SortieEnd::ReturnToLaunch) {
    items.push_back(returnToLaunchItem());
  }
  return flown;
}

// The whole route as one mission: the sorties one after the other, each landing followed by the
// next take-off from the same station. After the battery and tank are swapped the operator
// restarts the mission at that take-off item.
Mission wholeRouteMission(const grid::TaskMap& map, const grid::Route& route,
                          const std::vector<RouteLeg>& legs, const ExportSettings& settings,
                          bool clipped) {
  const Wgs84Transform wgs84(map, "export");
  Mission mission;
  mission.home = padOrCentre(map, wgs84, route.start);
  const std::vector<SortieLegs> sorties = sortieLegs(map, route, legs);
  if (sorties.empty()) {
    mission.items.push_back(navItem(kNavTakeoff, mission.home, settings.altitude_m));
    mission.items.push_back(speedItem(settings.speed_m_s));
  }
  for (const SortieLegs& sortie : sorties) {
    const FlownTurns turns =
        flownTurns(appendSortie(mission.items, mission.spray_lines, map, wgs84, route, legs, sortie,
                                settings, clipped, SortieEnd::OverLastCell));
    mission.turns.manoeuvres += turns.manoeuvres;
    mission.turns.degrees += turns.degrees;
  }
  return mission;
}

// One complete mission per sortie, home at its take-off.
std::vector<Mission> sortieMissions(const grid::TaskMap& map, const grid::Route& route,
                                    const std::vector<RouteLeg>& legs,
                                    const ExportSettings& settings, bool clipped) {
  const Wgs84Transform wgs84(map, "export");
  std::vector<Mission> missions;
  for (const SortieLegs& sortie : sortieLegs(map, route, legs)) {
    Mission mission;
    mission.home = padOrCentre(map, wgs84, sortie.takeoff);
    mission.turns =
        flownTurns(appendSortie(mission.items, mission.spray_lines, map, wgs84, route, legs, sortie,
                                settings, clipped, SortieEnd::ReturnToLaunch));
    missions.push_back(std::move(mission));
  }
  if (missions.empty()) {
    // A route without moves still gets a mission that takes off and comes back.
    Mission mission;
    mission.home = padOrCentre(map, wgs84, route.start);
    mission.items = {navItem(kNavTakeoff, mission.home, settings.altitude_m),
                     speedItem(settings.speed_m_s), returnToLaunchItem()};
    missions.push_back(std::move(mission));
  }
  return missions;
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
    const LonLat at = padOrCentre(map, wgs84, s);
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
        // MAV_AUTOPILOT_PX4 for PX4's own actuator command, else MAV_AUTOPILOT_ARDUPILOTMEGA
        // (DO_SET_SERVO and DO_SPRAYER are ArduPilot's; QGC also loads such a plan for PX4).
        {"firmwareType", settings.spray_command == "actuator" ? 12 : 3},
        {"vehicleType", 2},  // MAV_TYPE_QUADROTOR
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
  const std::vector<RouteLeg> legs =
      exportLegs(map, route, settings.speed_m_s, /*simplify=*/true, options.clip_to_boundary);
  const auto boundary = map.metadata().find(kBoundaryMetadataKey);
  const bool clipped =
      options.clip_to_boundary && boundary != map.metadata().end() && !boundary->second.empty();
  const std::vector<Mission> missions =
      options.per_sortie
          ? sortieMissions(map, route, legs, settings, clipped)
          : std::vector<Mission>{wholeRouteMission(map, route, legs, settings, clipped)};
  std::vector<std::string> paths;
  if (missions.size() == 1) {
    paths.push_back(output);
  } else {
    for (std::size_t i = 0; i < missions.size(); ++i) {
      paths.push_back(
          sortieMissionPath(output, static_cast<int>(i) + 1, static_cast<int>(missions.size())));
    }
  }

  ExportResult result;
  std::vector<std::vector<GridPoint>> spray_lines;
  for (const Mission& mission : missions) {
    spray_lines.insert(spray_lines.end(), mission.spray_lines.begin(), mission.spray_lines.end());
  }
  // Missions are flown only at the cell's swath (cmd_export refuses others), so the boom is a
  // cell wide. A route in the paper's per-cell units draws the paper's route, not a spray job.
  if (route.energy_units == "si") {
    result.footprint = sprayFootprint(map, spray_lines, 1.0, route.unreachable);
  }
  for (std::size_t i = 0; i < missions.size(); ++i) {
    const int items = static_cast<int>(missions[i].items.size());
    result.mission_items += items;
    result.mission_manoeuvres += missions[i].turns.manoeuvres;
    result.mission_turn_deg += missions[i].turns.degrees;
    if (options.per_sortie) result.sortie_items.push_back(items);
    if (items > settings.max_mission_items) {
      result.warnings.push_back(paths[i] + ": the mission has " + std::to_string(items) +
                                " items, more than export.max_mission_items = " +
                                std::to_string(settings.max_mission_items) +
                                "; many autopilots refuse so many: check that yours takes it "
                                "(then raise the limit), or plan shorter sorties (fewer "
                                "litres per sortie, uav.load_l)");
    }
  }
  // All or nothing across the files: each is staged beside its target and the set is renamed
  // into place only once every file is written, so a failure or Ctrl-C leaves an earlier export
  // of the same name whole (a half set of sorties, or one mixed with an older set, would be
  // flown with a gap). A folder in the way is found before anything is written.
  namespace fs = std::filesystem;
  for (const std::string& target : paths) {
    std::error_code ec;
    if (fs::is_directory(target, ec)) {
      throw InputError(target + ": is a folder; give a file name for the output");
    }
  }
  std::vector<std::string> staged;
  const auto remove_all = [](const std::vector<std::string>& files) {
    for (const std::string& file : files) {
      std::error_code ec;
      fs::remove(file, ec);
    }
  };
  try {
    for (std::size_t i = 0; i < missions.size(); ++i) {
      if (options.should_stop && options.should_stop()) {
        remove_all(staged);
        ExportResult stopped;
        stopped.interrupted = true;
        return stopped;
      }
      // Hidden like writeTextAtomically's temporary files, which a SIGKILL may leave too.
      const fs::path target(paths[i]);
      const std::string stage =
          (target.parent_path() / ("." + target.filename().string() + ".partial")).string();
      grid::writeTextAtomically(stage, options.format == ExportFormat::Plan
                                           ? planText(map, missions[i], settings)
                                           : waypointsText(missions[i]));
      staged.push_back(stage);
    }
  } catch (...) {
    remove_all(staged);
    throw;
  }
  // Sortie files of an earlier export to the same name would look like part of this mission.
  std::vector<std::string> stale;
  for (const std::string& file :
       options.per_sortie ? existingSortieMissionFiles(output) : std::vector<std::string>{}) {
    if (std::find(paths.begin(), paths.end(), file) == paths.end()) stale.push_back(file);
  }
  // A route of one sortie is written to `output` itself: an earlier such export is stale
  // beside a set of sortie files too.
  std::error_code output_ec;
  if (options.per_sortie && paths.size() > 1 && fs::is_regular_file(output, output_ec)) {
    stale.insert(stale.begin(), output);
  }
  for (std::size_t i = 0; i < paths.size(); ++i) {
    std::error_code ec;
    fs::rename(staged[i], paths[i], ec);
    if (ec) {
      // Rare (the folder became unwritable): no set is left rather than a mixed one.
      remove_all(std::vector<std::string>(paths.begin(), paths.begin() + i));
      remove_all(std::vector<std::string>(staged.begin() + i, staged.end()));
      remove_all(stale);
      throw InputError(paths[i] + ": cannot be written (" + ec.message() +
                       "); no mission file of this export is left");
    }
  }
  remove_all(stale);
  if (!stale.empty()) {
    result.warnings.push_back(
        "removed " + std::to_string(stale.size()) + " mission file" +
        (stale.size() == 1 ? "" : "s") + " of an earlier export to " + output + " (" +
        fs::path(stale.front()).filename().string() +
        (stale.size() > 1 ? " ... " + fs::path(stale.back()).filename().string() : "") +
        ") that this mission does not have");
  }
  result.files = paths;
  return result;
}

}  // namespace hcpp::geo::detail

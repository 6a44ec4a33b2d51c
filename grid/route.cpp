#include "grid/route.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <limits>

#include "grid/atomic_file.h"
#include "grid/errors.h"

namespace hcpp::grid {

namespace {

constexpr const char* kEventNames[] = {"cover", "transit", "repeat", "early", "recharge"};
constexpr const char* kStatusNames[] = {"complete", "incomplete", "crashed"};

nlohmann::json cellJson(Cell c) { return nlohmann::json::array({c.row, c.col}); }

// nlohmann's get<int>() static_casts whatever number it holds, so 1e20 was undefined behaviour
// and 4294967296 wrapped (found by fuzzing the route reader): whole numbers are checked here.
template <typename Int>
Int wholeNumber(const nlohmann::json& j, const char* key) {
  if (j.is_number_unsigned()) {
    const std::uint64_t v = j.get<std::uint64_t>();
    if (v <= static_cast<std::uint64_t>(std::numeric_limits<Int>::max()))
      return static_cast<Int>(v);
  } else if (j.is_number_integer()) {
    const std::int64_t v = j.get<std::int64_t>();
    if (v >= 0 || std::numeric_limits<Int>::is_signed) {
      if (v >= static_cast<std::int64_t>(std::numeric_limits<Int>::min()) &&
          static_cast<std::uint64_t>(std::max<std::int64_t>(v, 0)) <=
              static_cast<std::uint64_t>(std::numeric_limits<Int>::max())) {
        return static_cast<Int>(v);
      }
    }
  }
  throw InputError(std::string("'") + key + "' must be a whole number from " +
                   std::to_string(std::numeric_limits<Int>::min()) + " to " +
                   std::to_string(std::numeric_limits<Int>::max()) + ", not " +
                   j.dump().substr(0, 40));
}

Cell cellFromJson(const nlohmann::json& j) {
  return {wholeNumber<int>(j.at(0), "cell"), wholeNumber<int>(j.at(1), "cell")};
}

RouteStatus parseStatus(const std::string& name, const std::string& source) {
  for (int i = 0; i < 3; ++i) {
    if (name == kStatusNames[i]) return static_cast<RouteStatus>(i);
  }
  throw InputError(source + ": unknown route status '" + name + "'");
}

}  // namespace

const char* stepEventName(StepEvent e) { return kEventNames[static_cast<int>(e)]; }

StepEvent parseStepEvent(const std::string& name) {
  for (int i = 0; i < 5; ++i) {
    if (name == kEventNames[i]) return static_cast<StepEvent>(i);
  }
  throw InputError("unknown route step event '" + name + "'");
}

const char* routeStatusName(RouteStatus s) { return kStatusNames[static_cast<int>(s)]; }

std::string taskMapChecksum(const TaskMap& map) {
  std::uint64_t hash = 1469598103934665603ull;
  auto mix = [&hash](const void* data, std::size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) {
      hash ^= bytes[i];
      hash *= 1099511628211ull;
    }
  };
  const int header[] = {map.rows(), map.cols(), map.levels(), map.start().row, map.start().col};
  mix(header, sizeof header);
  mix(map.codes().data(), map.codes().size());
  for (Cell s : map.stations()) mix(&s, sizeof s);
  const double geo[] = {map.geo().origin_x, map.geo().origin_y, map.geo().cell_size};
  mix(geo, sizeof geo);
  mix(map.geo().crs_wkt.data(), map.geo().crs_wkt.size());
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

nlohmann::json routeToJson(const Route& route) {
  nlohmann::json steps = nlohmann::json::array();
  for (const RouteStep& s : route.steps) {
    nlohmann::json step = {{"move", std::string(moveName(s.move))},
                           {"cell", cellJson(s.cell)},
                           {"event", stepEventName(s.event)},
                           {"level", s.level},
                           {"energy", s.energy},
                           {"battery", s.battery},
                           {"payload", s.payload},
                           {"segment", s.segment}};
    if (s.to_station) step["to_station"] = true;
    if (s.planner != 0) step["planner"] = s.planner;
    steps.push_back(std::move(step));
  }
  const RouteMetrics& m = route.metrics;
  nlohmann::json metrics = {{"path_length", m.path_length},
                            {"task_cells", m.task_cells},
                            {"covered", m.covered},
                            {"repeats", m.repeats},
                            {"coverage_efficiency", m.coverage_efficiency},
                            {"redundancy_rate", m.redundancy_rate},
                            {"coverage_rate", m.coverage_rate},
                            {"energy_used", m.energy_used},
                            {"recharges", m.recharges},
                            {"priority_violations", m.priority_violations},
                            {"obstacle_entries", m.obstacle_entries},
                            {"complete", m.complete},
                            {"distance_m", m.distance_m},
                            {"lower_bound_gap", m.lower_bound_gap},
                            {"flight_time_s", m.flight_time_s},
                            {"sprayed_l", m.sprayed_l},
                            {"sorties", m.sorties},
                            {"turns", m.turns},
                            {"turn_angle_deg", m.turn_angle_deg}};
  nlohmann::json unreachable = nlohmann::json::array();
  for (Cell c : route.unreachable) unreachable.push_back(cellJson(c));
  return {{"schema", "hcpp-route"},
          {"schema_version", kRouteSchemaVersion},
          {"planner", route.planner},
          {"planners", route.planners.empty() ? std::vector<std::string>{route.planner}
                                              : route.planners},
          {"seed", route.seed},
          {"map", {{"path", route.map_path}, {"checksum", route.map_checksum}}},
          {"start", cellJson(route.start)},
          {"initial_battery", route.initial_battery},
          {"initial_payload", route.initial_payload},
          {"energy_units", route.energy_units},
          {"status", routeStatusName(route.status)},
          {"status_message", route.status_message},
          {"unreachable", unreachable},
          // Timings only here, so two runs of the same command differ in this block alone.
          {"timing", {{"planning_seconds", route.planning_seconds}}},
          {"metrics", metrics},
          {"settings", route.settings},
          {"steps", steps}};
}

Route routeFromJson(const nlohmann::json& j, const std::string& source) {
  // Compared as JSON: value("schema", "") threw a type_error for a non-string schema.
  if (!j.is_object() || !j.contains("schema") || j.at("schema") != "hcpp-route") {
    throw InputError(source + ": not an hcpp route file (expected \"schema\": \"hcpp-route\")");
  }
  int version = 0;  // missing, not a number or out of range: reported as version 0
  if (j.contains("schema_version")) {
    try {
      version = wholeNumber<int>(j.at("schema_version"), "schema_version");
    } catch (const InputError&) {
    }
  }
  if (version != kRouteSchemaVersion) {
    throw InputError(source + ": route schema version " + std::to_string(version) +
                     " is not supported (this hcpp reads " + std::to_string(kRouteSchemaVersion) +
                     "); re-plan it with this version");
  }
  try {
    Route route;
    route.planner = j.at("planner").get<std::string>();
    route.planners = j.at("planners").get<std::vector<std::string>>();
    route.seed = wholeNumber<std::uint64_t>(j.at("seed"), "seed");
    route.map_path = j.at("map").at("path").get<std::string>();
    route.map_checksum = j.at("map").at("checksum").get<std::string>();
    route.start = cellFromJson(j.at("start"));
    route.initial_battery = j.at("initial_battery").get<double>();
    route.initial_payload = j.at("initial_payload").get<double>();
    route.energy_units = j.at("energy_units").get<std::string>();
    if (route.energy_units != "si" && route.energy_units != "cells") {
      throw InputError("energy_units '" + route.energy_units + "' is not si or cells");
    }
    route.status = parseStatus(j.at("status").get<std::string>(), source);
    route.status_message = j.value("status_message", "");
    for (const auto& c : j.at("unreachable")) route.unreachable.push_back(cellFromJson(c));
    if (j.contains("timing")) {
      route.planning_seconds = j.at("timing").value("planning_seconds", 0.0);
    }
    route.settings = j.value("settings", nlohmann::json::object());
    const auto& m = j.at("metrics");
    RouteMetrics& metrics = route.metrics;
    metrics.path_length = wholeNumber<int>(m.at("path_length"), "path_length");
    metrics.task_cells = wholeNumber<int>(m.at("task_cells"), "task_cells");
    metrics.covered = wholeNumber<int>(m.at("covered"), "covered");
    metrics.repeats = wholeNumber<int>(m.at("repeats"), "repeats");
    metrics.coverage_efficiency = m.at("coverage_efficiency").get<double>();
    metrics.redundancy_rate = m.at("redundancy_rate").get<double>();
    metrics.coverage_rate = m.at("coverage_rate").get<double>();
    metrics.energy_used = m.at("energy_used").get<double>();
    metrics.recharges = wholeNumber<int>(m.at("recharges"), "recharges");
    metrics.priority_violations =
        wholeNumber<int>(m.at("priority_violations"), "priority_violations");
    metrics.obstacle_entries = wholeNumber<int>(m.at("obstacle_entries"), "obstacle_entries");
    metrics.complete = m.at("complete").get<bool>();
    metrics.distance_m = m.at("distance_m").get<double>();
    metrics.lower_bound_gap = wholeNumber<int>(m.at("lower_bound_gap"), "lower_bound_gap");
    metrics.flight_time_s = m.at("flight_time_s").get<double>();
    metrics.sprayed_l = m.at("sprayed_l").get<double>();
    metrics.sorties = wholeNumber<int>(m.at("sorties"), "sorties");
    metrics.turns = wholeNumber<int>(m.at("turns"), "turns");
    metrics.turn_angle_deg = m.at("turn_angle_deg").get<double>();
    int index = 0;
    for (const auto& s : j.at("steps")) {
      RouteStep step;
      const auto move = parseMove(s.at("move").get<std::string>());
      if (!move) throw InputError("step " + std::to_string(index) + " has an unknown move");
      step.move = *move;
      step.cell = cellFromJson(s.at("cell"));
      step.event = parseStepEvent(s.at("event").get<std::string>());
      step.level = wholeNumber<int>(s.at("level"), "level");
      step.energy = s.at("energy").get<double>();
      step.battery = s.at("battery").get<double>();
      step.payload = s.at("payload").get<double>();
      step.segment = wholeNumber<int>(s.at("segment"), "segment");
      step.to_station = s.value("to_station", false);
      step.planner = s.contains("planner") ? wholeNumber<int>(s.at("planner"), "planner") : 0;
      if (step.planner < 0 || step.planner >= static_cast<int>(route.planners.size())) {
        throw InputError("step " + std::to_string(index) + " names planner " +
                         std::to_string(step.planner) + ", which is not listed");
      }
      route.steps.push_back(step);
      ++index;
    }
    return route;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source + ": malformed route file: " + e.what());
  } catch (const InputError& e) {
    throw InputError(source + ": " + e.what());
  }
}

Route readRouteFile(const std::string& path) {
  const std::string text = readTextFile(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range for 1e999
    throw InputError(path + ": not valid JSON (" + e.what() + "); is this a route.json?");
  }
  return routeFromJson(j, path);
}

void writeRouteFile(const std::string& path, const Route& route) {
  writeTextAtomically(path, routeToJson(route).dump(1) + "\n");
}

}  // namespace hcpp::grid

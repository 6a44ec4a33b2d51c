#include "grid/route.h"

#include <cstdio>

#include "grid/atomic_file.h"
#include "grid/errors.h"

namespace hcpp::grid {

namespace {

constexpr const char* kEventNames[] = {"cover", "transit", "repeat", "early", "recharge"};
constexpr const char* kStatusNames[] = {"complete", "incomplete", "crashed"};

nlohmann::json cellJson(Cell c) { return nlohmann::json::array({c.row, c.col}); }

Cell cellFromJson(const nlohmann::json& j) { return {j.at(0).get<int>(), j.at(1).get<int>()}; }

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
                            {"turn_angle_deg", m.turn_angle_deg},
                            {"passes", m.passes},
                            {"transit_over_sprayed", m.transit_over_sprayed}};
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
  if (!j.is_object() || j.value("schema", "") != "hcpp-route") {
    throw InputError(source + ": not an hcpp route file (expected \"schema\": \"hcpp-route\")");
  }
  const int version = j.value("schema_version", 0);
  if (version != kRouteSchemaVersion) {
    throw InputError(source + ": route schema version " + std::to_string(version) +
                     " is not supported (this hcpp reads " + std::to_string(kRouteSchemaVersion) +
                     "); re-plan it with this version");
  }
  try {
    Route route;
    route.planner = j.at("planner").get<std::string>();
    route.planners = j.at("planners").get<std::vector<std::string>>();
    route.seed = j.at("seed").get<std::uint64_t>();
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
    metrics.path_length = m.at("path_length").get<int>();
    metrics.task_cells = m.at("task_cells").get<int>();
    metrics.covered = m.at("covered").get<int>();
    metrics.repeats = m.at("repeats").get<int>();
    metrics.coverage_efficiency = m.at("coverage_efficiency").get<double>();
    metrics.redundancy_rate = m.at("redundancy_rate").get<double>();
    metrics.coverage_rate = m.at("coverage_rate").get<double>();
    metrics.energy_used = m.at("energy_used").get<double>();
    metrics.recharges = m.at("recharges").get<int>();
    metrics.priority_violations = m.at("priority_violations").get<int>();
    metrics.obstacle_entries = m.at("obstacle_entries").get<int>();
    metrics.complete = m.at("complete").get<bool>();
    metrics.distance_m = m.at("distance_m").get<double>();
    metrics.lower_bound_gap = m.at("lower_bound_gap").get<int>();
    metrics.flight_time_s = m.at("flight_time_s").get<double>();
    metrics.sprayed_l = m.at("sprayed_l").get<double>();
    metrics.sorties = m.at("sorties").get<int>();
    metrics.turns = m.at("turns").get<int>();
    metrics.turn_angle_deg = m.at("turn_angle_deg").get<double>();
    // Added after schema 2 was released: older files lack them and still read.
    metrics.passes = m.value("passes", -1);
    metrics.transit_over_sprayed = m.value("transit_over_sprayed", -1.0);
    int index = 0;
    for (const auto& s : j.at("steps")) {
      RouteStep step;
      const auto move = parseMove(s.at("move").get<std::string>());
      if (!move) throw InputError("step " + std::to_string(index) + " has an unknown move");
      step.move = *move;
      step.cell = cellFromJson(s.at("cell"));
      step.event = parseStepEvent(s.at("event").get<std::string>());
      step.level = s.at("level").get<int>();
      step.energy = s.at("energy").get<double>();
      step.battery = s.at("battery").get<double>();
      step.payload = s.at("payload").get<double>();
      step.segment = s.at("segment").get<int>();
      step.to_station = s.value("to_station", false);
      step.planner = s.value("planner", 0);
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

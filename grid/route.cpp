#include "grid/route.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <cstdio>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <type_traits>

#include "grid/atomic_file.h"
#include "grid/checksum.h"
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
  Fnv1a64 hash;
  const int header[] = {map.rows(), map.cols(), map.levels(), map.start().row, map.start().col};
  hash.add(header, sizeof header);
  hash.add(map.codes().data(), map.codes().size());
  for (Cell s : map.stations()) hash.add(&s, sizeof s);
  const double geo[] = {map.geo().origin_x, map.geo().origin_y, map.geo().cell_size};
  hash.add(geo, sizeof geo);
  hash.add(map.geo().crs_wkt.data(), map.geo().crs_wkt.size());
  return hash.hex();
}

namespace {

nlohmann::json stepJson(const RouteStep& s) {
  nlohmann::json step = {{"move", std::string(moveName(s.move))},
                         {"cell", cellJson(s.cell)},
                         {"event", stepEventName(s.event)},
                         {"level", s.level},
                         {"energy", s.energy},
                         {"battery", s.battery},
                         {"payload", s.payload},
                         {"segment", s.segment}};
  if (s.to_station) step["to_station"] = true;
  if (s.sprayer_off) step["sprayer_off"] = true;
  if (s.planner != 0) step["planner"] = s.planner;
  return step;
}

}  // namespace

nlohmann::json routeToJson(const Route& route) {
  nlohmann::json j = routeHeadJson(route);
  nlohmann::json& steps = j["steps"];
  for (const RouteStep& s : route.steps) steps.push_back(stepJson(s));
  return j;
}

nlohmann::json routeHeadJson(const Route& route) {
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
                            {"manoeuvres", m.manoeuvres},
                            {"transit_over_sprayed", m.transit_over_sprayed}};
  nlohmann::json unreachable = nlohmann::json::array();
  for (Cell c : route.unreachable) unreachable.push_back(cellJson(c));
  nlohmann::json head = {{"schema", "hcpp-route"},
          {"schema_version", kRouteSchemaVersion},
          {"planner", route.planner},
          {"planners",
           route.planners.empty() ? std::vector<std::string>{route.planner} : route.planners},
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
          {"steps", nlohmann::json::array()}};
  if (!route.model_path.empty()) {
    head["model"] = {{"path", route.model_path}, {"fingerprint", route.model_fingerprint}};
  }
  return head;
}

namespace {

// One field of a route object, with a message that names it (`metrics.sorties has the wrong
// type ("x")`) instead of the JSON library's type error.
template <class T>
T field(const nlohmann::json& object, const char* key, const std::string& where) {
  const std::string name = where.empty() ? key : where + "." + key;
  if (!object.is_object() || !object.contains(key)) {
    throw InputError(name + " is missing");
  }
  const nlohmann::json& value = object.at(key);
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    return wholeNumber<T>(value, name.c_str());
  }
  try {
    return value.get<T>();
  } catch (const nlohmann::json::exception&) {
    std::string shown = value.dump();
    if (shown.size() > 40) shown = shown.substr(0, 40) + "...";
    throw InputError(name + " has the wrong type (" + shown + ")");
  }
}

RouteStep stepFromJson(const nlohmann::json& s, int index) {
  const std::string step_name = "steps[" + std::to_string(index) + "]";
  RouteStep step;
  const auto move = parseMove(field<std::string>(s, "move", step_name));
  if (!move) throw InputError("step " + std::to_string(index) + " has an unknown move");
  step.move = *move;
  step.cell = cellFromJson(s.at("cell"));
  step.event = parseStepEvent(field<std::string>(s, "event", step_name));
  step.level = field<int>(s, "level", step_name);
  step.energy = field<double>(s, "energy", step_name);
  step.battery = field<double>(s, "battery", step_name);
  step.payload = field<double>(s, "payload", step_name);
  step.segment = field<int>(s, "segment", step_name);
  step.to_station = s.value("to_station", false);
  step.sprayer_off = s.contains("sprayer_off") ? field<bool>(s, "sprayer_off", step_name) : false;
  step.planner = s.contains("planner") ? field<int>(s, "planner", step_name) : 0;
  return step;
}

// Steps the file reader took out of the tree as they were parsed, in order, and the first
// problem with one (reported where the steps are read, after the head's checks).
struct StreamedSteps {
  std::vector<RouteStep> steps;
  std::string error;
};

Route routeFromJson(const nlohmann::json& j, const std::string& source, StreamedSteps* streamed) {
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
  std::string where;  // the part being read, for messages the field helper cannot name
  try {
    Route route;
    route.planner = field<std::string>(j, "planner", "");
    route.planners = field<std::vector<std::string>>(j, "planners", "");
    route.seed = field<std::uint64_t>(j, "seed", "");
    route.map_path = field<std::string>(j.at("map"), "path", "map");
    route.map_checksum = field<std::string>(j.at("map"), "checksum", "map");
    if (j.contains("model")) {
      route.model_path = field<std::string>(j.at("model"), "path", "model");
      route.model_fingerprint = field<std::string>(j.at("model"), "fingerprint", "model");
    }
    where = "start";
    route.start = cellFromJson(j.at("start"));
    where = "";
    route.initial_battery = field<double>(j, "initial_battery", "");
    route.initial_payload = field<double>(j, "initial_payload", "");
    route.energy_units = field<std::string>(j, "energy_units", "");
    if (route.energy_units != "si" && route.energy_units != "cells") {
      throw InputError("energy_units '" + route.energy_units + "' is not si or cells");
    }
    route.status = parseStatus(field<std::string>(j, "status", ""), source);
    route.status_message = j.value("status_message", "");
    where = "unreachable";
    for (const auto& c : j.at("unreachable")) route.unreachable.push_back(cellFromJson(c));
    where = "";
    if (j.contains("timing")) {
      route.planning_seconds = j.at("timing").value("planning_seconds", 0.0);
    }
    route.settings = j.value("settings", nlohmann::json::object());
    where = "metrics";
    const auto& m = j.at("metrics");
    RouteMetrics& metrics = route.metrics;
    metrics.path_length = field<int>(m, "path_length", "metrics");
    metrics.task_cells = field<int>(m, "task_cells", "metrics");
    metrics.covered = field<int>(m, "covered", "metrics");
    metrics.repeats = field<int>(m, "repeats", "metrics");
    metrics.coverage_efficiency = field<double>(m, "coverage_efficiency", "metrics");
    metrics.redundancy_rate = field<double>(m, "redundancy_rate", "metrics");
    metrics.coverage_rate = field<double>(m, "coverage_rate", "metrics");
    metrics.energy_used = field<double>(m, "energy_used", "metrics");
    metrics.recharges = field<int>(m, "recharges", "metrics");
    metrics.priority_violations = field<int>(m, "priority_violations", "metrics");
    metrics.obstacle_entries = field<int>(m, "obstacle_entries", "metrics");
    metrics.complete = field<bool>(m, "complete", "metrics");
    metrics.distance_m = field<double>(m, "distance_m", "metrics");
    metrics.lower_bound_gap = field<int>(m, "lower_bound_gap", "metrics");
    metrics.flight_time_s = field<double>(m, "flight_time_s", "metrics");
    metrics.sprayed_l = field<double>(m, "sprayed_l", "metrics");
    metrics.sorties = field<int>(m, "sorties", "metrics");
    metrics.turns = field<int>(m, "turns", "metrics");
    metrics.turn_angle_deg = field<double>(m, "turn_angle_deg", "metrics");
    // Added after schema 2 was released: older files lack them and still read.
    metrics.passes = m.contains("passes") ? field<int>(m, "passes", "metrics") : -1;
    metrics.manoeuvres =
        m.contains("manoeuvres") ? field<int>(m, "manoeuvres", "metrics") : -1;
    metrics.transit_over_sprayed =
        m.contains("transit_over_sprayed") ? field<double>(m, "transit_over_sprayed", "metrics")
                                           : -1.0;
    where = "steps";
    if (streamed) {
      if (!streamed->error.empty()) throw InputError(streamed->error);
      route.steps = std::move(streamed->steps);
    }
    for (const auto& s : j.at("steps")) {
      where = "steps[" + std::to_string(route.steps.size()) + "]";
      route.steps.push_back(stepFromJson(s, static_cast<int>(route.steps.size())));
    }
    for (std::size_t i = 0; i < route.steps.size(); ++i) {
      const int planner = route.steps[i].planner;
      if (planner < 0 || planner >= static_cast<int>(route.planners.size())) {
        throw InputError("step " + std::to_string(i) + " names planner " + std::to_string(planner) +
                         ", which is not listed");
      }
    }
    return route;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source + ": malformed route file" + (where.empty() ? "" : " at " + where) +
                     ": " + e.what());
  } catch (const InputError& e) {
    throw InputError(source + ": " + e.what());
  }
}

}  // namespace

Route routeFromJson(const nlohmann::json& j, const std::string& source) {
  return routeFromJson(j, source, nullptr);
}

Route readRouteFile(const std::string& path) {
  std::ifstream text = openInputFile(path);
  // Parsed from the file as it is read, and each step becomes a RouteStep as soon as it is
  // parsed and leaves the tree: a field-scale route (millions of steps) as one JSON tree took
  // about 2 KB of memory per step.
  StreamedSteps streamed;
  std::string top_key;
  const auto take_steps = [&](int depth, nlohmann::json::parse_event_t event,
                              nlohmann::json& parsed) {
    if (event == nlohmann::json::parse_event_t::key && depth == 1) {
      top_key = parsed.get<std::string>();
    } else if (event == nlohmann::json::parse_event_t::object_end && depth == 2 &&
               top_key == "steps") {
      if (!streamed.error.empty()) return false;
      const int index = static_cast<int>(streamed.steps.size());
      try {
        streamed.steps.push_back(stepFromJson(parsed, index));
      } catch (const nlohmann::json::exception& e) {
        streamed.error =
            "malformed route file at steps[" + std::to_string(index) + "]: " + e.what();
      } catch (const InputError& e) {
        streamed.error = e.what();
      }
      return false;
    } else if ((event == nlohmann::json::parse_event_t::value ||
                event == nlohmann::json::parse_event_t::array_end) &&
               depth == 2 && top_key == "steps") {
      if (streamed.error.empty()) {
        streamed.error = "steps[" + std::to_string(streamed.steps.size()) + "] is not an object";
      }
      return false;
    }
    return true;
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text, take_steps);
  } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range for 1e999
    throw InputError(path + ": not valid JSON (" + e.what() + "); is this a route.json?");
  }
  return routeFromJson(j, path, &streamed);
}

void writeRouteFile(const std::string& path, const Route& route) {
  // Written a step at a time (see readRouteFile), with the text routeToJson(route).dump(1)
  // gives: the steps are spliced in where the head's empty "steps" array is.
  const std::string head = routeHeadJson(route).dump(1);
  const std::string empty_steps = "\n \"steps\": []";
  const std::size_t at = head.find(empty_steps);
  if (at == std::string::npos) throw std::logic_error("route head without its steps array");
  writeAtomically(path, [&](const std::string& temp) {
    std::ofstream out(temp, std::ios::binary);
    out << head.substr(0, at) << "\n \"steps\": [";
    if (route.steps.empty()) {
      out << "]";
    } else {
      std::string text;
      for (std::size_t i = 0; i < route.steps.size(); ++i) {
        text = stepJson(route.steps[i]).dump(1);
        out << (i == 0 ? "\n  " : ",\n  ");
        for (char c : text) {
          out << c;
          if (c == '\n') out << "  ";  // the step's lines, two levels in
        }
      }
      out << "\n ]";
    }
    out << head.substr(at + empty_steps.size()) << "\n";
    out.close();
    if (!out) throw InputError(path + ": could not write the file (disk full?)");
  });
}

}  // namespace hcpp::grid

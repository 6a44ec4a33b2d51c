#pragma once
// A planned flight over a task map, as every planner produces it and `route.json` stores it.
// Shared by planner/ (which makes routes), geo/ (which exports and renders them) and cli/.
// The schema is documented in docs/formats.md.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "grid/move.h"
#include "grid/task_map.h"

namespace hcpp::grid {

inline constexpr int kRouteSchemaVersion = 2;

// What happened on entering a cell.
enum class StepEvent : std::uint8_t {
  Cover,     // an uncovered cell of the current level k*: sprayed
  Transit,   // a non-task cell (or a station passed without stopping to recharge)
  Repeat,    // a task cell already covered: a repeated visit (Eq. 20's numerator)
  Early,     // an uncovered cell of a lower level than k*: flown over, not sprayed, penalised
  Recharge,  // a charging station: battery and payload restored
};

const char* stepEventName(StepEvent e);
StepEvent parseStepEvent(const std::string& name);  // throws InputError

struct RouteStep {
  Move move = Move::N;
  Cell cell;                // the cell entered by this move
  StepEvent event = StepEvent::Transit;
  int level = 0;            // priority level of `cell` (0 for non-task)
  double energy = 0.0;      // energy this move used
  double battery = 0.0;     // battery left after the move (and after a recharge, if any)
  double payload = 0.0;     // payload mass carried after the move
  int segment = 0;          // 0 outbound, n after the n-th recharge
  bool to_station = false;  // part of a leg flown to reach a charging station
  int planner = 0;          // index into Route::planners (a repaired route mixes two)
  // An uncovered cell of the current level flown over with the sprayer off (a planner's transit
  // with the physical UAV): not sprayed, so its own pass sprays it later. Set only where it
  // changed the event.
  bool sprayer_off = false;
};

// The paper's Table 5 metrics plus what a user needs to trust a route (docs/algorithms.md).
struct RouteMetrics {
  int path_length = 0;              // steps, every move counts one
  int task_cells = 0;               // task cells on the map
  int covered = 0;                  // task cells sprayed
  int repeats = 0;                  // entries into already-covered cells
  double coverage_efficiency = 0;   // Eq. 19: covered / path_length
  double redundancy_rate = 0;       // Eq. 20: repeats / covered
  double coverage_rate = 0;         // covered / task_cells
  double energy_used = 0;
  int recharges = 0;
  int priority_violations = 0;      // cells of level k covered while a level < k cell was left
  int obstacle_entries = 0;
  bool complete = false;            // every reachable task cell covered, no crash
  double distance_m = 0;            // flown distance (diagonals sqrt(2) cells) in metres
  int lower_bound_gap = 0;          // path_length - task_cells (>= 0 for a complete route)
  // What an operator plans with (energy.units "si"; in "cells" units litres are payload units).
  double flight_time_s = 0;         // airborne time at the spray/transit speeds, turns included
  double sprayed_l = 0;             // litres (payload units) put down; diagonals spray more
  int sorties = 0;                  // take-off to landing; each recharge ends one
  int turns = 0;                    // changes of heading within a sortie
  double turn_angle_deg = 0;        // their summed angles
  // Turns as an operator counts them: heading changes, with the two halves of a U-turn (two
  // changes to the same side one move apart, 180 degrees at most together) counted once, so a
  // boustrophedon of P passes has P - 1. -1: not in the file (an older route).
  int manoeuvres = 0;
  // Straight spraying lines: maximal runs of consecutive covering moves that keep one heading
  // after their first cell (entered from anywhere). -1: not in the file (an older route).
  int passes = 0;
  // Share of the moves that spray nothing (transits, station trips) flown over sprayed crop:
  // repeats / (path_length - covered). -1: not in the file.
  double transit_over_sprayed = 0;
};

enum class RouteStatus : std::uint8_t {
  Complete,    // every task cell covered
  Incomplete,  // stopped early: unreachable cells, a stalled policy, or a step limit
  Crashed,     // battery depleted or obstacle/boundary entered: not flyable
};

const char* routeStatusName(RouteStatus s);

struct Route {
  std::string planner;                 // the planner that produced it, e.g. "astar"
  std::vector<std::string> planners;   // planners that contributed steps; [0] == planner
  std::uint64_t seed = 0;
  nlohmann::json settings = nlohmann::json::object();  // the settings tree used
  std::string map_path;                // the task map, as given to the planner
  std::string map_checksum;            // taskMapChecksum() of that map
  // A learned planner's model file and its fileFingerprint(), so a route says which model
  // planned it; empty for the classical planners (and not written then).
  std::string model_path;
  std::string model_fingerprint;
  Cell start;
  double initial_battery = 0;
  double initial_payload = 0;
  std::string energy_units = "si";     // "si": battery in Wh, payload in litres; "cells": paper's
  std::vector<RouteStep> steps;
  RouteMetrics metrics;
  RouteStatus status = RouteStatus::Incomplete;
  std::string status_message;          // why it is incomplete, in one line
  std::vector<Cell> unreachable;       // task cells no flyable path reaches
  double planning_seconds = 0;          // in route.json's "timing" block, which diffs skip
};

// Content checksum of a task map (cells, levels, stations, start, georeference), independent of
// the file format it was read from: 16 hex digits of FNV-1a 64.
std::string taskMapChecksum(const TaskMap& map);

nlohmann::json routeToJson(const Route& route);
// routeToJson without the steps (an empty "steps" array): everything but the route itself.
nlohmann::json routeHeadJson(const Route& route);
// Throws InputError prefixed with `source` when the JSON is not a route of a known schema.
Route routeFromJson(const nlohmann::json& json, const std::string& source);

Route readRouteFile(const std::string& path);
void writeRouteFile(const std::string& path, const Route& route);

}  // namespace hcpp::grid

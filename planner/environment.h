#pragma once
// The H-CPP environment (paper sections 2.2-2.4, 2.5.3): one UAV on a task map, eight moves, the
// strict priority rule, the payload- and wind-dependent energy model, charging stations, the
// composite reward and the termination rule. Every planner, classical or learned, flies in it.
// No torch here: observations are built by planner/observation.h from the public state.
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "grid/route.h"
#include "grid/task_map.h"
#include "planner/energy_model.h"
#include "planner/grid_paths.h"
#include "planner/settings.h"

namespace hcpp::planner {

enum class Termination : std::uint8_t {
  None,        // still running
  Complete,    // every reachable task cell covered
  StepLimit,   // steps > T_max
  NoProgress,  // steps without covering a cell > N_max
  Collision,   // obstacle or out-of-map entry
  Depleted,    // battery below zero
  Stranded,    // a full battery at a station cannot reach any more work and return
};
const char* terminationName(Termination t);

struct StepResult {
  double reward = 0.0;
  bool done = false;
  Termination termination = Termination::None;
  int moves = 0;  // cells flown this step: 1, more when auto recharge flew to a station, 0 on a
                  // collision
};

class Environment {
 public:
  // Throws InputError when the map or settings are unusable (no start...) and PlanningError when
  // the UAV cannot do the task at all (a tank smaller than one cell's dose).
  Environment(const grid::TaskMap& map, const PlannerSettings& settings, std::uint64_t seed);

  // Back to the start with full battery and payload; the noise RNG restarts from `seed`.
  void reset(std::uint64_t seed);

  // Flies move m. In auto recharge mode, if m would leave too little energy to reach a station
  // (or m would spray with an empty tank), the UAV first flies to the nearest station instead and
  // m is not executed; the result then reports the trip's moves and reward.
  // `sprayer_off`: with physical units, an uncovered cell of the current level entered by m is
  // flown over and not sprayed (a transit; the paper's units always spray it).
  StepResult step(grid::Move m, bool sprayer_off = false);

  // Flies straight to the nearest station and recharges (used by planners and the agent mode).
  // With physical units a completed route also ends with this flight home (a UAV lands).
  StepResult returnToStation();

  // --- state ---
  const grid::TaskMap& map() const { return map_; }
  const PlannerSettings& settings() const { return settings_; }
  const EnergyModel& energyModel() const { return model_; }
  grid::Cell position() const { return position_; }
  double battery() const { return battery_; }
  double payload() const { return payload_; }
  // Whether the last move sprayed the cell it entered (EnergyModel::sprayLitres).
  bool lastMoveSprayed() const { return last_move_sprayed_; }
  bool isCovered(grid::Cell c) const { return covered_[map_.index(c)] != 0; }
  bool isReachable(grid::Cell c) const { return reachable_[map_.index(c)] != 0; }
  // k*: the highest-priority level with uncovered reachable cells; 0 when all are covered.
  int currentLevel() const { return current_level_; }
  // The last move flown (grid::moveIndex); -1 after a take-off.
  int heading() const { return heading_; }
  int remaining(int level) const { return remaining_[level]; }
  int reachableTaskCells(int level) const { return level_total_[level]; }
  int steps() const { return steps_; }
  int stepsSinceCover() const { return steps_since_cover_; }
  // T_max; with physical units and env.t_max = 0 it grows with every recharge.
  int tMax() const { return t_max_ + sortie_steps_ * productive_recharges_; }
  int nMax() const { return n_max_; }
  bool done() const { return termination_ != Termination::None; }
  Termination termination() const { return termination_; }
  int recharges() const { return recharges_; }
  // d_t of Eq. 6 from the current cell to level k* (0 when all covered).
  double nearestTaskDistance() const { return nearest_distance_; }
  // The uncovered current-level cell nearestTaskDistance() measures to; -1 when none is left.
  int nearestTargetIndex() const { return nearest_target_; }
  // Moves that stay on the map and off obstacles.
  bool isValidMove(grid::Move m) const { return map_.canMove(position_, m); }
  const std::vector<grid::Cell>& unreachableTaskCells() const { return unreachable_; }
  // Of those, the ones a path reaches but a full battery cannot fly to and back from.
  int beyondRangeTaskCells() const { return beyond_range_; }
  // Length of the return path to the nearest station (kUnreachable without stations).
  double stationDistance(grid::Cell c) const { return return_length_[map_.index(c)]; }

  // The deterministic part of Eq. 7 for a spraying move flown with `payload` on board and no
  // turn before it (the planners' estimate; the environment adds turns and transit speeds).
  double moveEnergy(grid::Move m, double payload) const;
  // The energy (without noise) of the return path from `c` to a station carrying `payload`: the
  // path that costs least with a full tank, which returnToStation flies, with its turns. An upper
  // bound for any lighter payload. `heading` is the move that reached `c` (-1: none), for the
  // turn onto the path.
  double returnEnergyBound(grid::Cell c, double payload, int heading = -1) const;
  // The moves returnToStation would fly from `c` (empty at a station or without one) and the
  // station it ends on.
  std::vector<grid::Move> returnPath(grid::Cell c, grid::Cell* station = nullptr) const;

  // The cheapest energy, with a full tank at transit speed and no turns, from the nearest of
  // `from` out to each cell; kUnreachable where there is no path or it costs more than `limit`.
  std::vector<double> outboundEnergy(const std::vector<grid::Cell>& from,
                                     double limit = kUnreachable) const;
  // The range rule of isReachable: a fresh sortie that spends `outbound` on its way out to task
  // cell `c` can spray it and fly home with the reserve left.
  bool withinRange(double outbound, grid::Cell c) const;
  // Two reversals with a full tank: what the range rule and station hops allow for the turns of
  // a way out whose path they do not trace.
  double untrackedTurnsEnergy() const;

  // Every cell entered so far, as route steps (recording can be switched off for training).
  const std::vector<grid::RouteStep>& trajectory() const { return trajectory_; }
  // Every move step() was asked for while recording, flown or not (a move that needs a station
  // first is answered with the trip there). Replayed from the same start, they give this flight.
  const std::vector<grid::Move>& decisions() const { return decisions_; }
  void setRecording(bool record) { record_ = record; }
  // The flight so far as a route with metrics; `planner` names who flew it.
  grid::Route toRoute(const std::string& planner) const;

 private:
  // Enters the neighbour cell through move m (which must be valid) and applies every rule; a
  // final landing on a station does not recharge.
  double enter(grid::Move m, bool to_station, bool final_landing = false, bool sprayer_off = false);
  void updateCurrentLevel();
  double nearestDistance(grid::Cell from, int level);
  double nearestEuclidean(grid::Cell from, int level);
  double nearestGeodesic(grid::Cell from, int level);
  bool isTarget(int index, int level) const {
    return codes_[index] == level && !covered_[index] && reachable_[index];
  }
  bool needsStationFirst(grid::Move m, bool sprayer_off) const;
  void checkEndOfEpisode(StepResult& result);
  void flyHome(StepResult& result);
  // The way back (returnPath) from here to its station, move by move: returnToStation's trips
  // and flyHome's final landing. False when a cell on it has no way back.
  bool flyWayBack(StepResult& result, bool final_landing);
  std::string unreachableReason() const;

  const grid::TaskMap& map_;
  PlannerSettings settings_;
  EnergyModel model_;
  const std::vector<std::uint8_t>& codes_;
  std::vector<std::uint8_t> connected_;  // connected to the start around obstacles
  std::vector<std::uint8_t> reachable_;      // and within battery range: the task
  std::vector<grid::Cell> unreachable_;
  // Per cell: the first move of the cheapest (full-tank) way back to a station, its length in
  // cells and its energy as return_base_ + return_per_payload_ * payload (turns included).
  std::vector<int> return_move_;
  std::vector<double> return_length_;
  std::vector<double> return_base_;
  std::vector<double> return_per_payload_;
  int beyond_range_ = 0;
  // Of those, cells a station's range covers but no flight from the start reaches that station.
  int beyond_hops_ = 0;
  grid::Cell unreached_station_{-1, -1};
  grid::Cell range_example_{-1, -1};  // a cell beyond range of every station
  bool range_example_nearest_ = false;  // it is the nearest such (else none is one way in range)
  void computeReturnPaths();
  // Cells a full battery cannot reach from a station and come back from: left out like
  // walled-off cells, since no route could cover them safely.
  void excludeCellsBeyondRange();
  std::vector<int> level_total_;  // reachable task cells per level, index 1..K
  int t_max_ = 0;
  int sortie_steps_ = 0;  // added to T_max per recharge
  int n_max_ = 0;
  bool auto_recharge_ = true;
  bool geodesic_ = false;

  // Episode state.
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
  grid::Cell position_;
  double battery_ = 0.0;
  double payload_ = 0.0;
  int heading_ = -1;  // the last move flown; -1 after a take-off
  std::vector<std::uint8_t> covered_;
  std::vector<int> remaining_;
  int current_level_ = 0;
  int steps_ = 0;
  int steps_since_cover_ = 0;
  int segment_ = 0;
  int recharges_ = 0;
  int productive_recharges_ = 0;  // landings after a sortie that sprayed at least one cell
  bool sortie_covered_ = false;
  bool last_move_sprayed_ = false;  // the move before sprayed: the next sprays its first half
  int obstacle_entries_ = 0;
  double energy_used_ = 0.0;
  double nearest_distance_ = 0.0;
  // The last nearest target (-1: none); also the upper bound the next Euclidean search starts from.
  int nearest_target_ = -1;
  Termination termination_ = Termination::None;
  bool record_ = true;
  std::vector<grid::RouteStep> trajectory_;
  std::vector<grid::Move> decisions_;
  // Scratch for the geodesic nearest-distance search.
  std::vector<double> scratch_dist_;
  std::vector<unsigned> scratch_stamp_;
  unsigned scratch_generation_ = 0;
};

}  // namespace hcpp::planner

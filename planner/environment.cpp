#include "planner/environment.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

#include "grid/errors.h"
#include "planner/metrics.h"

namespace hcpp::planner {

using grid::Cell;
using grid::Move;
using grid::StepEvent;

namespace {

constexpr double kEps = 1e-9;
// With physical units the way back to a station is flown with the valve closed at the transit
// speed (enter() does not spray on it), so the return bound costs its moves as transit.
constexpr bool kReturnSprays = false;

}  // namespace

const char* terminationName(Termination t) {
  static const char* kNames[] = {"none",      "complete", "step_limit", "no_progress",
                                 "collision", "depleted", "stranded"};
  return kNames[static_cast<int>(t)];
}

Environment::Environment(const grid::TaskMap& map, const PlannerSettings& settings,
                         std::uint64_t seed)
    : map_(map),
      settings_(settings),
      model_(settings.energy, settings.uav, map.geo().cell_size),
      codes_(map.codes()) {
  map.validate("task map");
  auto_recharge_ = settings_.env.recharge == "auto";
  geodesic_ = settings_.env.distance == "geodesic";

  connected_ = reachableFrom(map, map.start());
  reachable_ = connected_;
  computeReturnPaths();
  if (auto_recharge_ && !map.stations().empty()) excludeCellsBeyondRange();
  level_total_.assign(map.levels() + 1, 0);
  for (int i = 0; i < map.cellCount(); ++i) {
    const int level = codes_[i] <= grid::kMaxLevels ? codes_[i] : 0;
    if (level == 0) continue;
    if (reachable_[i]) {
      ++level_total_[level];
    } else {
      unreachable_.push_back(map.cellOf(i));
    }
  }
  t_max_ = settings_.env.t_max > 0 ? settings_.env.t_max : 4 * map.cellCount() + 100;
  // A physical UAV may need a sortie per few cells (a 150 m cell takes most of a 40 L tank): by
  // default each landing adds the steps of a flight across the map and back to the limit.
  if (settings_.env.t_max == 0 && model_.physical()) sortie_steps_ = 2 * (map.rows() + map.cols());
  n_max_ = settings_.env.n_max > 0 ? settings_.env.n_max : 2 * (map.rows() + map.cols()) + 20;
  reset(seed);
}

void Environment::reset(std::uint64_t seed) {
  rng_.seed(seed);
  noise_.reset();
  position_ = map_.start();
  battery_ = model_.batteryCapacity();
  payload_ = model_.tankCapacity();
  heading_ = -1;
  covered_.assign(map_.cellCount(), 0);
  remaining_ = level_total_;
  steps_ = 0;
  steps_since_cover_ = 0;
  segment_ = 0;
  recharges_ = 0;
  productive_recharges_ = 0;
  sortie_covered_ = false;
  last_move_sprayed_ = false;
  obstacle_entries_ = 0;
  energy_used_ = 0.0;
  nearest_target_ = -1;
  termination_ = Termination::None;
  trajectory_.clear();
  decisions_.clear();
  updateCurrentLevel();
  nearest_distance_ = nearestDistance(position_, current_level_);
  if (current_level_ == 0) termination_ = Termination::Complete;
}

double Environment::moveEnergy(Move m, double payload) const {
  return model_.moveEnergy(m, payload, true, 0.0);
}

double Environment::returnEnergyBound(Cell c, double payload, int heading) const {
  const int i = map_.index(c);
  if (return_length_[i] == kUnreachable) return kUnreachable;
  double energy = return_base_[i] + return_per_payload_[i] * payload;
  if (heading >= 0 && return_move_[i] >= 0) {
    const Move first = static_cast<Move>(return_move_[i]);
    energy += model_.moveEnergy(first, payload, kReturnSprays, turnDegrees(heading, first)) -
              model_.moveEnergy(first, payload, kReturnSprays, 0.0);
  }
  return energy;
}

std::vector<Move> Environment::returnPath(Cell c, Cell* station) const {
  std::vector<Move> moves;
  while (map_.inBounds(c) && return_move_[map_.index(c)] >= 0) {
    const Move m = static_cast<Move>(return_move_[map_.index(c)]);
    moves.push_back(m);
    c = grid::step(c, m);
  }
  if (station) *station = c;
  return moves;
}

void Environment::computeReturnPaths() {
  // Dijkstra outwards from the stations over reversed moves, costing each move at transit speed
  // with a full tank plus the turn onto the rest of the path; a hand-written search because the
  // cost depends on the move's direction (wind) and on the path already chosen (turns). With
  // turns the tree is not always the cheapest path, but each cell's cost is exactly that of the
  // path returnToStation flies from it.
  const int n = map_.cellCount();
  std::vector<double> energy(n, kUnreachable);
  return_move_.assign(n, -1);
  return_length_.assign(n, kUnreachable);
  return_base_.assign(n, 0.0);
  return_per_payload_.assign(n, 0.0);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  for (Cell s : map_.stations()) {
    energy[map_.index(s)] = 0.0;
    return_length_[map_.index(s)] = 0.0;
    queue.push({0.0, map_.index(s)});
  }
  const double full = model_.tankCapacity();
  while (!queue.empty()) {
    const auto [cost, i] = queue.top();
    queue.pop();
    if (cost > energy[i]) continue;
    const Cell here = map_.cellOf(i);
    for (Move m : grid::kAllMoves) {
      // A UAV at `from` would fly m to reach `here`, then turn onto here's own way back.
      const Cell from{here.row - grid::rowDelta(m), here.col - grid::colDelta(m)};
      if (!map_.isFlyable(from)) continue;
      const int fi = map_.index(from);
      // The turn at `here` is paid on the next move, here's own first move back.
      double empty = model_.moveEnergy(m, 0.0, kReturnSprays, 0.0);
      double slope = model_.moveEnergy(m, 1.0, kReturnSprays, 0.0) - empty;
      if (return_move_[i] >= 0) {
        const Move next = static_cast<Move>(return_move_[i]);
        const double turn = turnDegrees(grid::moveIndex(m), next);
        const double straight0 = model_.moveEnergy(next, 0.0, kReturnSprays, 0.0);
        const double turned0 = model_.moveEnergy(next, 0.0, kReturnSprays, turn);
        empty += turned0 - straight0;
        slope += (model_.moveEnergy(next, 1.0, kReturnSprays, turn) - turned0) -
                 (model_.moveEnergy(next, 1.0, kReturnSprays, 0.0) - straight0);
      }
      const double c = cost + empty + slope * full;
      if (c < energy[fi] - kEps) {
        energy[fi] = c;
        return_move_[fi] = grid::moveIndex(m);
        return_length_[fi] = return_length_[i] + grid::moveLength(m);
        return_base_[fi] = return_base_[i] + empty;
        return_per_payload_[fi] = return_per_payload_[i] + slope;
        queue.push({c, fi});
      }
    }
  }
}

std::vector<double> Environment::outboundEnergy(const std::vector<Cell>& from, double limit) const {
  // Forward Dijkstra at transit speed with a full tank; a hand-written search because a move's
  // cost depends on its direction (wind).
  const int n = map_.cellCount();
  std::vector<double> outbound(n, kUnreachable);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  for (Cell s : from) {
    outbound[map_.index(s)] = 0.0;
    queue.push({0.0, map_.index(s)});
  }
  const double full = model_.tankCapacity();
  while (!queue.empty()) {
    const auto [cost, i] = queue.top();
    queue.pop();
    if (cost > outbound[i]) continue;
    for (Move m : grid::kAllMoves) {
      const Cell to = grid::step(map_.cellOf(i), m);
      if (!map_.isFlyable(to)) continue;
      const double c = cost + model_.moveEnergy(m, full, kReturnSprays, 0.0);
      if (c <= limit && c < outbound[map_.index(to)] - kEps) {
        outbound[map_.index(to)] = c;
        queue.push({c, map_.index(to)});
      }
    }
  }
  return outbound;
}

double Environment::untrackedTurnsEnergy() const {
  const double full = model_.tankCapacity();
  return 2 * (model_.moveEnergy(grid::Move::N, full, kReturnSprays, 180.0) -
              model_.moveEnergy(grid::Move::N, full, kReturnSprays, 0.0));
}

bool Environment::withinRange(double outbound, Cell c) const {
  // Turning round on the cell (180 degrees) is the worst turn onto the way back; the way out's
  // turns are not tracked, untrackedTurnsEnergy stands for them.
  const double full = model_.tankCapacity();
  const int i = map_.index(c);
  const int reversed = return_move_[i] >= 0 ? (return_move_[i] + 4) % 8 : -1;
  return outbound + untrackedTurnsEnergy() + returnEnergyBound(c, full, reversed) <=
         model_.usableBattery();
}

void Environment::excludeCellsBeyondRange() {
  // Only the stations the UAV can get to count: from the start, station to station, each leg on
  // one battery (any station recharges it). A field in range of a station no flight reaches is
  // as far as one in range of none, and a planner would only fly out and back trying.
  const double usable = model_.usableBattery();
  const double leg_margin = untrackedTurnsEnergy();
  const std::vector<Cell>& stations = map_.stations();
  std::vector<std::uint8_t> reached(stations.size(), 0);
  std::vector<Cell> frontier{map_.start()};
  if (stations.size() == 1 && stations[0] == map_.start()) {  // the usual field: nothing to find
    reached[0] = 1;
    frontier.clear();
  }
  while (!frontier.empty()) {
    const std::vector<double> energy = outboundEnergy(frontier, usable);
    frontier.clear();
    for (std::size_t k = 0; k < stations.size(); ++k) {
      if (!reached[k] && energy[map_.index(stations[k])] + leg_margin <= usable) {
        reached[k] = 1;
        frontier.push_back(stations[k]);
      }
    }
  }
  std::vector<Cell> usable_stations;
  for (std::size_t k = 0; k < stations.size(); ++k) {
    if (reached[k]) usable_stations.push_back(stations[k]);
  }
  const std::vector<double> outbound = outboundEnergy(usable_stations, usable);
  std::vector<double> from_any;  // only needed to tell the user why
  if (usable_stations.size() < stations.size()) {
    from_any = outboundEnergy(stations, usable);
    for (std::size_t k = 0; k < stations.size(); ++k) {
      if (!reached[k] && unreached_station_.row < 0) unreached_station_ = stations[k];
    }
  }
  // The example named is the nearest cell out of range: how far short the battery falls.
  double example_energy = std::numeric_limits<double>::infinity();
  for (int i = 0; i < map_.cellCount(); ++i) {
    if (!reachable_[i] || codes_[i] == 0 || codes_[i] > grid::kMaxLevels) continue;
    if (!withinRange(outbound[i], map_.cellOf(i))) {
      reachable_[i] = 0;
      ++beyond_range_;
      if (!from_any.empty() && withinRange(from_any[i], map_.cellOf(i))) {
        ++beyond_hops_;
      } else if (range_example_.row < 0 || outbound[i] < example_energy) {
        range_example_ = map_.cellOf(i);
        example_energy = outbound[i];
        // (outboundEnergy gives up beyond a one-way battery: such cells all tie at infinity.)
        range_example_nearest_ = std::isfinite(example_energy);
      }
    }
  }
}

bool Environment::needsStationFirst(Move m, bool sprayer_off) const {
  if (!auto_recharge_ || map_.stations().empty()) return false;
  const Cell next = grid::step(position_, m);
  if (map_.isStation(next)) return false;
  const int index = map_.index(next);
  // Out of spray: go and refill before the next cell that would be sprayed.
  const bool target =
      current_level_ > 0 && isTarget(index, current_level_) && !(sprayer_off && model_.physical());
  // (A full tank can spray any cell a take-off reaches: EnergyModel refuses a smaller one.)
  if (target && payload_ + kEps < model_.litresToSpray(m, last_move_sprayed_)) return true;
  const double after_move =
      battery_ - model_.moveEnergy(m, payload_, target, turnDegrees(heading_, m));
  return after_move - returnEnergyBound(next, payload_, grid::moveIndex(m)) <
         model_.reserve() * model_.batteryCapacity();
}

StepResult Environment::step(Move m, bool sprayer_off) {
  StepResult result;
  if (done()) {
    result.done = true;
    result.termination = termination_;
    return result;
  }
  if (record_) decisions_.push_back(m);
  const Cell next = grid::step(position_, m);
  if (!map_.isFlyable(next)) {
    // Eq. 18: entering an obstacle or leaving the map ends the episode; the UAV stays put.
    ++obstacle_entries_;
    ++steps_;
    termination_ = Termination::Collision;
    result.reward = settings_.reward.collision;
    result.done = true;
    result.termination = termination_;
    return result;
  }
  if (needsStationFirst(m, sprayer_off)) {
    if (map_.isStation(position_) && battery_ >= model_.batteryCapacity() - kEps &&
        payload_ >= model_.tankCapacity() - kEps) {
      // Fresh battery and full tank at a station, and still the move cannot be flown safely:
      // nothing more can be.
      termination_ = Termination::Stranded;
      result.done = true;
      result.termination = termination_;
      return result;
    }
    return returnToStation();
  }
  result.reward = enter(m, false, false, sprayer_off);
  result.moves = 1;
  checkEndOfEpisode(result);
  return result;
}

StepResult Environment::returnToStation() {
  StepResult result;
  if (done() || map_.stations().empty()) {
    result.done = done();
    result.termination = termination_;
    return result;
  }
  if (map_.isStation(position_)) {
    // Already here: entering a station recharged (step() tells a move that cannot be flown even
    // fresh from here), so a planned trip that auto recharge has already flown is no move.
    return result;
  }
  if (!flyWayBack(result, /*final_landing=*/false)) termination_ = Termination::Stranded;
  checkEndOfEpisode(result);
  return result;
}

double Environment::enter(Move m, bool to_station, bool final_landing, bool sprayer_off) {
  const RewardSettings& r = settings_.reward;
  const int level_before = current_level_;
  const double distance_before = nearest_distance_;
  const Cell next = grid::step(position_, m);
  const int index = map_.index(next);
  const int level = codes_[index] <= grid::kMaxLevels ? codes_[index] : 0;

  // The event first: the move's speed, and so its energy, depends on whether it sprays.
  StepEvent event = StepEvent::Transit;
  double reward = 0.0;
  bool held_off = false;  // the sprayer kept off over a cell it would have sprayed
  if (level > 0 && reachable_[index]) {
    if (covered_[index]) {
      event = StepEvent::Repeat;
      reward += r.repeat;
    } else if (level == current_level_ &&
               payload_ + kEps >= model_.litresToSpray(m, last_move_sprayed_) &&
               !(to_station && model_.physical())) {
      if (sprayer_off && model_.physical()) {
        held_off = true;
        reward += r.non_task;
      } else {
        event = StepEvent::Cover;
        reward += r.cover;
      }
    } else if (level > current_level_) {
      event = StepEvent::Early;
      reward += r.early;
    } else {
      // A cell of the current level flown over with an empty tank.
      reward += r.non_task;
    }
  } else {
    reward += r.non_task;
  }
  double energy = model_.moveEnergy(m, payload_, event == StepEvent::Cover,
                                    turnDegrees(heading_, m));
  if (settings_.energy.noise_sigma > 0.0) {
    energy = std::max(0.0, energy + settings_.energy.noise_sigma * noise_(rng_));
  }
  battery_ -= energy;
  energy_used_ += energy;
  position_ = next;
  heading_ = grid::moveIndex(m);
  ++steps_;
  if (!to_station) ++steps_since_cover_;
  if (event == StepEvent::Cover) {
    sortie_covered_ = true;
    covered_[index] = 1;
    --remaining_[level];
    steps_since_cover_ = 0;
  }
  payload_ = std::max(
      0.0, payload_ - model_.sprayLitres(m, last_move_sprayed_, event == StepEvent::Cover));
  last_move_sprayed_ = event == StepEvent::Cover;
  if (!final_landing && battery_ >= 0.0 && map_.isStation(position_) &&
      (battery_ < model_.batteryCapacity() - kEps || payload_ < model_.tankCapacity() - kEps)) {
    event = StepEvent::Recharge;
    battery_ = model_.batteryCapacity();
    payload_ = model_.tankCapacity();
    heading_ = -1;  // landed: the next sortie takes off straight
    last_move_sprayed_ = false;
    ++segment_;
    ++recharges_;
    // A sortie that sprayed something is progress; one that did not (flown out and forced back)
    // must not keep an episode alive for ever, so it neither resets N_max nor extends T_max.
    if (sortie_covered_ || !model_.physical()) {  // the paper's rule: every recharge resets
      steps_since_cover_ = 0;
      ++productive_recharges_;
    }
    sortie_covered_ = false;
  }
  reward += r.energy * energy;

  if (event == StepEvent::Cover) updateCurrentLevel();
  // Distance guidance compares distances to the same level; a finished level has no term.
  if (level_before > 0 && level_before == current_level_) {
    nearest_distance_ = nearestDistance(position_, current_level_);
    reward += r.distance * (distance_before - nearest_distance_);
  } else {
    nearest_distance_ = nearestDistance(position_, current_level_);
  }

  if (record_) {
    grid::RouteStep s;
    s.move = m;
    s.cell = position_;
    s.event = event;
    s.level = level;
    s.energy = energy;
    s.battery = battery_;
    s.payload = payload_;
    s.segment = segment_;
    s.to_station = to_station;
    s.sprayer_off = held_off;
    trajectory_.push_back(s);
  }
  return reward;
}

void Environment::checkEndOfEpisode(StepResult& result) {
  if (termination_ == Termination::None) {
    if (battery_ < 0.0) {
      termination_ = Termination::Depleted;
      result.reward += settings_.reward.depletion;
    } else if (current_level_ == 0) {
      if (model_.physical() && auto_recharge_) flyHome(result);
      termination_ = battery_ < 0.0 ? Termination::Depleted : Termination::Complete;
      result.reward += settings_.reward.completion;
    } else if (steps_ > tMax()) {
      termination_ = Termination::StepLimit;
    } else if (steps_since_cover_ > n_max_) {
      termination_ = Termination::NoProgress;
    }
  }
  result.done = done();
  result.termination = termination_;
}

void Environment::flyHome(StepResult& result) {
  // A real sortie ends on the ground: the last one lands at the nearest station, as
  // returnToStation flies it (reserve permitting, which needsStationFirst kept). The landing is
  // no recharge: nothing follows it.
  flyWayBack(result, /*final_landing=*/true);
}

bool Environment::flyWayBack(StepResult& result, bool final_landing) {
  // A trip ends at the station, or when the battery is spent (or, before the final landing,
  // when the episode ended).
  while (!map_.isStation(position_) && battery_ >= 0.0 && (final_landing || !done())) {
    const int move = return_move_[map_.index(position_)];
    if (move < 0) return false;
    result.reward += enter(static_cast<Move>(move), true, final_landing);
    ++result.moves;
  }
  return true;
}

void Environment::updateCurrentLevel() {
  current_level_ = 0;
  for (int k = 1; k <= map_.levels(); ++k) {
    if (remaining_[k] > 0) {
      current_level_ = k;
      break;
    }
  }
  nearest_target_ = -1;
}

double Environment::nearestDistance(Cell from, int level) {
  if (level == 0) {
    nearest_target_ = -1;
    return 0.0;
  }
  return geodesic_ ? nearestGeodesic(from, level) : nearestEuclidean(from, level);
}

double Environment::nearestEuclidean(Cell from, int level) {
  // Search square rings outwards: every cell on ring r is at least r away, so the search stops
  // once r exceeds the best distance found. The last nearest cell, if still a target, gives an
  // upper bound that usually ends the search after a ring or two.
  double best2 = std::numeric_limits<double>::infinity();
  int best_index = -1;
  if (nearest_target_ >= 0 && isTarget(nearest_target_, level)) {
    const Cell h = map_.cellOf(nearest_target_);
    const double dr = h.row - from.row;
    const double dc = h.col - from.col;
    best2 = dr * dr + dc * dc;
    best_index = nearest_target_;
  }
  const int max_radius = std::max(map_.rows(), map_.cols());
  for (int r = 0; r <= max_radius; ++r) {
    if (double(r) * r > best2) break;
    const int r0 = from.row - r, r1 = from.row + r, c0 = from.col - r, c1 = from.col + r;
    auto visit = [&](int row, int col) {
      if (row < 0 || row >= map_.rows() || col < 0 || col >= map_.cols()) return;
      const int i = row * map_.cols() + col;
      if (!isTarget(i, level)) return;
      const double dr = row - from.row;
      const double dc = col - from.col;
      const double d2 = dr * dr + dc * dc;
      if (d2 < best2 || (d2 == best2 && i < best_index)) {
        best2 = d2;
        best_index = i;
      }
    };
    if (r == 0) {
      visit(from.row, from.col);
      continue;
    }
    for (int col = c0; col <= c1; ++col) {
      visit(r0, col);
      visit(r1, col);
    }
    for (int row = r0 + 1; row < r1; ++row) {
      visit(row, c0);
      visit(row, c1);
    }
  }
  nearest_target_ = best_index;
  return best_index >= 0 ? std::sqrt(best2) : 0.0;
}

double Environment::nearestGeodesic(Cell from, int level) {
  // Dijkstra from the UAV that stops at the first target popped: the work is proportional to
  // the area closer than the nearest target, not to the map size.
  if (scratch_dist_.empty()) {
    scratch_dist_.assign(map_.cellCount(), 0.0);
    scratch_stamp_.assign(map_.cellCount(), 0);
  }
  if (++scratch_generation_ == 0) {
    std::fill(scratch_stamp_.begin(), scratch_stamp_.end(), 0);
    scratch_generation_ = 1;
  }
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  const int start = map_.index(from);
  scratch_dist_[start] = 0.0;
  scratch_stamp_[start] = scratch_generation_;
  queue.push({0.0, start});
  while (!queue.empty()) {
    const auto [d, i] = queue.top();
    queue.pop();
    if (d > scratch_dist_[i]) continue;
    if (isTarget(i, level)) {
      nearest_target_ = i;
      return d;
    }
    const Cell c = map_.cellOf(i);
    for (Move m : grid::kAllMoves) {
      const Cell n = grid::step(c, m);
      if (!map_.isFlyable(n)) continue;
      const int ni = map_.index(n);
      const double nd = d + grid::moveLength(m);
      if (scratch_stamp_[ni] != scratch_generation_ || nd < scratch_dist_[ni]) {
        scratch_stamp_[ni] = scratch_generation_;
        scratch_dist_[ni] = nd;
        queue.push({nd, ni});
      }
    }
  }
  nearest_target_ = -1;
  return 0.0;
}

std::string Environment::unreachableReason() const {
  const auto cellText = [](Cell c) {
    return "row " + std::to_string(c.row) + ", col " + std::to_string(c.col);
  };
  const auto count = [](std::size_t n) {
    return std::to_string(n) + (n == 1 ? " task cell" : " task cells");
  };
  const int walled = static_cast<int>(unreachable_.size()) - beyond_range_;
  std::string text = count(unreachable_.size()) + " cannot be covered:";
  if (walled > 0) {
    const auto it = std::find_if(unreachable_.begin(), unreachable_.end(), [&](Cell c) {
      return connected_[map_.index(c)] == 0;
    });
    text += " " + std::to_string(walled) + " walled off by obstacles or the map edge (e.g. " +
            cellText(*it) + ")";
    // Most of the field cut off from the start: the start is what is wrong, not the field.
    if (2 * walled > map_.taskCellCount()) {
      text += ", more than half of the field: the start (" + cellText(map_.start()) +
              ") is cut off from it; put the start or a station inside the field (hcpp taskmap "
              "--start LON,LAT or --stations)";
    }
  }
  // A lighter load flies further; uav.auto_load finds one unless the load is already chosen
  // (a uav.load_l of the whole tank is a full tank, and auto_load needs it unset).
  const UavSettings& uav = settings_.uav;
  const bool load_chosen = uav.auto_load || (uav.load_l > 0 && uav.load_l < uav.tank_l);
  const std::string raise =
      !model_.physical() ? "raise energy.battery_capacity"
      : load_chosen      ? "raise uav.battery_wh, lower uav.reserve"
                    : std::string("raise uav.battery_wh, lower uav.reserve, load less (--set ") +
                          (uav.load_l > 0 ? "uav.load_l=0 " : "") + "uav.auto_load=true)";
  std::string separator = walled > 0 ? ";" : "";
  if (beyond_range_ > beyond_hops_) {
    text += separator + " " + std::to_string(beyond_range_ - beyond_hops_) +
            " beyond battery range (a full battery cannot fly to " + cellText(range_example_) +
            (range_example_nearest_ ? ", the nearest of them," : "") +
            " and back to a station keeping the reserve; " + raise +
            " or add a station nearer the field)";
    separator = ";";
  }
  if (beyond_hops_ > 0) {
    text += separator + " " + std::to_string(beyond_hops_) +
            " in range only of stations the UAV cannot get to (no flight from the start reaches "
            "the station at " +
            cellText(unreached_station_) + ", even station to station on one battery per leg; " +
            raise + " or add a station between)";
  }
  return text;
}

grid::Route Environment::toRoute(const std::string& planner) const {
  grid::Route route;
  route.planner = planner;
  route.planners = {planner};
  route.start = map_.start();
  route.initial_battery = model_.batteryCapacity();
  route.initial_payload = model_.tankCapacity();
  route.energy_units = model_.physical() ? "si" : "cells";
  route.steps = trajectory_;
  route.metrics = computeMetrics(map_, trajectory_, unreachable_, model_);
  route.metrics.obstacle_entries += obstacle_entries_;
  route.unreachable = unreachable_;
  route.map_checksum = grid::taskMapChecksum(map_);
  switch (termination_) {
    case Termination::Collision:
    case Termination::Depleted:
      route.status = grid::RouteStatus::Crashed;
      route.metrics.complete = false;
      route.status_message = termination_ == Termination::Collision
                                 ? "entered an obstacle or left the map"
                                 : "battery depleted before reaching a station";
      break;
    case Termination::Complete:
      route.status =
          unreachable_.empty() ? grid::RouteStatus::Complete : grid::RouteStatus::Incomplete;
      if (!unreachable_.empty()) route.status_message = unreachableReason();
      break;
    default:
      route.status = grid::RouteStatus::Incomplete;
      route.status_message =
          (termination_ == Termination::None ? std::string("stopped early")
                                             : std::string("stopped (") +
                                                   terminationName(termination_) + ")") +
          " with " + std::to_string(route.metrics.task_cells - route.metrics.covered) +
          " task cells uncovered";
      break;
  }
  return route;
}

}  // namespace hcpp::planner

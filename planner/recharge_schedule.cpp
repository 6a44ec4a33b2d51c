#include "planner/recharge_schedule.h"

#include <algorithm>
#include <limits>
#include <queue>

namespace hcpp::planner {

namespace {

// A flown leg's step count and energy as a + b * payload (Eq. 7 is linear in the payload).
struct Leg {
  int steps = 0;
  double a = 0.0;
  double b = 0.0;
};

// `heading` is the move flown before the leg (-1 after a take-off; kUnknownHeading: assume the
// worst turn, a reversal), so turns are counted too (with physical units they cost energy).
constexpr int kUnknownHeading = -2;

Leg legAlong(const EnergyModel& model, const std::vector<grid::Move>& moves, int heading) {
  Leg leg;
  leg.steps = static_cast<int>(moves.size());
  for (grid::Move m : moves) {
    const double turn = heading == kUnknownHeading ? 180.0 : turnDegrees(heading, m);
    const double base = model.moveEnergy(m, 0.0, true, turn);
    leg.a += base;
    leg.b += model.moveEnergy(m, 1.0, true, turn) - base;
    heading = grid::moveIndex(m);
  }
  return leg;
}

// From one station to every cell along shortest (octile) paths: the leg out after a recharge.
// One Dijkstra per station instead of an A* search per cell.
std::vector<Leg> legsFromStation(const Environment& env, grid::Cell station) {
  const grid::TaskMap& map = env.map();
  std::vector<double> length(map.cellCount(), kUnreachable);
  std::vector<Leg> legs(map.cellCount());
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  length[map.index(station)] = 0.0;
  queue.push({0.0, map.index(station)});
  while (!queue.empty()) {
    const auto [d, i] = queue.top();
    queue.pop();
    if (d > length[i]) continue;
    for (grid::Move m : grid::kAllMoves) {
      const grid::Cell next = grid::step(map.cellOf(i), m);
      if (!map.isFlyable(next)) continue;
      const int ni = map.index(next);
      const double nd = d + grid::moveLength(m);
      if (nd < length[ni] - 1e-12) {
        length[ni] = nd;
        // Turns on the way out are not tracked here: a reversal's worth per leg is added below.
        const double base = env.moveEnergy(m, 0.0);
        legs[ni] = {legs[i].steps + 1, legs[i].a + base, legs[i].b + env.moveEnergy(m, 1.0) - base};
        queue.push({nd, ni});
      }
    }
  }
  return legs;
}

}  // namespace

std::vector<bool> planRechargeStops(const Environment& env, PathFinder& paths,
                                    const std::vector<grid::Cell>& order,
                                    const std::function<bool()>& stop) {
  const auto stopped = [&](int k) { return k % 1024 == 0 && stop && stop(); };
  const int n = static_cast<int>(order.size());
  std::vector<bool> stops(n, false);
  const grid::TaskMap& map = env.map();
  if (n == 0 || map.stations().empty()) return stops;
  const EnergyModel& model = env.energyModel();
  const double usable = model.usableBattery() - 1e-9;
  const double full = model.tankCapacity();
  const double dose = model.dosePerCell();
  // A landed UAV's last sortie must reach a station too (see Environment::flyHome).
  const bool ends_home = model.physical();

  // legs[k]: from order[k-1] (or the current position for k = 0) to order[k].
  std::vector<Leg> legs(n);
  std::vector<int> arrival_heading(n, -1);
  // The litres between consecutive cells: the half of the move out of order[k] and of the move
  // into order[k + 1] (EnergyModel::sprayLitres), so diagonals count what they spray.
  std::vector<double> sum_litres(n + 1, 0.0);
  double first_litres = 0.0;  // spraying order[0]
  grid::Cell from = env.position();
  int heading = env.steps() == 0 ? -1 : kUnknownHeading;
  for (int k = 0; k < n; ++k) {
    if (stopped(k)) return stops;
    const std::vector<grid::Move> path = paths.shortestPath(from, order[k]);
    legs[k] = legAlong(model, path, heading);
    const grid::Move in = path.empty() ? grid::Move::N : path.back();
    if (k == 0) {
      first_litres = model.sprayLitres(in, env.lastMoveSprayed(), true);
    } else {
      const double between =
          model.sprayLitres(path.empty() ? grid::Move::N : path.front(), true, false) +
          model.sprayLitres(in, false, true);
      sum_litres[k + 1] = sum_litres[k] + between;
    }
    if (!path.empty()) heading = grid::moveIndex(path.back());
    arrival_heading[k] = heading;
    from = order[k];
  }
  // The unknown turn at the start of a leg out of a station, as a reversal.
  const grid::Move any = grid::Move::N;
  const Leg reversal{0, model.moveEnergy(any, 0.0, true, 180.0) - model.moveEnergy(any, 0.0, true, 0),
                     (model.moveEnergy(any, 1.0, true, 180.0) - model.moveEnergy(any, 1.0, true, 0)) -
                         (model.moveEnergy(any, 0.0, true, 180.0) - model.moveEnergy(any, 0.0, true, 0))};
  // Trip after visiting order[j]: home along the return path, then out to order[j + 1].
  std::vector<std::vector<Leg>> from_station;
  for (grid::Cell s : map.stations()) from_station.push_back(legsFromStation(env, s));
  std::vector<Leg> home(n), out(n);
  for (int j = 0; j < n; ++j) {
    if (stopped(j)) return stops;
    grid::Cell station;
    home[j] = legAlong(model, env.returnPath(order[j], &station), arrival_heading[j]);
    if (j + 1 < n) {
      const auto s = std::find(map.stations().begin(), map.stations().end(), station);
      if (s != map.stations().end()) {
        out[j + 1] = from_station[s - map.stations().begin()][map.index(order[j + 1])];
        out[j + 1].a += reversal.a;
        out[j + 1].b += reversal.b;
      }
    }
  }

  // Prefix sums over legs 1..n-1 (between consecutive cells) for O(1) segment energy.
  std::vector<double> sum_a(n + 1, 0.0), sum_b(n + 1, 0.0), sum_bk(n + 1, 0.0);
  std::vector<int> sum_steps(n + 1, 0);
  for (int k = 0; k < n; ++k) {
    const Leg& leg = k > 0 ? legs[k] : Leg{};
    sum_a[k + 1] = sum_a[k] + leg.a;
    sum_b[k + 1] = sum_b[k] + leg.b;
    sum_bk[k + 1] = sum_bk[k] + leg.b * k;
    sum_steps[k + 1] = sum_steps[k] + leg.steps;
  }
  // A segment covers order[i..j] after a full recharge (or from the start for i = 0). On the
  // leg into order[k] (k > i) the tank has already sprayed k - i cells.
  auto segment_energy = [&](int i, int j, bool returns) {
    const Leg& first = i == 0 ? legs[0] : out[i];
    double energy = first.a + first.b * full;
    const double a = sum_a[j + 1] - sum_a[i + 1];
    const double b = sum_b[j + 1] - sum_b[i + 1];
    const double bk = sum_bk[j + 1] - sum_bk[i + 1];
    energy += a + full * b - dose * (bk - i * b);
    if (returns) {
      const double payload_left = std::max(0.0, full - dose * (j - i + 1));
      energy += home[j].a + home[j].b * payload_left;
    }
    return energy;
  };
  // What must be on board to spray order[i..j] after a recharge (or from the start for i = 0):
  // a sortie out of a station may reach order[i] by a diagonal, and the way out of order[j] may
  // be one.
  const double exit_reserve =
      model.litresToSpray(grid::Move::N, false) - model.sprayLitres(grid::Move::N, false, true);
  const double station_entry = model.sprayLitres(grid::Move::NE, false, true);
  auto segment_litres = [&](int i, int j) {
    return (i == 0 ? first_litres : station_entry) + sum_litres[j + 1] - sum_litres[i + 1] +
           exit_reserve;
  };
  auto segment_steps = [&](int i, int j, bool returns) {
    const int first = i == 0 ? legs[0].steps : out[i].steps;
    return first + sum_steps[j + 1] - sum_steps[i + 1] + (returns ? home[j].steps : 0);
  };

  // best[j + 1]: fewest steps to cover order[0..j] and be back at a station after order[j].
  constexpr int kNone = std::numeric_limits<int>::max();
  // Ties go to fewer trips (a trip through a station that lies on the way costs nothing).
  std::vector<int> best(n + 1, kNone), choice(n + 1, -1), trips(n + 1, 0);
  best[0] = 0;
  int best_total = kNone, best_last = -1, best_trips = 0;
  for (int j = 0; j < n; ++j) {
    if (stopped(j)) return std::vector<bool>(n, false);
    // Longer segments only cost more energy, so scan i downwards and stop when one no longer
    // fits (the first segment starts elsewhere, so it is checked on its own).
    for (int i = j; i >= 0; --i) {
      if (segment_litres(i, j) > full + 1e-9) break;
      if (best[i] == kNone) continue;
      if (segment_energy(i, j, true) > usable) {
        if (i > 0) break;
        continue;
      }
      const int with_trip = best[i] + segment_steps(i, j, true);
      if (with_trip < best[j + 1] || (with_trip == best[j + 1] && trips[i] + 1 < trips[j + 1])) {
        best[j + 1] = with_trip;
        choice[j + 1] = i;
        trips[j + 1] = trips[i] + 1;
      }
      if (j == n - 1) {
        const int total = best[i] + segment_steps(i, j, ends_home);
        if (total < best_total || (total == best_total && trips[i] < best_trips)) {
          best_total = total;
          best_last = i;
          best_trips = trips[i];
        }
      }
    }
  }
  if (best_last < 0) return stops;  // nothing fits: leave it all to auto recharge
  for (int i = best_last; i > 0; i = choice[i]) stops[i - 1] = true;
  return stops;
}

}  // namespace hcpp::planner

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

Leg legAlong(const Environment& env, const std::vector<grid::Move>& moves) {
  Leg leg;
  leg.steps = static_cast<int>(moves.size());
  for (grid::Move m : moves) {
    const double base = env.moveEnergy(m, 0.0);
    leg.a += base;
    leg.b += env.moveEnergy(m, 1.0) - base;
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
                                    const std::vector<grid::Cell>& order) {
  const int n = static_cast<int>(order.size());
  std::vector<bool> stops(n, false);
  const grid::TaskMap& map = env.map();
  if (n == 0 || map.stations().empty()) return stops;
  const EnergySettings& e = env.settings().energy;
  const double usable = e.battery_capacity * (1.0 - e.safety_margin) - 1e-9;
  const double full = e.payload_capacity;
  const int cells_per_tank =
      e.dose_per_cell > 0 ? static_cast<int>(full / e.dose_per_cell + 1e-9) : n + 1;

  // legs[k]: from order[k-1] (or the current position for k = 0) to order[k].
  std::vector<Leg> legs(n);
  grid::Cell from = env.position();
  for (int k = 0; k < n; ++k) {
    legs[k] = legAlong(env, paths.shortestPath(from, order[k]));
    from = order[k];
  }
  // Trip after visiting order[j]: home along the return path, then out to order[j + 1].
  std::vector<std::vector<Leg>> from_station;
  for (grid::Cell s : map.stations()) from_station.push_back(legsFromStation(env, s));
  std::vector<Leg> home(n), out(n);
  for (int j = 0; j < n; ++j) {
    grid::Cell station;
    home[j] = legAlong(env, env.returnPath(order[j], &station));
    if (j + 1 < n) {
      const auto s = std::find(map.stations().begin(), map.stations().end(), station);
      if (s != map.stations().end()) {
        out[j + 1] = from_station[s - map.stations().begin()][map.index(order[j + 1])];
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
    energy += a + full * b - e.dose_per_cell * (bk - i * b);
    if (returns) {
      const double payload_left = std::max(0.0, full - e.dose_per_cell * (j - i + 1));
      energy += home[j].a + home[j].b * payload_left;
    }
    return energy;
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
    // Longer segments only cost more energy, so scan i downwards and stop when one no longer
    // fits (the first segment starts elsewhere, so it is checked on its own).
    for (int i = j; i >= 0; --i) {
      if (j - i + 1 > cells_per_tank) break;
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
        const int total = best[i] + segment_steps(i, j, false);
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

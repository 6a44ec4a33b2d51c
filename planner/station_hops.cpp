#include "planner/station_hops.h"

#include <algorithm>
#include <limits>

namespace hcpp::planner {

namespace {
constexpr double kEps = 1e-9;
}  // namespace

StationHops::StationHops(const Environment& env)
    : env_(env),
      stations_(env.map().stations()),
      outbound_(stations_.size()),
      hop_margin_(env.untrackedTurnsEnergy()) {}

int StationHops::baseStation() const {
  grid::Cell station = env_.position();
  if (!env_.map().isStation(station)) env_.returnPath(station, &station);
  const auto it = std::find(stations_.begin(), stations_.end(), station);
  return it == stations_.end() ? -1 : static_cast<int>(it - stations_.begin());
}

const std::vector<float>& StationHops::outbound(int station) {
  std::vector<float>& field = outbound_[station];
  if (field.empty()) {
    const std::vector<double> energy =
        env_.outboundEnergy({stations_[station]}, env_.energyModel().usableBattery());
    field.assign(energy.begin(), energy.end());
  }
  return field;
}

bool StationHops::serves(int station, grid::Cell target) {
  const float out = outbound(station)[env_.map().index(target)];
  return out < std::numeric_limits<float>::infinity() && env_.withinRange(out, target);
}

std::vector<grid::Cell> StationHops::before(grid::Cell target,
                                            const std::vector<grid::Move>& direct) {
  if (stations_.size() < 2 || !env_.isReachable(target)) return {};
  const EnergyModel& model = env_.energyModel();
  // Does the flight fit what is left? The path at the current payload, then the way home.
  {
    double energy = 0.0;
    int heading = env_.heading();
    grid::Cell at = env_.position();
    for (grid::Move m : direct) {
      energy += model.moveEnergy(m, env_.payload(), false, turnDegrees(heading, m));
      heading = grid::moveIndex(m);
      at = grid::step(at, m);
    }
    energy += env_.returnEnergyBound(at, env_.payload(), heading) + hop_margin_;
    if (energy <= env_.battery() - model.reserve() * model.batteryCapacity()) return {};
  }
  const int base = baseStation();
  if (base < 0 || serves(base, target)) return {};

  // Dijkstra over the stations by energy flown: a hop is a leg one battery covers. The chain
  // ends at the station whose own sortie out to the target is cheapest overall.
  const int n = static_cast<int>(stations_.size());
  const double usable = model.usableBattery();
  std::vector<double> cost(n, std::numeric_limits<double>::infinity());
  std::vector<int> previous(n, -1);
  std::vector<std::uint8_t> settled(n, 0);
  cost[base] = 0.0;
  int best = -1;
  double best_total = std::numeric_limits<double>::infinity();
  for (int round = 0; round < n; ++round) {
    int i = -1;
    for (int k = 0; k < n; ++k) {
      if (!settled[k] && cost[k] < std::numeric_limits<double>::infinity() &&
          (i < 0 || cost[k] < cost[i])) {
        i = k;
      }
    }
    if (i < 0) break;
    settled[i] = 1;
    if (i != base && serves(i, target)) {
      const double total = cost[i] + outbound(i)[env_.map().index(target)];
      if (total < best_total - kEps) {
        best_total = total;
        best = i;
      }
    }
    const std::vector<float>& from_i = outbound(i);
    for (int k = 0; k < n; ++k) {
      const double leg = from_i[env_.map().index(stations_[k])];
      if (settled[k] || leg + hop_margin_ > usable) continue;
      if (cost[i] + leg < cost[k] - kEps) {
        cost[k] = cost[i] + leg;
        previous[k] = i;
      }
    }
  }
  std::vector<grid::Cell> chain;
  for (int k = best; k >= 0 && k != base; k = previous[k]) chain.push_back(stations_[k]);
  std::reverse(chain.begin(), chain.end());
  return chain;
}

}  // namespace hcpp::planner

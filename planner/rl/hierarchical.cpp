#include "planner/rl/hierarchical.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <unordered_map>

#include "planner/energy_model.h"
#include "planner/grid_paths.h"
#include "planner/progress_note.h"
#include "planner/rl/replay_buffer.h"
#include "planner/rl/rollout.h"
#include "planner/route_executor.h"
#include "planner/visit_order.h"

namespace hcpp::planner::rl {

namespace {

struct Window {
  std::vector<int> cells;  // map indices of the level's uncovered cells in this tile
  grid::Cell anchor;       // the cell nearest the tile's centre of mass: the tour's node
};

// Splits each tile into its 8-connected pieces, so that the policy never has to find a second
// patch of the window beyond ground it has no reason to cross; the tour orders the pieces.
std::vector<Window> connectedPieces(const grid::TaskMap& map, std::vector<Window> tiles) {
  std::vector<int> piece_of(static_cast<std::size_t>(map.cellCount()), -1);
  std::vector<Window> pieces;
  for (std::size_t t = 0; t < tiles.size(); ++t) {
    const int tile_mark = -2 - static_cast<int>(t);
    for (int i : tiles[t].cells) piece_of[i] = tile_mark;
    for (int seed : tiles[t].cells) {
      if (piece_of[seed] != tile_mark) continue;
      Window piece;
      piece_of[seed] = static_cast<int>(pieces.size());
      piece.cells.push_back(seed);
      for (std::size_t k = 0; k < piece.cells.size(); ++k) {
        const grid::Cell c = map.cellOf(piece.cells[k]);
        for (grid::Move m : grid::kAllMoves) {
          const grid::Cell n = grid::step(c, m);
          if (!map.inBounds(n) || piece_of[map.index(n)] != tile_mark) continue;
          piece_of[map.index(n)] = static_cast<int>(pieces.size());
          piece.cells.push_back(map.index(n));
        }
      }
      std::sort(piece.cells.begin(), piece.cells.end());
      pieces.push_back(std::move(piece));
    }
  }
  return pieces;
}

// The level's uncovered reachable cells, grouped by tiles of `side` x `side` cells (with
// `split`, by the connected pieces of each tile).
std::vector<Window> levelWindows(const Environment& env, int level, int side, bool split) {
  const grid::TaskMap& map = env.map();
  std::map<std::pair<int, int>, Window> tiles;  // ordered: the same map gives the same windows
  for (int i = 0; i < map.cellCount(); ++i) {
    const grid::Cell c = map.cellOf(i);
    if (map.level(c) != level || !env.isReachable(c) || env.isCovered(c)) continue;
    tiles[{c.row / side, c.col / side}].cells.push_back(i);
  }
  std::vector<Window> windows;
  windows.reserve(tiles.size());
  for (auto& [key, window] : tiles) windows.push_back(std::move(window));
  if (split) windows = connectedPieces(map, std::move(windows));
  for (Window& window : windows) {
    double mean_row = 0, mean_col = 0;
    for (int i : window.cells) {
      mean_row += map.cellOf(i).row;
      mean_col += map.cellOf(i).col;
    }
    mean_row /= window.cells.size();
    mean_col /= window.cells.size();
    double best = 1e300;
    for (int i : window.cells) {
      const grid::Cell c = map.cellOf(i);
      const double d = std::hypot(c.row - mean_row, c.col - mean_col);
      if (d < best) {
        best = d;
        window.anchor = c;
      }
    }
  }
  return windows;
}

// The order to visit the windows in: an open tour over their anchors from `from`.
std::vector<int> windowOrder(const Environment& env, const std::vector<Window>& windows,
                             grid::Cell from, const StopCondition& stop) {
  std::vector<grid::Cell> nodes{from};
  for (const Window& w : windows) nodes.push_back(w.anchor);
  const TspSettings& tsp = env.settings().tsp;
  // Exact distances cost a search per node; a few hundred windows keep that to a second.
  const bool exact = nodes.size() <= 400;
  const CellDistances distances(env.map(), nodes, exact);
  std::vector<int> order = nearestNeighbourPath(distances, 0, [&] { return stop.shouldStop(); });
  improveOpenPath(order, distances, tsp.neighbours, tsp.improvement_rounds,
                  [&] { return stop.shouldStop(); });
  std::vector<int> windows_in_order;
  for (std::size_t i = 1; i < order.size(); ++i) windows_in_order.push_back(order[i] - 1);
  return windows_in_order;
}

// Labels the steps env took since `from`; the legs of an automatic station trip are the
// environment's, whatever asked for the move.
void label(const Environment& env, std::size_t from, StepSource source,
           std::vector<StepSource>& sources) {
  const std::vector<grid::RouteStep>& steps = env.trajectory();
  for (std::size_t i = from; i < steps.size(); ++i) {
    sources.push_back(steps[i].to_station ? StepSource::Station : source);
  }
}

// The energy of the steps env flew since `from`, but for the flights to a station and back
// to work after it (from a recharge to the next sprayed cell).
double workEnergy(const Environment& env, std::size_t from) {
  const std::vector<grid::RouteStep>& steps = env.trajectory();
  double energy = 0;
  bool returning = false;
  for (std::size_t i = from; i < steps.size(); ++i) {
    const grid::RouteStep& step = steps[i];
    if (step.event == grid::StepEvent::Recharge) returning = true;
    if (step.event == grid::StepEvent::Cover) returning = false;
    if (!step.to_station && !returning) energy += step.energy;
  }
  return energy;
}

// What a step costs, for the way on to the next window: the mean of the flight so far.
double nominalStepEnergy(const Environment& env) {
  const std::vector<grid::RouteStep>& steps = env.trajectory();
  if (steps.empty()) return 0;
  double energy = 0;
  for (const grid::RouteStep& step : steps) energy += step.energy;
  return energy / steps.size();
}

}  // namespace

int penalisedMove(const std::vector<float>& q, std::uint8_t valid_mask, int heading,
                  std::uint8_t sprayed_mask, const MovePenalties& penalties, bool open_ahead) {
  int best = -1;
  double best_score = 0;
  for (int a = 0; a < kActions; ++a) {
    if (valid_mask != 0 && !((valid_mask >> a) & 1)) continue;
    double score =
        q[a] - penalties.turn * turnDegrees(heading, static_cast<grid::Move>(a)) / 180.0;
    if ((sprayed_mask >> a) & 1) score -= penalties.repeat;
    if (open_ahead && a != heading) score -= penalties.pass;
    if (best < 0 || score > best_score) {
      best = a;
      best_score = score;
    }
  }
  return best < 0 ? 0 : best;
}

namespace {

class WindowFlight {
 public:
  WindowFlight(Environment& env, const ObservationBuilder& builder, const Agent& agent, double tau,
               const HierarchySettings& settings, bool transits, const StopCondition& stop,
               HierarchicalOutcome& outcome)
      : env_(env),
        builder_(builder),
        agent_(agent),
        tau_(tau),
        stall_limit_(settings.stall_steps > 0 ? settings.stall_steps : 2 * settings.window),
        // On a map the model was trained for (no transits) the policy flies as its training
        // evaluated it, plain greedy; the costs are for fields larger than that.
        penalties_{transits ? settings.turn_penalty : 0.0, transits ? settings.repeat_penalty : 0.0,
                   transits ? settings.pass_penalty : 0.0},
        policy_reach_(settings.policy_reach),
        transits_(transits),
        stop_(stop),
        outcome_(outcome),
        paths_(env.map()),
        hops_(env),
        focus_cells_(static_cast<std::size_t>(env.map().cellCount()), 0),
        history_(agent.spec().frames()) {}

  bool flyTo(grid::Cell target) {
    return flyToTarget(env_, paths_, &hops_, target, [this] { return stop_.shouldStop(); });
  }

  // Covers the window's cells that are still uncovered.
  void cover(const Window& window) {
    const grid::TaskMap& map = env_.map();
    for (int i : window.cells) focus_cells_[i] = 1;
    ObservationFocus focus;
    focus.cells = &focus_cells_;
    focus.total = static_cast<int>(window.cells.size());
    ++outcome_.windows;

    // A* flies to the window whenever its nearest open cell is beyond hierarchy.policy_reach
    // radii of the policy's crop (nearer, the policy flies there itself, guided by the way to the
    // cell among its inputs): on arrival, and after an automatic station trip left the UAV at
    // the station.
    const double reach = policy_reach_ * (builder_.shape().height / 2);
    bool stalled = false;
    bool fresh = true;  // the frame history restarts after each transit
    int since_cover = 0;
    int nudges = 0;
    std::unordered_map<long long, int> visits;
    while (!env_.done() && !stop_.shouldStop() && nearest(window, focus)) {
      if (transits_ && focus.target_distance > reach) {
        const bool from_station = map.isStation(env_.position());
        const std::size_t before = env_.trajectory().size();
        const bool arrived = flyTo(map.cellOf(focus.target));
        label(env_, before, StepSource::Transit, outcome_.sources);
        if (from_station) {
          outcome_.station_returns += static_cast<int>(env_.trajectory().size() - before);
        }
        if (!arrived) break;
        fresh = true;
        since_cover = 0;
        continue;
      }
      const long long key =
          map.index(env_.position()) + static_cast<long long>(map.cellCount()) * focus.remaining;
      if (++visits[key] > 2 || since_cover > stall_limit_) {
        // The policy circles or wanders: A* takes it to the window's nearest open cell and it
        // goes on from there, up to a nudge per few cells of the window; beyond that, tsp.
        if (++nudges > std::max(1, focus.total / 4)) {
          stalled = true;
          break;
        }
        ++outcome_.nudges;
        const std::size_t before = env_.trajectory().size();
        const bool arrived = flyTo(map.cellOf(focus.target));
        label(env_, before, StepSource::Transit, outcome_.sources);
        if (!arrived) break;
        visits.clear();
        fresh = true;
        since_cover = 0;
        continue;
      }
      builder_.build(env_, obs_, &focus);
      quantise(obs_, validMoveMask(env_), frame_);
      if (fresh) {
        history_.reset(frame_);
        fresh = false;
      } else {
        history_.push(frame_);
      }
      history_.toState(state_);
      const int action = chooseMove();
      const int remaining_before = focus.remaining;
      const std::size_t before = env_.trajectory().size();
      env_.step(static_cast<grid::Move>(action));
      label(env_, before, StepSource::Policy, outcome_.sources);
      nearest(window, focus);
      since_cover = focus.remaining < remaining_before ? 0 : since_cover + 1;
    }
    if (stop_.shouldStop()) outcome_.stopped = true;
    if (stalled && !env_.done() && !stop_.shouldStop()) {
      ++outcome_.fallback_windows;
      std::vector<grid::Cell> left;
      for (int i : window.cells) {
        if (!env_.isCovered(map.cellOf(i))) left.push_back(map.cellOf(i));
      }
      const std::size_t before = env_.trajectory().size();
      // A window is compact: octile distances order it as well as geodesic ones would, and
      // the geodesic ones cost a search of the whole field per cell.
      flyTspTour(env_, paths_, &hops_, left, stop_, nullptr, /*exact_allowed=*/false);
      label(env_, before, StepSource::Fallback, outcome_.sources);
    }
    for (int i : window.cells) focus_cells_[i] = 0;
  }

 private:
  int chooseMove() const {
    if (penalties_.turn <= 0 && penalties_.repeat <= 0 && penalties_.pass <= 0) {
      return agent_.greedyAction(state_, frame_.valid_mask, tau_);
    }
    std::uint8_t sprayed = 0;
    const grid::TaskMap& map = env_.map();
    for (int a = 0; a < kActions; ++a) {
      const grid::Cell to = grid::step(env_.position(), static_cast<grid::Move>(a));
      if (map.inBounds(to) && map.isTask(to) && env_.isCovered(to)) sprayed |= 1 << a;
    }
    // A sprayer flies a pass to its end: the cell ahead still to spray in this window makes
    // every other move pay hierarchy.pass_penalty.
    bool open_ahead = false;
    if (env_.heading() >= 0) {
      const grid::Cell ahead = grid::step(env_.position(), static_cast<grid::Move>(env_.heading()));
      open_ahead =
          map.inBounds(ahead) && focus_cells_[map.index(ahead)] != 0 && !env_.isCovered(ahead);
    }
    return penalisedMove(agent_.qValues(state_, tau_), frame_.valid_mask, env_.heading(), sprayed,
                         penalties_, open_ahead);
  }

  // Updates the focus's uncovered count and nearest uncovered cell; false when none is left.
  bool nearest(const Window& window, ObservationFocus& focus) const {
    const grid::TaskMap& map = env_.map();
    const grid::Cell at = env_.position();
    focus.remaining = 0;
    focus.target = -1;
    double best = 1e300;
    for (int i : window.cells) {
      const grid::Cell c = map.cellOf(i);
      if (env_.isCovered(c)) continue;
      ++focus.remaining;
      const double d = octileDistance(at, c);
      if (d < best) {
        best = d;
        focus.target = i;
      }
    }
    focus.target_distance = focus.target >= 0 ? best : 0;
    return focus.remaining > 0;
  }

  Environment& env_;
  const ObservationBuilder& builder_;
  const Agent& agent_;
  double tau_;
  int stall_limit_;
  MovePenalties penalties_;
  double policy_reach_;
  bool transits_;
  const StopCondition& stop_;
  HierarchicalOutcome& outcome_;
  PathFinder paths_;
  StationHops hops_;
  std::vector<std::uint8_t> focus_cells_;
  FrameHistory history_;
  Observation obs_;
  Frame frame_;
  StateBatch state_;
};

}  // namespace

HierarchyPlan hierarchyPlanFor(const grid::TaskMap& map, int max_side,
                               const HierarchySettings& settings) {
  HierarchyPlan plan{settings, false};
  const int longest = std::max(map.rows(), map.cols());
  if (longest <= max_side) plan.settings.window = longest;
  plan.transits = plan.settings.window < longest;
  return plan;
}

HierarchicalOutcome flyHierarchically(Environment& env, const ObservationBuilder& builder,
                                      const Agent& agent, double tau,
                                      const HierarchySettings& settings, bool transits,
                                      const StopCondition& stop,
                                      const std::function<void(const std::string&)>& progress) {
  ProgressNote note(progress);
  HierarchicalOutcome outcome;
  outcome.sources.assign(env.trajectory().size(), StepSource::Policy);
  // The penalty sets a window's trial flights use: the settings', then turns and passes priced
  // twice, then half the turn price and no pass price, then overflights priced twice.
  std::vector<HierarchySettings> trial_settings(
      static_cast<std::size_t>(transits ? settings.window_trials : 1), settings);
  if (trial_settings.size() > 1) {
    trial_settings[1].turn_penalty *= 2;
    trial_settings[1].pass_penalty *= 2;
  }
  if (trial_settings.size() > 2) {
    trial_settings[2].turn_penalty *= 0.5;
    trial_settings[2].pass_penalty = 0;
  }
  if (trial_settings.size() > 3) trial_settings[3].repeat_penalty *= 2;
  std::vector<std::unique_ptr<WindowFlight>> flights;
  for (const HierarchySettings& s : trial_settings) {
    flights.push_back(
        std::make_unique<WindowFlight>(env, builder, agent, tau, s, transits, stop, outcome));
  }
  PathFinder paths(env.map());
  StationHops hops(env);
  while (!env.done() && env.currentLevel() > 0 && !stop.shouldStop()) {
    const int level = env.currentLevel();
    const std::vector<Window> windows = levelWindows(env, level, settings.window,
                                                    transits && settings.split_pieces);
    const std::vector<int> order = windowOrder(env, windows, env.position(), stop);
    for (std::size_t i = 0; i < order.size(); ++i) {
      if (env.done() || stop.shouldStop() || env.currentLevel() != level) break;
      std::size_t chosen = 0;
      if (flights.size() > 1) {
        // Each penalty set flies the window on a copy; the energy it spends there (station
        // trips aside, which every flight needs as often) and the octile way on to the next
        // window decide. The chosen one is then flown for real: same state, same flight.
        const grid::Cell next =
            i + 1 < order.size() ? windows[order[i + 1]].anchor : env.position();
        double best = 0;
        for (std::size_t k = 0; k < trial_settings.size(); ++k) {
          Environment trial = env;
          HierarchicalOutcome scratch;
          WindowFlight trial_flight(trial, builder, agent, tau, trial_settings[k], transits, stop,
                                    scratch);
          const std::size_t before = trial.trajectory().size();
          trial_flight.cover(windows[order[i]]);
          const double spent = workEnergy(trial, before) +
                               octileDistance(trial.position(), next) * nominalStepEnergy(trial);
          if (k == 0 || spent < best) {
            best = spent;
            chosen = k;
          }
        }
      }
      flights[chosen]->cover(windows[order[i]]);
      note.note([&] {
        return "level " + std::to_string(level) + ": window " + std::to_string(i + 1) + " of " +
               std::to_string(order.size()) + ", " + std::to_string(env.trajectory().size()) +
               " steps so far";
      });
    }
    if (env.currentLevel() == level && !env.done() && !stop.shouldStop()) {
      // Cells no window flight reached (a window tsp could not finish): the level's tour.
      std::vector<grid::Cell> left;
      for (int i = 0; i < env.map().cellCount(); ++i) {
        const grid::Cell c = env.map().cellOf(i);
        if (env.map().level(c) == level && env.isReachable(c) && !env.isCovered(c)) {
          left.push_back(c);
        }
      }
      const std::size_t before = env.trajectory().size();
      flyTspTour(env, paths, &hops, left, stop);
      label(env, before, StepSource::Fallback, outcome.sources);
      if (env.currentLevel() == level) break;  // no progress possible
    }
  }
  if (stop.shouldStop()) outcome.stopped = true;
  return outcome;
}

}  // namespace hcpp::planner::rl

#include "planner/rl/beam_search.h"

#include <algorithm>
#include <cstring>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "planner/progress_note.h"
#include "planner/rl/rollout.h"

namespace hcpp::planner::rl {

namespace {

struct Node {
  std::unique_ptr<Environment> env;
  FrameHistory history;
  Frame frame;
  double reward = 0;  // collected so far
  int decisions = 0;
};

struct Candidate {
  double value = 0;  // reward so far + Q(s, a)
  int node = 0;
  int action = 0;
};

// What the future of a flight depends on besides its battery (the noise RNG aside, which planning
// keeps off by default): cell, the move that reached it (turn costs), payload and coverage. Of two
// flights with the same key, the one that got there first with at least as much battery is at
// least as good, so the other is dropped; this is also what stops the search from circling.
std::string stateKey(const Environment& env, int last_action) {
  const grid::TaskMap& map = env.map();
  std::string key;
  key.reserve(static_cast<std::size_t>(map.cellCount()) / 8 + 32);
  const int index = map.index(env.position());
  const double payload = env.payload();
  key.append(reinterpret_cast<const char*>(&index), sizeof index);
  key.append(reinterpret_cast<const char*>(&last_action), sizeof last_action);
  key.append(reinterpret_cast<const char*>(&payload), sizeof payload);
  unsigned char bits = 0;
  for (int i = 0; i < map.cellCount(); ++i) {
    if (env.isCovered(map.cellOf(i))) bits |= static_cast<unsigned char>(1u << (i % 8));
    if (i % 8 == 7) {
      key.push_back(static_cast<char>(bits));
      bits = 0;
    }
  }
  key.push_back(static_cast<char>(bits));
  return key;
}

// betterFlight's order on the flights' metrics, so the search can keep its best flight's metrics
// instead of rebuilding that route for every comparison.
bool betterMetrics(const grid::RouteMetrics& ma, const grid::RouteMetrics& mb) {
  if (ma.complete != mb.complete) return ma.complete;
  if (ma.complete) {
    if (ma.path_length != mb.path_length) return ma.path_length < mb.path_length;
    return ma.energy_used < mb.energy_used;
  }
  if (ma.covered != mb.covered) return ma.covered > mb.covered;
  return ma.path_length < mb.path_length;
}

}  // namespace

bool betterFlight(const Environment& a, const Environment& b) {
  return betterMetrics(a.toRoute("").metrics, b.toRoute("").metrics);
}

Environment beamSearch(const Environment& start, const ObservationBuilder& builder,
                       const Agent& agent, double tau, int width, const StopCondition& stop,
                       BeamSearchStats* stats,
                       const std::function<void(const std::string&)>& progress) {
  width = std::max(1, width);
  ProgressNote note(progress);
  const int frames = agent.spec().frames();
  Observation obs;
  std::vector<Node> beam;
  {
    Node root{std::make_unique<Environment>(start), FrameHistory(frames), Frame(), 0.0, 0};
    observe(builder, *root.env, obs, root.frame);
    root.history.reset(root.frame);
    beam.push_back(std::move(root));
  }
  std::unordered_map<std::string, double> seen;  // state key -> most battery it was reached with
  seen.emplace(stateKey(start, -1), start.battery());
  std::unique_ptr<Environment> best;  // the best finished (or, failing that, abandoned) flight
  grid::RouteMetrics best_metrics;
  const auto offer = [&](std::unique_ptr<Environment> env) {
    const grid::RouteMetrics metrics = env->toRoute("").metrics;
    if (!best || betterMetrics(metrics, best_metrics)) {
      best = std::move(env);
      best_metrics = metrics;
    }
  };
  BeamSearchStats local;
  StateBatch batch;
  while (!beam.empty() && !stop.shouldStop()) {
    // One forward pass for the whole beam.
    batch.clear(frames);
    for (const Node& n : beam) n.history.appendTo(batch);
    const std::vector<float> q = agent.qValues(batch, tau);
    std::vector<Candidate> candidates;
    for (int i = 0; i < static_cast<int>(beam.size()); ++i) {
      for (int a = 0; a < kActions; ++a) {
        if (!((beam[i].frame.valid_mask >> a) & 1)) continue;
        candidates.push_back({beam[i].reward + q[static_cast<std::size_t>(i) * kActions + a], i, a});
      }
    }
    std::stable_sort(candidates.begin(), candidates.end(),
                     [](const Candidate& x, const Candidate& y) { return x.value > y.value; });
    std::vector<Node> next;
    for (const Candidate& c : candidates) {
      if (static_cast<int>(next.size()) >= width) break;
      const Node& parent = beam[c.node];
      auto env = std::make_unique<Environment>(*parent.env);
      const StepResult r = env->step(static_cast<grid::Move>(c.action));
      ++local.expanded;
      const auto [it, fresh] = seen.emplace(stateKey(*env, c.action), env->battery());
      if (!fresh) {
        if (it->second >= env->battery()) {
          ++local.duplicates;
          continue;
        }
        it->second = env->battery();
      }
      if (env->done()) {
        offer(std::move(env));
        continue;
      }
      Node child{std::move(env), parent.history, Frame(), parent.reward + r.reward,
                 parent.decisions + 1};
      observe(builder, *child.env, obs, child.frame);
      child.history.push(child.frame);
      local.depth = std::max(local.depth, child.decisions);
      next.push_back(std::move(child));
    }
    // A complete flight is found: partial flights already as long cannot finish shorter.
    if (best && best_metrics.complete) {
      const int best_length = best_metrics.path_length;
      next.erase(std::remove_if(next.begin(), next.end(),
                                [&](const Node& n) {
                                  return static_cast<int>(n.env->trajectory().size()) >=
                                         best_length;
                                }),
                 next.end());
    }
    if (next.empty()) {
      // Nothing left to expand: the partial flights of this depth compete as they are.
      for (Node& n : beam) offer(std::move(n.env));
    }
    beam = std::move(next);
    note.note([&] {
      return "beam search: depth " + std::to_string(local.depth) + ", " +
             std::to_string(beam.size()) + " flights in the beam" +
             (best && best_metrics.complete
                  ? ", best complete flight " + std::to_string(best_metrics.path_length) + " moves"
                  : std::string());
    });
  }
  for (Node& n : beam) offer(std::move(n.env));  // stopped early
  if (stats) *stats = local;
  return std::move(*best);
}

}  // namespace hcpp::planner::rl

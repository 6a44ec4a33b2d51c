#include "planner/rl/learned_planner.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <memory>

#include "grid/errors.h"
#include "planner/environment.h"
#include "planner/observation.h"
#include "planner/rl/beam_search.h"
#include "planner/rl/hierarchical.h"
#include "planner/rl/model_file.h"
#include "planner/rl/rl_settings.h"
#include "planner/rl/rollout.h"
#include "planner/rl/rollout_search.h"
#include "planner/route_executor.h"

namespace hcpp::planner::rl {

namespace {

// Names in route.planners the parts that flew steps (the policy first) and points each step at
// its part; returns the steps per StepSource.
std::array<int, kStepSources> labelSources(grid::Route& route,
                                           const std::vector<StepSource>& sources,
                                           const std::string& policy_name) {
  std::array<int, kStepSources> count{};
  for (StepSource source : sources) ++count[static_cast<int>(source)];
  const char* part_names[kStepSources] = {nullptr, "a*", "tsp", "station"};
  int part_index[kStepSources] = {0, 0, 0, 0};
  route.planners = {policy_name};
  for (int part = 1; part < kStepSources; ++part) {
    if (count[part] == 0) continue;
    part_index[part] = static_cast<int>(route.planners.size());
    route.planners.push_back(part_names[part]);
  }
  for (std::size_t i = 0; i < route.steps.size() && i < sources.size(); ++i) {
    route.steps[i].planner = part_index[static_cast<int>(sources[i])];
  }
  return count;
}

// Puts the planner's note in front of the route's status, and the timing in.
void finishResult(PlanResult& result, const std::string& note,
                  std::chrono::steady_clock::time_point started) {
  if (!note.empty()) {
    result.route.status_message =
        result.route.status_message.empty() ? note : note + "; " + result.route.status_message;
  }
  result.message = result.route.status_message;
  result.route.planning_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
}

class LearnedPlanner : public Planner {
 public:
  LearnedPlanner(Algorithm algorithm, PlannerOptions options)
      : algorithm_(algorithm), options_(std::move(options)) {}

  PlanResult plan(const PlanningProblem& problem, const StopCondition& stop) override {
    const auto started = std::chrono::steady_clock::now();
    const grid::TaskMap& map = *problem.map;
    const std::string name = algorithmName(algorithm_);
    const LoadedModel model = loadModel(options_.model_path, options_.device);
    const std::string& source = options_.model_path;
    if (model.spec.algorithm != algorithm_) {
      throw InputError(source + ": the model was trained with " +
                       algorithmName(model.spec.algorithm) + ", not " + name + "; give --algo " +
                       algorithmName(model.spec.algorithm));
    }
    const ObservationBuilder builder(map, model.observation);
    if (!(builder.shape() == model.spec.shape)) {
      // A map-specific model has one input channel per priority level: the same size with
      // other channels is another number of levels, not another size.
      const ObservationShape& want = model.spec.shape;
      const ObservationShape got = builder.shape();
      const bool levels_differ = want.channels != got.channels && want.height == got.height &&
                                 want.width == got.width && want.global_size == got.global_size;
      throw InputError(source + ": the model expects observations " + want.describe() +
                       " but this map gives " + got.describe() +
                       (levels_differ ? " (another number of priority levels)" : "") +
                       "; train a model on this map, or plan it with the shipped general model "
                       "(--algo moe-d3qn without --model)");
    }

    // A general model flies window by window: on a map larger than it was trained for, windows
    // of hierarchy.window cells; on one it was trained for, the whole level is the window, as in
    // training, and what the windows add is the A* nudge where the policy would loop.
    const int max_side = generalModelMaxSide(model.meta);
    const int longest = std::max(map.rows(), map.cols());
    if (options_.rollout_candidates > 0 && (max_side == 0 || longest <= max_side)) {
      return planWithRollouts(problem, builder, model, max_side, stop, started);
    }
    if (max_side > 0 && (longest > max_side || options_.beam_width == 0)) {
      return planHierarchically(problem, builder, model,
                                hierarchyPlanFor(map, max_side, problem.settings.hierarchy), stop,
                                started);
    }
    auto flight = std::make_unique<Environment>(map, problem.settings, problem.seed);
    RolloutOutcome outcome =
        greedyRollout(*flight, builder, *model.agent, model.plan_tau, stop);
    std::string search_note;
    if (options_.beam_width > 0 && !stop.shouldStop()) {
      // The greedy flight stays a candidate, so the search never returns a worse route.
      const Environment start(map, problem.settings, problem.seed);
      BeamSearchStats stats;
      Environment found = beamSearch(start, builder, *model.agent, model.plan_tau,
                                     options_.beam_width, stop, &stats, problem.progress);
      const std::size_t greedy_steps = flight->trajectory().size();
      if (betterFlight(found, *flight)) {
        flight = std::make_unique<Environment>(std::move(found));
        outcome = RolloutOutcome();
        outcome.decisions = stats.depth;
        search_note = "beam search (width " + std::to_string(options_.beam_width) +
                      ") replaced the greedy flight of " + std::to_string(greedy_steps) +
                      " moves";
      } else {
        search_note = "beam search (width " + std::to_string(options_.beam_width) +
                      ") found nothing better than the greedy flight";
      }
    }
    Environment& env = *flight;
    const std::size_t learned_steps = env.trajectory().size();
    bool repaired = false;
    if (options_.repair && !env.done() && !stop.shouldStop()) {
      repairWithTsp(env, stop);
      repaired = env.trajectory().size() > learned_steps;
    } else if (options_.repair && env.done() && env.termination() == Termination::NoProgress) {
      // The environment already ended the stalled episode; no further moves are possible in it.
    }

    // The same route-to-result mapping as every classical planner (status, stranded, seed).
    PlanResult result = planResultOf(env, name, problem, started, false);
    if (repaired) {
      result.route.planners = {name, "tsp"};
      for (std::size_t i = learned_steps; i < result.route.steps.size(); ++i) {
        result.route.steps[i].planner = 1;
      }
    }
    std::string note;
    if (outcome.looped && !repaired) {
      note = "the greedy " + name + " policy loops after " +
             std::to_string(learned_steps) + " steps (use --repair to finish with tsp)";
    } else if (outcome.stopped) {
      note = "stopped before finishing";
    } else if (!env.done() && !repaired) {
      note = "the greedy policy stopped";
    }
    if (repaired) {
      note = "repaired: " + name + " flew " + std::to_string(learned_steps) + " steps, tsp " +
             std::to_string(result.route.steps.size() - learned_steps);
    }
    if (!search_note.empty()) note = note.empty() ? search_note : search_note + "; " + note;
    // The status stays planResultOf's: a looped rollout ended before the environment did, so its
    // route is already incomplete.
    finishResult(result, note, started);
    return result;
  }

 private:
  // --search rollout:K on a map the model serves without windows: the base flight is what plan
  // flies without a search (the general model's one window per level with A* nudges, or the
  // plain greedy policy), and the search improves on it (rollout_search.h).
  PlanResult planWithRollouts(const PlanningProblem& problem, const ObservationBuilder& builder,
                              const LoadedModel& model, int max_side, const StopCondition& stop,
                              std::chrono::steady_clock::time_point started) const {
    const std::string name = algorithmName(algorithm_);
    const grid::TaskMap& map = *problem.map;
    const HierarchyPlan plan = hierarchyPlanFor(map, max_side, problem.settings.hierarchy);
    const Agent& agent = *model.agent;
    const double tau = model.plan_tau;
    const BaseFlight base = [&](Environment& env, std::vector<StepSource>& sources) {
      const std::size_t before = env.trajectory().size();
      if (max_side > 0) {
        const HierarchicalOutcome flown =
            flyHierarchically(env, builder, agent, tau, plan.settings, false, stop);
        sources.insert(sources.end(), flown.sources.begin() + static_cast<long>(before),
                       flown.sources.end());
      } else {
        greedyRollout(env, builder, agent, tau, stop);
        for (std::size_t i = before; i < env.trajectory().size(); ++i) {
          sources.push_back(env.trajectory()[i].to_station ? StepSource::Station
                                                           : StepSource::Policy);
        }
      }
    };
    const Environment start(map, problem.settings, problem.seed);
    RolloutSearchStats stats;
    RolloutSearchResult found =
        rolloutSearch(start, builder, agent, tau, options_.rollout_candidates, base, stop, &stats,
                      problem.progress);
    Environment& env = *found.flight;
    std::vector<StepSource>& sources = found.sources;
    const std::size_t searched_steps = env.trajectory().size();
    if (options_.repair && !env.done() && !stop.shouldStop()) repairWithTsp(env, stop);
    sources.resize(env.trajectory().size(), StepSource::Fallback);
    PlanResult result = planResultOf(env, name, problem, started, false);
    const int nudged = labelSources(result.route, sources, name)[1];
    std::string note = "rollout search (" + std::to_string(options_.rollout_candidates) +
                       " moves a decision, " + std::to_string(stats.rollouts) +
                       " policy flights): " + std::to_string(stats.improvements) +
                       " improvements on the policy's own flight";
    if (nudged > 0) {
      note += "; a* flew " + std::to_string(nudged) + " steps where the policy stalled";
    }
    if (env.trajectory().size() > searched_steps) note += "; then repaired by tsp";
    if (stop.shouldStop()) note += "; stopped before finishing";
    finishResult(result, note, started);
    return result;
  }

  PlanResult planHierarchically(const PlanningProblem& problem, const ObservationBuilder& builder,
                                const LoadedModel& model, const HierarchyPlan& plan,
                                const StopCondition& stop,
                                std::chrono::steady_clock::time_point started) const {
    const std::string name = algorithmName(algorithm_);
    const HierarchySettings& hierarchy = plan.settings;
    Environment env(*problem.map, problem.settings, problem.seed);
    const HierarchicalOutcome outcome =
        flyHierarchically(env, builder, *model.agent, model.plan_tau, hierarchy, plan.transits,
                          stop, problem.progress);
    std::vector<StepSource> sources = outcome.sources;
    const std::size_t hierarchical_steps = env.trajectory().size();
    if (options_.repair && !env.done() && !stop.shouldStop()) repairWithTsp(env, stop);
    sources.resize(env.trajectory().size(), StepSource::Fallback);

    PlanResult result = planResultOf(env, name, problem, started, false);
    const std::array<int, kStepSources> count = labelSources(result.route, sources, name);
    std::string note;
    if (plan.transits || count[1] + count[2] > 0) {
      const auto percent = [&](int of) {
        return std::to_string(of > 0 ? (100 * count[0] + of / 2) / of : 0) + " %";
      };
      const int chosen = count[0] + count[1] + count[2];  // the steps not flown to a station
      note = (plan.transits ? "hierarchical (" + std::to_string(outcome.windows) + " windows of " +
                                  std::to_string(hierarchy.window) + " cells a side): "
                            : std::string()) +
             name + " flew " + std::to_string(count[0]) + " steps (" + percent(chosen) +
             " of those not flown to a station, " + percent(chosen - outcome.station_returns) +
             " of those not flown to or from one), a* " + std::to_string(count[1]) + " (" +
             std::to_string(outcome.station_returns) + " back from a station, " +
             std::to_string(outcome.nudges) + " nudges where the policy stalled), tsp " +
             std::to_string(count[2]) + " (" + std::to_string(outcome.fallback_windows) +
             (outcome.fallback_windows == 1 ? " window" : " windows") + "), station trips " +
             std::to_string(count[3]);
      if (env.trajectory().size() > hierarchical_steps) note += "; then repaired by tsp";
      if (plan.transits && (options_.rollout_candidates > 0 || options_.beam_width > 0)) {
        note += "; --search is not used on a map larger than the model's " +
                std::to_string(generalModelMaxSide(model.meta)) +
                " cells a side: each window is flown greedily";
      }
    }
    if (outcome.stopped)
      note += note.empty() ? "stopped before finishing" : "; stopped before finishing";
    finishResult(result, note, started);
    return result;
  }

  Algorithm algorithm_;
  PlannerOptions options_;
};

}  // namespace

void registerLearnedPlanners() {
  for (const std::string& name : algorithmNames()) {
    const Algorithm algorithm = parseAlgorithm(name);
    registerPlanner(
        name,
        [algorithm, name](const PlannerOptions& options) -> std::unique_ptr<Planner> {
          PlannerOptions chosen = options;
          // Without --model, the shipped general model, where there is one.
          if (chosen.model_path.empty()) chosen.model_path = shippedModelPath(algorithm);
          if (chosen.model_path.empty()) {
            throw InputError("--algo " + name +
                             " needs a trained model (train one with hcpp train)");
          }
          return std::make_unique<LearnedPlanner>(algorithm, chosen);
        },
        /*learned=*/true);
  }
}

}  // namespace hcpp::planner::rl

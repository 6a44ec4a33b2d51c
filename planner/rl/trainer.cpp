#include "planner/rl/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <memory>
#include <random>
#include <sstream>

#include "grid/atomic_file.h"
#include "grid/errors.h"
#include "grid/route.h"
#include "planner/coverage_bound.h"
#include "planner/environment.h"
#include "planner/rl/agent.h"
#include "planner/rl/model_file.h"
#include "planner/rl/replay_buffer.h"
#include "planner/rl/rollout.h"

namespace hcpp::planner::rl {

namespace {

using Clock = std::chrono::steady_clock;

// Time-limit endings (T_max, N_max) are truncations: the state still has a future, so the
// n-step target bootstraps from it. Everything else really ends the episode.
bool isTerminal(Termination t) {
  return t != Termination::None && t != Termination::StepLimit && t != Termination::NoProgress;
}

nlohmann::json recordJson(const EpisodeRecord& r) {
  return {{"episode", r.episode},
          {"end_step", r.end_step},
          {"reward", r.reward},
          {"steps", r.steps},
          {"path_length", r.path_length},
          {"coverage", r.coverage},
          {"efficiency", r.efficiency},
          {"redundancy", r.redundancy},
          {"epsilon", r.epsilon},
          {"tau", r.tau},
          {"loss", r.loss},
          {"expert_entropy", r.expert_entropy},
          {"termination", r.termination}};
}

EpisodeRecord recordFromJson(const nlohmann::json& j) {
  EpisodeRecord r;
  r.episode = j.at("episode");
  r.end_step = j.at("end_step");
  r.reward = j.at("reward");
  r.steps = j.at("steps");
  r.path_length = j.at("path_length");
  r.coverage = j.at("coverage");
  r.efficiency = j.at("efficiency");
  r.redundancy = j.at("redundancy");
  r.epsilon = j.at("epsilon");
  r.tau = j.at("tau");
  r.loss = j.at("loss");
  r.expert_entropy = j.at("expert_entropy");
  r.termination = j.at("termination");
  return r;
}

nlohmann::json diagnosticJson(const DiagnosticRecord& d) {
  nlohmann::json groups = nlohmann::json::array();
  for (const auto& [name, norm] : d.grad_groups) groups.push_back({name, norm});
  return {{"step", d.step},         {"updates", d.updates},
          {"epsilon", d.epsilon},   {"tau", d.tau},
          {"loss", d.loss},         {"td_abs", d.td_abs},
          {"q_mean", d.q_mean},     {"q_abs_max", d.q_abs_max},
          {"target_mean", d.target_mean}, {"grad_norm", d.grad_norm},
          {"gate_entropy", d.gate_entropy}, {"usage", d.usage},
          {"grad_groups", groups},  {"jump_share", d.jump_share}};
}

DiagnosticRecord diagnosticFromJson(const nlohmann::json& j) {
  DiagnosticRecord d;
  d.step = j.at("step");
  d.updates = j.at("updates");
  d.epsilon = j.at("epsilon");
  d.tau = j.at("tau");
  d.loss = j.at("loss");
  d.td_abs = j.at("td_abs");
  d.q_mean = j.at("q_mean");
  d.q_abs_max = j.at("q_abs_max");
  d.target_mean = j.at("target_mean");
  d.grad_norm = j.at("grad_norm");
  d.gate_entropy = j.at("gate_entropy");
  d.usage = j.at("usage").get<std::vector<double>>();
  for (const auto& g : j.at("grad_groups")) d.grad_groups.emplace_back(g.at(0), g.at(1));
  d.jump_share = j.at("jump_share");
  return d;
}

// Sums of LearnStats over a diagnostics window; record() turns them into means.
struct DiagnosticWindow {
  int updates = 0;
  long steps = 0;
  long jumps = 0;
  DiagnosticRecord sum;
  void add(const LearnStats& s, const std::vector<std::pair<std::string, double>>& groups) {
    ++updates;
    sum.loss += s.loss;
    sum.td_abs += s.td_abs;
    sum.q_mean += s.q_mean;
    sum.q_abs_max = std::max(sum.q_abs_max, s.q_abs_max);
    sum.target_mean += s.target_mean;
    sum.grad_norm += s.grad_norm;
    sum.gate_entropy += s.gate_entropy;
    if (sum.usage.size() < s.usage.size()) sum.usage.resize(s.usage.size(), 0.0);
    for (std::size_t e = 0; e < s.usage.size(); ++e) sum.usage[e] += s.usage[e];
    if (sum.grad_groups.empty()) {
      sum.grad_groups = groups;
    } else {
      for (std::size_t g = 0; g < groups.size() && g < sum.grad_groups.size(); ++g) {
        sum.grad_groups[g].second += groups[g].second;
      }
    }
  }
  DiagnosticRecord record(long step, long total_updates, double epsilon, double tau) const {
    DiagnosticRecord d = sum;
    const double n = updates > 0 ? updates : 1;
    d.step = step;
    d.updates = total_updates;
    d.epsilon = epsilon;
    d.tau = tau;
    d.loss /= n;
    d.td_abs /= n;
    d.q_mean /= n;
    d.target_mean /= n;
    d.grad_norm /= n;
    d.gate_entropy /= n;
    for (double& u : d.usage) u /= n;
    for (auto& g : d.grad_groups) g.second /= n;
    d.jump_share = steps > 0 ? double(jumps) / steps : 0.0;
    return d;
  }
};

nlohmann::json metricsJson(const grid::Route& route, long step, double tau) {
  const grid::RouteMetrics& m = route.metrics;
  return {{"step", step},
          {"tau", tau},
          {"complete", route.status == grid::RouteStatus::Complete},
          {"path_length", m.path_length},
          {"covered", m.covered},
          {"coverage_rate", m.coverage_rate},
          {"coverage_efficiency", m.coverage_efficiency},
          {"redundancy_rate", m.redundancy_rate},
          {"recharges", m.recharges}};
}

// One map DQfD demonstrates on, and the seed its episode resets with.
struct DemoSource {
  const grid::TaskMap* map = nullptr;
  std::uint64_t seed = 0;
  PlannerSettings settings;
};

// DQfD's demonstrations: the tsp tour of each source map from its episode's start, flown once in
// a fresh environment into a replay of its own with the trainer's n-step returns and reward scale.
std::unique_ptr<ReplayBuffer> tspDemonstrations(const std::vector<DemoSource>& sources,
                                                const AgentSpec& spec,
                                                const ObservationSettings& observation,
                                                const StopCondition& stop) {
  const TrainingSettings& t = spec.training;
  std::vector<std::vector<grid::Move>> tours(sources.size());
  int frames = 0;
  for (std::size_t s = 0; s < sources.size() && !stop.shouldStop(); ++s) {
    Environment tour(*sources[s].map, sources[s].settings, sources[s].seed);
    tour.reset(sources[s].seed);
    repairWithTsp(tour, StopCondition(), &tours[s]);
    frames += static_cast<int>(tours[s].size()) + 1;
  }
  auto demos = std::make_unique<ReplayBuffer>(spec.shape, std::max(1, frames), spec.frames());
  Observation obs;
  Frame frame;
  std::deque<PendingStep> pending;
  std::vector<Transition> ready;
  for (std::size_t s = 0; s < sources.size() && !stop.shouldStop(); ++s) {
    const ObservationBuilder builder(*sources[s].map, observation);
    Environment env(*sources[s].map, sources[s].settings, sources[s].seed);
    env.reset(sources[s].seed);
    const auto observe = [&] {
      builder.build(env, obs);
      quantise(obs, validMoveMask(env), frame);
    };
    observe();
    std::int64_t current = demos->addFrame(frame, true);
    pending.clear();
    const std::vector<grid::Move>& moves = tours[s];
    for (std::size_t i = 0; i < moves.size() && !env.done(); ++i) {
      const StepResult r = env.step(moves[i]);
      observe();
      const std::int64_t next = demos->addFrame(frame, false);
      pending.push_back({current, static_cast<int>(moves[i]), r.reward * t.reward_scale});
      ready.clear();
      takeReadyTransitions(pending, next, t.n_step, t.gamma, r.done,
                           r.done && isTerminal(r.termination), ready);
      for (const Transition& one : ready) demos->addTransition(one);
      current = next;
    }
  }
  if (demos->size() == 0 && !stop.shouldStop()) {
    throw PlanningError("training.demo_share: the tsp planner found no move to demonstrate on "
                        "this map");
  }
  return demos;
}

// What identifies a stream of training maps (its checkpoint must resume on the same one).
nlohmann::json generatorJson(const MapGeneratorOptions& g) {
  return {{"size", {g.min_size, g.max_size}},
          {"levels", {g.min_levels, g.max_levels}},
          {"task_cells", {g.min_task, g.max_task}},
          {"extra_fields", g.max_extra_fields},
          {"obstacles", g.max_obstacles},
          {"stations", {g.min_stations, g.max_stations}},
          {"station_in_corner", g.station_in_corner},
          {"random_start", g.random_start},
          {"cell_size", g.cell_size}};
}

std::string streamSignature(const MapStream& m) {
  // The generator's keys and the stream's side by side (one flat object, as checkpoints hold it).
  nlohmann::json j = generatorJson(m.generator);
  j["first_seed"] = m.first_seed;
  j["validation_maps"] = m.validation_maps;
  j["validation_seed"] = m.validation_seed;
  j["demo_maps"] = m.demo_maps;
  if (m.alternate) {
    j["alternate"] = {{"generator", generatorJson(m.alternate_generator)},
                      {"units", m.alternate_units}};
  }
  return j.dump();
}

// The map stream's greedy evaluation, summed over the validation maps: how many the policy
// completes, cells covered, and the mean of its path length over tsp's on the completed ones.
struct ValidationMap {
  grid::TaskMap map;
  PlannerSettings settings;
  int tsp_length = 0;
};

nlohmann::json validationJson(long step, double tau, int complete, int maps, int covered,
                              double length_ratio, double efficiency) {
  return {{"step", step},
          {"tau", tau},
          {"complete", complete == maps},
          {"complete_maps", complete},
          {"maps", maps},
          {"covered", covered},
          {"length_ratio", length_ratio},
          {"coverage_efficiency", efficiency}};
}

// More maps completed, then shorter routes against tsp on them, then more cells covered. (Cells
// covered before length: a generated map can have cells no route reaches, and what a policy
// covers of it says little, so run 1 kept its step-40 000 policy for 853 cells against 1.07 x.)
bool betterValidation(const nlohmann::json& a, const nlohmann::json& b) {
  if (b.is_null()) return true;
  if (a["complete_maps"] != b["complete_maps"]) {
    return a["complete_maps"].get<int>() > b["complete_maps"].get<int>();
  }
  const double ra = a["length_ratio"].get<double>(), rb = b["length_ratio"].get<double>();
  if (std::abs(ra - rb) > 1e-9) return ra < rb;
  return a["covered"].get<int>() >= b["covered"].get<int>();
}

// Complete beats incomplete, then more coverage, then higher efficiency.
bool better(const nlohmann::json& a, const nlohmann::json& b) {
  if (b.is_null()) return true;
  if (a["complete"] != b["complete"]) return a["complete"].get<bool>();
  if (a["covered"] != b["covered"]) return a["covered"].get<int>() > b["covered"].get<int>();
  return a["coverage_efficiency"].get<double>() >= b["coverage_efficiency"].get<double>();
}

}  // namespace

TrainResult train(const TrainRequest& request, const StopCondition& stop,
                  const TrainCallbacks& callbacks) {
  if (!request.map && !request.stream) throw InputError("train: no map");
  const MapStream* stream = request.stream;
  const Clock::time_point started = Clock::now();
  // What the checkpoint must match: the training map, or the stream's signature.
  const std::string training_checksum =
      stream ? "stream " + streamSignature(*stream) : grid::taskMapChecksum(*request.map);
  // The current episode's map: the one training map, or the stream's map of this episode.
  std::unique_ptr<grid::TaskMap> generated;
  // Stream map i (episode, validation or demonstration index i) is of the alternate kind when
  // i is odd and the stream alternates.
  const auto alternateKind = [&](long i) { return stream && stream->alternate && i % 2 == 1; };
  const auto kindGenerator = [&](long i) -> const MapGeneratorOptions& {
    return alternateKind(i) ? stream->alternate_generator : stream->generator;
  };
  const auto kindSettings = [&](long i) {
    PlannerSettings settings = request.planner;
    if (alternateKind(i)) settings.energy.units = stream->alternate_units;
    return settings;
  };
  const auto streamMap = [&](long e) {
    return generatePaperLikeMap(kindGenerator(e),
                                stream->first_seed + static_cast<std::uint64_t>(e));
  };
  if (stream) generated = std::make_unique<grid::TaskMap>(streamMap(0));
  const grid::TaskMap* map = stream ? generated.get() : request.map;

  AgentSpec spec;
  ObservationSettings observation = request.observation;
  nlohmann::json resume_meta;
  // A model fine-tuned from a general one still serves other maps: it keeps what that one was
  // trained for (and so plans larger maps window by window).
  nlohmann::json inherited_trained_for;
  if (!request.resume_path.empty()) {
    resume_meta = nlohmann::json::parse(Agent::readMeta(request.resume_path), nullptr, false);
    if (resume_meta.is_discarded() || !resume_meta.contains("checkpoint")) {
      throw InputError("--resume " + request.resume_path + ": not an hcpp training checkpoint");
    }
    specFromMeta(resume_meta, request.resume_path, spec, observation);
    if (resume_meta.contains("trained_for") && !stream) {
      inherited_trained_for = resume_meta["trained_for"];
    }
    if (resume_meta["checkpoint"].value("map_checksum", "") != training_checksum) {
      throw InputError("--resume " + request.resume_path +
                       (stream ? ": the checkpoint was trained on another map stream"
                               : ": the checkpoint was trained on another map"));
    }
  } else {
    spec.algorithm = request.algorithm;
    spec.network = request.rl.network;
    spec.training = request.rl.training;
    if (!request.init_path.empty()) {
      const nlohmann::json init_meta =
          nlohmann::json::parse(Agent::readMeta(request.init_path), nullptr, false);
      if (init_meta.is_discarded()) {
        throw InputError("--init " + request.init_path + ": not an hcpp model");
      }
      AgentSpec init_spec;
      specFromMeta(init_meta, "--init " + request.init_path, init_spec, observation);
      if (init_spec.algorithm != request.algorithm) {
        throw InputError("--init " + request.init_path + ": the model was trained with " +
                         algorithmName(init_spec.algorithm) + ", not " +
                         algorithmName(request.algorithm));
      }
      spec.network = init_spec.network;
      if (init_meta.contains("trained_for")) inherited_trained_for = init_meta["trained_for"];
    }
  }
  if (request.steps > 0) spec.training.steps = static_cast<int>(request.steps);
  spec.device = request.device;
  const TrainingSettings& t = spec.training;
  if (stream && observation.mode != "general") {
    throw InputError(
        "training on generated maps needs observation.mode=general (the same "
        "inputs on every map); set it with --set observation.mode=general");
  }
  auto builder = std::make_unique<ObservationBuilder>(*map, observation);
  spec.shape = builder->shape();
  if (t.batch_size > t.replay_capacity) {
    throw InputError("training.batch_size " + std::to_string(t.batch_size) +
                     " is larger than training.replay_capacity");
  }

  auto env = std::make_unique<Environment>(*map, kindSettings(0), request.seed);
  Agent agent(spec, request.seed);
  if (resume_meta.is_null() && !request.init_path.empty())
    agent.loadModelWeights(request.init_path);
  ReplayBuffer replay(spec.shape, t.replay_capacity, spec.frames());
  std::unique_ptr<ReplayBuffer> demos;
  if (t.demo_share > 0) {
    std::vector<DemoSource> sources;
    std::vector<grid::TaskMap> demo_maps;
    if (stream) {
      demo_maps.reserve(std::max(1, stream->demo_maps));
      for (int e = 0; e < std::max(1, stream->demo_maps); ++e) demo_maps.push_back(streamMap(e));
      for (std::size_t e = 0; e < demo_maps.size(); ++e) {
        sources.push_back({&demo_maps[e], request.seed + e, kindSettings(static_cast<long>(e))});
      }
    } else {
      sources.push_back({map, request.seed, request.planner});
    }
    demos = tspDemonstrations(sources, spec, observation, stop);
  }
  // The stream's validation maps with their tsp lengths, made once.
  std::vector<ValidationMap> validation;
  if (stream) {
    for (int i = 0; i < stream->validation_maps && !stop.shouldStop(); ++i) {
      ValidationMap v{generatePaperLikeMap(kindGenerator(i),
                                           stream->validation_seed + static_cast<std::uint64_t>(i)),
                      kindSettings(i), 0};
      Environment tour(v.map, v.settings, request.seed);
      tour.reset(request.seed);
      repairWithTsp(tour, StopCondition());
      v.tsp_length = tour.toRoute("tsp").metrics.path_length;
      validation.push_back(std::move(v));
    }
  }
  const int demo_count =
      demos ? std::clamp(static_cast<int>(std::lround(t.demo_share * t.batch_size)), 1,
                         t.batch_size)
            : 0;
  std::mt19937_64 rng(request.seed * 0x9E3779B97F4A7C15ull + 1);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const long total = t.steps;
  int reachable = reachableTaskCells(*env);
  // The early stop needs the bound only when it is on; on a large map the bound costs a search.
  // A stream has no one bound: it trains its steps.
  const int bound_moves = t.stop_at_bound > 0 && !stream ? coverageBound(*map).min_moves : 0;
  const bool diagnostics = request.diagnostics_every > 0;
  DiagnosticWindow window;

  TrainResult result;
  long step = 0, episode = 0, updates = 0;
  double earlier_seconds = 0;
  nlohmann::json best = nullptr;
  std::string best_weights;
  double best_tau = t.tau_min;

  // The current episode.
  FrameHistory history(spec.frames());
  Observation obs;
  Frame frame;
  StateBatch state;
  std::deque<PendingStep> pending;
  std::vector<Transition> ready;
  std::vector<int> episode_actions;
  std::int64_t current_frame = 0;
  double episode_reward = 0, episode_loss = 0, episode_entropy = 0;
  int episode_updates = 0;

  const auto observe = [&] {
    builder->build(*env, obs);
    quantise(obs, validMoveMask(*env), frame);
  };
  // A stream's episode flies a map of its own.
  const auto loadEpisodeMap = [&] {
    if (!stream) return;
    generated = std::make_unique<grid::TaskMap>(streamMap(episode));
    map = generated.get();
    builder = std::make_unique<ObservationBuilder>(*map, observation);
    env = std::make_unique<Environment>(*map, kindSettings(episode), request.seed);
    reachable = reachableTaskCells(*env);
  };
  const auto beginEpisode = [&] {
    loadEpisodeMap();
    env->reset(request.seed + static_cast<std::uint64_t>(episode));
    observe();
    current_frame = replay.addFrame(frame, true);
    history.reset(frame);
    pending.clear();
    episode_actions.clear();
    episode_reward = episode_loss = episode_entropy = 0;
    episode_updates = 0;
  };

  if (!resume_meta.is_null()) {
    Blobs blobs;
    agent.loadCheckpoint(request.resume_path, blobs);
    for (const auto& [name, bytes] : blobs) {
      if (name == "replay") replay.deserialize(bytes);
      if (name == "best_weights") best_weights.assign(bytes.begin(), bytes.end());
    }
    const nlohmann::json& c = resume_meta["checkpoint"];
    step = c.at("step");
    episode = c.at("episode");
    updates = c.at("updates");
    earlier_seconds = c.value("seconds", 0.0);
    best = c.value("best", nlohmann::json());
    best_tau = c.value("best_tau", t.tau_min);
    std::istringstream(c.at("rng").get<std::string>()) >> rng;
    for (const auto& r : c.at("history")) result.history.push_back(recordFromJson(r));
    if (c.contains("diagnostics")) {
      for (const auto& d : c["diagnostics"]) result.diagnostics.push_back(diagnosticFromJson(d));
      const nlohmann::json& w = c["diag_window"];
      window.updates = w.at("updates");
      window.steps = w.at("steps");
      window.jumps = w.at("jumps");
      window.sum = diagnosticFromJson(w.at("sum"));
    }
    // Re-fly the unfinished episode: the environment is deterministic given seed and moves.
    loadEpisodeMap();
    env->reset(request.seed + static_cast<std::uint64_t>(episode));
    observe();
    history.reset(frame);
    for (int a : c.at("episode_actions")) {
      env->step(static_cast<grid::Move>(a));
      observe();
      history.push(frame);
      episode_actions.push_back(a);
    }
    current_frame = c.at("current_frame");
    for (const auto& p : c.at("pending")) pending.push_back({p.at(0), p.at(1), p.at(2)});
    episode_reward = c.at("episode_reward");
    episode_loss = c.at("episode_loss");
    episode_entropy = c.at("episode_entropy");
    episode_updates = c.at("episode_updates");
  } else {
    beginEpisode();
  }
  const long first_step = step;

  const auto elapsed = [&] {
    return std::chrono::duration<double>(Clock::now() - started).count();
  };
  const auto baseMeta = [&] {
    nlohmann::json meta = modelMeta(spec, observation);
    if (stream) {
      // What a general model was trained for: plan-time checks read "trained_for".
      const MapGeneratorOptions& g = stream->generator;
      meta["map_stream"] = nlohmann::json::parse(streamSignature(*stream));
      const int max_side = stream->alternate
                               ? std::max(g.max_size, stream->alternate_generator.max_size)
                               : g.max_size;
      meta["trained_for"] = {{"max_side", max_side},
                             {"levels", {g.min_levels, g.max_levels}},
                             {"stations", {g.min_stations, g.max_stations}},
                             {"task_cells", {g.min_task, g.max_task}}};
    } else {
      meta["map"] = {{"path", request.map_path},
                     {"checksum", training_checksum},
                     {"rows", map->rows()},
                     {"cols", map->cols()},
                     {"levels", map->levels()}};
      if (!inherited_trained_for.is_null()) meta["trained_for"] = inherited_trained_for;
    }
    meta["seed"] = request.seed;
    return meta;
  };
  Clock::time_point last_checkpoint = Clock::now();
  const auto writeCheckpoint = [&] {
    if (request.checkpoint_path.empty()) return;
    nlohmann::json meta = baseMeta();
    nlohmann::json records = nlohmann::json::array();
    for (const EpisodeRecord& r : result.history) records.push_back(recordJson(r));
    nlohmann::json pending_json = nlohmann::json::array();
    for (const PendingStep& p : pending) pending_json.push_back({p.frame, p.action, p.reward});
    nlohmann::json diagnostic_records = nlohmann::json::array();
    for (const DiagnosticRecord& d : result.diagnostics) {
      diagnostic_records.push_back(diagnosticJson(d));
    }
    std::ostringstream rng_text;
    rng_text << rng;
    meta["checkpoint"] = {{"step", step},
                          {"episode", episode},
                          {"updates", updates},
                          {"seconds", earlier_seconds + elapsed()},
                          {"map_checksum", training_checksum},
                          {"rng", rng_text.str()},
                          {"history", records},
                          {"episode_actions", episode_actions},
                          {"current_frame", current_frame},
                          {"pending", pending_json},
                          {"episode_reward", episode_reward},
                          {"episode_loss", episode_loss},
                          {"episode_entropy", episode_entropy},
                          {"episode_updates", episode_updates},
                          {"best", best},
                          {"best_tau", best_tau},
                          {"diagnostics", diagnostic_records},
                          {"diag_window",
                           {{"updates", window.updates},
                            {"steps", window.steps},
                            {"jumps", window.jumps},
                            {"sum", diagnosticJson(window.sum)}}}};
    Blobs blobs;
    blobs.emplace_back("replay", replay.serialize());
    blobs.emplace_back("best_weights",
                       std::vector<std::uint8_t>(best_weights.begin(), best_weights.end()));
    grid::writeAtomically(request.checkpoint_path, [&](const std::string& temp) {
      agent.saveCheckpoint(temp, meta.dump(), blobs);
    });
    if (callbacks.checkpoint) callbacks.checkpoint(request.checkpoint_path);
  };
  const auto evaluateStream = [&] {
    const double tau = tauAt(t, step);
    int complete = 0, covered = 0;
    double ratio_sum = 0, efficiency_sum = 0;
    for (const ValidationMap& v : validation) {
      const ObservationBuilder eval_builder(v.map, observation);
      Environment eval_env(v.map, v.settings, request.seed);
      greedyRollout(eval_env, eval_builder, agent, tau, StopCondition());
      const grid::Route route = eval_env.toRoute(algorithmName(spec.algorithm));
      covered += route.metrics.covered;
      efficiency_sum += route.metrics.coverage_efficiency;
      if (route.status == grid::RouteStatus::Complete) {
        ++complete;
        ratio_sum += double(route.metrics.path_length) / std::max(1, v.tsp_length);
      }
    }
    const int maps = static_cast<int>(validation.size());
    const nlohmann::json metrics =
        validationJson(step, tau, complete, maps, covered, complete > 0 ? ratio_sum / complete : 0,
                       maps > 0 ? efficiency_sum / maps : 0);
    if (betterValidation(metrics, best)) {
      best = metrics;
      best_weights = agent.exportWeights();
      best_tau = tau;
    }
  };
  const auto evaluate = [&] {
    if (stream) {
      evaluateStream();
      return;
    }
    Environment eval_env(*map, request.planner, request.seed);
    const double tau = tauAt(t, step);
    greedyRollout(eval_env, *builder, agent, tau, StopCondition());
    const nlohmann::json metrics =
        metricsJson(eval_env.toRoute(algorithmName(spec.algorithm)), step, tau);
    if (better(metrics, best)) {
      best = metrics;
      best_weights = agent.exportWeights();
      best_tau = tau;
    }
    if (bound_moves > 0 && metrics["complete"].get<bool>() &&
        metrics["path_length"].get<int>() <= t.stop_at_bound * bound_moves) {
      result.stopped_at_bound = true;
    }
  };

  Batch batch;
  Clock::time_point last_progress = Clock::now() - std::chrono::seconds(1);
  int pretrain_updates = 0, pretrain_total = 0;
  Clock::time_point steps_started = Clock::now();
  const auto reportProgress = [&](bool force) {
    if (!callbacks.progress) return;
    const Clock::time_point now = Clock::now();
    if (!force && now - last_progress < std::chrono::milliseconds(250)) return;
    last_progress = now;
    TrainProgress p;
    p.step = step;
    p.total = total;
    p.episode = episode;
    // The rate of environment steps, so not counting the pre-training before the first one.
    const double seconds = std::chrono::duration<double>(now - steps_started).count();
    p.steps_per_second = seconds > 0 ? (step - first_step) / seconds : 0;
    p.eta_seconds = p.steps_per_second > 0 ? (total - step) / p.steps_per_second : 0;
    const std::size_t n = std::min<std::size_t>(20, result.history.size());
    for (std::size_t i = result.history.size() - n; i < result.history.size(); ++i) {
      p.mean_reward += result.history[i].reward / n;
    }
    p.coverage = result.history.empty() ? 0 : result.history.back().coverage;
    p.epsilon = epsilonAt(t, episode, step);
    p.tau = tauAt(t, step);
    p.pretrain_updates = pretrain_updates;
    p.pretrain_total = pretrain_total;
    p.best_efficiency = best.is_null() || !best["complete"].get<bool>()
                            ? 0
                            : best["coverage_efficiency"].get<double>();
    if (stream) {
      p.validation_maps = static_cast<int>(validation.size());
      p.validation_complete = best.is_null() ? -1 : best["complete_maps"].get<int>();
    }
    callbacks.progress(p);
  };

  if (demos && step == 0 && updates == 0) {
    // DQfD's pre-training: the demonstrations alone, the target copied as often per update as
    // during training, so the first episodes already follow the tour.
    const int copy_every = std::max(1, t.target_update / t.train_every);
    pretrain_total = t.demo_pretrain;
    for (int i = 0; i < t.demo_pretrain && !stop.shouldStop(); ++i) {
      demos->sample(t.batch_size, rng, batch);
      batch.demonstrations = t.batch_size;
      agent.learn(batch, tauAt(t, 0));
      ++updates;
      if (updates % copy_every == 0) agent.copyToTarget();
      pretrain_updates = i + 1;
      reportProgress(false);
    }
    pretrain_total = 0;
    agent.copyToTarget();
    steps_started = Clock::now();
  }

  // Fine-tuning: the model it starts from is the first candidate, so the result is never a
  // policy that evaluates worse than it.
  if (!request.init_path.empty() && resume_meta.is_null() && request.eval_every > 0) evaluate();

  while (step < total && !result.stopped_at_bound) {
    if (stop.shouldStop()) {
      result.interrupted = true;
      break;
    }
    const double epsilon = epsilonAt(t, episode, step);
    const double tau = tauAt(t, step);
    const std::uint8_t mask = t.mask_invalid ? frame.valid_mask : std::uint8_t(0xff);
    int action;
    if (uniform(rng) < epsilon) {
      // Eq. 1: with probability epsilon a random move (among the valid ones when masking).
      int choices[kActions];
      int count = 0;
      for (int a = 0; a < kActions; ++a) {
        if ((mask >> a) & 1) choices[count++] = a;
      }
      action = count > 0 ? choices[std::uniform_int_distribution<int>(0, count - 1)(rng)] : 0;
    } else {
      history.toState(state);
      action = agent.greedyAction(state, t.mask_invalid ? frame.valid_mask : 0, tau);
    }
    StepResult r = env->step(static_cast<grid::Move>(action));
    ++step;
    ++window.steps;
    if (r.moves > 1) ++window.jumps;
    episode_actions.push_back(action);
    // The training-only limits (training.t_max, training.n_max) truncate like T_max / N_max.
    bool cut = false;
    if (!r.done && ((t.t_max > 0 && static_cast<int>(episode_actions.size()) >= t.t_max) ||
                    (t.n_max > 0 && env->stepsSinceCover() >= t.n_max))) {
      r.done = true;
      r.termination = Termination::StepLimit;
      cut = true;
    }
    episode_reward += r.reward;
    observe();
    const std::int64_t next_frame = replay.addFrame(frame, false);
    history.push(frame);
    pending.push_back({current_frame, action, r.reward * t.reward_scale});
    const bool terminal = r.done && isTerminal(r.termination);
    ready.clear();
    takeReadyTransitions(pending, next_frame, t.n_step, t.gamma, r.done, terminal, ready);
    for (const Transition& ready_one : ready) replay.addTransition(ready_one);
    current_frame = next_frame;

    if (step >= t.warmup_steps && step % t.train_every == 0 && replay.size() >= t.batch_size) {
      if (demo_count > 0) {
        demos->sample(demo_count, rng, batch);  // first: Batch::demonstrations counts from 0
        replay.sample(t.batch_size - demo_count, rng, batch, /*append=*/true);
      } else {
        replay.sample(t.batch_size, rng, batch);
      }
      batch.demonstrations = demo_count;
      const LearnStats stats = agent.learn(batch, tau, diagnostics);
      ++updates;
      if (diagnostics) {
        window.add(stats, agent.gradientNorms());
        if (window.updates >= request.diagnostics_every) {
          result.diagnostics.push_back(window.record(step, updates, epsilon, tau));
          window = DiagnosticWindow();
        }
      }
      episode_loss += stats.loss;
      episode_entropy += stats.expert_entropy;
      ++episode_updates;
    }
    if (t.polyak <= 0 && step % t.target_update == 0) agent.copyToTarget();

    if (r.done) {
      const grid::Route route = env->toRoute(algorithmName(spec.algorithm));
      EpisodeRecord rec;
      rec.episode = episode;
      rec.end_step = step;
      rec.reward = episode_reward;
      rec.steps = static_cast<int>(episode_actions.size());
      rec.path_length = route.metrics.path_length;
      rec.coverage = reachable > 0 ? double(coveredCells(*env)) / reachable : 1.0;
      rec.efficiency = route.metrics.coverage_efficiency;
      rec.redundancy = route.metrics.redundancy_rate;
      rec.epsilon = epsilon;
      rec.tau = tau;
      rec.loss = episode_updates ? episode_loss / episode_updates : 0;
      rec.expert_entropy = episode_updates ? episode_entropy / episode_updates : 0;
      rec.termination = cut ? "train_limit" : terminationName(r.termination);
      result.history.push_back(rec);
      if (callbacks.episode) callbacks.episode(rec);
      ++episode;
      beginEpisode();
    }
    if (request.eval_every > 0 && step % request.eval_every == 0) evaluate();
    const bool checkpoint_due =
        (t.checkpoint_every > 0 && step % t.checkpoint_every == 0) ||
        (t.checkpoint_minutes > 0 &&
         std::chrono::duration<double>(Clock::now() - last_checkpoint).count() >=
             60.0 * t.checkpoint_minutes);
    if (checkpoint_due && step < total && !result.stopped_at_bound) {
      writeCheckpoint();
      last_checkpoint = Clock::now();
    }
    reportProgress(false);
  }
  if (result.interrupted) writeCheckpoint();
  if (request.eval_every > 0 && step % request.eval_every != 0 && !result.stopped_at_bound) {
    evaluate();
  }
  reportProgress(true);

  result.steps = step;
  result.episodes = episode;
  result.updates = updates;
  result.seconds = elapsed();
  result.total_seconds = earlier_seconds + result.seconds;
  result.best_evaluation = best;

  if (!request.model_path.empty()) {
    nlohmann::json meta = baseMeta();
    meta["trained_steps"] = step;
    meta["training_seconds"] = result.total_seconds;
    meta["plan_tau"] = request.eval_every > 0 ? best_tau : tauAt(t, step);
    if (request.eval_every > 0 && !best_weights.empty()) {
      agent.importWeights(best_weights);
      meta["evaluation"] = best;
    }
    grid::writeAtomically(request.model_path,
                          [&](const std::string& temp) { agent.saveModel(temp, meta.dump()); });
  }
  return result;
}

}  // namespace hcpp::planner::rl

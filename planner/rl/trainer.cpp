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
#include "grid/settings_registry.h"
#include "planner/coverage_bound.h"
#include "planner/environment.h"
#include "planner/rl/agent.h"
#include "planner/rl/compressed_bytes.h"
#include "planner/rl/demonstrations.h"
#include "planner/rl/hierarchical.h"
#include "planner/rl/model_file.h"
#include "planner/rl/replay_buffer.h"
#include "planner/rl/rollout.h"
#include "planner/settings.h"

namespace hcpp::planner::rl {

namespace {

using Clock = std::chrono::steady_clock;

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
  return {{"step", d.step},
          {"updates", d.updates},
          {"epsilon", d.epsilon},
          {"tau", d.tau},
          {"loss", d.loss},
          {"td_abs", d.td_abs},
          {"q_mean", d.q_mean},
          {"q_abs_max", d.q_abs_max},
          {"target_mean", d.target_mean},
          {"grad_norm", d.grad_norm},
          {"gate_entropy", d.gate_entropy},
          {"usage", d.usage},
          {"grad_groups", groups},
          {"jump_share", d.jump_share}};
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

// The planner settings a training's episodes run with, flat by key: a checkpoint keeps them,
// so that a resume with other ones is refused instead of trained on under them.
nlohmann::json plannerSettingValues(const PlannerSettings& settings) {
  PlannerSettings copy = settings;
  grid::SettingsRegistry registry;
  registerPlannerSettings(registry, copy);
  nlohmann::json values = nlohmann::json::object();
  for (const std::string& key : registry.keys()) values[key] = registry.value(key);
  return values;
}

// What identifies a stream of training maps (its checkpoint must resume on the same one).
nlohmann::json generatorJson(const MapGeneratorOptions& g) {
  nlohmann::json j = {{"size", {g.min_size, g.max_size}},
                      {"levels", {g.min_levels, g.max_levels}},
                      {"task_cells", {g.min_task, g.max_task}},
                      {"extra_fields", g.max_extra_fields},
                      {"obstacles", g.max_obstacles},
                      {"stations", {g.min_stations, g.max_stations}},
                      {"station_in_corner", g.station_in_corner},
                      {"random_start", g.random_start},
                      {"cell_size", g.cell_size}};
  // Written only when set, so blob streams keep the signature their checkpoints hold.
  if (g.solid) j["solid"] = true;
  return j;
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

// One training run, its state in members and each stage a function of its own: set-up (the
// constructor: maps, settings, agent, replay, demonstrations, validation maps, resume), DQfD's
// pre-training, the environment step with its learning step and episode end, the greedy
// evaluations, checkpoints, progress and the model file at the end. The order of every draw from
// `rng_` and every call into the agent follows the loop, so one seed always gives one run.
class Trainer {
 public:
  Trainer(const TrainRequest& request, const StopCondition& stop, const TrainCallbacks& callbacks);
  TrainResult run();

 private:
  // The maps: the one training map, or the stream's (stream map i, an episode's, validation's or
  // demonstration's, is of the alternate kind when i is odd and the stream alternates).
  bool alternateKind(long i) const { return stream_ && stream_->alternate && i % 2 == 1; }
  const MapGeneratorOptions& kindGenerator(long i) const {
    return alternateKind(i) ? stream_->alternate_generator : stream_->generator;
  }
  PlannerSettings kindSettings(long i) const;
  grid::TaskMap streamMap(long e) const {
    return generatePaperLikeMap(kindGenerator(e),
                                stream_->first_seed + static_cast<std::uint64_t>(e));
  }

  // Set-up.
  void resolveSpec();
  void makeDemonstrations();
  void makeValidationMaps();
  void resumeFromCheckpoint();

  // The episode being flown.
  void observe();
  void loadEpisodeMap();
  void beginEpisode();

  // The loop.
  void pretrainOnDemonstrations();
  void environmentStep();
  int chooseAction(double epsilon, double tau);
  void learningStep(double epsilon, double tau);
  void endEpisode(const StepResult& r, bool cut, double epsilon, double tau);
  void evaluate();
  void evaluateStream();
  void checkpointIfDue();

  // Output.
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - started_).count(); }
  nlohmann::json baseMeta() const;
  void writeCheckpoint();
  void reportProgress(bool force);
  void writeModel();

  const TrainRequest& request_;
  const StopCondition& stop_;
  const TrainCallbacks& callbacks_;
  const MapStream* stream_;
  const Clock::time_point started_ = Clock::now();
  // What the checkpoint must match: the training map, or the stream's signature.
  std::string training_checksum_;
  // The current episode's map: the one training map, or the stream's map of this episode.
  std::unique_ptr<grid::TaskMap> generated_;
  const grid::TaskMap* map_ = nullptr;

  AgentSpec spec_;
  const TrainingSettings& t_ = spec_.training;
  ObservationSettings observation_;
  nlohmann::json resume_meta_;
  // A model fine-tuned from a general one still serves other maps: it keeps what that one was
  // trained for (and so plans larger maps window by window).
  nlohmann::json inherited_trained_for_;

  std::unique_ptr<ObservationBuilder> builder_;
  std::unique_ptr<Environment> env_;
  std::unique_ptr<Agent> agent_;
  std::unique_ptr<ReplayBuffer> replay_;
  std::unique_ptr<ReplayBuffer> demos_;
  std::vector<ValidationMap> validation_;  // the stream's, with their tsp lengths, made once
  int demo_count_ = 0;                     // demonstrations in each training batch
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  long total_ = 0;
  int reachable_ = 0;
  int bound_moves_ = 0;
  bool diagnostics_ = false;
  DiagnosticWindow window_;

  TrainResult result_;
  long step_ = 0, episode_ = 0, updates_ = 0;
  long first_step_ = 0;
  double earlier_seconds_ = 0;
  nlohmann::json best_ = nullptr;
  std::string best_weights_;
  double best_tau_ = 0;

  // The current episode.
  std::unique_ptr<FrameHistory> history_;
  Observation obs_;
  Frame frame_;
  StateBatch state_;
  std::deque<PendingStep> pending_;
  std::vector<Transition> ready_;
  std::vector<int> episode_actions_;
  std::int64_t current_frame_ = 0;
  double episode_reward_ = 0, episode_loss_ = 0, episode_entropy_ = 0;
  int episode_updates_ = 0;

  Batch batch_;
  Clock::time_point last_checkpoint_;
  Clock::time_point last_progress_;
  Clock::time_point steps_started_;
  int pretrain_updates_ = 0, pretrain_total_ = 0;
};

Trainer::Trainer(const TrainRequest& request, const StopCondition& stop,
                 const TrainCallbacks& callbacks)
    : request_(request), stop_(stop), callbacks_(callbacks), stream_(request.stream) {
  if (!request_.map && !stream_) throw InputError("train: no map");
  training_checksum_ =
      stream_ ? "stream " + streamSignature(*stream_) : grid::taskMapChecksum(*request_.map);
  if (stream_) generated_ = std::make_unique<grid::TaskMap>(streamMap(0));
  map_ = stream_ ? generated_.get() : request_.map;

  resolveSpec();
  if (stream_ && observation_.mode != "general") {
    throw InputError(
        "training on generated maps needs observation.mode=general (the same "
        "inputs on every map); set it with --set observation.mode=general");
  }
  builder_ = std::make_unique<ObservationBuilder>(*map_, observation_);
  spec_.shape = builder_->shape();
  if (t_.batch_size > t_.replay_capacity) {
    throw InputError("training.batch_size " + std::to_string(t_.batch_size) +
                     " is larger than training.replay_capacity");
  }

  env_ = std::make_unique<Environment>(*map_, kindSettings(0), request_.seed);
  agent_ = std::make_unique<Agent>(spec_, request_.seed);
  if (resume_meta_.is_null() && !request_.init_path.empty()) {
    agent_->loadModelWeights(request_.init_path);
  }
  replay_ = std::make_unique<ReplayBuffer>(spec_.shape, t_.replay_capacity, spec_.frames());
  if (t_.demo_share > 0) makeDemonstrations();
  if (stream_) makeValidationMaps();
  demo_count_ = demos_ ? std::clamp(static_cast<int>(std::lround(t_.demo_share * t_.batch_size)), 1,
                                    t_.batch_size)
                       : 0;
  rng_.seed(request_.seed * 0x9E3779B97F4A7C15ull + 1);
  total_ = t_.steps;
  reachable_ = reachableTaskCells(*env_);
  // The early stop needs the bound only when it is on; on a large map the bound costs a search.
  // A stream has no one bound: it trains its steps.
  bound_moves_ = t_.stop_at_bound > 0 && !stream_ ? coverageBound(*map_).min_moves : 0;
  diagnostics_ = request_.diagnostics_every > 0;
  best_tau_ = t_.tau_min;
  history_ = std::make_unique<FrameHistory>(spec_.frames());

  if (!resume_meta_.is_null()) {
    resumeFromCheckpoint();
  } else {
    beginEpisode();
  }
  first_step_ = step_;
}

PlannerSettings Trainer::kindSettings(long i) const {
  PlannerSettings settings = request_.planner;
  if (alternateKind(i)) settings.energy.units = stream_->alternate_units;
  return settings;
}

// The network, training and observation settings: a resumed checkpoint's, or the request's with
// an init model's network and observation.
void Trainer::resolveSpec() {
  observation_ = request_.observation;
  if (!request_.resume_path.empty()) {
    resume_meta_ = nlohmann::json::parse(Agent::readMeta(request_.resume_path), nullptr, false);
    if (resume_meta_.is_discarded() || !resume_meta_.contains("checkpoint")) {
      throw InputError("--resume " + request_.resume_path + ": not an hcpp training checkpoint");
    }
    specFromMeta(resume_meta_, request_.resume_path, spec_, observation_);
    if (resume_meta_.contains("trained_for") && !stream_) {
      inherited_trained_for_ = resume_meta_["trained_for"];
    }
    const std::string mismatch = resumeMismatch(request_);
    if (!mismatch.empty()) throw InputError(mismatch);
    if (resume_meta_["checkpoint"].value("map_checksum", "") != training_checksum_) {
      throw InputError("--resume " + request_.resume_path +
                       (stream_ ? ": the checkpoint was trained on another map stream"
                                : ": the checkpoint was trained on another map"));
    }
  } else {
    spec_.algorithm = request_.algorithm;
    spec_.network = request_.rl.network;
    spec_.training = request_.rl.training;
    if (!request_.init_path.empty()) {
      const nlohmann::json init_meta =
          nlohmann::json::parse(Agent::readMeta(request_.init_path), nullptr, false);
      if (init_meta.is_discarded()) {
        throw InputError("--init " + request_.init_path + ": not an hcpp model");
      }
      AgentSpec init_spec;
      specFromMeta(init_meta, "--init " + request_.init_path, init_spec, observation_);
      if (init_spec.algorithm != request_.algorithm) {
        throw InputError("--init " + request_.init_path + ": the model was trained with " +
                         algorithmName(init_spec.algorithm) + ", not " +
                         algorithmName(request_.algorithm) + "; add --algo " +
                         algorithmName(init_spec.algorithm));
      }
      spec_.network = init_spec.network;
      if (init_meta.contains("trained_for")) inherited_trained_for_ = init_meta["trained_for"];
      if (spec_.training.tau_from_init && init_meta.contains("plan_tau")) {
        const double tau = init_meta["plan_tau"].get<double>();
        spec_.training.tau_start = tau;
        spec_.training.tau_min = tau;
      }
    }
  }
  if (request_.steps > 0) spec_.training.steps = static_cast<int>(request_.steps);
  spec_.device = request_.device;
}

// DQfD: the tsp tours of the training map, or of the stream's first demo_maps maps.
void Trainer::makeDemonstrations() {
  std::vector<DemoSource> sources;
  std::vector<grid::TaskMap> demo_maps;
  if (stream_) {
    demo_maps.reserve(std::max(1, stream_->demo_maps));
    for (int e = 0; e < std::max(1, stream_->demo_maps); ++e) demo_maps.push_back(streamMap(e));
    for (std::size_t e = 0; e < demo_maps.size(); ++e) {
      sources.push_back({&demo_maps[e], request_.seed + e, kindSettings(static_cast<long>(e))});
    }
  } else {
    sources.push_back({map_, request_.seed, request_.planner});
  }
  demos_ = demonstrations(sources, spec_, observation_, stop_);
}

void Trainer::makeValidationMaps() {
  for (int i = 0; i < stream_->validation_maps && !stop_.shouldStop(); ++i) {
    ValidationMap v{generatePaperLikeMap(kindGenerator(i),
                                         stream_->validation_seed + static_cast<std::uint64_t>(i)),
                    kindSettings(i), 0};
    Environment tour(v.map, v.settings, request_.seed);
    tour.reset(request_.seed);
    repairWithTsp(tour, StopCondition());
    v.tsp_length = tour.toRoute("tsp").metrics.path_length;
    validation_.push_back(std::move(v));
  }
}

void Trainer::resumeFromCheckpoint() {
  Blobs blobs;
  agent_->loadCheckpoint(request_.resume_path, blobs);
  for (const auto& [name, bytes] : blobs) {
    if (name == "replay") replay_->deserialize(bytes);  // checkpoints before replay_zlib
    if (name == "replay_zlib") {
      replay_->deserialize(decompressBytes(bytes, "--resume " + request_.resume_path));
    }
    if (name == "best_weights") best_weights_.assign(bytes.begin(), bytes.end());
  }
  const nlohmann::json& c = resume_meta_["checkpoint"];
  step_ = c.at("step");
  episode_ = c.at("episode");
  updates_ = c.at("updates");
  earlier_seconds_ = c.value("seconds", 0.0);
  best_ = c.value("best", nlohmann::json());
  best_tau_ = c.value("best_tau", t_.tau_min);
  std::istringstream(c.at("rng").get<std::string>()) >> rng_;
  for (const auto& r : c.at("history")) result_.history.push_back(recordFromJson(r));
  if (c.contains("diagnostics")) {
    for (const auto& d : c["diagnostics"]) result_.diagnostics.push_back(diagnosticFromJson(d));
    const nlohmann::json& w = c["diag_window"];
    window_.updates = w.at("updates");
    window_.steps = w.at("steps");
    window_.jumps = w.at("jumps");
    window_.sum = diagnosticFromJson(w.at("sum"));
  }
  // Re-fly the unfinished episode: the environment is deterministic given seed and moves.
  loadEpisodeMap();
  env_->reset(request_.seed + static_cast<std::uint64_t>(episode_));
  observe();
  history_->reset(frame_);
  for (int a : c.at("episode_actions")) {
    env_->step(static_cast<grid::Move>(a));
    observe();
    history_->push(frame_);
    episode_actions_.push_back(a);
  }
  current_frame_ = c.at("current_frame");
  for (const auto& p : c.at("pending")) pending_.push_back({p.at(0), p.at(1), p.at(2)});
  episode_reward_ = c.at("episode_reward");
  episode_loss_ = c.at("episode_loss");
  episode_entropy_ = c.at("episode_entropy");
  episode_updates_ = c.at("episode_updates");
}

void Trainer::observe() {
  builder_->build(*env_, obs_);
  quantise(obs_, validMoveMask(*env_), frame_);
}

// A stream's episode flies a map of its own.
void Trainer::loadEpisodeMap() {
  if (!stream_) return;
  generated_ = std::make_unique<grid::TaskMap>(streamMap(episode_));
  map_ = generated_.get();
  builder_ = std::make_unique<ObservationBuilder>(*map_, observation_);
  env_ = std::make_unique<Environment>(*map_, kindSettings(episode_), request_.seed);
  reachable_ = reachableTaskCells(*env_);
}

void Trainer::beginEpisode() {
  loadEpisodeMap();
  env_->reset(request_.seed + static_cast<std::uint64_t>(episode_));
  observe();
  current_frame_ = replay_->addFrame(frame_, true);
  history_->reset(frame_);
  pending_.clear();
  episode_actions_.clear();
  episode_reward_ = episode_loss_ = episode_entropy_ = 0;
  episode_updates_ = 0;
}

TrainResult Trainer::run() {
  last_checkpoint_ = Clock::now();
  last_progress_ = Clock::now() - std::chrono::seconds(1);
  steps_started_ = Clock::now();
  // Fine-tuning: the model it starts from is the first candidate, so the result is never a
  // policy that evaluates worse than it. Before any update, demonstrations' included.
  if (!request_.init_path.empty() && resume_meta_.is_null() && request_.eval_every > 0) {
    evaluate();
  }
  if (demos_ && step_ == 0 && updates_ == 0) pretrainOnDemonstrations();

  while (step_ < total_ && !result_.stopped_at_bound) {
    if (stop_.shouldStop()) {
      result_.interrupted = true;
      break;
    }
    environmentStep();
  }
  if (result_.interrupted) writeCheckpoint();
  if (request_.eval_every > 0 && step_ % request_.eval_every != 0 && !result_.stopped_at_bound) {
    evaluate();
  }
  reportProgress(true);

  result_.steps = step_;
  result_.episodes = episode_;
  result_.updates = updates_;
  result_.seconds = elapsed();
  result_.total_seconds = earlier_seconds_ + result_.seconds;
  result_.best_evaluation = best_;
  writeModel();
  return std::move(result_);
}

// DQfD's pre-training: the demonstrations alone, the target copied as often per update as during
// training, so the first episodes already follow the tour.
void Trainer::pretrainOnDemonstrations() {
  const int copy_every = std::max(1, t_.target_update / t_.train_every);
  pretrain_total_ = t_.demo_pretrain;
  for (int i = 0; i < t_.demo_pretrain && !stop_.shouldStop(); ++i) {
    demos_->sample(t_.batch_size, rng_, batch_);
    batch_.demonstrations = t_.batch_size;
    agent_->learn(batch_, tauAt(t_, 0));
    ++updates_;
    if (updates_ % copy_every == 0) agent_->copyToTarget();
    pretrain_updates_ = i + 1;
    reportProgress(false);
  }
  pretrain_total_ = 0;
  agent_->copyToTarget();
  steps_started_ = Clock::now();
}

// One move in the environment and all that follows it: the transition into the replay, a
// learning step when due, the target copy, the episode's end, an evaluation, a checkpoint.
void Trainer::environmentStep() {
  const double epsilon = epsilonAt(t_, episode_, step_);
  const double tau = tauAt(t_, step_);
  const int action = chooseAction(epsilon, tau);
  StepResult r = env_->step(static_cast<grid::Move>(action));
  ++step_;
  ++window_.steps;
  if (r.moves > 1) ++window_.jumps;
  episode_actions_.push_back(action);
  // The training-only limits (training.t_max, training.n_max) truncate like T_max / N_max.
  bool cut = false;
  if (!r.done && ((t_.t_max > 0 && static_cast<int>(episode_actions_.size()) >= t_.t_max) ||
                  (t_.n_max > 0 && env_->stepsSinceCover() >= t_.n_max))) {
    r.done = true;
    r.termination = Termination::StepLimit;
    cut = true;
  }
  episode_reward_ += r.reward;
  observe();
  const std::int64_t next_frame = replay_->addFrame(frame_, false);
  history_->push(frame_);
  pending_.push_back({current_frame_, action, r.reward * t_.reward_scale});
  const bool terminal = r.done && isTerminal(r.termination);
  ready_.clear();
  takeReadyTransitions(pending_, next_frame, t_.n_step, t_.gamma, r.done, terminal, ready_);
  for (const Transition& ready_one : ready_) replay_->addTransition(ready_one);
  current_frame_ = next_frame;

  if (step_ >= t_.warmup_steps && step_ % t_.train_every == 0 && replay_->size() >= t_.batch_size) {
    learningStep(epsilon, tau);
  }
  if (t_.polyak <= 0 && step_ % t_.target_update == 0) agent_->copyToTarget();

  if (r.done) endEpisode(r, cut, epsilon, tau);
  if (request_.eval_every > 0 && step_ % request_.eval_every == 0) evaluate();
  checkpointIfDue();
  reportProgress(false);
}

// Eq. 1: with probability epsilon a random move (among the valid ones when masking), else the
// greedy one.
int Trainer::chooseAction(double epsilon, double tau) {
  const std::uint8_t mask = t_.mask_invalid ? frame_.valid_mask : std::uint8_t(0xff);
  if (uniform_(rng_) < epsilon) {
    int choices[kActions];
    int count = 0;
    for (int a = 0; a < kActions; ++a) {
      if ((mask >> a) & 1) choices[count++] = a;
    }
    return count > 0 ? choices[std::uniform_int_distribution<int>(0, count - 1)(rng_)] : 0;
  }
  history_->toState(state_);
  return agent_->greedyAction(state_, t_.mask_invalid ? frame_.valid_mask : 0, tau);
}

// One gradient step on a batch of replay (and demonstrations, with DQfD), with its diagnostics.
void Trainer::learningStep(double epsilon, double tau) {
  if (demo_count_ > 0) {
    demos_->sample(demo_count_, rng_, batch_);  // first: Batch::demonstrations counts from 0
    replay_->sample(t_.batch_size - demo_count_, rng_, batch_, /*append=*/true);
  } else {
    replay_->sample(t_.batch_size, rng_, batch_);
  }
  batch_.demonstrations = demo_count_;
  const LearnStats stats = agent_->learn(batch_, tau, diagnostics_);
  ++updates_;
  if (diagnostics_) {
    window_.add(stats, agent_->gradientNorms());
    if (window_.updates >= request_.diagnostics_every) {
      result_.diagnostics.push_back(window_.record(step_, updates_, epsilon, tau));
      window_ = DiagnosticWindow();
    }
  }
  episode_loss_ += stats.loss;
  episode_entropy_ += stats.expert_entropy;
  ++episode_updates_;
}

void Trainer::endEpisode(const StepResult& r, bool cut, double epsilon, double tau) {
  const grid::Route route = env_->toRoute(algorithmName(spec_.algorithm));
  EpisodeRecord rec;
  rec.episode = episode_;
  rec.end_step = step_;
  rec.reward = episode_reward_;
  rec.steps = static_cast<int>(episode_actions_.size());
  rec.path_length = route.metrics.path_length;
  rec.coverage = reachable_ > 0 ? double(coveredCells(*env_)) / reachable_ : 1.0;
  rec.efficiency = route.metrics.coverage_efficiency;
  rec.redundancy = route.metrics.redundancy_rate;
  rec.epsilon = epsilon;
  rec.tau = tau;
  rec.loss = episode_updates_ ? episode_loss_ / episode_updates_ : 0;
  rec.expert_entropy = episode_updates_ ? episode_entropy_ / episode_updates_ : 0;
  rec.termination = cut ? "train_limit" : terminationName(r.termination);
  result_.history.push_back(rec);
  if (callbacks_.episode) callbacks_.episode(rec);
  ++episode_;
  beginEpisode();
}

// A greedy flight of the training map; the best one so far becomes the model, and one within
// training.stop_at_bound of the map's coverage bound ends the training.
void Trainer::evaluate() {
  if (stream_) {
    evaluateStream();
    return;
  }
  Environment eval_env(*map_, request_.planner, request_.seed);
  const double tau = tauAt(t_, step_);
  const int max_side = generalModelMaxSide({{"trained_for", inherited_trained_for_}});
  if (max_side > 0) {
    // A general model's fine-tune keeps trained_for, so `hcpp plan` flies it window by window
    // (learned_planner.cpp); judged the same way, the model kept is the one that plans best, and
    // never one that plans worse than the model it started from.
    const HierarchyPlan plan = hierarchyPlanFor(*map_, max_side, request_.planner.hierarchy);
    flyHierarchically(eval_env, *builder_, *agent_, tau, plan.settings, plan.transits,
                      StopCondition());
  } else {
    greedyRollout(eval_env, *builder_, *agent_, tau, StopCondition());
  }
  const nlohmann::json metrics =
      metricsJson(eval_env.toRoute(algorithmName(spec_.algorithm)), step_, tau);
  if (better(metrics, best_)) {
    best_ = metrics;
    best_weights_ = agent_->exportWeights();
    best_tau_ = tau;
  }
  if (bound_moves_ > 0 && metrics["complete"].get<bool>() &&
      metrics["path_length"].get<int>() <= t_.stop_at_bound * bound_moves_) {
    result_.stopped_at_bound = true;
  }
}

// A greedy flight of every validation map of the stream.
void Trainer::evaluateStream() {
  const double tau = tauAt(t_, step_);
  int complete = 0, covered = 0;
  double ratio_sum = 0, efficiency_sum = 0;
  for (const ValidationMap& v : validation_) {
    const ObservationBuilder eval_builder(v.map, observation_);
    Environment eval_env(v.map, v.settings, request_.seed);
    greedyRollout(eval_env, eval_builder, *agent_, tau, StopCondition());
    const grid::Route route = eval_env.toRoute(algorithmName(spec_.algorithm));
    covered += route.metrics.covered;
    efficiency_sum += route.metrics.coverage_efficiency;
    if (route.status == grid::RouteStatus::Complete) {
      ++complete;
      ratio_sum += double(route.metrics.path_length) / std::max(1, v.tsp_length);
    }
  }
  const int maps = static_cast<int>(validation_.size());
  const nlohmann::json metrics =
      validationJson(step_, tau, complete, maps, covered, complete > 0 ? ratio_sum / complete : 0,
                     maps > 0 ? efficiency_sum / maps : 0);
  if (betterValidation(metrics, best_)) {
    best_ = metrics;
    best_weights_ = agent_->exportWeights();
    best_tau_ = tau;
  }
}

// Every training.checkpoint_every steps or training.checkpoint_minutes, not at the end (the
// model is written then).
void Trainer::checkpointIfDue() {
  const bool due = (t_.checkpoint_every > 0 && step_ % t_.checkpoint_every == 0) ||
                   (t_.checkpoint_minutes > 0 &&
                    std::chrono::duration<double>(Clock::now() - last_checkpoint_).count() >=
                        60.0 * t_.checkpoint_minutes);
  if (due && step_ < total_ && !result_.stopped_at_bound) {
    writeCheckpoint();
    last_checkpoint_ = Clock::now();
  }
}

// What the model and checkpoint files say about the training: the settings, the map or the
// stream (and what a general model was trained for), the seed.
nlohmann::json Trainer::baseMeta() const {
  nlohmann::json meta = modelMeta(spec_, observation_);
  if (stream_) {
    // What a general model was trained for: plan-time checks read "trained_for".
    const MapGeneratorOptions& g = stream_->generator;
    meta["map_stream"] = nlohmann::json::parse(streamSignature(*stream_));
    const int max_side = stream_->alternate
                             ? std::max(g.max_size, stream_->alternate_generator.max_size)
                             : g.max_size;
    meta["trained_for"] = {{"max_side", max_side},
                           {"levels", {g.min_levels, g.max_levels}},
                           {"stations", {g.min_stations, g.max_stations}},
                           {"task_cells", {g.min_task, g.max_task}}};
  } else {
    meta["map"] = {{"path", request_.map_path},
                   {"checksum", training_checksum_},
                   {"rows", map_->rows()},
                   {"cols", map_->cols()},
                   {"levels", map_->levels()}};
    if (!inherited_trained_for_.is_null()) meta["trained_for"] = inherited_trained_for_;
  }
  meta["seed"] = request_.seed;
  return meta;
}

// Everything a resume needs: counters, the random generator, the history, the unfinished
// episode's moves and pending steps, the best policy so far, and the replay as a blob.
void Trainer::writeCheckpoint() {
  if (request_.checkpoint_path.empty()) return;
  nlohmann::json meta = baseMeta();
  nlohmann::json records = nlohmann::json::array();
  for (const EpisodeRecord& r : result_.history) records.push_back(recordJson(r));
  nlohmann::json pending_json = nlohmann::json::array();
  for (const PendingStep& p : pending_) pending_json.push_back({p.frame, p.action, p.reward});
  nlohmann::json diagnostic_records = nlohmann::json::array();
  for (const DiagnosticRecord& d : result_.diagnostics) {
    diagnostic_records.push_back(diagnosticJson(d));
  }
  std::ostringstream rng_text;
  rng_text << rng_;
  meta["checkpoint"] = {{"step", step_},
                        {"episode", episode_},
                        {"updates", updates_},
                        {"seconds", earlier_seconds_ + elapsed()},
                        {"map_checksum", training_checksum_},
                        {"planner_settings", plannerSettingValues(request_.planner)},
                        {"rng", rng_text.str()},
                        {"history", records},
                        {"episode_actions", episode_actions_},
                        {"current_frame", current_frame_},
                        {"pending", pending_json},
                        {"episode_reward", episode_reward_},
                        {"episode_loss", episode_loss_},
                        {"episode_entropy", episode_entropy_},
                        {"episode_updates", episode_updates_},
                        {"best", best_},
                        {"best_tau", best_tau_},
                        {"diagnostics", diagnostic_records},
                        {"diag_window",
                         {{"updates", window_.updates},
                          {"steps", window_.steps},
                          {"jumps", window_.jumps},
                          {"sum", diagnosticJson(window_.sum)}}}};
  Blobs blobs;
  // Deflated: torch's archive stores blobs as they are, and the frames are mostly zeros.
  blobs.emplace_back("replay_zlib", compressBytes(replay_->serialize()));
  blobs.emplace_back("best_weights",
                     std::vector<std::uint8_t>(best_weights_.begin(), best_weights_.end()));
  grid::writeAtomically(request_.checkpoint_path, [&](const std::string& temp) {
    agent_->saveCheckpoint(temp, meta.dump(), blobs);
  });
  if (callbacks_.checkpoint) callbacks_.checkpoint(request_.checkpoint_path);
}

// At most four times a second unless forced.
void Trainer::reportProgress(bool force) {
  if (!callbacks_.progress) return;
  const Clock::time_point now = Clock::now();
  if (!force && now - last_progress_ < std::chrono::milliseconds(250)) return;
  last_progress_ = now;
  TrainProgress p;
  p.step = step_;
  p.total = total_;
  p.episode = episode_;
  // The rate of environment steps, so not counting the pre-training before the first one.
  const double seconds = std::chrono::duration<double>(now - steps_started_).count();
  p.steps_per_second = seconds > 0 ? (step_ - first_step_) / seconds : 0;
  p.eta_seconds = p.steps_per_second > 0 ? (total_ - step_) / p.steps_per_second : 0;
  const std::vector<EpisodeRecord>& history = result_.history;
  const std::size_t n = std::min<std::size_t>(20, history.size());
  for (std::size_t i = history.size() - n; i < history.size(); ++i) {
    p.mean_reward += history[i].reward / n;
  }
  p.coverage = history.empty() ? 0 : history.back().coverage;
  p.epsilon = epsilonAt(t_, episode_, step_);
  p.tau = tauAt(t_, step_);
  p.pretrain_updates = pretrain_updates_;
  p.pretrain_total = pretrain_total_;
  p.best_efficiency = best_.is_null() || !best_["complete"].get<bool>()
                          ? 0
                          : best_["coverage_efficiency"].get<double>();
  if (stream_) {
    p.validation_maps = static_cast<int>(validation_.size());
    p.validation_complete = best_.is_null() ? -1 : best_["complete_maps"].get<int>();
  }
  callbacks_.progress(p);
}

// The model: the best evaluated policy (the last one without evaluations), with the tau it was
// evaluated at.
void Trainer::writeModel() {
  if (request_.model_path.empty()) return;
  nlohmann::json meta = baseMeta();
  meta["trained_steps"] = step_;
  meta["training_seconds"] = result_.total_seconds;
  meta["plan_tau"] = request_.eval_every > 0 ? best_tau_ : tauAt(t_, step_);
  if (request_.eval_every > 0 && !best_weights_.empty()) {
    agent_->importWeights(best_weights_);
    meta["evaluation"] = best_;
  }
  grid::writeAtomically(request_.model_path,
                        [&](const std::string& temp) { agent_->saveModel(temp, meta.dump()); });
}

}  // namespace

std::string resumeMismatch(const TrainRequest& request) {
  if (request.resume_path.empty()) return "";
  const nlohmann::json meta =
      nlohmann::json::parse(Agent::readMeta(request.resume_path), nullptr, false);
  if (meta.is_discarded() || !meta.contains("checkpoint")) {
    throw InputError("--resume " + request.resume_path + ": not an hcpp training checkpoint");
  }
  AgentSpec spec;
  ObservationSettings observation;
  specFromMeta(meta, request.resume_path, spec, observation);
  if (spec.algorithm != request.algorithm) {
    return "--resume " + request.resume_path + ": the checkpoint trains " +
           algorithmName(spec.algorithm) + ", not " + algorithmName(request.algorithm) +
           "; give --algo " + algorithmName(spec.algorithm);
  }
  const nlohmann::json& recorded = meta["checkpoint"].value("planner_settings", nlohmann::json());
  if (!recorded.is_object()) return "";
  const nlohmann::json now = plannerSettingValues(request.planner);
  std::vector<std::string> differ;
  for (const auto& [key, value] : recorded.items()) {
    if (!now.contains(key) || now[key] != value) {
      differ.push_back(key + "=" + value.dump() + " (now " +
                       (now.contains(key) ? now[key].dump() : "unset") + ")");
    }
  }
  if (differ.empty()) return "";
  return "--resume " + request.resume_path + ": the checkpoint was trained with " + differ.front() +
         (differ.size() > 1 ? " and " + std::to_string(differ.size() - 1) + " more" : "") +
         "; give the --preset, --config and --set of the training it continues";
}

TrainResult train(const TrainRequest& request, const StopCondition& stop,
                  const TrainCallbacks& callbacks) {
  return Trainer(request, stop, callbacks).run();
}

}  // namespace hcpp::planner::rl

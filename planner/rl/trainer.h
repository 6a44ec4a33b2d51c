#pragma once
// The training loop shared by every DRL algorithm: epsilon-greedy episodes (Eq. 1-2) in the
// environment, n-step transitions into the replay buffer, a gradient step every few steps, target
// copies, periodic greedy evaluations (the best policy becomes the model), checkpoints and resume.
// No torch here; it never prints: progress goes through the callbacks.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "grid/task_map.h"
#include "planner/map_generator.h"
#include "planner/observation.h"
#include "planner/planner.h"
#include "planner/rl/rl_settings.h"

namespace hcpp::planner::rl {

// Training on a stream of generated maps instead of one map (the general model that plans maps
// it never saw): episode e flies generatePaperLikeMap(generator, first_seed + e), the greedy
// evaluations fly a fixed set of other generated maps, and with training.demo_share > 0 the
// demonstrations are the tsp tours of the stream's first demo_maps maps. Needs
// observation.mode=general, whose inputs are the same on every map.
struct MapStream {
  MapGeneratorOptions generator;
  std::uint64_t first_seed = 1000000;      // disjoint from the suite's (1000...) and the tests'
  int validation_maps = 16;                // flown by every greedy evaluation
  std::uint64_t validation_seed = 500000;  // validation map i has this seed + i
  int demo_maps = 200;
  // A second kind of map, flown by every odd episode (and every odd validation and demonstration
  // map) with its own energy units: e.g. dense field-like maps with the physical UAV, so one
  // model serves the paper's grids and the windows of a real field.
  bool alternate = false;
  MapGeneratorOptions alternate_generator;
  std::string alternate_units = "si";
};

struct TrainRequest {
  const grid::TaskMap* map = nullptr;  // one training map, or nullptr with `stream`
  const MapStream* stream = nullptr;
  std::string map_path;
  PlannerSettings planner;
  ObservationSettings observation;
  RlSettings rl;
  Algorithm algorithm = Algorithm::MoeD3qn;
  std::uint64_t seed = 0;
  long steps = 0;               // > 0 overrides training.steps (also of a resumed checkpoint)
  std::string device = "cpu";
  std::string model_path;       // written at the end (and on Ctrl-C): the best evaluated policy
  std::string checkpoint_path;  // "" = no checkpoints
  std::string resume_path;      // "" = start fresh
  // "" = fresh weights; else a model file (the shipped general model: hcpp train --init general)
  // whose weights training starts from. Its network and observation settings replace the
  // request's, as its weights only fit them; the training settings stay the request's.
  std::string init_path;
  int eval_every = 2000;        // env steps between greedy evaluations (0: keep the last policy)
  int diagnostics_every = 0;    // gradient updates per DiagnosticRecord (0: none)
};

// What learning looks like inside, averaged over a window of updates (`hcpp train
// --diagnostics`): the Q scale and TD error, the gate, gradient norms per part of the network,
// and how often the frames the Bi-LSTM reads jump because an automatic recharge flew to a station.
struct DiagnosticRecord {
  long step = 0;     // training step at the end of the window
  long updates = 0;  // updates so far
  double epsilon = 0;
  double tau = 0;
  double loss = 0;
  double td_abs = 0;
  double q_mean = 0;
  double q_abs_max = 0;  // largest over the window
  double target_mean = 0;
  double grad_norm = 0;  // before clipping
  double gate_entropy = 0;
  std::vector<double> usage;  // per expert
  std::vector<std::pair<std::string, double>> grad_groups;  // per parameter group
  double jump_share = 0;  // env steps in the window in which an automatic recharge flew
};

struct EpisodeRecord {
  long episode = 0;
  long end_step = 0;  // training step count when the episode ended
  double reward = 0;
  int steps = 0;      // decisions in the episode
  int path_length = 0;
  double coverage = 0;
  double efficiency = 0;
  double redundancy = 0;
  double epsilon = 0;
  double tau = 0;
  double loss = 0;            // mean TD loss of the updates during the episode
  double expert_entropy = 0;  // mean entropy of expert usage (nats), MoE only
  std::string termination;
};

struct TrainProgress {
  long step = 0;
  long total = 0;
  long episode = 0;
  double steps_per_second = 0;
  double eta_seconds = 0;
  double mean_reward = 0;  // over the last 20 episodes
  double coverage = 0;     // of the last episode
  double epsilon = 0;
  double tau = 0;
  double best_efficiency = 0;  // best greedy evaluation so far (0 until one is complete)
  int validation_complete = -1;  // map stream: validation maps the best policy completes
  int validation_maps = 0;
  int pretrain_updates = 0;  // DQfD pre-training on the demonstrations: updates done so far
  int pretrain_total = 0;    // ... of this many (0: no pre-training in this run)
};

struct TrainCallbacks {
  std::function<void(const TrainProgress&)> progress;  // a few times a second
  std::function<void(const EpisodeRecord&)> episode;
  std::function<void(const std::string&)> checkpoint;  // path written
};

struct TrainResult {
  long steps = 0;
  long episodes = 0;
  long updates = 0;
  double seconds = 0;  // wall time of this run (not counting a resumed run's earlier part)
  double total_seconds = 0;
  bool interrupted = false;
  bool stopped_at_bound = false;  // a greedy evaluation reached training.stop_at_bound
  std::vector<EpisodeRecord> history;  // every episode, including those before a resume
  std::vector<DiagnosticRecord> diagnostics;  // likewise, when diagnostics_every > 0
  nlohmann::json best_evaluation;      // metrics of the greedy policy saved as the model
};

// Trains, writes request.model_path (atomically) and returns. On `stop` it writes a checkpoint
// (when checkpoint_path is set) and the model so far, and returns with interrupted = true.
// Throws InputError for unusable settings or files, PlanningError when training fails.
// Why the checkpoint at request.resume_path cannot continue `request`: it trains another
// algorithm, or its episodes ran with other planner settings (energy units, reward, ...);
// "" when it can, or when it predates the record of those settings. Reads only the
// checkpoint's metadata; throws InputError when that is not a checkpoint's.
std::string resumeMismatch(const TrainRequest& request);

TrainResult train(const TrainRequest& request, const StopCondition& stop,
                  const TrainCallbacks& callbacks = {});

}  // namespace hcpp::planner::rl

#pragma once
// Settings of the learned planners (network.* and training.* in the settings tree), one struct
// each with the defaults documented in docs/algorithms.md ("Learned planners"). No torch here.
#include <cstdint>
#include <string>
#include <vector>

#include "grid/settings_registry.h"

namespace hcpp::planner::rl {

// The five deep-RL algorithms; one implementation, these select its parts.
enum class Algorithm { Dqn, Ddqn, Dueling, D3qn, MoeD3qn };
const std::vector<std::string>& algorithmNames();   // "dqn", "ddqn", "dueling", "d3qn", "moe-d3qn"
Algorithm parseAlgorithm(const std::string& name);  // throws InputError
const char* algorithmName(Algorithm a);
inline bool usesDoubleTarget(Algorithm a) {
  return a == Algorithm::Ddqn || a == Algorithm::D3qn || a == Algorithm::MoeD3qn;
}
inline bool usesDueling(Algorithm a) {
  return a == Algorithm::Dueling || a == Algorithm::D3qn || a == Algorithm::MoeD3qn;
}

struct NetworkSettings {
  // Plain CNN (dqn, ddqn, dueling, d3qn): two 3x3 convolutions, the second with stride 2.
  int conv_channels = 32;
  int hidden = 256;  // the plain CNN's fully connected layer
  // MoE-D3QN (Eq. 10-13).
  // The frame encoder: the paper's depthwise-separable blocks with squeeze-excitation, or
  // (false) the plain CNN's two full 3x3 convolutions (docs/benchmarks.md, issue 14 diagnosis).
  bool separable = true;
  // ... and with separable blocks, a full 3x3 convolution as the first layer (MobileNet's
  // layout) instead of a depthwise-separable one (false: every block separable).
  bool full_first_block = false;
  int frame_channels = 16;      // channels of the frame encoder
  bool se_first_block = false;  // squeeze-excitation in the first block too (measured slower)
  int se_reduction = 4;         // squeeze-excitation bottleneck = channels / se_reduction
  int frame_features = 64;      // per-frame linear layer (the scalars join here)
  int history = 4;              // T: frames the Bi-LSTM reads
  bool use_lstm = true;         // false: the last frame's features only (ablation)
  // false: the earlier frames are encoded without gradients (cheaper updates; measured in
  // docs/benchmarks.md), the current frame and everything after the encoder still learn.
  bool history_gradient = true;
  int lstm_hidden = 64;  // per direction; the state is both final hidden states, 2 x this
  // The current frame's features beside the Bi-LSTM's final states: the experts then see this
  // frame's view without it passing through the LSTM's gates (docs/algorithms.md).
  bool frame_skip = true;
  int experts = 4;  // E
  // One more expert beside the gated ones that every state uses at full weight, Q = Q_shared +
  // sum_e g_e Q_e (shared-expert isolation, DeepSeekMoE, Dai et al. 2024). A gated expert
  // learns from its gate's share of each state's error only, so with four experts the value
  // function learns about four times slower than a plain head; the shared one gets it all.
  bool shared_expert = false;
  int expert_hidden = 128;
  int gate_rank = 8;  // r of the low-rank gate h -> r -> E
};

struct TrainingSettings {
  int steps = 60000;  // environment steps (the paper's budget)
  double gamma = 0.97;
  int n_step = 3;               // n-step returns
  double learning_rate = 1e-3;  // Adam
  int batch_size = 64;
  int replay_capacity = 60000;
  int warmup_steps = 1000;  // learning starts once the replay holds this many steps
  int train_every = 2;      // env steps per gradient update
  int target_update = 500;  // hard copy every C env steps
  double polyak = 0.0;      // > 0: soft update with this rate each update instead
  double huber_delta = 1.0;
  double reward_scale = 1.0;  // rewards are multiplied by this before they enter the replay
  double grad_clip = 10.0;    // max global gradient norm
  double eps_max = 1.0;       // Eq. 2
  double eps_min = 0.05;
  double eps_decay = 3.0;  // in units of n (episodes, or eps_unit steps)
  int eps_unit = 1000;     // Eq. 2's n: 0 = episodes so far; > 0 = steps so far / eps_unit
  double tau_start = 2.0;  // Eq. 13 gate temperature
  double tau_min = 0.5;
  int tau_anneal_steps = 0;  // 0 = 80 % of `steps`
  // A fine-tune (TrainRequest::init_path) holds the gate at the temperature its starting model
  // plans with: its experts were trained to that gate, and annealing afresh from tau_start would
  // first blur a gate the model has already sharpened.
  bool tau_from_init = true;
  double load_balance = 0.01;    // weight of the expert load-balancing loss
  bool mask_invalid = true;      // never choose moves off the map or into obstacles
  int t_max = 0;                 // training episodes are cut (truncated) after this many steps;
                                 // 0 = the environment's T_max. Evaluation and planning keep it.
  int n_max = 30;                // ... or after this many steps without a cover; 0 = env N_max
  int checkpoint_every = 10000;  // env steps between checkpoints (0: only at the end / Ctrl-C)
  // ... and wall-clock minutes between them (0: by steps only), so a slow or shared machine
  // loses at most this much to a kill (SIGKILL, power). Checkpoints never change the training.
  double checkpoint_minutes = 10.0;
  bool parallel_target = true;  // target network's forward on a second thread during updates
  // Training ends early once a greedy evaluation is complete within this factor of the map's
  // coverage bound (1: at the bound, where no route can be shorter; 0: never).
  double stop_at_bound = 1.0;
  // Demonstrations from the tsp planner (DQfD, Hester et al. 2018), off at 0: the tsp route on
  // the training map is flown once into a replay of its own, which is never overwritten; this
  // share of every batch is drawn from it, and on those transitions a large-margin loss
  // max_a [Q(s,a) + margin (a != a_E)] - Q(s,a_E) pushes the demonstrated move above the rest.
  double demo_share = 0.0;
  double demo_margin = 0.8;  // l(a_E, a) of the margin loss
  double demo_weight = 1.0;  // lambda of the margin loss beside the TD loss
  int demo_pretrain = 1000;  // updates on demonstrations alone before the first step
  // Whose route is demonstrated: "tsp" (the shortest tours, the paper's metric) or "swath"
  // (straight passes with sortie breaks at pass ends, what a field's flight time rewards).
  std::string demo_planner = "tsp";
};

struct RlSettings {
  NetworkSettings network;
  TrainingSettings training;
};

void registerRlSettings(grid::SettingsRegistry& registry, RlSettings& settings);

// Eq. 2: epsilon(n) = eps_min + (eps_max - eps_min) * exp(-n / decay), n = episodes so far, or
// with eps_unit > 0, n = step / eps_unit (the same form counted in blocks of steps).
double epsilonAt(const TrainingSettings& t, long episode, long step = 0);
// Eq. 13: tau anneals linearly from tau_start to tau_min over the anneal steps, then stays.
double tauAt(const TrainingSettings& t, long step);

}  // namespace hcpp::planner::rl

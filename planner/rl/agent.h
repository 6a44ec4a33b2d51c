#pragma once
// The learning agent of every DRL algorithm: online and target Q-networks, Adam, the Huber TD
// loss with the max / double-DQN target (Eq. 8), and model/checkpoint files. Torch stays behind
// a pimpl so code including this header compiles without it.
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "planner/observation.h"
#include "planner/rl/replay_buffer.h"
#include "planner/rl/rl_settings.h"

namespace hcpp::planner::rl {

inline constexpr int kActions = 8;

struct AgentSpec {
  Algorithm algorithm = Algorithm::MoeD3qn;
  NetworkSettings network;
  TrainingSettings training;
  ObservationShape shape;
  std::string device = "cpu";  // cpu | cuda
  // Frames per state: network.history for MoE-D3QN, 1 for the others.
  int frames() const { return algorithm == Algorithm::MoeD3qn ? network.history : 1; }
};

struct LearnStats {
  double loss = 0.0;           // TD (Huber) loss
  double balance_loss = 0.0;   // load-balancing term (MoE only)
  double margin_loss = 0.0;    // DQfD margin loss on the batch's demonstrations (0 without)
  double expert_entropy = 0.0; // entropy of the batch-mean gate weights (MoE only), nats
  // Filled only when learn() is asked for diagnostics (they cost a few extra reductions).
  double q_mean = 0.0;        // mean Q(s, a) of the batch's actions
  double q_abs_max = 0.0;     // largest |Q(s, a')| over the batch and all moves
  double target_mean = 0.0;   // mean TD target
  double td_abs = 0.0;        // mean |target - Q(s, a)|
  double grad_norm = 0.0;     // global gradient norm before clipping
  double gate_entropy = 0.0;  // mean per-state entropy of the gate (MoE only), nats
  std::vector<double> usage;  // batch-mean gate weight of each expert (MoE only)
};

// Named blobs stored beside the networks in a checkpoint (the trainer's replay and counters).
using Blobs = std::vector<std::pair<std::string, std::vector<std::uint8_t>>>;

class Agent {
 public:
  // Seeds torch (weights) from `seed`. Throws InputError for an unusable device.
  Agent(const AgentSpec& spec, std::uint64_t seed);
  ~Agent();
  Agent(const Agent&) = delete;
  Agent& operator=(const Agent&) = delete;

  const AgentSpec& spec() const { return spec_; }

  // Q-values (kActions per state) of the online network; no gradients.
  std::vector<float> qValues(const StateBatch& states, double tau) const;
  // The best move among those set in `valid_mask` (all when the mask is 0).
  int greedyAction(const StateBatch& state, std::uint8_t valid_mask, double tau) const;
  // Gate weights (experts per state) of the online network; empty for non-MoE algorithms.
  std::vector<float> gateWeights(const StateBatch& states, double tau) const;

  // One gradient step on the batch; with `diagnostics` the extra LearnStats fields are filled.
  LearnStats learn(const Batch& batch, double tau, bool diagnostics = false);
  void copyToTarget();
  // After learn(): the gradient norm of each named parameter group (tests check that every
  // expert, the gate and the LSTM get gradients).
  std::vector<std::pair<std::string, double>> gradientNorms() const;

  // Model file: online weights plus `meta` (JSON text: algorithm, settings, shapes).
  void saveModel(const std::string& path, const std::string& meta) const;
  // Checkpoint: online, target, Adam state, meta and blobs.
  void saveCheckpoint(const std::string& path, const std::string& meta, const Blobs& blobs) const;
  void loadCheckpoint(const std::string& path, Blobs& blobs);
  // Loads the weights of a model file written by saveModel with the same spec.
  void loadModelWeights(const std::string& path);

  // The online weights in memory (the trainer keeps the best evaluated policy this way).
  std::string exportWeights() const;
  void importWeights(const std::string& bytes);

  // The meta text of a model or checkpoint file; throws InputError naming the file.
  static std::string readMeta(const std::string& path);

 private:
  struct Impl;
  AgentSpec spec_;
  std::unique_ptr<Impl> impl_;
};

// torch::set_num_threads (also the inter-op pool once); 0 leaves torch's default.
void setTorchThreads(int threads);

// Plain-vector mirrors of the network's building blocks, run through the same torch code the
// agent uses, for tests and documentation.
// Eq. 9: Q = V + A - mean(A) for one state.
std::vector<float> duelingAggregate(float value, const std::vector<float>& advantages);
// Eq. 8 targets: y = r + discount * Q_target(s', argmax_a' Q_online(s', a')) over valid a'
// (double), or r + discount * max_a' Q_target(s', a') (plain). Rows of kActions values.
std::vector<float> tdTargets(const std::vector<float>& q_online_next,
                             const std::vector<float>& q_target_next,
                             const std::vector<float>& returns, const std::vector<float>& discounts,
                             const std::vector<std::uint8_t>& next_masks, bool double_dqn,
                             bool mask_invalid);

}  // namespace hcpp::planner::rl

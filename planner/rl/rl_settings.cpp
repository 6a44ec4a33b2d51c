#include "planner/rl/rl_settings.h"

#include <algorithm>
#include <cmath>

#include "grid/errors.h"

namespace hcpp::planner::rl {

const std::vector<std::string>& algorithmNames() {
  static const std::vector<std::string> kNames = {"dqn", "ddqn", "dueling", "d3qn", "moe-d3qn"};
  return kNames;
}

Algorithm parseAlgorithm(const std::string& name) {
  const auto& names = algorithmNames();
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) {
    throw InputError("unknown learned algorithm '" + name +
                     "' (expected dqn, ddqn, dueling, d3qn or moe-d3qn)");
  }
  return static_cast<Algorithm>(it - names.begin());
}

const char* algorithmName(Algorithm a) {
  return algorithmNames()[static_cast<int>(a)].c_str();
}

void registerRlSettings(grid::SettingsRegistry& r, RlSettings& s) {
  NetworkSettings& n = s.network;
  r.addInt("network.conv_channels", &n.conv_channels, 1, 1024,
           "plain CNN (dqn..d3qn): channels of its two 3x3 convolutions");
  r.addInt("network.hidden", &n.hidden, 1, 65536, "plain CNN: fully connected layer width");
  r.addBool("network.separable", &n.separable,
            "MoE-D3QN: frame encoder of depthwise-separable blocks with squeeze-excitation (the "
            "paper's); false: two full 3x3 convolutions like the plain CNN's");
  r.addBool("network.full_first_block", &n.full_first_block,
            "MoE-D3QN with separable blocks: a full 3x3 convolution as the first layer "
            "(MobileNet's layout) instead of a separable block");
  r.addInt("network.frame_channels", &n.frame_channels, 1, 1024,
           "MoE-D3QN: channels of the frame encoder's conv layers");
  r.addBool("network.se_first_block", &n.se_first_block,
            "squeeze-excitation in the first separable block as well as the second");
  r.addInt("network.se_reduction", &n.se_reduction, 1, 1024,
           "MoE-D3QN: squeeze-excitation bottleneck = channels / this");
  r.addInt("network.frame_features", &n.frame_features, 1, 65536,
           "MoE-D3QN: per-frame feature width (the scalars join this linear layer)");
  r.addInt("network.history", &n.history, 1, 64, "MoE-D3QN: frames T the Bi-LSTM reads");
  r.addBool("network.frame_skip", &n.frame_skip,
            "MoE state = the Bi-LSTM's final states plus the current frame's features");
  r.addBool("network.history_gradient", &n.history_gradient,
            "MoE-D3QN: gradients through the encoding of the earlier frames too (false: only "
            "the current frame's encoding learns; cheaper updates)");
  r.addBool("network.use_lstm", &n.use_lstm,
            "MoE-D3QN: Bi-LSTM over the frames (false: last frame's features, an ablation)");
  r.addInt("network.lstm_hidden", &n.lstm_hidden, 1, 4096, "MoE-D3QN: LSTM width per direction");
  r.addInt("network.experts", &n.experts, 1, 64, "MoE-D3QN: number of experts E");
  r.addBool("network.shared_expert", &n.shared_expert,
            "MoE-D3QN: one more expert at full weight for every state beside the gated ones, "
            "Q = Q_shared + sum_e g_e Q_e (it learns from every update's whole error)");
  r.addInt("network.expert_hidden", &n.expert_hidden, 1, 65536,
           "MoE-D3QN: each expert's feature transform width");
  r.addInt("network.gate_rank", &n.gate_rank, 1, 4096, "MoE-D3QN: rank r of the low-rank gate");

  TrainingSettings& t = s.training;
  r.addInt("training.steps", &t.steps, 1, 2000000000, "environment steps to train for");
  r.addDouble("training.gamma", &t.gamma, 0, 1, "discount factor");
  r.addInt("training.n_step", &t.n_step, 1, 100, "n of the n-step return");
  r.addDouble("training.learning_rate", &t.learning_rate, 1e-8, 1, "Adam learning rate");
  r.addInt("training.batch_size", &t.batch_size, 1, 65536, "transitions per gradient update");
  r.addInt("training.replay_capacity", &t.replay_capacity, 1, 100000000,
           "transitions the replay buffer keeps");
  r.addInt("training.warmup_steps", &t.warmup_steps, 0, 100000000,
           "environment steps before the first update");
  r.addInt("training.train_every", &t.train_every, 1, 100000, "environment steps per update");
  r.addInt("training.target_update", &t.target_update, 1, 100000000,
           "environment steps between hard target-network copies (C)");
  r.addDouble("training.polyak", &t.polyak, 0, 1,
              "> 0: soft target update target += polyak * (online - target) after each update");
  r.addDouble("training.huber_delta", &t.huber_delta, 1e-6, 1e6, "Huber loss threshold");
  r.addDouble("training.reward_scale", &t.reward_scale, 1e-6, 1e6,
              "factor on every reward before learning (keeps TD errors in the Huber loss's "
              "quadratic part)");
  r.addDouble("training.grad_clip", &t.grad_clip, 0, 1e9, "max gradient norm (0: off)");
  r.addDouble("training.eps_max", &t.eps_max, 0, 1, "Eq. 2: epsilon at episode 0");
  r.addDouble("training.eps_min", &t.eps_min, 0, 1, "Eq. 2: epsilon floor");
  r.addDouble("training.eps_decay", &t.eps_decay, 1e-6, 1e9,
              "Eq. 2: decay constant, in units of n (episodes, or training.eps_unit steps)");
  r.addInt("training.eps_unit", &t.eps_unit, 0, 2000000000,
           "Eq. 2: 0 = n counts episodes; > 0 = n = environment steps / this");
  r.addDouble("training.tau_start", &t.tau_start, 1e-6, 1e6, "Eq. 13: initial gate temperature");
  r.addDouble("training.tau_min", &t.tau_min, 1e-6, 1e6, "Eq. 13: gate temperature floor");
  r.addBool("training.tau_from_init", &t.tau_from_init,
            "with --init, hold the gate temperature at the starting model's planning temperature "
            "(false: anneal from tau_start as a fresh training does)");
  r.addInt("training.tau_anneal_steps", &t.tau_anneal_steps, 0, 2000000000,
           "Eq. 13: steps over which tau falls to tau_min; 0 = 80 % of training.steps");
  r.addDouble("training.load_balance", &t.load_balance, 0, 1e6,
              "weight of the expert load-balancing loss (0: off)");
  r.addBool("training.parallel_target", &t.parallel_target,
            "run the target network's forward pass on a second thread while the online network "
            "learns (same results; uses a second core)");
  r.addBool("training.mask_invalid", &t.mask_invalid,
            "never choose moves that leave the map or enter an obstacle (false: the episode "
            "ends there with the collision penalty, as in the paper)");
  r.addInt("training.t_max", &t.t_max, 0, 2000000000,
           "training episodes are truncated after this many steps (0: env T_max); evaluation "
           "and planning use the environment's limits");
  r.addInt("training.n_max", &t.n_max, 0, 2000000000,
           "training episodes are truncated after this many steps without a cover (0: env "
           "N_max)");
  r.addDouble("training.stop_at_bound", &t.stop_at_bound, 0, 100,
              "stop training once a greedy evaluation is complete with a path at most this "
              "times the map's coverage bound (1: at the bound, where no route is shorter; 0: "
              "never)");
  r.addDouble("training.demo_share", &t.demo_share, 0, 1,
              "share of each batch drawn from a demonstration of the map "
              "(training.demo_planner), with DQfD's "
              "large-margin loss on it (0: no demonstrations)");
  r.addDouble("training.demo_margin", &t.demo_margin, 0, 1e6,
              "DQfD margin: how far the demonstrated move's Q must lie above the others'");
  r.addDouble("training.demo_weight", &t.demo_weight, 0, 1e6,
              "weight of DQfD's margin loss beside the TD loss");
  r.addInt("training.demo_pretrain", &t.demo_pretrain, 0, 100000000,
           "with demonstrations: updates on them alone before the first environment step");
  r.addChoice("training.demo_planner", &t.demo_planner, {"tsp", "swath"},
              "with demonstrations: the planner whose route on each demonstration map is "
              "demonstrated (tsp: the shortest tour; swath: straight passes, sortie breaks at "
              "pass ends)");
  r.addInt("training.checkpoint_every", &t.checkpoint_every, 0, 2000000000,
           "environment steps between checkpoints (0: only at the end and on Ctrl-C)");
  r.addDouble("training.checkpoint_minutes", &t.checkpoint_minutes, 0, 1e6,
              "also checkpoint when this many minutes passed since the last one (0: by steps "
              "only)");
}

double epsilonAt(const TrainingSettings& t, long episode, long step) {
  const double n = t.eps_unit > 0 ? double(step) / t.eps_unit : double(episode);
  return t.eps_min + (t.eps_max - t.eps_min) * std::exp(-n / t.eps_decay);
}

double tauAt(const TrainingSettings& t, long step) {
  const double span = t.tau_anneal_steps > 0 ? t.tau_anneal_steps : 0.8 * t.steps;
  const double progress = span > 0 ? std::min(1.0, double(step) / span) : 1.0;
  return std::max(t.tau_min, t.tau_start - (t.tau_start - t.tau_min) * progress);
}

}  // namespace hcpp::planner::rl

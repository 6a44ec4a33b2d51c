#pragma once
// Shared fixtures of the RL tests: a tiny map, small networks, one torch thread.
#include <string>

#include "../scratch_dir.h"
#include "../tiny_map.h"
#include "grid/map_format.h"
#include "planner/rl/agent.h"
#include "planner/rl/trainer.h"

namespace hcpp::planner::rl::testing {

// 5x5, 8 task cells in two levels, one obstacle; no recharge needed.
inline grid::TaskMap tinyMap() {
  return grid::parseMap(hcpp::testing::kTinyMapText, "tiny.map");
}

// Networks small enough that a test trains in seconds.
inline RlSettings smallSettings() {
  RlSettings s;
  s.network.conv_channels = 16;
  s.network.hidden = 64;
  s.network.frame_channels = 16;
  s.network.frame_features = 48;
  s.network.history = 3;
  s.network.lstm_hidden = 24;
  s.network.experts = 3;
  s.network.expert_hidden = 32;
  s.network.gate_rank = 4;
  s.training.batch_size = 32;
  s.training.warmup_steps = 200;
  s.training.target_update = 250;
  s.training.learning_rate = 1e-3;
  s.training.eps_decay = 15;
  s.training.train_every = 4;  // the settings these tiny runs were measured with
  s.training.eps_unit = 0;     // decay per episode
  s.training.t_max = 0;        // and the environment's episode limits
  s.training.n_max = 0;
  s.training.replay_capacity = 20000;
  s.training.checkpoint_every = 0;
  return s;
}

// A file of its own under $TMPDIR (scratch_dir.h), so concurrent suites never share one.
inline std::string tempPath(const std::string& name) {
  return hcpp::testing::scratchFile("hcpp_rl_" + name).string();
}

struct OneThread {
  OneThread() { setTorchThreads(1); }
};

}  // namespace hcpp::planner::rl::testing
